//! What a faster swimmer would take (docs/physics.md, "Toward burst swimming"): the top-speed
//! swim-MC on a body with every spring constant scaled by `s` and the gait's frequencies by
//! √s (dynamic similarity: with the quadratic water law, speed in body lengths a second
//! should scale by √s), at several steps a second.
//!
//! `cargo run --release --example burst_study`

use shoal::body::{BodyModel, BodyParams, IntegratorConfig};
use shoal::motor::calibrate;
use shoal::world::Species;

fn main() {
    println!("steps/s  stiffness  frequency  speed BL/s  speed / √s  tail amp BL  tail Hz");
    for steps_per_s in [60.0, 120.0, 240.0] {
        for s in [1.0f64, 2.0, 4.0, 6.0, 9.0] {
            let mut cfg = IntegratorConfig::default();
            cfg.dt = 1.0 / steps_per_s;
            let mut p = BodyParams::shoal();
            p.stiffness_scale *= s;
            let mut sp = Species::default_species();
            sp.body = BodyModel::new(p, 1.0, cfg);
            sp.motor.max_gait.s1 *= s.sqrt();
            sp.motor.max_gait.s2 *= s.sqrt();
            let f = calibrate::measure_swim(&sp, 1.0);
            println!(
                "{:>7.0}  {:>9}  {:>8.2}×  {:>10.3}  {:>9.3}  {:>11.3}  {:>7.2}",
                steps_per_s,
                format!("×{s}"),
                s.sqrt(),
                f.speed_bl_per_s,
                f.speed_bl_per_s / s.sqrt(),
                f.tail_amp_bl,
                f.tail_freq_hz
            );
        }
    }
}
