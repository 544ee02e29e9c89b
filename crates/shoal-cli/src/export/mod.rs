//! `shoal export REC --gltf out.glb`: a recording as a glTF 2.0 binary for Blender and other
//! animation tools (`docs/film.md`).
//!
//! Each fish is a skinned mesh: the page's skin (`skin.rs`) in the fish's first exported pose,
//! a joint per body node, animated at every recorded frame by its node's position and its
//! ring's orientation. Plants are skinned chains (a joint per node), the fishing line a
//! skinned tube between its two ends; food particles and the hook are animated nodes; rocks,
//! the height-field seabed and the water surface are static meshes; the scene's scripted
//! camera is an animated glTF camera, and the light from above a `KHR_lights_punctual` sun.
//! Positions are metres in glTF's axes: simulation (x, y, z) is glTF (x, z, −y), which a
//! Z-up importer such as Blender's turns back into (x, y, z).

mod glb;
pub mod skin;

use std::collections::{BTreeMap, BTreeSet};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use glam::{DMat3, DMat4, DQuat, DVec3};
use indicatif::{ProgressBar, ProgressStyle};
use serde_json::{json, Value};
use shoal::record::{Frame, Header};
use shoal::scene::{self, Scene};
use shoal::world::obstacles::Rock;

use crate::run::{open_recording, Invalid};
use glb::{Doc, ARRAY_BUFFER};
use skin::{Influences, INFLUENCES, NODES};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// A `.shoal` recording.
    recording: PathBuf,
    /// Write a glTF 2.0 binary (`.glb`) here.
    #[arg(long)]
    gltf: PathBuf,
    /// First simulated second to export (default: the recording's start).
    #[arg(long)]
    from: Option<f64>,
    /// Last simulated second to export (default: its end).
    #[arg(long)]
    to: Option<f64>,
    /// Only these fishes, by id (comma separated, as `shoal view`'s inspector numbers them).
    #[arg(long, value_delimiter = ',')]
    fish: Option<Vec<u32>>,
    /// Also write the exported fishes' node positions (simulation axes, metres) at every
    /// exported frame as JSON, to check the file against in another tool.
    #[arg(long)]
    nodes_json: Option<PathBuf>,
    /// No progress bar or closing line.
    #[arg(long)]
    quiet: bool,
}

/// Simulation (x, y, z) in glTF's axes.
fn gl(p: [f32; 3]) -> DVec3 {
    DVec3::new(p[0] as f64, p[2] as f64, -(p[1] as f64))
}

fn gl64(p: [f64; 3]) -> DVec3 {
    DVec3::new(p[0], p[2], -p[1])
}

fn f3(v: DVec3) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}

fn flat3(v: &[DVec3]) -> Vec<f32> {
    v.iter().flat_map(|p| f3(*p)).collect()
}

/// The frames of a recording within a time window, with every fish's, plant's, food
/// particle's and the hook's track over them.
pub struct Tracks {
    /// Simulated time of each exported frame, seconds.
    pub times: Vec<f64>,
    /// Steps of the exported frames.
    pub steps: Vec<u64>,
    /// By (id, generation): species and the nodes in each frame (None where absent).
    pub fishes: BTreeMap<(u32, u32), FishTrack>,
    plants: BTreeMap<u32, Vec<Option<Vec<[f32; 3]>>>>,
    food: BTreeMap<u32, Vec<Option<[f32; 3]>>>,
    hook: Vec<Option<shoal::record::HookFrame>>,
}

pub struct FishTrack {
    pub species: u16,
    pub nodes: Vec<Option<[[f32; 3]; NODES]>>,
}

impl Tracks {
    fn new() -> Self {
        Tracks {
            times: vec![],
            steps: vec![],
            fishes: BTreeMap::new(),
            plants: BTreeMap::new(),
            food: BTreeMap::new(),
            hook: vec![],
        }
    }

    fn add(&mut self, f: &Frame, only: Option<&BTreeSet<u32>>) {
        let k = self.times.len();
        self.times.push(f.time);
        self.steps.push(f.step);
        for fish in &f.fishes {
            if only.is_some_and(|s| !s.contains(&fish.id)) {
                continue;
            }
            let t = self
                .fishes
                .entry((fish.id, fish.generation))
                .or_insert_with(|| FishTrack { species: fish.species, nodes: vec![] });
            t.nodes.resize(k, None);
            t.nodes.push(Some(fish.nodes));
        }
        for p in &f.plants {
            let t = self.plants.entry(p.id).or_default();
            t.resize(k, None);
            t.push(Some(p.nodes.clone()));
        }
        for p in &f.food {
            let t = self.food.entry(p.id).or_default();
            t.resize(k, None);
            t.push(Some(p.pos));
        }
        self.hook.push(f.hook.clone());
    }

    fn close(&mut self) {
        let n = self.times.len();
        self.fishes.values_mut().for_each(|t| t.nodes.resize(n, None));
        self.plants.values_mut().for_each(|t| t.resize(n, None));
        self.food.values_mut().for_each(|t| t.resize(n, None));
    }
}

/// Each frame's value, with an absent one held at the nearest present (the previous one, or
/// the first for frames before it), and whether it was present. None if never present.
fn filled<T: Clone>(track: &[Option<T>]) -> Option<(Vec<T>, Vec<bool>)> {
    let first = track.iter().find_map(|x| x.clone())?;
    let mut last = first;
    let mut out = Vec::with_capacity(track.len());
    for x in track {
        if let Some(v) = x {
            last = v.clone();
        }
        out.push(last.clone());
    }
    Some((out, track.iter().map(Option::is_some).collect()))
}

