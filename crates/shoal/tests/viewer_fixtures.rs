//! Fixtures for the browser viewer's decoder (`viewer/test/`): frame payloads as
//! `shoal::record::encode_frame_payload` makes them (the bytes the `shoal view` WebSocket
//! sends after its type byte), the values Rust decodes them to as JSON, a header, and the
//! body topology. The viewer's tests decode each `.bin` and compare with its `.json`.
//!
//! The test checks rather than rewrites: if a committed fixture differs from what this code
//! produces now, it fails and names the files. After an intended change (to the format, the
//! scene defaults or the simulation), rerun with `SHOAL_BLESS=1` to rewrite them, and commit
//! them with the change.

use std::path::{Path, PathBuf};

use serde_json::{json, Value};
use shoal::body::topology::{self, SpringClass};
use shoal::genome::{Genome, Lineage};
use shoal::record::lineage::LifeEntry;
use shoal::record::{
    capture, decode_frame_payload, encode_frame_payload, Event, FishFrame, FoodFrame, Frame, HookFrame,
    PlantFrame, FISH_NODES,
};
use shoal::scene;
use shoal::world::life::{Census, Death, LifeCounts, LifeRecord};
use shoal::world::Command;
use shoal::world::Species;

/// A small world with everything the viewer draws: three species, rocks of each shape,
/// plants, food and a hook.
const SCENE: &str = r##"
name = "viewer-fixture"
dt = 0.016666666666666666
seed = 7

[world]
size = [4.0, 3.0, 2.0]

[[species]]
name = "minnow"
inherits = "prey"
body_length = 0.15
colors = { body = "#4a7ab0", belly = "#e0e8f0", fin = "#30507a" }

[[population]]
species = "minnow"
count = 3
region = { min = [0.5, 0.5, 0.5], max = [2.0, 2.5, 1.5] }

[[population]]
species = "predator"
count = 1
region = { min = [2.5, 0.5, 0.5], max = [3.5, 2.5, 1.5] }

[[population]]
species = "default"
count = 2
region = { min = [1.0, 1.0, 0.5], max = [3.0, 2.0, 1.5] }

[food]
count = 4

[hook]
x = 2.0
y = 1.5
script = [{ action = "descend", depth = 1.0, speed = 0.5 }]

[[plant]]
position = [0.5, 2.5]
height = 0.8
segments = 4
fronds = 2

[[plant]]
position = [3.5, 0.5]
height = 1.0

[[rock]]
shape = "sphere"
center = [1.0, 1.0, 0.0]
radius = 0.3

[[rock]]
shape = "capsule"
a = [3.0, 2.5, 0.0]
b = [3.0, 2.5, 0.8]
radius = 0.15

[[rock]]
shape = "box"
center = [2.0, 0.4, 0.2]
half_extents = [0.3, 0.2, 0.2]
yaw_deg = 30.0
"##;

fn fixture_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../viewer/test/fixtures")
}

/// An `f32` as JSON: its exact value as an `f64` (so that JavaScript parses the very number
/// a `Float32Array` holds), or a string for the values JSON has no number for.
fn num(v: f32) -> Value {
    if v.is_nan() {
        json!("NaN")
    } else if v.is_infinite() {
        json!(if v > 0.0 { "Infinity" } else { "-Infinity" })
    } else {
        json!(v as f64)
    }
}

fn point(p: &[f32; 3]) -> Value {
    Value::Array(p.iter().map(|&c| num(c)).collect())
}

/// A mental-state value as the byte it was stored as (the decoder reads byte / 255).
fn unit_byte(v: f32) -> u8 {
    let b = (v * 255.0).round();
    assert!((0.0..=255.0).contains(&b) && (b / 255.0 - v).abs() < 1e-6, "{v} is not a stored byte / 255");
    b as u8
}

