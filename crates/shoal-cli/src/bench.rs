//! `shoal bench`: whole-world throughput.

use std::time::Instant;

use anyhow::bail;
use glam::DVec3;
use serde::Serialize;
use shoal::world::{Species, StageTimes, World};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Bench only the physics: independent swimming fishes (motor, forces, integrate).
    #[arg(long)]
    physics_only: bool,
    /// Number of fishes.
    #[arg(long, default_value_t = 1000)]
    fish: usize,
    /// Number of steps to time (after a warm-up of 10% as many).
    #[arg(long, default_value_t = 1000)]
    steps: usize,
    /// Worker threads.
    #[arg(long, default_value_t = 1)]
    threads: usize,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Debug, Serialize)]
struct Report {
    fish: usize,
    steps: usize,
    threads: usize,
    dt: f64,
    fish_steps_per_s: f64,
    realtime_fish: f64,
    stage_seconds: StageTimes,
}

pub fn run(a: Args) -> anyhow::Result<()> {
    if a.fish == 0 || a.steps == 0 || a.threads == 0 {
        bail!("--fish, --steps and --threads must be at least 1");
    }
    if !a.physics_only {
        bail!("only --physics-only is available so far: the full world (senses, minds) is not built yet");
    }
    let mut world = World::new(vec![Species::default_species()]);
    // Fishes on a grid two body lengths apart, headings and speeds varied.
    let side = (a.fish as f64).cbrt().ceil() as usize;
    for i in 0..a.fish {
        let p = DVec3::new((i % side) as f64, ((i / side) % side) as f64, (i / (side * side)) as f64) * 2.0;
        let ang = i as f64 * 2.399;
        let f = world.add_fish(0, p, DVec3::new(ang.cos(), ang.sin(), 0.0));
        world.fish[f.index as usize].motor.speed = 0.3 + 0.7 * ((i * 7919) % 100) as f64 / 99.0;
    }
    let pool = rayon::ThreadPoolBuilder::new().num_threads(a.threads).build()?;
    let motor = world.species[0].motor.clone();
    let turn_every = (2.0 / world.dt()) as usize;
    let run = |world: &mut World, n: usize| {
        for k in 0..n {
            if k.is_multiple_of(turn_every) {
                // A quarter of the fishes start a turn every two seconds.
                for (i, f) in world.fish.iter_mut().enumerate() {
                    if (i + k / turn_every).is_multiple_of(4) && !f.motor.turning() {
                        f.motor.request_turn(&motor, if i.is_multiple_of(2) { 45.0 } else { -60.0 });
                    }
                }
            }
            pool.install(|| world.step());
        }
    };
    run(&mut world, (a.steps / 10).max(1));
    world.stage_times = StageTimes::default();
    let t = Instant::now();
    run(&mut world, a.steps);
    let secs = t.elapsed().as_secs_f64();
    let fsps = (a.fish * a.steps) as f64 / secs;
    let r = Report {
        fish: a.fish,
        steps: a.steps,
        threads: a.threads,
        dt: world.dt(),
        fish_steps_per_s: fsps,
        realtime_fish: fsps * world.dt(),
        stage_seconds: world.stage_times,
    };
    if a.json {
        println!("{}", serde_json::to_string_pretty(&r)?);
    } else {
        println!(
            "{} fish × {} steps on {} thread(s): {:.0} fish-steps/s, {:.0} fish at real time (dt {:.4} s)",
            r.fish, r.steps, r.threads, r.fish_steps_per_s, r.realtime_fish, r.dt
        );
        let s = r.stage_seconds;
        println!("stages (s): motor {:.3}, forces {:.3}, integrate {:.3}", s.motor, s.forces, s.integrate);
    }
    Ok(())
}