/// Reads the frames of `path` within [from, to] seconds: the header and the tracks. A cut
/// file gives its whole frames (with a warning); damage is an error naming the file.
pub fn read_tracks(
    path: &Path,
    from: Option<f64>,
    to: Option<f64>,
    only: Option<&BTreeSet<u32>>,
    quiet: bool,
) -> anyhow::Result<(Header, Tracks)> {
    let mut r = open_recording(path)?;
    let header = r.header().clone();
    let bad = |e: shoal::record::RecordError| Invalid(format!("{}: {e}", path.display()));
    let total = r.frame_count().map_err(bad)? as u64;
    let pb = bar(total, "frames read", quiet);
    let mut tracks = Tracks::new();
    let (lo, hi) = (from.unwrap_or(f64::NEG_INFINITY), to.unwrap_or(f64::INFINITY));
    let mut k = 0;
    while let Some(f) = r.next_frame().map_err(bad)? {
        k += 1;
        if k % 64 == 0 {
            pb.set_position(k);
        }
        if f.time < lo - 1e-9 {
            continue;
        }
        if f.time > hi + 1e-9 {
            break;
        }
        tracks.add(&f, only);
    }
    pb.finish_and_clear();
    tracks.close();
    let s = r.summary();
    // Warnings are printed whatever `--quiet` says: it hides only the progress bar and the
    // closing line.
    if s.truncated {
        eprintln!(
            "warning: {} is cut off after frame {} ({} bytes of a partial frame ignored); its {} whole frames are read",
            path.display(),
            s.frames.saturating_sub(1),
            s.bytes_ignored,
            s.frames
        );
    }
    if tracks.times.is_empty() {
        bail!(Invalid(format!(
            "{}: no frames in the time range asked for ({} frames in the file)",
            path.display(),
            s.frames
        )));
    }
    if let Some(ids) = only {
        let seen: BTreeSet<u32> = tracks.fishes.keys().map(|k| k.0).collect();
        let missing: Vec<String> = ids.difference(&seen).map(u32::to_string).collect();
        if !missing.is_empty() {
            bail!(Invalid(format!(
                "{}: no fish with id {} in the frames exported",
                path.display(),
                missing.join(", ")
            )));
        }
    }
    Ok((header, tracks))
}

/// The scene of a recording's header; None (with a warning) when it cannot be read.
pub fn header_scene(header: &Header, path: &Path) -> Option<Scene> {
    match scene::parse(&header.scene, &format!("{} (scene)", path.display())) {
        Ok(s) => Some(s),
        Err(e) => {
            eprintln!("warning: the recording's scene cannot be read, so the seabed, rocks and camera are left out: {e}");
            None
        }
    }
}

pub fn bar(total: u64, what: &str, quiet: bool) -> ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let pb = ProgressBar::new(total);
    pb.set_style(
        ProgressStyle::with_template(&format!("{{bar:40}} {{pos}}/{{len}} {what}  {{per_sec}}  ETA {{eta}}"))
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    pb
}

pub fn run(a: Args) -> anyhow::Result<()> {
    if let (Some(f), Some(t)) = (a.from, a.to) {
        if f.partial_cmp(&t) != Some(std::cmp::Ordering::Less) && f != t {
            bail!("--from {f} must not be after --to {t}");
        }
    }
    let only: Option<BTreeSet<u32>> = a.fish.as_ref().map(|v| v.iter().copied().collect());
    let (header, tracks) = read_tracks(&a.recording, a.from, a.to, only.as_ref(), a.quiet)?;
    let scene = header_scene(&header, &a.recording);
    let pb = bar(tracks.fishes.len() as u64 + 1, "objects written", a.quiet);
    let bytes = build(&header, scene.as_ref(), &tracks, &pb)?;
    pb.finish_and_clear();
    std::fs::write(&a.gltf, &bytes).with_context(|| format!("writing {}", a.gltf.display()))?;
    if let Some(p) = &a.nodes_json {
        write_nodes_json(p, &header, &tracks)?;
    }
    if !a.quiet {
        eprintln!(
            "wrote {}: {} fishes, {} frames ({:.2}–{:.2} s), {:.1} MB",
            a.gltf.display(),
            tracks.fishes.len(),
            tracks.times.len(),
            tracks.times[0],
            tracks.times[tracks.times.len() - 1],
            bytes.len() as f64 / 1e6
        );
    }
    Ok(())
}

/// The reference positions: per fish (named as in the glTF file), its body length and the
/// nodes at every exported frame (null where absent).
fn write_nodes_json(path: &Path, header: &Header, t: &Tracks) -> anyhow::Result<()> {
    let fishes: Vec<Value> = t
        .fishes
        .iter()
        .map(|(&(id, g), tr)| {
            json!({
                "name": fish_name(id, g),
                "body_length": header.species.get(tr.species as usize).map_or(1.0, |s| s.body_length),
                "nodes": tr.nodes,
            })
        })
        .collect();
    let doc = json!({"times": t.times, "steps": t.steps, "fishes": fishes});
    std::fs::write(path, serde_json::to_string(&doc)?).with_context(|| format!("writing {}", path.display()))
}

fn fish_name(id: u32, generation: u32) -> String {
    if generation == 0 {
        format!("fish {id}")
    } else {
        format!("fish {id}.{generation}")
    }
}

