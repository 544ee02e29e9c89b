//! `shoal calibrate`: the controllers' measured figures, as a table, JSON or SVG plots.

use std::path::PathBuf;

use anyhow::Context;
use shoal::body::Preset;
use shoal::motor::calibrate::{self, CalibrationReport};
use shoal::world::Species;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Body and controller constants: `shoal` (calibrated) or `paper` (the paper's exact ones).
    #[arg(long, default_value = "shoal")]
    preset: Preset,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
    /// Write SVG plots (speed vs parameter, top view of the turns) into this folder.
    #[arg(long, value_name = "DIR")]
    plot: Option<PathBuf>,
    /// Re-tune the turn-MC keys (30°, 45°, 60°, 90°) by bisection on the hold time and print
    /// the parameter sets found, to be committed as the preset's calibration.
    #[arg(long)]
    tune: bool,
    /// The precision of the body's implicit stage (the scene setting `world.precision`).
    #[arg(long, value_enum, default_value_t = crate::bench::Precision::Single)]
    precision: crate::bench::Precision,
}

pub fn run(a: Args) -> anyhow::Result<()> {
    let mut species = Species::preset_species(a.preset);
    species.body.integrator.single_precision = a.precision == crate::bench::Precision::Single;
    if a.tune {
        let base = species.motor.turns[3];
        for k in shoal::motor::TURN_KEYS_DEG {
            let (p, got) = calibrate::tune_turn(&species, base, k);
            outln!("{k:>4}°: {}  (measured {got:.1}°)", serde_json::to_string(&p)?);
        }
        return Ok(());
    }
    let report = calibrate::calibrate(&species, a.preset);
    if let Some(dir) = &a.plot {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        crate::plot::speed_plot(&report, &dir.join("speed.svg"))?;
        crate::plot::turn_plot(&report, &dir.join("turns.svg"))?;
        eprintln!("wrote {} and {}", dir.join("speed.svg").display(), dir.join("turns.svg").display());
    }
    if a.json {
        outln!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_table(&report);
    }
    Ok(())
}

fn print_table(r: &CalibrationReport) {
    outln!("Calibration of the {:?} preset: body length {} , dt {:.4} s", r.preset, r.body_length, r.dt);
    outln!();
    outln!("swim-MC   speed BL/s   drift BL/s   tail amp BL   tail Hz   Strouhal");
    for s in &r.swim {
        outln!(
            "  {:>4.1}    {:>9.3}    {:>9.3}    {:>10.3}    {:>6.2}    {:>7.2}",
            s.param,
            s.speed_bl_per_s,
            s.drift_bl_per_s,
            s.tail_amp_bl,
            s.tail_freq_hz,
            s.strouhal
        );
    }
    outln!();
    outln!(
        "turn-MC   side    requested°   achieved°   fins flat°   fins' share   steps   spring-back°   max roll°   roll fins flat°"
    );
    for t in &r.turns {
        let flat = t.fins_flat_deg.unwrap_or(f64::NAN);
        outln!(
            "          {:<6}  {:>9.0}   {:>9.1}   {:>10.1}   {:>10.0}%   {:>5}   {:>12.1}   {:>9.1}   {:>15.1}",
            t.side,
            t.requested_deg,
            t.achieved_deg,
            flat,
            100.0 * (t.achieved_deg - flat) / t.achieved_deg,
            t.steps,
            t.springback_deg,
            t.max_roll_deg,
            t.fins_flat_max_roll_deg.unwrap_or(f64::NAN)
        );
    }
    outln!();
    outln!("C-start   side    from swim-MC   asked°   stage 1 s   angle°   time s   90° at s   max°   travel°   speed BL/s   max roll°   axis°   axis 1.5 s°   folded s");
    for c in &r.c_start {
        let t90 = c.time_to_90_s.map_or("never".to_string(), |t| format!("{t:.3}"));
        let asked = c.requested_deg.map_or("-".to_string(), |a| format!("{a:.0}"));
        outln!(
            "          {:<6}  {:>12.1}   {:>6}   {:>9.3}   {:>6.1}   {:>6.3}   {:>8}   {:>4.0}   {:>7.1}   {:>10.2}   {:>9.1}   {:>5.0}   {:>11.0}   {:>8.2}",
            c.side,
            c.from_speed,
            asked,
            c.stage1_s,
            c.angle_deg,
            c.duration_s,
            t90,
            c.max_angle_deg,
            c.travel_deg,
            c.speed_after_bl_per_s,
            c.max_roll_deg,
            c.axis_deg,
            c.axis_after_deg,
            c.folded_s
        );
    }
    outln!();
    for p in &r.pitch {
        outln!("pitch {:<4}  depth rate {:+.3} BL/s", p.dir, p.depth_rate_bl_per_s);
    }
    outln!(
        "brake       coast {:.2} BL, brake {:.2} BL",
        r.brake.coast_distance_bl,
        r.brake.brake_distance_bl
    );
    outln!("balance     max roll during a 90° turn {:.1}°", r.balance.max_roll_deg_during_90_turn);
    let e = &r.energy_bound;
    outln!(
        "energy      the bound clamped {:.2} times a second and removed {:.3}% of the muscles' work",
        e.clamps_per_s,
        100.0 * e.removed_fraction
    );
}
