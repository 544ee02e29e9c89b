//! The time-step study behind the default integrator (docs/physics.md): for several steps
//! and iteration counts, the top-speed swim measured with the prefactored integrator against
//! the reference, and the cost of one fish-step.
//!
//! `cargo run --release --example integrator_study`

use std::time::Instant;

use shoal::body::{BodyModel, BodyParams, IntegratorConfig};
use shoal::motor::calibrate;
use shoal::world::Species;

fn species(cfg: IntegratorConfig) -> Species {
    let mut sp = Species::default_species();
    sp.body = BodyModel::new(BodyParams::shoal(), 1.0, cfg);
    sp
}

fn main() {
    let base = IntegratorConfig::default();
    let reference = calibrate::measure_swim_with(&species(base), 1.0, Some(40));
    println!(
        "reference (symplectic Euler, dt/40): speed {:.3} BL/s, tail {:.3} BL at {:.2} Hz",
        reference.speed_bl_per_s, reference.tail_amp_bl, reference.tail_freq_hz
    );
    println!(
        "steps/s  steps/beat  θ     iters  speed   Δspeed   tail    Δtail   µs/step  realtime fish/core"
    );
    for steps_per_s in [30.0, 45.0, 60.0, 90.0, 120.0] {
        for (theta, iterations) in [(0.6, 2), (0.6, 3), (0.55, 2), (1.0, 2)] {
            let mut cfg = base;
            (cfg.dt, cfg.theta, cfg.iterations) = (1.0 / steps_per_s, theta, iterations);
            let sp = species(cfg);
            let f = calibrate::measure_swim(&sp, 1.0);
            let mut s = calibrate::cruising(&sp, 1.0);
            let n = 20_000;
            let t = Instant::now();
            for _ in 0..n {
                s.step();
            }
            let per = t.elapsed().as_secs_f64() / n as f64;
            println!(
                "{:>7.0}  {:>10.1}  {:<4}  {:>5}  {:>5.3}  {:>+6.1}%  {:>5.3}  {:>+6.1}%  {:>7.2}  {:>8.0}",
                steps_per_s,
                steps_per_s / reference.tail_freq_hz,
                theta,
                iterations,
                f.speed_bl_per_s,
                100.0 * (f.speed_bl_per_s / reference.speed_bl_per_s - 1.0),
                f.tail_amp_bl,
                100.0 * (f.tail_amp_bl / reference.tail_amp_bl - 1.0),
                per * 1e6,
                cfg.dt / per
            );
        }
    }
}