fn event_json(e: &Event) -> Value {
    match *e {
        Event::FoodEaten { fish, food } => json!({"tag": 1, "type": "FoodEaten", "fish": fish, "food": food}),
        Event::PreyEaten { predator, prey } => {
            json!({"tag": 2, "type": "PreyEaten", "predator": predator, "prey": prey})
        }
        Event::Hooked { fish } => json!({"tag": 3, "type": "Hooked", "fish": fish}),
        Event::IntentionChanged { fish, from, to } => {
            json!({"tag": 4, "type": "IntentionChanged", "fish": fish, "from": from, "to": to})
        }
        Event::CourtshipStage { fish, stage } => {
            json!({"tag": 5, "type": "CourtshipStage", "fish": fish, "stage": stage})
        }
        Event::Mated { male, female } => json!({"tag": 6, "type": "Mated", "male": male, "female": female}),
        Event::NonfiniteReset { fish } => json!({"tag": 7, "type": "NonfiniteReset", "fish": fish}),
        Event::ObstaclePenetration { fish } => json!({"tag": 8, "type": "ObstaclePenetration", "fish": fish}),
        Event::FishInterpenetration { a, b } => {
            json!({"tag": 9, "type": "FishInterpenetration", "a": a, "b": b})
        }
        ref other => panic!("the fixtures do not cover {other:?}: add it here and to the page's decoder"),
    }
}

/// What a decoder must read from a payload, as JSON (the frame as Rust decodes it).
fn frame_json(f: &Frame) -> Value {
    json!({
        "step": f.step,
        "time": f.time,
        "fishes": f.fishes.iter().map(|x| json!({
            "id": x.id,
            "generation": x.generation,
            "species": x.species,
            "intention": x.intention,
            "behavior": x.behavior,
            "motor": x.motor,
            "hunger_byte": unit_byte(x.hunger),
            "libido_byte": unit_byte(x.libido),
            "fear_byte": unit_byte(x.fear),
            "nodes": x.nodes.iter().map(point).collect::<Vec<_>>(),
        })).collect::<Vec<_>>(),
        "plants": f.plants.iter().map(|p| json!({
            "id": p.id,
            "nodes": p.nodes.iter().map(point).collect::<Vec<_>>(),
        })).collect::<Vec<_>>(),
        "food": f.food.iter().map(|p| json!({"id": p.id, "pos": point(&p.pos)})).collect::<Vec<_>>(),
        "hook": f.hook.as_ref().map(|h| json!({
            "line_top": point(&h.line_top),
            "hook": point(&h.hook),
            "hooked_fish": h.hooked_fish,
        })),
        "events": f.events.iter().map(event_json).collect::<Vec<_>>(),
        "life": f.life.iter().map(life_json).collect::<Vec<_>>(),
    })
}

/// A life entry as the viewer's decoder gives it (the parts it keeps).
fn life_json(e: &LifeEntry) -> Value {
    match e {
        LifeEntry::Born { fish, record } => json!({
            "type": "Born",
            "fish": fish,
            "species": record.species,
            "male": record.male,
            "serial": record.lineage.serial,
            "parents": record.lineage.parents,
            "generation": record.lineage.generation,
            "born": record.lineage.born,
        }),
        LifeEntry::Died { serial, time, death } => json!({
            "type": "Died",
            "serial": serial,
            "time": time,
            "death": serde_json::to_value(death).unwrap(),
        }),
        LifeEntry::Census(c) => json!({
            "type": "Census",
            "time": c.time,
            "alive": c.alive,
            "larvae": c.larvae,
            "maxGeneration": c.max_generation,
        }),
        LifeEntry::Counts(c) => {
            let v = serde_json::to_value(c).unwrap();
            let order = [
                "spawnings",
                "eggs_laid",
                "eggs_fertilized",
                "eggs_eaten",
                "eggs_decayed",
                "eggs_crowded",
                "hatched",
                "grown",
                "starved",
                "eaten",
            ];
            json!({ "type": "Counts", "counts": order.iter().map(|k| v[k].clone()).collect::<Vec<_>>() })
        }
        _ => unreachable!("a life entry the fixtures do not make"),
    }
}