/// A rotation whose local −Z looks from `eye` towards `at`, +Y as near world up as it can
/// be (glTF cameras and lights look along −Z).
fn look_rotation(eye: DVec3, at: DVec3) -> DQuat {
    let f = (at - eye).normalize_or_zero();
    if f == DVec3::ZERO {
        return DQuat::IDENTITY;
    }
    let z = -f;
    let up = if f.y.abs() > 0.999 { DVec3::Z } else { DVec3::Y };
    let x = up.cross(z).normalize();
    let y = z.cross(x);
    DQuat::from_mat3(&DMat3::from_cols(x, y, z)).normalize()
}

/// Quaternions as a glTF rotation track, each on the same side as the one before so that
/// interpolation takes the short way.
fn quat_track(q: impl Iterator<Item = DQuat>) -> Vec<f32> {
    let mut prev = DQuat::IDENTITY;
    let mut out = vec![];
    for (k, mut r) in q.enumerate() {
        if k > 0 && r.dot(prev) < 0.0 {
            r = -r;
        }
        prev = r;
        out.extend([r.x as f32, r.y as f32, r.z as f32, r.w as f32]);
    }
    out
}

fn trs(t: DVec3, r: DQuat) -> Value {
    json!({"translation": f3(t), "rotation": [r.x as f32, r.y as f32, r.z as f32, r.w as f32]})
}

/// A mesh primitive's attribute set from positions, normals and optional colors.
fn primitive(
    doc: &mut Doc,
    pos: &[DVec3],
    nrm: &[DVec3],
    col: Option<&[[f32; 3]]>,
    idx: usize,
    mat: usize,
) -> Value {
    let p = doc.floats(&flat3(pos), 3, true, Some(ARRAY_BUFFER));
    let n = doc.floats(&flat3(nrm), 3, false, Some(ARRAY_BUFFER));
    let mut attrs = json!({"POSITION": p, "NORMAL": n});
    if let Some(c) = col {
        let c: Vec<f32> = c.iter().flatten().copied().collect();
        attrs["COLOR_0"] = json!(doc.floats(&c, 3, false, Some(ARRAY_BUFFER)));
    }
    json!({"attributes": attrs, "indices": idx, "material": mat})
}

fn normals_of(pos: &[DVec3], idx: &[u32]) -> Vec<DVec3> {
    let mut n = vec![DVec3::ZERO; pos.len()];
    for t in idx.chunks_exact(3) {
        let (a, b, c) = (t[0] as usize, t[1] as usize, t[2] as usize);
        let f = (pos[b] - pos[a]).cross(pos[c] - pos[a]);
        n[a] += f;
        n[b] += f;
        n[c] += f;
    }
    n.iter().map(|v| v.normalize_or(DVec3::Y)).collect()
}

/// A deterministic value in [−1, 1] for a point (the page's rock bumps and sand).
fn bump(x: f64, y: f64, z: f64, seed: f64) -> f64 {
    let h = (x * 12.9898 + y * 78.233 + z * 37.719 + seed * 19.17).sin() * 43758.5453;
    2.0 * (h - h.floor()) - 1.0
}

/// A UV sphere (radius 1, centred on 0): positions and triangles.
fn sphere(lon: usize, lat: usize) -> (Vec<DVec3>, Vec<u32>) {
    let mut p = vec![];
    for j in 0..=lat {
        let phi = std::f64::consts::PI * j as f64 / lat as f64;
        for i in 0..=lon {
            let th = 2.0 * std::f64::consts::PI * i as f64 / lon as f64;
            p.push(DVec3::new(phi.sin() * th.cos(), phi.cos(), -phi.sin() * th.sin()));
        }
    }
    let mut idx = vec![];
    for j in 0..lat {
        for i in 0..lon {
            let a = (j * (lon + 1) + i) as u32;
            let b = a + lon as u32 + 1;
            if j > 0 {
                idx.extend([a, b, a + 1]);
            }
            if j + 1 < lat {
                idx.extend([a + 1, b, b + 1]);
            }
        }
    }
    (p, idx)
}

/// A tube along a polyline (each point with its radius), `sides` around, open ends.
fn tube(points: &[(DVec3, f64)], sides: usize) -> (Vec<DVec3>, Vec<DVec3>, Vec<u32>) {
    let (mut p, mut n, mut idx) = (vec![], vec![], vec![]);
    for (k, &(c, r)) in points.iter().enumerate() {
        let a = points[k.saturating_sub(1)].0;
        let b = points[(k + 1).min(points.len() - 1)].0;
        let t = (b - a).normalize_or(DVec3::Y);
        let u = if t.x.abs() < 0.9 { DVec3::X } else { DVec3::Z };
        let u = (u - u.dot(t) * t).normalize();
        let v = t.cross(u);
        for i in 0..sides {
            let (s, co) = (2.0 * std::f64::consts::PI * i as f64 / sides as f64).sin_cos();
            let d = co * u + s * v;
            p.push(c + r * d);
            n.push(d);
        }
    }
    for k in 0..points.len() - 1 {
        for i in 0..sides {
            let i1 = (i + 1) % sides;
            let (a, b, c, d) = (k * sides + i, k * sides + i1, (k + 1) * sides + i, (k + 1) * sides + i1);
            idx.extend([a, b, c, b, d, c].map(|x| x as u32));
        }
    }
    (p, n, idx)
}

fn material(doc: &mut Doc, name: &str, rgba: [f64; 4], roughness: f64, metallic: f64, double: bool) -> usize {
    let mut m = json!({
        "name": name,
        "pbrMetallicRoughness": {"baseColorFactor": rgba, "metallicFactor": metallic, "roughnessFactor": roughness},
        "doubleSided": double,
    });
    if rgba[3] < 1.0 {
        m["alphaMode"] = json!("BLEND");
    }
    doc.material(m)
}

