//! The step allocates (almost) nothing once the world's lists have grown to its size: a long
//! run's memory is then what the world holds, not what the allocator keeps of lists freed
//! and allocated again on other threads (`benches/results/soak.md`).
//!
//! Its own test binary, one test: the counting allocator is the process's, so no other test
//! may allocate while it counts.

mod memory;
use memory::{allocated, live_kb, reef, Counting};

use shoal::scene;

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// The reef of 200 fishes, after 500 steps to grow its lists (schools form, the percept lists
/// reach their room), allocates over the next 500 steps no more than a few calls per step and
/// a kilobyte per fish per step at most.
#[test]
fn the_reef_allocates_next_to_nothing_per_step() {
    let fish = 200;
    let mut w = scene::build_world(&reef(fish));
    for _ in 0..500 {
        w.step();
    }
    let steps = 500;
    let (calls0, bytes0) = allocated();
    for _ in 0..steps {
        w.step();
    }
    let (calls1, bytes1) = allocated();
    let calls = (calls1 - calls0) as f64 / steps as f64;
    let bytes = (bytes1 - bytes0) as f64 / steps as f64;
    eprintln!(
        "{fish} fishes, {} threads: {calls:.1} allocating calls and {:.1} kB per step",
        rayon::current_num_threads(),
        bytes / 1024.0
    );
    assert!(calls <= 64.0, "{calls:.1} allocating calls per step");
    assert!(bytes <= 1024.0 * fish as f64, "{:.1} kB allocated per step", bytes / 1024.0);
    drop(w);

    // What a fish costs the heap (the same test: the allocator is the process's): the live
    // heap of a reef of 1,000 fishes against one of 200, each after 300 steps, per extra fish.
    // The reef's food, plants and grids grow with it. Measured 2026-12-20: 4.69 KB, the same
    // to a few bytes run to run (2026-12-19: 5.4 KB, before the single copy of the looks and
    // the courtship held only while courting). A percept list per fish with room for 80
    // percepts would add about 5 KB, forces kept per fish 1.2 KB, the second copy of the looks
    // and an idle courtship per fish together 0.47 KB: the limit catches any of them.
    let live = |n: u64| {
        let before = live_kb();
        let mut w = scene::build_world(&reef(n));
        for _ in 0..300 {
            w.step();
        }
        let kb = live_kb() - before;
        drop(w);
        kb
    };
    let (small, large) = (live(200), live(1000));
    let per_fish = (large - small) as f64 * 1024.0 / 800.0;
    eprintln!("live heap: {small} kB at 200 fishes, {large} kB at 1,000: {per_fish:.0} bytes per extra fish");
    assert!(per_fish <= 5.0 * 1024.0, "{per_fish:.0} bytes of heap per fish");
}
