//! The run summary and the trajectory hash (`docs/recording.md`), on frames with known
//! answers.

use shoal::record::{
    courtship, summary, trajectory_hash, Event, FishFrame, Frame, SchoolingSpecies, TrajectoryHasher,
    FISH_NODES,
};

mod record_support;
use record_support::{fish_shape, frame, frames, Rng};

fn fish_at(id: u32, species: u16, snout: [f64; 3], fwd: [f64; 3], len: f64) -> FishFrame {
    FishFrame {
        id,
        generation: 0,
        species,
        nodes: fish_shape(snout, fwd, len, 0.0),
        intention: 0,
        behavior: 0,
        motor: 0,
        hunger: 0.0,
        libido: 0.0,
        fear: 0.0,
    }
}

#[test]
fn aligned_school_on_a_grid_has_polarization_one_and_the_grid_spacing() {
    // 4 × 4 fishes of 0.3 m, 0.45 m apart (1.5 body lengths), all facing +x; species 1 is
    // a predator far away, facing the other way, which must not count.
    let (len, gap) = (0.3, 0.45);
    let school: Vec<FishFrame> = (0..16)
        .map(|i| fish_at(i, 0, [(i % 4) as f64 * gap, 0.0, (i / 4) as f64 * gap], [1.0, 0.0, 0.0], len))
        .chain([fish_at(16, 1, [20.0, 0.0, 0.0], [-1.0, 0.0, 0.0], 1.0)])
        .collect();
    let f = Frame { fishes: school, ..Default::default() };
    let s = summary(&[f.clone(), f], &[SchoolingSpecies { species: 0, body_length: len }]);
    assert!((s.school.polarization_mean - 1.0).abs() < 1e-6, "{:?}", s.school);
    assert!((s.school.nn_distance_bl_mean - gap / len).abs() < 1e-6, "{:?}", s.school);
    assert_eq!((s.school.frames, s.school.fish_mean), (1, 16.0), "second half of two frames is one");
}

#[test]
fn opposed_headings_cancel_and_only_the_second_half_counts() {
    let len = 0.3;
    let line = |dir_of: &dyn Fn(u32) -> [f64; 3]| Frame {
        fishes: (0..10).map(|i| fish_at(i, 2, [i as f64, 0.0, 0.0], dir_of(i), len)).collect(),
        ..Default::default()
    };
    let opposed = line(&|i| if i % 2 == 0 { [0.0, 0.0, 1.0] } else { [0.0, 0.0, -1.0] });
    let aligned = line(&|_| [0.0, 1.0, 0.0]);
    let sp = [SchoolingSpecies { species: 2, body_length: len }];

    let s = summary(&[opposed.clone(), opposed.clone()], &sp);
    assert!(s.school.polarization_mean < 1e-6, "{:?}", s.school);
    // Centres 1 m apart along x: the aligned line's neighbour distance.
    let s = summary(std::slice::from_ref(&aligned), &sp);
    assert!((s.school.nn_distance_bl_mean - 1.0 / len).abs() < 1e-5, "{:?}", s.school);

    // Three frames of disorder, then three aligned: only the aligned half is measured.
    let run = [&opposed, &opposed, &opposed, &aligned, &aligned, &aligned];
    let s = summary(run, &sp);
    assert!((s.school.polarization_mean - 1.0).abs() < 1e-6, "{:?}", s.school);
    assert_eq!(s.school.frames, 3);

    // Half of one frame of each kind: the mean over frames.
    let s = summary([&opposed, &aligned, &opposed, &aligned], &sp);
    assert!((s.school.polarization_mean - 0.5).abs() < 1e-6, "{:?}", s.school);

    // No schooling species, or fewer than two of its fishes: nothing measured.
    let s = summary(run, &[]);
    assert_eq!((s.school.frames, s.school.polarization_mean), (0, 0.0));
}

#[test]
fn summary_counts_events_and_health() {
    let mut rng = Rng(1);
    let mut fs = frames(3, 2);
    fs.push(frame(&mut rng, 3, 0));
    fs[1].events.push(Event::CourtshipStage { fish: 1, stage: courtship::LOOPING });
    fs[1].events.push(Event::CourtshipStage { fish: 1, stage: courtship::NUZZLING });
    fs[2].events.push(Event::CourtshipStage { fish: 1, stage: courtship::NONE });
    let s = summary(&fs, &[]);
    let e = s.events;
    // Every frame holds one event of each kind, one of them a circling stage.
    assert_eq!((e.food_eaten, e.prey_eaten, e.hooked, e.matings), (4, 4, 4, 4));
    let c = e.courtship_stages;
    assert_eq!((c.looping, c.circling, c.ascending, c.nuzzling), (1, 4, 0, 1));
    let h = s.health;
    assert_eq!((h.nonfinite_resets, h.obstacle_penetrations, h.fish_interpenetrations), (4, 4, 4));
    // The JSON field names of the run summary (issue 5, item 9).
    let json = serde_json::to_value(s).unwrap();
    for key in ["food_eaten", "prey_eaten", "hooked", "matings", "courtship_stages"] {
        assert!(json["events"].get(key).is_some(), "events.{key}");
    }
    for key in ["looping", "circling", "ascending", "nuzzling"] {
        assert!(json["events"]["courtship_stages"].get(key).is_some(), "{key}");
    }
    assert!(
        json["school"].get("polarization_mean").is_some()
            && json["school"].get("nn_distance_bl_mean").is_some()
    );
    for key in ["nonfinite_resets", "obstacle_penetrations", "fish_interpenetrations"] {
        assert!(json["health"].get(key).is_some(), "health.{key}");
    }
}

#[test]
fn trajectory_hash_is_fnv1a_over_the_documented_byte_stream() {
    let steps: Vec<Vec<Vec<[f64; 3]>>> =
        (0..3).map(|s| (0..2).map(|f| vec![[s as f64, f as f64, 0.5]; FISH_NODES]).collect()).collect();
    // An independent FNV-1a 64 over: per step, the step as u64 LE, then every x, y, z as f64 LE.
    let mut stream = Vec::new();
    for (s, fishes) in steps.iter().enumerate() {
        stream.extend_from_slice(&(s as u64).to_le_bytes());
        for p in fishes.iter().flatten().flatten() {
            stream.extend_from_slice(&p.to_le_bytes());
        }
    }
    let mut h: u64 = 0xcbf29ce484222325;
    for b in stream {
        h = (h ^ b as u64).wrapping_mul(0x100000001b3);
    }
    let hex = trajectory_hash(&steps);
    assert_eq!(hex, format!("{h:016x}"));
    assert_eq!(hex.len(), 16);

    let mut incremental = TrajectoryHasher::new();
    for (s, fishes) in steps.iter().enumerate() {
        incremental.begin_step(s as u64);
        for nodes in fishes {
            incremental.add_fish(nodes);
        }
    }
    assert_eq!(incremental.hex(), hex);

    // One bit of one coordinate changes the hash; so does the sign of zero.
    let mut other = steps.clone();
    other[2][1][22][2] = f64::from_bits(0.5f64.to_bits() ^ 1);
    assert_ne!(trajectory_hash(&other), hex);
    let mut zero = steps.clone();
    zero[0][0][0][0] = -0.0;
    assert_ne!(trajectory_hash(&zero), hex);
}