fn srgb_hex(h: u32, alpha: f64) -> [f64; 4] {
    [skin::linear((h >> 16) as u8), skin::linear((h >> 8) as u8), skin::linear(h as u8), alpha]
}

/// Builds the whole `.glb`.
pub fn build(
    header: &Header,
    scene: Option<&Scene>,
    t: &Tracks,
    pb: &ProgressBar,
) -> anyhow::Result<Vec<u8>> {
    let mut doc = Doc::default();
    let n = t.times.len();
    let t0 = t.times[0];
    let times: Vec<f32> = t.times.iter().map(|x| (x - t0) as f32).collect();
    let input = doc.floats(&times, 1, true, None);
    let hide = |doc: &mut Doc, node: usize, present: &[bool]| {
        if present.iter().all(|&p| p) {
            return;
        }
        let s: Vec<f32> = present.iter().flat_map(|&p| [if p { 1.0 } else { 0.0 }; 3]).collect();
        let out = doc.floats(&s, 3, false, None);
        doc.channel(node, "scale", input, out, true);
    };

    // Fishes.
    let fish_idx = doc.indices(&skin::indices());
    let weights = skin::weights();
    let set = |k: usize, w: &Influences| -> ([u16; 4], [f32; 4]) {
        let mut j = [0u16; 4];
        let mut x = [0f32; 4];
        for i in 0..4 {
            (j[i], x[i]) = w[4 * k + i];
            if x[i] == 0.0 {
                j[i] = 0;
            }
        }
        (j, x)
    };
    let mut attr_sets = vec![];
    for k in 0..INFLUENCES / 4 {
        let (js, ws): (Vec<[u16; 4]>, Vec<[f32; 4]>) = weights.iter().map(|w| set(k, w)).unzip();
        let ja = doc.joints(&js.concat());
        let wa = doc.floats(&ws.concat(), 4, false, Some(ARRAY_BUFFER));
        attr_sets.push((ja, wa));
    }
    // A material per species that has a fish in the file (the colors are the vertices').
    let mut species_mat: BTreeMap<u16, usize> = BTreeMap::new();
    for (&(id, generation), tr) in &t.fishes {
        pb.inc(1);
        let Some((nodes, present)) = filled(&tr.nodes) else { continue };
        let nodes: Vec<[DVec3; NODES]> = nodes.iter().map(|f| f.map(gl)).collect();
        let rot: Vec<[DQuat; 5]> = nodes.iter().map(skin::ring_rotations).collect();
        let first = present.iter().position(|&p| p).unwrap_or(0);
        let (bind, bind_rot) = (&nodes[first], &rot[first]);
        let sp = header.species.get(tr.species as usize);
        let colors =
            skin::fish_colors(sp.map_or(&[][..], |s| &s.colors), sp.map_or("plain", |s| &s.pattern), id);
        let (pos, nrm) = skin::fish_skin(bind);
        let mat = *species_mat.entry(tr.species).or_insert_with(|| {
            let name = sp.map_or("fish".to_string(), |s| s.name.clone());
            material(&mut doc, &format!("{name} skin"), [1.0, 1.0, 1.0, 1.0], 0.45, 0.1, true)
        });
        let mut prim = primitive(&mut doc, &pos, &nrm, Some(&colors), fish_idx, mat);
        for (k, (ja, wa)) in attr_sets.iter().enumerate() {
            prim["attributes"][format!("JOINTS_{k}")] = json!(ja);
            prim["attributes"][format!("WEIGHTS_{k}")] = json!(wa);
        }
        let name = fish_name(id, generation);
        let mesh = doc.mesh(json!({"name": format!("{name} skin"), "primitives": [prim]}));
        let joints: Vec<usize> = (0..NODES)
            .map(|j| {
                let mut v = trs(bind[j], bind_rot[skin::joint_ring(j)]);
                v["name"] = json!(format!("{name} node {j}"));
                doc.node(v)
            })
            .collect();
        let ibm: Vec<f32> = (0..NODES)
            .flat_map(|j| {
                let m = DMat4::from_rotation_translation(bind_rot[skin::joint_ring(j)], bind[j]).inverse();
                m.to_cols_array().map(|x| x as f32)
            })
            .collect();
        let ibm = doc.floats(&ibm, 16, false, None);
        let root = doc.node(json!({"name": name, "children": joints}));
        doc.skins.push(json!({"name": format!("{name} rig"), "joints": joints, "inverseBindMatrices": ibm, "skeleton": root}));
        let skin_node =
            doc.node(json!({"name": format!("{name} skin"), "mesh": mesh, "skin": doc.skins.len() - 1}));
        doc.scene_nodes.extend([root, skin_node]);
        // Animation: a translation per node, a rotation per ring (shared by its nodes).
        let rings: Vec<usize> = (0..5)
            .map(|r| {
                let q = quat_track(rot.iter().map(|x| x[r]));
                doc.floats(&q, 4, false, None)
            })
            .collect();
        for (j, &node) in joints.iter().enumerate() {
            let tr: Vec<f32> = nodes.iter().flat_map(|f| f3(f[j])).collect();
            let out = doc.floats(&tr, 3, false, None);
            doc.channel(node, "translation", input, out, false);
            doc.channel(node, "rotation", input, rings[skin::joint_ring(j)], false);
        }
        hide(&mut doc, root, &present);
    }

    // Plants: one skinned mesh, a joint per node of every blade.
    let plant_tracks: Vec<(u32, Vec<Vec<DVec3>>)> = t
        .plants
        .iter()
        .filter_map(|(&id, tr)| {
            let (f, _) = filled(tr)?;
            let f: Vec<Vec<DVec3>> = f.iter().map(|nodes| nodes.iter().map(|&p| gl(p)).collect()).collect();
            // A blade is a fixed chain; one whose node count changes is left out rather than
            // rigged wrongly.
            let n = f[0].len();
            (n >= 2 && f.iter().all(|x| x.len() == n)).then_some((id, f))
        })
        .collect();
    if !plant_tracks.is_empty() {
        plants(&mut doc, &plant_tracks, input);
    }

    // Food: a small sphere per particle, hidden while it is not in the water.
    if !t.food.is_empty() {
        let (p, idx) = sphere(8, 6);
        let p: Vec<DVec3> = p.iter().map(|v| 0.012 * *v).collect();
        let nrm = normals_of(&p, &idx);
        let ia = doc.indices(&idx);
        let mat = material(&mut doc, "food", srgb_hex(0xe0c060, 1.0), 0.6, 0.0, false);
        let prim = primitive(&mut doc, &p, &nrm, None, ia, mat);
        let mesh = doc.mesh(json!({"name": "food particle", "primitives": [prim]}));
        let mut children = vec![];
        for (&id, tr) in &t.food {
            let Some((pos, present)) = filled(tr) else { continue };
            let node =
                doc.node(json!({"name": format!("food {id}"), "mesh": mesh, "translation": f3(gl(pos[0]))}));
            let out = doc.floats(&pos.iter().flat_map(|&p| f3(gl(p))).collect::<Vec<_>>(), 3, false, None);
            doc.channel(node, "translation", input, out, false);
            hide(&mut doc, node, &present);
            children.push(node);
        }
        let g = doc.node(json!({"name": "food", "children": children}));
        doc.scene_nodes.push(g);
    }

    if let Some((hooks, present)) = filled(&t.hook) {
        hook(&mut doc, &hooks, &present, input);
    }

    if let Some(s) = scene {
        statics(&mut doc, s);
    }
    camera_and_light(&mut doc, scene, &t.times, input);
    pb.inc(1);

    if doc.bin.len() > (u32::MAX as usize) - (64 << 20) {
        bail!(
            "the export would be {:.1} GB, more than a .glb can hold (4 GB): export fewer frames (--from, --to) or fishes (--fish)",
            doc.bin.len() as f64 / 1e9
        );
    }
    let extras = json!({"shoal": {
        "software": header.software, "seed": header.seed, "start_time": t0,
        "frames": n, "first_step": t.steps[0], "last_step": t.steps[n - 1],
        "frames_per_second": if n > 1 { (n - 1) as f64 / (t.times[n - 1] - t0) } else { 0.0 },
        // What glTF cannot carry, for a film-maker to rebuild (docs/film.md): the page's
        // water color (linear RGB), the distance it fades things out over, metres, and the
        // light's attenuation with depth (1/m).
        "water": {
            "color": [skin::linear(0x0f), skin::linear(0x4f), skin::linear(0x66)],
            "visibility": scene.map_or(8.0, |s| s.world.visibility),
            "light_attenuation": scene.map_or(0.08, |s| s.world.light.attenuation),
            "surface_height": scene.map_or(6.0, |s| s.world.size[2]),
        },
    }});
    let generator = format!("shoal {} (shoal export)", env!("CARGO_PKG_VERSION"));
    Ok(doc.finish(&generator, "film", extras))
}