/// Life entries of each kind: a founder and a child (one of them dead before any frame
/// showed it), a death, a census and the counts.
fn hand_made_life() -> Vec<LifeEntry> {
    let genome = Genome::of_species(&Species::default_species());
    let record = |serial: u64, parents: Option<[u64; 2]>, generation: u32, born: f64| LifeRecord {
        lineage: Lineage { serial, parents, generation, born, genome, stage: 0, starving: 0.0 },
        species: 2,
        male: serial.is_multiple_of(2),
        died: None,
        death: None,
        children: 0,
    };
    vec![
        LifeEntry::Born { fish: Some(5), record: record(0, None, 0, 0.0) },
        LifeEntry::Born { fish: None, record: record(300, Some([0, 129]), 7, 1234.5) },
        LifeEntry::Died { serial: 300, time: 1250.25, death: Death::Starved },
        LifeEntry::Died { serial: 0, time: 2000.0, death: Death::Eaten },
        LifeEntry::Census(Census {
            time: 2010.0,
            alive: 70000,
            larvae: 3,
            others: 1,
            eggs: 12,
            food: 99,
            max_generation: 7,
            mean_generation: 3.25,
        }),
        LifeEntry::Counts(LifeCounts {
            spawnings: 1,
            eggs_laid: 4,
            hatched: 300,
            starved: 129,
            eaten: 70000,
            ..Default::default()
        }),
    ]
}

/// A straight fish of length `len` along +x from `snout`, its rings as the topology lays
/// them out (top-left, top-right, bottom-right, bottom-left), bent sideways by `bend` m at
/// the tail.
fn fish_nodes(snout: [f32; 3], len: f32, bend: f32) -> [[f32; 3]; FISH_NODES] {
    let mut n = [[0.0f32; 3]; FISH_NODES];
    n[0] = snout;
    let rings = [
        (0.1f32, 0.05f32, 0.06f32),
        (0.3, 0.07, 0.09),
        (0.5, 0.06, 0.08),
        (0.7, 0.04, 0.05),
        (0.85, 0.02, 0.03),
    ];
    for (r, &(along, half_w, half_h)) in rings.iter().enumerate() {
        let side = bend * along * along;
        let corners = [(half_w, half_h), (-half_w, half_h), (-half_w, -half_h), (half_w, -half_h)];
        for (k, (w, h)) in corners.iter().enumerate() {
            n[topology::ring(r) + k] =
                [snout[0] - along * len, snout[1] + (w + side) * len, snout[2] + h * len];
        }
    }
    n[topology::TAIL_TOP] = [snout[0] - len, snout[1] + bend * len, snout[2] + 0.1 * len];
    n[topology::TAIL_BOTTOM] = [snout[0] - len, snout[1] + bend * len, snout[2] - 0.1 * len];
    n
}

fn fish(
    id: u32,
    generation: u32,
    species: u16,
    nodes: [[f32; 3]; FISH_NODES],
    codes: [u8; 3],
    hlf: [f32; 3],
) -> FishFrame {
    FishFrame {
        id,
        generation,
        species,
        nodes,
        intention: codes[0],
        behavior: codes[1],
        motor: codes[2],
        hunger: hlf[0],
        libido: hlf[1],
        fear: hlf[2],
    }
}

