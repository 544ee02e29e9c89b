//! Faults in the world: a fish whose nodes are overwritten with NaN in the middle of a run is
//! quarantined — reset, counted, with an event — before any stage reads it, and the rest of
//! the world goes on exactly as if it had been reset by hand ([`World::reset_fish`]).

use std::path::Path;

use shoal::scene;
use shoal::world::{FishId, World, WorldEvent};

fn school() -> World {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/school.toml");
    scene::build_world(&scene::load(&path).expect("the school scene loads"))
}

/// Every live fish's nodes and velocities, as exact bits, by slot.
fn bits(w: &World) -> Vec<(usize, Vec<u64>)> {
    let s = w.state();
    s.live()
        .map(|i| {
            let b = &s.bodies[i];
            (i, b.x.iter().chain(b.v.iter()).flat_map(|p| p.to_array()).map(f64::to_bits).collect())
        })
        .collect()
}

fn neighbours(all: &[(usize, Vec<u64>)], of: usize) -> Vec<&(usize, Vec<u64>)> {
    all.iter().filter(|(i, _)| *i != of).collect()
}

#[test]
fn a_fish_gone_nan_is_quarantined_and_its_neighbours_move_as_if_reset_by_hand() {
    const BEFORE: u64 = 300;
    const AFTER: u64 = 600;
    let mut base = school();
    for _ in 0..BEFORE {
        base.step();
    }
    // A schooling fish in the middle of the slot range.
    let slot = base.state().live_count() / 2;
    let fish: FishId = base.id(slot).unwrap();

    // The fault: NaN written into some of its nodes and velocities, between two steps.
    let mut faulty = base.clone();
    let mut state = faulty.snapshot();
    state.bodies[slot].x[3].x = f64::NAN;
    state.bodies[slot].x[7].z = f64::NAN;
    state.bodies[slot].v[0].y = f64::INFINITY;
    faulty.restore(state).unwrap();
    // The same fish reset by hand at the same moment.
    let mut by_hand = base.clone();
    by_hand.reset_fish(fish).unwrap();
    // And left alone: its neighbours would move otherwise, so the comparison means something.
    let mut untouched = base;

    let mut differs_from_untouched = 0;
    for k in 0..AFTER {
        faulty.step();
        by_hand.step();
        untouched.step();
        if k == 0 {
            let resets: Vec<&WorldEvent> =
                faulty.events().iter().filter(|e| matches!(e, WorldEvent::NonFiniteReset { .. })).collect();
            assert_eq!(resets.len(), 1, "{resets:?}");
            assert!(matches!(resets[0], WorldEvent::NonFiniteReset { fish: f } if *f == fish), "{resets:?}");
            assert!(!by_hand.events().iter().any(|e| matches!(e, WorldEvent::NonFiniteReset { .. })));
        }
        let (a, b, c) = (bits(&faulty), bits(&by_hand), bits(&untouched));
        assert_eq!(neighbours(&a, slot), neighbours(&b, slot), "the neighbours differ at step {}", k + 1);
        // The quarantined fish itself too: its reset is the hand reset.
        assert_eq!(a, b, "the quarantined fish differs at step {}", k + 1);
        differs_from_untouched += usize::from(neighbours(&a, slot) != neighbours(&c, slot));
    }
    assert!(differs_from_untouched > AFTER as usize / 2, "the fish never mattered to its neighbours");
    assert_eq!(faulty.health().nonfinite_resets, 1);
    assert_eq!(by_hand.health().nonfinite_resets, 0);
    // The run went on: the fish swims again, finite, and nobody else was reset.
    let f = faulty.fish(fish).expect("the quarantined fish lives");
    assert!(f.nodes().iter().all(|p| p.is_finite()));
    println!(
        "quarantine: fish {slot} reset at step {}, {} neighbours bit-identical to the hand reset over {AFTER} steps, \
         {differs_from_untouched} of those steps unlike the untouched run",
        BEFORE + 1,
        faulty.state().live_count() - 1
    );
}