fn plants(doc: &mut Doc, tracks: &[(u32, Vec<Vec<DVec3>>)], input: usize) {
    const SUB: usize = 3;
    let (mut pos, mut nrm, mut col, mut idx, mut js, mut ws) =
        (vec![], vec![], vec![], vec![], vec![], vec![]);
    let mut joints = vec![];
    let mut bind_joint = vec![];
    let base = [skin::linear(0x3f), skin::linear(0x8a), skin::linear(0x35)];
    let tip = [skin::linear(0xa8), skin::linear(0xd8), skin::linear(0x60)];
    for (id, tr) in tracks {
        let pts = &tr[0];
        let n = pts.len();
        let j0 = joints.len();
        for (i, p) in pts.iter().enumerate() {
            let node = doc.node(json!({"name": format!("plant {id} node {i}"), "translation": f3(*p)}));
            joints.push(node);
            bind_joint.push(*p);
            let out = doc.floats(&tr.iter().flat_map(|f| f3(f[i])).collect::<Vec<_>>(), 3, false, None);
            doc.channel(node, "translation", input, out, false);
        }
        let len: f64 = pts.windows(2).map(|w| w[0].distance(w[1])).sum();
        let az = *id as f64 * 2.399963;
        let side0 = DVec3::new(az.cos(), 0.0, az.sin());
        let stations = (n - 1) * SUB + 1;
        let first = pos.len() as u32;
        for s in 0..stations {
            let u = s as f64 / SUB as f64;
            let i = (u.floor() as usize).min(n - 2);
            let f = u - i as f64;
            // Catmull–Rom through the chain (ends extrapolated), as the page draws it.
            let p0 = if i > 0 { pts[i - 1] } else { 2.0 * pts[0] - pts[1] };
            let p3 = if i + 2 < n { pts[i + 2] } else { 2.0 * pts[n - 1] - pts[n - 2] };
            let (t2, t3) = (f * f, f * f * f);
            let w = [
                (-t3 + 2.0 * t2 - f) / 2.0,
                (3.0 * t3 - 5.0 * t2 + 2.0) / 2.0,
                (-3.0 * t3 + 4.0 * t2 + f) / 2.0,
                (t3 - t2) / 2.0,
            ];
            let x = w[0] * p0 + w[1] * pts[i] + w[2] * pts[i + 1] + w[3] * p3;
            let tan = (pts[i + 1] - pts[i]).normalize_or(DVec3::Y);
            let side = (side0 - side0.dot(tan) * tan).normalize_or(DVec3::X);
            let ff = s as f64 / (stations - 1) as f64;
            let width = (0.12 * len).max(0.015)
                * (std::f64::consts::PI * (0.15 + ff).min(1.0)).sin()
                * (1.0 - 0.85 * ff);
            let normal = tan.cross(side).normalize_or(DVec3::Z);
            let c: Vec<f32> = (0..3).map(|k| (base[k] + ff * (tip[k] - base[k])) as f32).collect();
            for sgn in [-0.5, 0.5] {
                pos.push(x + sgn * width * side);
                nrm.push(normal);
                col.push([c[0], c[1], c[2]]);
                // Weighted between the two nodes around the station, linearly.
                let (a, b) = ((j0 + i) as u16, (j0 + i + 1) as u16);
                if f == 0.0 || f == 1.0 {
                    js.extend([if f == 0.0 { a } else { b }, 0, 0, 0]);
                    ws.extend([1.0f32, 0.0, 0.0, 0.0]);
                } else {
                    js.extend([a, b, 0, 0]);
                    let wb = f as f32;
                    ws.extend([1.0 - wb, wb, 0.0, 0.0]);
                }
            }
        }
        for s in 0..stations as u32 - 1 {
            let a = first + 2 * s;
            idx.extend([a, a + 1, a + 2, a + 1, a + 3, a + 2]);
        }
    }
    let ia = doc.indices(&idx);
    let mat = material(doc, "plant", [1.0, 1.0, 1.0, 1.0], 0.8, 0.0, true);
    let mut prim = primitive(doc, &pos, &nrm, Some(&col), ia, mat);
    prim["attributes"]["JOINTS_0"] = json!(doc.joints(&js));
    prim["attributes"]["WEIGHTS_0"] = json!(doc.floats(&ws, 4, false, Some(ARRAY_BUFFER)));
    let mesh = doc.mesh(json!({"name": "plants", "primitives": [prim]}));
    let ibm: Vec<f32> = bind_joint
        .iter()
        .flat_map(|p| DMat4::from_translation(-*p).to_cols_array().map(|x| x as f32))
        .collect();
    let ibm = doc.floats(&ibm, 16, false, None);
    let root = doc.node(json!({"name": "plants", "children": joints}));
    doc.skins
        .push(json!({"name": "plants rig", "joints": joints, "inverseBindMatrices": ibm, "skeleton": root}));
    let skin_node = doc.node(json!({"name": "plants skin", "mesh": mesh, "skin": doc.skins.len() - 1}));
    doc.scene_nodes.extend([root, skin_node]);
}

