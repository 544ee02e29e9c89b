//! A small glTF 2.0 binary (`.glb`) writer: one buffer, accessors, and the JSON document.
//!
//! Written by hand over `serde_json` rather than with a glTF crate: the exporter needs only a
//! handful of the format's objects (accessors, meshes, skins, nodes, animations, a camera,
//! materials, one light), each a few JSON fields, and the one well-kept crate for it
//! (`gltf-json`) would add a dependency tree for what is here about a hundred lines. The file
//! is checked by the Khronos validator and by Blender's importer in `make test`
//! (`docs/film.md`).

use serde_json::{json, Value};

/// glTF `bufferView.target` for vertex attributes.
pub const ARRAY_BUFFER: u32 = 34962;
/// glTF `bufferView.target` for indices.
pub const ELEMENT_ARRAY_BUFFER: u32 = 34963;
const FLOAT: u32 = 5126;
const UNSIGNED_SHORT: u32 = 5123;
const UNSIGNED_INT: u32 = 5125;

/// The document being built: its JSON arrays and the binary buffer.
#[derive(Debug, Default)]
pub struct Doc {
    pub bin: Vec<u8>,
    pub buffer_views: Vec<Value>,
    pub accessors: Vec<Value>,
    pub meshes: Vec<Value>,
    pub materials: Vec<Value>,
    pub nodes: Vec<Value>,
    pub skins: Vec<Value>,
    pub cameras: Vec<Value>,
    pub channels: Vec<Value>,
    pub samplers: Vec<Value>,
    pub lights: Vec<Value>,
    pub scene_nodes: Vec<usize>,
}

fn type_name(components: usize) -> &'static str {
    match components {
        1 => "SCALAR",
        2 => "VEC2",
        3 => "VEC3",
        4 => "VEC4",
        16 => "MAT4",
        _ => unreachable!("no glTF accessor type has {components} components"),
    }
}

impl Doc {
    fn view(&mut self, bytes: &[u8], target: Option<u32>) -> usize {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        let mut v = json!({"buffer": 0, "byteOffset": self.bin.len(), "byteLength": bytes.len()});
        if let Some(t) = target {
            v["target"] = json!(t);
        }
        self.bin.extend_from_slice(bytes);
        self.buffer_views.push(v);
        self.buffer_views.len() - 1
    }

    /// A float accessor of `components` per element; `bounds` adds min and max (required
    /// for positions and animation inputs).
    pub fn floats(&mut self, data: &[f32], components: usize, bounds: bool, target: Option<u32>) -> usize {
        let bytes: Vec<u8> = data.iter().flat_map(|x| x.to_le_bytes()).collect();
        let view = self.view(&bytes, target);
        let count = data.len() / components;
        let mut a = json!({"bufferView": view, "componentType": FLOAT, "count": count, "type": type_name(components)});
        if bounds && count > 0 {
            let mut min = vec![f32::INFINITY; components];
            let mut max = vec![f32::NEG_INFINITY; components];
            for e in data.chunks_exact(components) {
                for c in 0..components {
                    min[c] = min[c].min(e[c]);
                    max[c] = max[c].max(e[c]);
                }
            }
            a["min"] = json!(min);
            a["max"] = json!(max);
        }
        self.accessors.push(a);
        self.accessors.len() - 1
    }

    /// Joint indices, four per vertex (a JOINTS_n attribute).
    pub fn joints(&mut self, data: &[u16]) -> usize {
        let bytes: Vec<u8> = data.iter().flat_map(|x| x.to_le_bytes()).collect();
        let view = self.view(&bytes, Some(ARRAY_BUFFER));
        self.accessors.push(json!({"bufferView": view, "componentType": UNSIGNED_SHORT, "count": data.len() / 4, "type": "VEC4"}));
        self.accessors.len() - 1
    }

    /// Triangle indices.
    pub fn indices(&mut self, data: &[u32]) -> usize {
        let bytes: Vec<u8> = data.iter().flat_map(|x| x.to_le_bytes()).collect();
        let view = self.view(&bytes, Some(ELEMENT_ARRAY_BUFFER));
        self.accessors.push(
            json!({"bufferView": view, "componentType": UNSIGNED_INT, "count": data.len(), "type": "SCALAR"}),
        );
        self.accessors.len() - 1
    }

    pub fn node(&mut self, v: Value) -> usize {
        self.nodes.push(v);
        self.nodes.len() - 1
    }

    pub fn mesh(&mut self, v: Value) -> usize {
        self.meshes.push(v);
        self.meshes.len() - 1
    }

    pub fn material(&mut self, v: Value) -> usize {
        self.materials.push(v);
        self.materials.len() - 1
    }

    /// An animation channel on `node`'s `path` with its own sampler.
    pub fn channel(&mut self, node: usize, path: &str, input: usize, output: usize, step: bool) {
        self.samplers.push(
            json!({"input": input, "output": output, "interpolation": if step { "STEP" } else { "LINEAR" }}),
        );
        self.channels
            .push(json!({"sampler": self.samplers.len() - 1, "target": {"node": node, "path": path}}));
    }

    /// The whole `.glb`: the 12-byte header, the JSON chunk (space padded) and the binary
    /// chunk (zero padded).
    pub fn finish(mut self, generator: &str, animation: &str, extras: Value) -> Vec<u8> {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        let mut doc = json!({
            "asset": {"version": "2.0", "generator": generator},
            "scene": 0,
            "scenes": [{"name": "shoal", "nodes": self.scene_nodes, "extras": extras}],
            "nodes": self.nodes,
            "meshes": self.meshes,
            "materials": self.materials,
            "accessors": self.accessors,
            "bufferViews": self.buffer_views,
            "buffers": [{"byteLength": self.bin.len()}],
        });
        for (key, v) in [("skins", self.skins), ("cameras", self.cameras)] {
            if !v.is_empty() {
                doc[key] = Value::Array(v);
            }
        }
        if !self.channels.is_empty() {
            doc["animations"] =
                json!([{"name": animation, "channels": self.channels, "samplers": self.samplers}]);
        }
        if !self.lights.is_empty() {
            doc["extensionsUsed"] = json!(["KHR_lights_punctual"]);
            doc["extensions"] = json!({"KHR_lights_punctual": {"lights": self.lights}});
        }
        let mut text = serde_json::to_vec(&doc).unwrap_or_default();
        while !text.len().is_multiple_of(4) {
            text.push(b' ');
        }
        let total = 12 + 8 + text.len() + 8 + self.bin.len();
        let mut out = Vec::with_capacity(total);
        out.extend_from_slice(b"glTF");
        out.extend_from_slice(&2u32.to_le_bytes());
        out.extend_from_slice(&(total as u32).to_le_bytes());
        out.extend_from_slice(&(text.len() as u32).to_le_bytes());
        out.extend_from_slice(b"JSON");
        out.extend_from_slice(&text);
        out.extend_from_slice(&(self.bin.len() as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(&self.bin);
        out
    }
}
