//! `shoal export --gltf`: the file's structure and animation read back from its bytes, the
//! time window and fish filter, and the errors for foreign and cut files. The Khronos
//! validator and Blender check the same files in `make test` and `make test-blender`.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

fn shoal(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_shoal")).args(args).output().expect("run shoal")
}

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("shoal-export-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

fn ok(args: &[&str]) -> std::process::Output {
    let r = shoal(args);
    assert!(r.status.success(), "shoal {args:?}: {}", String::from_utf8_lossy(&r.stderr));
    r
}

/// A recording of go-fish (8 fishes, plants, hook, rock), 120 steps at 60 per second.
fn recording(name: &str) -> PathBuf {
    let out = tmp(&format!("{name}.shoal"));
    let scene = repo().join("scenes/go-fish.toml");
    ok(&["run", scene.to_str().unwrap(), "--steps", "120", "--out", out.to_str().unwrap(), "--quiet"]);
    out
}

/// The JSON and binary chunks of a .glb, checking its container.
fn glb(path: &Path) -> (Value, Vec<u8>) {
    let b = std::fs::read(path).unwrap();
    assert_eq!(&b[0..4], b"glTF");
    assert_eq!(u32::from_le_bytes(b[4..8].try_into().unwrap()), 2);
    assert_eq!(u32::from_le_bytes(b[8..12].try_into().unwrap()) as usize, b.len());
    let jl = u32::from_le_bytes(b[12..16].try_into().unwrap()) as usize;
    assert_eq!(&b[16..20], b"JSON");
    let json: Value = serde_json::from_slice(&b[20..20 + jl]).unwrap();
    let bl = u32::from_le_bytes(b[20 + jl..24 + jl].try_into().unwrap()) as usize;
    assert_eq!(&b[24 + jl..28 + jl], b"BIN\0");
    (json, b[28 + jl..28 + jl + bl].to_vec())
}

/// Accessor `i`'s floats.
fn floats(doc: &Value, bin: &[u8], i: usize) -> Vec<f32> {
    let a = &doc["accessors"][i];
    let v = &doc["bufferViews"][a["bufferView"].as_u64().unwrap() as usize];
    let off = v["byteOffset"].as_u64().unwrap() as usize;
    let len = v["byteLength"].as_u64().unwrap() as usize;
    bin[off..off + len].chunks_exact(4).map(|c| f32::from_le_bytes(c.try_into().unwrap())).collect()
}

#[test]
fn export_animates_every_fish_node_at_every_frame_as_recorded() {
    let rec = recording("all");
    let out = tmp("all.glb");
    let nodes = tmp("all.json");
    ok(&[
        "export",
        rec.to_str().unwrap(),
        "--gltf",
        out.to_str().unwrap(),
        "--nodes-json",
        nodes.to_str().unwrap(),
        "--quiet",
    ]);
    let (doc, bin) = glb(&out);
    let reference: Value = serde_json::from_str(&std::fs::read_to_string(&nodes).unwrap()).unwrap();
    let frames = reference["times"].as_array().unwrap().len();
    assert_eq!(frames, 120);
    let fishes = reference["fishes"].as_array().unwrap();
    assert_eq!(fishes.len(), 8);
    let skins: Vec<&str> =
        doc["skins"].as_array().unwrap().iter().map(|s| s["name"].as_str().unwrap()).collect();
    // A rig per fish, the plants' and the fishing line's.
    assert_eq!(skins.len(), 10, "{skins:?}");
    assert!(doc["cameras"].as_array().unwrap().len() == 1);
    let anim = &doc["animations"][0];
    let by_node =
        |name: &str| doc["nodes"].as_array().unwrap().iter().position(|n| n["name"] == name).unwrap();
    // Every fish joint's translation track equals the recorded node (glTF axes: x, z, −y).
    let mut worst = 0.0f64;
    for f in fishes {
        let name = f["name"].as_str().unwrap();
        for j in 0..23 {
            let node = by_node(&format!("{name} node {j}"));
            let ch = anim["channels"]
                .as_array()
                .unwrap()
                .iter()
                .find(|c| c["target"]["node"] == node && c["target"]["path"] == "translation")
                .expect("a translation channel");
            let s = &anim["samplers"][ch["sampler"].as_u64().unwrap() as usize];
            let input = floats(&doc, &bin, s["input"].as_u64().unwrap() as usize);
            assert_eq!(input.len(), frames);
            let out = floats(&doc, &bin, s["output"].as_u64().unwrap() as usize);
            for k in 0..frames {
                let p = &f["nodes"][k][j];
                let want = [p[0].as_f64().unwrap(), p[2].as_f64().unwrap(), -p[1].as_f64().unwrap()];
                for c in 0..3 {
                    worst = worst.max((out[3 * k + c] as f64 - want[c]).abs());
                }
            }
        }
    }
    assert!(worst < 1e-6, "largest joint difference {worst} m");
}

#[test]
fn export_keeps_the_time_window_and_the_fishes_asked_for() {
    let rec = recording("part");
    let out = tmp("part.glb");
    let nodes = tmp("part.json");
    ok(&[
        "export",
        rec.to_str().unwrap(),
        "--gltf",
        out.to_str().unwrap(),
        "--from",
        "0.5",
        "--to",
        "1.5",
        "--fish",
        "2,5",
        "--nodes-json",
        nodes.to_str().unwrap(),
        "--quiet",
    ]);
    let reference: Value = serde_json::from_str(&std::fs::read_to_string(&nodes).unwrap()).unwrap();
    let times: Vec<f64> =
        reference["times"].as_array().unwrap().iter().map(|t| t.as_f64().unwrap()).collect();
    // Steps 30 … 90 at 60 per second (the frame of step k is at k/60 s).
    assert_eq!(times.len(), 61, "{times:?}");
    assert!(times[0] >= 0.5 - 1e-9 && *times.last().unwrap() <= 1.5 + 1e-9);
    let (doc, _) = glb(&out);
    let fish_rigs = doc["skins"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|s| s["name"].as_str().unwrap().starts_with("fish "))
        .count();
    assert_eq!(fish_rigs, 2);
    assert_eq!(doc["scenes"][0]["extras"]["shoal"]["frames"], 61);
}

#[test]
fn export_names_a_foreign_or_cut_file_and_what_is_wrong() {
    let foreign = tmp("foreign.shoal");
    std::fs::write(&foreign, b"PK\x03\x04 not a recording at all").unwrap();
    let out = tmp("x.glb");
    let r = shoal(&["export", foreign.to_str().unwrap(), "--gltf", out.to_str().unwrap()]);
    assert_eq!(r.status.code(), Some(2));
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(err.contains("foreign.shoal") && err.contains("not a .shoal recording"), "{err}");

    let rec = std::fs::read(recording("cut-source")).unwrap();
    let cut_header = tmp("cut-header.shoal");
    std::fs::write(&cut_header, &rec[..100]).unwrap();
    let r = shoal(&["export", cut_header.to_str().unwrap(), "--gltf", out.to_str().unwrap()]);
    assert_eq!(r.status.code(), Some(2));
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(err.contains("cut-header.shoal") && err.contains("inside the header"), "{err}");

    // Cut inside its last frame: the whole frames are exported, and it says so (also under
    // --quiet, which hides only the progress bar and the closing line).
    let cut = tmp("cut.shoal");
    std::fs::write(&cut, &rec[..rec.len() - 200]).unwrap();
    let nodes = tmp("cut.json");
    let r = ok(&[
        "export",
        cut.to_str().unwrap(),
        "--gltf",
        out.to_str().unwrap(),
        "--nodes-json",
        nodes.to_str().unwrap(),
        "--quiet",
    ]);
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(err.contains("cut off") && err.contains("119 whole frames"), "{err}");
    let reference: Value = serde_json::from_str(&std::fs::read_to_string(&nodes).unwrap()).unwrap();
    assert_eq!(reference["times"].as_array().unwrap().len(), 119);
}