/// The line (a skinned tube from the surface to the hook), the hook and its bait (hidden once
/// a fish has taken it).
fn hook(doc: &mut Doc, hooks: &[shoal::record::HookFrame], present: &[bool], input: usize) {
    let top0 = gl(hooks[0].line_top);
    let hook0 = gl(hooks[0].hook);
    let tops: Vec<f32> = hooks.iter().flat_map(|h| f3(gl(h.line_top))).collect();
    let ends: Vec<f32> = hooks.iter().flat_map(|h| f3(gl(h.hook))).collect();
    let metal = material(doc, "hook", srgb_hex(0xb0b8c0, 1.0), 0.3, 0.9, false);
    // The hook: a shank up from the bend and a J-shaped bend, in the hook joint's frame.
    let mut j = vec![(DVec3::new(0.02, 0.05, 0.0), 0.0025), (DVec3::new(0.02, 0.0, 0.0), 0.0025)];
    for k in 1..=8 {
        let a = std::f64::consts::PI * k as f64 / 8.0;
        j.push((DVec3::new(0.02 * a.cos(), -0.02 * a.sin(), 0.0), 0.0025));
    }
    let (hp, hn, hi) = tube(&j, 6);
    let ia = doc.indices(&hi);
    let prim = primitive(doc, &hp, &hn, None, ia, metal);
    let hook_mesh = doc.mesh(json!({"name": "hook", "primitives": [prim]}));
    let (bp, bi) = sphere(10, 8);
    let bp: Vec<DVec3> = bp.iter().map(|v| 0.014 * *v + DVec3::new(-0.02, 0.0, 0.0)).collect();
    let bn = normals_of(&bp, &bi);
    let ia = doc.indices(&bi);
    let bait_mat = material(doc, "bait", srgb_hex(0xd05050, 1.0), 0.7, 0.0, false);
    let prim = primitive(doc, &bp, &bn, None, ia, bait_mat);
    let bait_mesh = doc.mesh(json!({"name": "bait", "primitives": [prim]}));
    let bait = doc.node(json!({"name": "bait", "mesh": bait_mesh}));
    let taken: Vec<bool> = hooks.iter().zip(present).map(|(h, &p)| p && h.hooked_fish.is_none()).collect();
    let hook_shape = doc.node(json!({"name": "hook shape", "mesh": hook_mesh, "children": [bait]}));
    let top = doc.node(json!({"name": "line top", "translation": f3(top0)}));
    let end = doc.node(json!({"name": "hook", "translation": f3(hook0), "children": [hook_shape]}));
    let out = doc.floats(&tops, 3, false, None);
    doc.channel(top, "translation", input, out, false);
    let out = doc.floats(&ends, 3, false, None);
    doc.channel(end, "translation", input, out, false);
    if taken.iter().any(|&b| !b) {
        let s: Vec<f32> = taken.iter().flat_map(|&p| [if p { 1.0 } else { 0.0 }; 3]).collect();
        let out = doc.floats(&s, 3, false, None);
        doc.channel(bait, "scale", input, out, true);
    }
    // The line: a thin tube from the top joint to the hook joint, skinned to both.
    let (lp, ln, li) = tube(&[(top0, 0.0015), (hook0, 0.0015)], 6);
    let ia = doc.indices(&li);
    let line_mat = material(doc, "fishing line", [0.8, 0.87, 0.87, 0.8], 0.4, 0.0, false);
    let mut prim = primitive(doc, &lp, &ln, None, ia, line_mat);
    let js: Vec<u16> = (0..lp.len()).flat_map(|k| [if k < 6 { 0 } else { 1 }, 0, 0, 0]).collect();
    let ws: Vec<f32> = (0..lp.len()).flat_map(|_| [1.0f32, 0.0, 0.0, 0.0]).collect();
    prim["attributes"]["JOINTS_0"] = json!(doc.joints(&js));
    prim["attributes"]["WEIGHTS_0"] = json!(doc.floats(&ws, 4, false, Some(ARRAY_BUFFER)));
    let mesh = doc.mesh(json!({"name": "fishing line", "primitives": [prim]}));
    let ibm: Vec<f32> = [top0, hook0]
        .iter()
        .flat_map(|p| DMat4::from_translation(-*p).to_cols_array().map(|x| x as f32))
        .collect();
    let ibm = doc.floats(&ibm, 16, false, None);
    let root = doc.node(json!({"name": "fishing line", "children": [top, end]}));
    doc.skins.push(json!({"name": "fishing line rig", "joints": [top, end], "inverseBindMatrices": ibm, "skeleton": root}));
    let skin_node = doc.node(json!({"name": "fishing line skin", "mesh": mesh, "skin": doc.skins.len() - 1}));
    doc.scene_nodes.extend([root, skin_node]);
}

