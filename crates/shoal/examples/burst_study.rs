//! What a faster swimmer would take (docs/physics.md, "Toward burst swimming"): the top-speed
//! swim-MC on a body with every spring constant scaled by `s` and the gait's frequencies by
//! √s (not an exact dynamic similarity, the water law being linear in the faces' velocity,
//! but measured, the speed grows about as √s while the step is fine enough), at several
//! steps a second. With each top speed, how far the fish
//! gets in its first 5 s from rest and how long it takes to reach 63% of its top speed: the
//! linear water law's time constant, which stiffness does not shorten.
//!
//! `cargo run --release --example burst_study [STEPS_PER_S,...] [STIFFNESS,...]`
//! (defaults: 60,120,240 and 1,2,4,6,9)

use shoal::body::{BodyModel, BodyParams, IntegratorConfig};
use shoal::motor::calibrate::{self, Swimmer};
use shoal::world::Species;

/// A comma-separated list of numbers from argument `i`, or `default`.
fn list(i: usize, default: &[f64]) -> Vec<f64> {
    std::env::args().nth(i).map_or(default.to_vec(), |a| {
        a.split(',').map(|x| x.trim().parse().unwrap_or_else(|_| panic!("not a number: {x}"))).collect()
    })
}

fn main() {
    let steps = list(1, &[60.0, 120.0, 240.0]);
    let scales = list(2, &[1.0, 2.0, 4.0, 6.0, 9.0]);
    println!("steps/s  stiffness  frequency  speed BL/s  speed / √s  tail amp BL  tail Hz  5 s from rest BL  63% at s");
    for &steps_per_s in &steps {
        for &s in &scales {
            let mut cfg = IntegratorConfig::default();
            cfg.dt = 1.0 / steps_per_s;
            let mut p = BodyParams::shoal();
            p.stiffness_scale *= s;
            let mut sp = Species::default_species();
            sp.body = BodyModel::new(p, 1.0, cfg);
            sp.motor.max_gait.s1 *= s.sqrt();
            sp.motor.max_gait.s2 *= s.sqrt();
            let f = calibrate::measure_swim(&sp, 1.0);
            // From rest, heading +x: the distance after 5 s, and when the speed over the last
            // beat first reaches 63% of the top speed.
            let mut sw = Swimmer::new(sp.clone());
            sw.motor.speed = 1.0;
            let beat = (steps_per_s / f.tail_freq_hz.max(0.1)).round().max(1.0) as usize;
            let (mut xs, mut t63) = (vec![0.0], None);
            sw.run_for(5.0, |s| {
                xs.push(s.frame().com.x);
                let n = xs.len() - 1;
                if t63.is_none() && n >= beat {
                    let v = (xs[n] - xs[n - beat]) * steps_per_s / beat as f64 / sp.body.length;
                    if v >= 0.63 * f.speed_bl_per_s {
                        t63 = Some(n as f64 / steps_per_s);
                    }
                }
            });
            let reach = xs.last().copied().unwrap_or(0.0) / sp.body.length;
            println!(
                "{:>7.0}  {:>9}  {:>8.2}×  {:>10.3}  {:>9.3}  {:>11.3}  {:>7.2}  {:>16.2}  {:>8}",
                steps_per_s,
                format!("×{s}"),
                s.sqrt(),
                f.speed_bl_per_s,
                f.speed_bl_per_s / s.sqrt(),
                f.tail_amp_bl,
                f.tail_freq_hz,
                reach,
                t63.map_or("> 5".to_string(), |t| format!("{t:.2}"))
            );
        }
    }
}