/// A frame made by hand to reach every branch of the format: consecutive and skipped ids,
/// multi-byte varints, generations, species changes, negative and positive step exponents,
/// a block of identical nodes, escaped blocks (huge and non-finite coordinates), plants of
/// 0, 1 and many nodes, food, a hook with a fish on it, and one event of each tag.
fn hand_made_frame() -> Frame {
    let mut huge = fish_nodes([1.0, 1.0, 1.0], 0.3, 0.0);
    huge[7] = [1.0e30, -2.5e29, 3.0];
    let tiny = fish_nodes([-2.5, 0.125, 1.0e-3], 1.0e-6, 0.3);
    let still = [[3.25f32, -1.5, 0.75]; FISH_NODES];
    let fishes = vec![
        fish(0, 0, 0, fish_nodes([1.5, 2.0, 1.2], 0.3, 0.0), [0, 0, 0], [0.0, 0.0, 0.0]),
        fish(1, 3, 0, fish_nodes([2.0, 1.0, 0.8], 0.3, 0.25), [1, 2, 1], [0.5, 0.25, 1.0]),
        fish(5, 0, 1, fish_nodes([0.3, 0.4, 0.5], 0.5, -0.3), [2, 5, 2], [0.1, 0.9, 0.33]),
        fish(200, 300, 1, fish_nodes([3.0, 2.5, 1.9], 0.2, 0.1), [3, 7, 3], [0.77, 0.0, 0.5]),
        fish(201, 0, 0, tiny, [4, 1, 0], [f32::NAN, 2.0, -1.0]),
        fish(202, 1, 2, huge, [5, 3, 1], [0.2, 0.4, 0.6]),
        fish(203, 70000, 300, still, [255, 254, 253], [1.0, 1.0, 1.0]),
        fish(70000, 0, 300, fish_nodes([-1.0e3, 2.0e3, -5.0e2], 1.5, 0.5), [6, 4, 2], [0.004, 0.996, 0.5]),
    ];
    let mut raw_plant: Vec<[f32; 3]> = (0..5).map(|i| [0.5, 0.5, i as f32 * 0.2]).collect();
    raw_plant[2] = [f32::NAN, 0.5, 0.4];
    raw_plant[4] = [0.5, f32::INFINITY, f32::NEG_INFINITY];
    let plants = vec![
        PlantFrame { id: 0, nodes: vec![] },
        PlantFrame { id: 1, nodes: vec![[2.0, 2.0, 0.0]] },
        PlantFrame {
            id: 7,
            nodes: (0..9)
                .map(|i| [1.0 + 0.02 * (i as f32).sin(), 2.0 - 0.01 * i as f32, 0.15 * i as f32])
                .collect(),
        },
        PlantFrame {
            id: 300,
            nodes: vec![[0.0, 0.0, 0.0], [1.0e6, -3.0e5, 2.0], [-7.5e5, 1.0, 4.0e5], [1.0, 2.0, 3.0]],
        },
        PlantFrame { id: 8, nodes: raw_plant },
    ];
    let food = vec![
        FoodFrame { id: 0, pos: [1.0, 2.0, 0.5] },
        FoodFrame { id: 127, pos: [0.1, 0.2, 0.3] },
        FoodFrame { id: 128, pos: [-0.0, 3.5, 1.75] },
        FoodFrame { id: 70000, pos: [5.5, 4.25, 2.125] },
    ];
    let events = vec![
        Event::FoodEaten { fish: 1, food: 128 },
        Event::PreyEaten { predator: 5, prey: 200 },
        Event::Hooked { fish: 200 },
        Event::IntentionChanged { fish: 0, from: 1, to: 2 },
        Event::CourtshipStage { fish: 201, stage: 4 },
        Event::Mated { male: 201, female: 1 },
        Event::NonfiniteReset { fish: 70000 },
        Event::ObstaclePenetration { fish: 0 },
        Event::FishInterpenetration { a: 1, b: 300 },
        Event::CourtshipStage { fish: 0, stage: 0 },
    ];
    Frame {
        step: 123_456_789,
        time: 2_057_613.15,
        fishes,
        plants,
        food,
        hook: Some(HookFrame { line_top: [2.0, 1.5, 3.0], hook: [2.0, 1.5, 1.25], hooked_fish: Some(200) }),
        events,
        life: hand_made_life(),
    }
}

/// A frame with nothing in it, and a hook with nothing on it.
fn empty_frame() -> Frame {
    Frame {
        step: 1 << 40,
        time: 1.0e7,
        hook: Some(HookFrame { line_top: [0.0, 0.0, 2.0], hook: [0.0, 0.0, 2.0], hooked_fish: None }),
        ..Frame::default()
    }
}