/// The seabed (the scene's height field, sand colored), rocks and the water's surface.
fn statics(doc: &mut Doc, s: &Scene) {
    let [sx, sy, sz] = s.world.size;
    let bed = &s.world.seabed;
    let (cols, rows) = bed.grid().unwrap_or((2, 2));
    let (nx, ny) = ((cols - 1).max(16), (rows - 1).max(16));
    let (mut p, mut c, mut idx) = (vec![], vec![], vec![]);
    let sand = DVec3::new(skin::linear(0xc9), skin::linear(0xb4), skin::linear(0x8a));
    let dark = DVec3::new(skin::linear(0x8a), skin::linear(0x7a), skin::linear(0x5c));
    for j in 0..=ny {
        for i in 0..=nx {
            let (x, y) = (sx * i as f64 / nx as f64, sy * j as f64 / ny as f64);
            p.push(gl64([x, y, bed.height_at(s.world.size, x, y)]));
            let k = 0.5 + 0.5 * bump((x * 40.0).round(), (y * 40.0).round(), 0.0, 3.0);
            c.push(f3(sand.lerp(dark, k)));
        }
    }
    for j in 0..ny {
        for i in 0..nx {
            let a = (j * (nx + 1) + i) as u32;
            let b = a + nx as u32 + 1;
            // Counter-clockwise seen from above (glTF +y).
            idx.extend([a, a + 1, b, a + 1, b + 1, b]);
        }
    }
    let nrm = normals_of(&p, &idx);
    let ia = doc.indices(&idx);
    let mat = material(doc, "seabed", [1.0, 1.0, 1.0, 1.0], 1.0, 0.0, false);
    let prim = primitive(doc, &p, &nrm, Some(&c), ia, mat);
    let mesh = doc.mesh(json!({"name": "seabed", "primitives": [prim]}));
    let bed = doc.node(json!({"name": "seabed", "mesh": mesh}));
    doc.scene_nodes.push(bed);

    let rock_mat = material(doc, "rock", srgb_hex(0x8a8174, 1.0), 0.95, 0.0, false);
    for (i, r) in s.rock.iter().enumerate() {
        let (p, idx) = rock_shape(r, i);
        let nrm = normals_of(&p, &idx);
        let ia = doc.indices(&idx);
        let prim = primitive(doc, &p, &nrm, None, ia, rock_mat);
        let mesh = doc.mesh(json!({"name": format!("rock {i}"), "primitives": [prim]}));
        let node = doc.node(json!({"name": format!("rock {i}"), "mesh": mesh}));
        doc.scene_nodes.push(node);
    }

    // The surface: a faint translucent sheet at the tank's depth, seen from both sides.
    let p = [[0.0, 0.0], [sx, 0.0], [sx, sy], [0.0, sy]].map(|q| gl64([q[0], q[1], sz]));
    let nrm = [DVec3::Y; 4];
    let ia = doc.indices(&[0, 1, 2, 0, 2, 3]);
    let mat = material(doc, "water surface", srgb_hex(0x8fd6e8, 0.18), 0.1, 0.0, true);
    let prim = primitive(doc, &p, &nrm, None, ia, mat);
    let mesh = doc.mesh(json!({"name": "water surface", "primitives": [prim]}));
    let node = doc.node(json!({"name": "water surface", "mesh": mesh}));
    doc.scene_nodes.push(node);
}

