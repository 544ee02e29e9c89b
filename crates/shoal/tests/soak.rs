//! Soaks: the reef run for a long time, checked at every step. `make test` runs the short one
//! (200 fishes, 10⁴ steps); `make soak` the long one (1,000 fishes, 10⁵ steps, about half an
//! hour on two cores), whose figures are committed in `benches/results/soak.md`.
//!
//! Each step: every live fish's nodes and velocities are finite, and no fish was reset for
//! going non-finite; no node ended a step inside a rock (the world's own count, taken after
//! the contacts are resolved); every 10 steps, every node of every live fish is inside the
//! water and outside every rock (the full check, against every rock). Memory: the peak
//! resident set (Linux's `VmHWM`) at the end is within 5% of its value after the first
//! tenth of the run, and so is the live heap (the bytes allocated and not freed, counted by
//! this test's allocator): the first is what the issue asks, the second tells a leak from
//! the allocator's own keeping.

use std::path::Path;
use std::time::Instant;

use shoal::scene;
use shoal::world::World;

mod memory;
use memory::{live_kb, memory_kb, reef, Counting};

#[global_allocator]
static ALLOCATOR: Counting = Counting;

#[derive(Debug, serde::Serialize)]
struct Figures {
    fish: u64,
    steps: u64,
    threads: usize,
    seconds: f64,
    /// Nodes or velocities found non-finite after a step, summed over the steps.
    nonfinite_values: u64,
    nonfinite_resets: u64,
    /// Fish-steps ending with a node inside a rock (the world's count).
    obstacle_penetrations: u64,
    /// Nodes found outside the water or inside a rock by the full check (every 10 steps).
    nodes_outside: u64,
    full_checks: u64,
    fish_alive_at_end: usize,
    /// What all the fishes perceived at the last step, after the first tenth and at the end
    /// (the biggest part of the live heap that follows what happens in the world).
    percepts_after_first_tenth: usize,
    percepts_at_end: usize,
    live_heap_kb_after_first_tenth: u64,
    live_heap_kb_at_end: u64,
    live_heap_growth: f64,
    rss_kb_after_first_tenth: u64,
    peak_rss_kb_after_first_tenth: u64,
    rss_kb_at_end: u64,
    peak_rss_kb_at_end: u64,
    peak_rss_growth: f64,
}

fn nodes_outside(w: &World) -> u64 {
    let m = w.model();
    let s = w.state();
    s.live()
        .map(|i| {
            s.bodies[i]
                .x
                .iter()
                .filter(|&&p| !(m.tank.contains(p) && m.rocks.iter().all(|r| r.distance(p).0 >= 0.0)))
                .count() as u64
        })
        .sum()
}

fn soak(fish: u64, steps: u64) -> Figures {
    let scene = reef(fish);
    let mut w = scene::build_world(&scene);
    assert_eq!(w.state().live_count() as u64, fish);
    let start = Instant::now();
    let (mut nonfinite, mut outside, mut checks) = (0u64, 0u64, 0u64);
    let mut first_tenth = (0, 0);
    let mut live_first = 0;
    let mut percepts_first = 0;
    let percepts = |w: &World| w.state().senses.iter().map(|s| s.percepts.len()).sum::<usize>();
    for k in 1..=steps {
        w.step();
        let s = w.state();
        nonfinite += s
            .live()
            .map(|i| {
                let b = &s.bodies[i];
                b.x.iter().chain(b.v.iter()).filter(|p| !p.is_finite()).count() as u64
            })
            .sum::<u64>();
        if k % 10 == 0 {
            outside += nodes_outside(&w);
            checks += 1;
        }
        if k == steps / 10 {
            first_tenth = memory_kb();
            live_first = live_kb();
            percepts_first = percepts(&w);
        }
        if k % 10_000 == 0 {
            let secs = start.elapsed().as_secs_f64();
            let (rss, peak) = memory_kb();
            eprintln!(
                "soak: {k} of {steps} steps, {secs:.0} s, RSS {rss} kB, peak {peak} kB, live heap {} kB, \
                 {} percepts, {} fishes",
                live_kb(),
                percepts(&w),
                w.state().live_count()
            );
        }
    }
    let end = memory_kb();
    let live_end = live_kb();
    let h = w.health();
    Figures {
        fish,
        steps,
        threads: rayon::current_num_threads(),
        seconds: start.elapsed().as_secs_f64(),
        nonfinite_values: nonfinite,
        nonfinite_resets: h.nonfinite_resets,
        obstacle_penetrations: h.obstacle_penetrations,
        nodes_outside: outside,
        full_checks: checks,
        fish_alive_at_end: w.state().live_count(),
        percepts_after_first_tenth: percepts_first,
        percepts_at_end: percepts(&w),
        live_heap_kb_after_first_tenth: live_first,
        live_heap_kb_at_end: live_end,
        live_heap_growth: live_end as f64 / live_first as f64 - 1.0,
        rss_kb_after_first_tenth: first_tenth.0,
        peak_rss_kb_after_first_tenth: first_tenth.1,
        rss_kb_at_end: end.0,
        peak_rss_kb_at_end: end.1,
        peak_rss_growth: end.1 as f64 / first_tenth.1 as f64 - 1.0,
    }
}

/// `rss_tolerance`: the peak resident set's allowed growth after the first tenth of the run.
fn check(f: &Figures, rss_tolerance: f64) {
    eprintln!("{}", serde_json::to_string_pretty(f).unwrap());
    assert_eq!(f.nonfinite_values, 0, "non-finite values");
    assert_eq!(f.nonfinite_resets, 0, "non-finite resets");
    assert_eq!(f.obstacle_penetrations, 0, "nodes left inside rocks");
    assert_eq!(f.nodes_outside, 0, "nodes outside the water or inside rocks");
    assert!(f.live_heap_growth <= 0.05, "the live heap grew by {:.1}%", 100.0 * f.live_heap_growth);
    assert!(
        f.peak_rss_growth <= rss_tolerance,
        "peak RSS grew by {:.1}% after the first tenth",
        100.0 * f.peak_rss_growth
    );
}

#[test]
fn the_reef_of_200_fishes_runs_10k_steps_finite_clear_and_flat() {
    // 10%, not the long soak's 5%: this world's resident set is about 9 MB, where the few
    // hundred kB of pages the allocator and the test harness take late are already 4%.
    check(&soak(200, 10_000), 0.10);
}

/// `make soak`; the figures go to the test's output and `target/tmp/soak-1000.json`.
#[test]
#[ignore]
fn the_reef_of_1000_fishes_runs_100k_steps_finite_clear_and_flat() {
    // `SOAK_STEPS` shortens (or lengthens) the run for a probe; the criterion is on 10^5.
    let steps = std::env::var("SOAK_STEPS").ok().and_then(|s| s.parse().ok()).unwrap_or(100_000);
    let f = soak(1000, steps);
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("soak-1000.json");
    std::fs::write(&out, serde_json::to_string_pretty(&f).unwrap()).unwrap();
    check(&f, 0.05);
}