/// Every fixture file: name and bytes.
fn fixtures() -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    let mut add_frame = |name: &str, frame: &Frame| {
        let payload = encode_frame_payload(frame);
        let decoded = decode_frame_payload(&payload).expect("Rust decodes its own payload");
        let mut text = serde_json::to_string_pretty(&frame_json(&decoded)).expect("JSON");
        text.push('\n');
        out.push((format!("{name}.bin"), payload));
        out.push((format!("{name}.json"), text.into_bytes()));
    };

    let scene = scene::parse(SCENE, "viewer-fixture.toml").expect("the fixture scene is valid");
    let mut world = scene::build_world(&scene);
    let header = capture::header(&scene, &world);
    add_frame("world-step0", &capture::frame(&world, &[]));
    // The stepped frame is of swimming bodies driven by their swim controllers, with the
    // minds off: it changes with the physics, not with every tuning of the minds.
    world.set_autonomous(false);
    let ids: Vec<_> = world.ids().collect();
    for (i, id) in ids.into_iter().enumerate() {
        world.command(id, Command::Swim { speed: [0.9, 0.5, 0.0][i % 3] }).unwrap();
    }
    let mut events = Vec::new();
    for _ in 0..30 {
        world.step();
        events.extend_from_slice(world.events());
    }
    let stepped = capture::frame(&world, &events);
    assert_eq!(stepped.fishes.len(), 6);
    // Each plant is a clump of blades, each blade its own chain: 2 + 3 blades.
    assert_eq!(stepped.plants.len(), 5);
    assert!(stepped.hook.is_some() && !stepped.food.is_empty());
    add_frame("world-step30", &stepped);
    add_frame("hand-made", &hand_made_frame());
    add_frame("empty", &empty_frame());

    let mut text = serde_json::to_string_pretty(&header).expect("header JSON");
    text.push('\n');
    out.push(("world-header.json".into(), text.into_bytes()));

    let springs: Vec<Value> = topology::springs()
        .iter()
        .map(|s| json!({"a": s.a, "b": s.b, "muscle": s.class == SpringClass::Muscle}))
        .collect();
    let mut text =
        serde_json::to_string_pretty(&json!({"nodes": topology::NODES, "springs": springs})).expect("JSON");
    text.push('\n');
    out.push(("topology.json".into(), text.into_bytes()));
    out
}

#[test]
fn the_hand_made_frame_decodes_to_what_was_encoded() {
    // Escaped blocks are exact (NaN included); quantized ones within the documented bound.
    let frame = hand_made_frame();
    let back = decode_frame_payload(&encode_frame_payload(&frame)).expect("decodes");
    assert_eq!(back.fishes.len(), frame.fishes.len());
    for (a, b) in frame.fishes.iter().zip(&back.fishes) {
        assert_eq!((a.id, a.generation, a.species), (b.id, b.generation, b.species));
        let m = a
            .nodes
            .iter()
            .flat_map(|p| (0..3).map(move |c| (p[c] as f64 - a.nodes[0][c] as f64).abs()))
            .fold(0.0, f64::max);
        for (p, q) in a.nodes.iter().zip(&b.nodes) {
            for c in 0..3 {
                if m > 1e20 {
                    assert_eq!(p[c].to_bits(), q[c].to_bits(), "escaped fish {}", a.id);
                } else {
                    let bound = m / 16383.0 + 2f64.powi(-24) * (p[c] as f64).abs();
                    assert!(
                        (p[c] as f64 - q[c] as f64).abs() <= bound,
                        "fish {} node off by more than {bound}",
                        a.id
                    );
                }
            }
        }
    }
    let raw = &back.plants[4].nodes;
    assert!(raw[2][0].is_nan() && raw[4][1] == f32::INFINITY && raw[4][2] == f32::NEG_INFINITY);
    assert_eq!(back.events, frame.events);
    assert_eq!(back.hook, frame.hook);
    assert_eq!(back.food, frame.food);
}

#[test]
fn viewer_fixtures_match_what_rust_produces() {
    let dir = fixture_dir();
    let bless = std::env::var_os("SHOAL_BLESS").is_some_and(|v| v == "1");
    if bless {
        std::fs::create_dir_all(&dir).expect("create the fixture folder");
    }
    let mut stale = Vec::new();
    for (name, bytes) in fixtures() {
        let path = dir.join(&name);
        if bless {
            std::fs::write(&path, &bytes).unwrap_or_else(|e| panic!("writing {}: {e}", path.display()));
        } else {
            match std::fs::read(&path) {
                Ok(old) if old == bytes => {}
                Ok(_) => stale.push(format!("{name} differs")),
                Err(e) => stale.push(format!("{name} cannot be read ({e})")),
            }
        }
    }
    assert!(
        stale.is_empty(),
        "the viewer's fixtures in viewer/test/fixtures are not what Rust produces now: {}. If the change \
         is intended (format, scene defaults or simulation), rerun this test with SHOAL_BLESS=1 to rewrite \
         them, check `cd viewer && npm test`, and commit them.",
        stale.join(", ")
    );
}