/// A rock's triangles in world glTF coordinates, bumped a little as the page bumps them.
fn rock_shape(r: &Rock, i: usize) -> (Vec<DVec3>, Vec<u32>) {
    match *r {
        Rock::Sphere { center, radius } => {
            let (p, idx) = sphere(24, 16);
            let c = gl64(center.to_array());
            let p = p
                .iter()
                .map(|v| {
                    let b = 1.0
                        + 0.07
                            * bump((v.x * 1e4).round(), (v.y * 1e4).round(), (v.z * 1e4).round(), i as f64);
                    c + radius * b * *v
                })
                .collect();
            (p, idx)
        }
        Rock::Capsule { a, b, radius } => {
            let (a, b) = (gl64(a.to_array()), gl64(b.to_array()));
            let axis = (b - a).normalize_or(DVec3::Y);
            let rot = DQuat::from_rotation_arc(DVec3::Y, axis);
            let half = 0.5 * a.distance(b);
            let mid = 0.5 * (a + b);
            let (p, idx) = sphere(24, 16);
            // The sphere's upper half moves up the axis, the lower down: a capsule.
            let p = p.iter().map(|v| mid + rot * (radius * *v + DVec3::Y * half * v.y.signum())).collect();
            (p, idx)
        }
        Rock::Box { center, half_extents, .. } => {
            let c = gl64(center.to_array());
            let h = DVec3::new(half_extents.x, half_extents.z, half_extents.y);
            let rot = DQuat::from_rotation_y(r.yaw());
            let mut p = vec![];
            let mut idx = vec![];
            // Six faces, four corners each, so each face keeps its own normal.
            for axis in 0..3 {
                for sign in [-1.0, 1.0] {
                    let n = DVec3::AXES[axis] * sign;
                    let u = DVec3::AXES[(axis + 1) % 3];
                    let v = n.cross(u);
                    let base = p.len() as u32;
                    for (su, sv) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                        p.push(c + rot * ((n + su * u + sv * v) * h));
                    }
                    idx.extend([base, base + 1, base + 2, base, base + 2, base + 3]);
                }
            }
            (p, idx)
        }
    }
}

/// The view of a camera script at time `t`: the page's `cameraAt` (smoothstep between
/// keyframes), in simulation coordinates, with the vertical field of view in degrees.
pub fn camera_at(keys: &[shoal::scene::CameraKey], t: f64) -> ([f64; 3], [f64; 3], f64) {
    let view = |k: &shoal::scene::CameraKey| (k.position, k.look_at, k.fov_deg);
    let (first, last) = (&keys[0], &keys[keys.len() - 1]);
    if t <= first.time || t.is_nan() {
        return view(first);
    }
    if t >= last.time {
        return view(last);
    }
    let i = keys.partition_point(|k| k.time <= t).saturating_sub(1);
    let (a, b) = (&keys[i], &keys[i + 1]);
    let u = (t - a.time) / (b.time - a.time);
    let s = u * u * (3.0 - 2.0 * u);
    let mix = |p: [f64; 3], q: [f64; 3]| std::array::from_fn(|c| p[c] + (q[c] - p[c]) * s);
    (mix(a.position, b.position), mix(a.look_at, b.look_at), a.fov_deg + (b.fov_deg - a.fov_deg) * s)
}

/// The page's camera where a scene has no script: in front of the tank, a little above.
pub fn default_view(size: [f64; 3]) -> ([f64; 3], [f64; 3], f64) {
    let [sx, sy, sz] = size;
    let d = sx.max(sy).max(sz);
    ([sx / 2.0 - 0.15 * d, -0.75 * d, sz * 0.4 + 0.35 * d], [sx / 2.0, sy / 2.0, sz * 0.4], 50.0)
}

fn camera_and_light(doc: &mut Doc, scene: Option<&Scene>, times: &[f64], input: usize) {
    let size = scene.map_or([10.0, 10.0, 6.0], |s| s.world.size);
    let script = scene.map(|s| &s.camera.script[..]).filter(|k| !k.is_empty());
    let views: Vec<([f64; 3], [f64; 3], f64)> = match script {
        Some(k) => times.iter().map(|&t| camera_at(k, t)).collect(),
        None => vec![default_view(size)],
    };
    let far = 10.0 * size[0].max(size[1]).max(size[2]) + 100.0;
    // glTF animates a camera's place, not its lens: the first view's field of view is kept.
    doc.cameras.push(json!({"name": "scene camera", "type": "perspective",
        "perspective": {"yfov": views[0].2.to_radians(), "aspectRatio": 16.0 / 9.0, "znear": 0.01, "zfar": far}}));
    let place = |v: &([f64; 3], [f64; 3], f64)| (gl64(v.0), look_rotation(gl64(v.0), gl64(v.1)));
    let (p0, r0) = place(&views[0]);
    let mut node = trs(p0, r0);
    node["name"] = json!("scene camera");
    node["camera"] = json!(0);
    let cam = doc.node(node);
    if views.len() > 1 {
        let out = doc.floats(&views.iter().flat_map(|v| f3(gl64(v.0))).collect::<Vec<_>>(), 3, false, None);
        doc.channel(cam, "translation", input, out, false);
        let q = quat_track(views.iter().map(|v| place(v).1));
        let out = doc.floats(&q, 4, false, None);
        doc.channel(cam, "rotation", input, out, false);
    }
    doc.scene_nodes.push(cam);
    // The sun above the surface, as the page places it, shining on the middle of the seabed.
    let [sx, sy, sz] = size;
    let from = gl64([sx * 0.45, sy * 0.4, sz + 8.0]);
    let at = gl64([sx / 2.0, sy / 2.0, 0.0]);
    doc.lights
        .push(json!({"name": "sun", "type": "directional", "color": [1.0, 0.88, 0.63], "intensity": 2000.0}));
    let mut node = trs(from, look_rotation(from, at));
    node["name"] = json!("sun");
    node["extensions"] = json!({"KHR_lights_punctual": {"light": 0}});
    let sun = doc.node(node);
    doc.scene_nodes.push(sun);
}
