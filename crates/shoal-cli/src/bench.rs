//! `shoal bench`: whole-world throughput.

use std::time::Instant;

use glam::DVec3;
use serde::Serialize;
use shoal::scene::species::builtin_mind;
use shoal::world::fields::{CurrentField, Vortex};
use shoal::world::food::FoodConfig;
use shoal::world::obstacles::Rock;
use shoal::world::plants::PlantConfig;
use shoal::world::water::Tank;
use shoal::world::{Command, Species, StageTimes, World};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Bench only the physics: independent swimming fishes (motor, forces, integrate).
    /// Without it, the full model at reef density: environment (food, plants, fields),
    /// perception, minds, behavior routines, motor, forces, integration and contacts.
    #[arg(long)]
    physics_only: bool,
    /// With the whole world, leave the minds off: the fishes swim and turn on fixed commands
    /// (the world and senses alone).
    #[arg(long, conflicts_with = "physics_only")]
    no_minds: bool,
    /// Bench the world of this scene file instead (its own fishes; `--fish` is ignored):
    /// the steps alone, as a program embedding the library or the Python package steps it.
    #[arg(long, conflicts_with_all = ["physics_only", "no_minds"])]
    scene: Option<std::path::PathBuf>,
    /// Number of fishes.
    #[arg(long, default_value_t = 1000)]
    fish: usize,
    /// Number of steps to time (after a warm-up of 10% as many).
    #[arg(long, default_value_t = 1000)]
    steps: usize,
    /// Worker threads, 1 to 1024.
    #[arg(long, default_value_t = 1, value_parser = crate::run::parse_threads)]
    threads: usize,
    /// Each fish perceives and thinks once every K steps, staggered (the scene setting
    /// `world.think_every`, default 3; with `--scene`, replaces the scene's).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=60))]
    think_every: Option<u32>,
    /// The precision of the bodies' implicit stage (the scene setting `world.precision`,
    /// default single; with `--scene`, replaces the scene's).
    #[arg(long, value_enum)]
    precision: Option<Precision>,
    /// Print JSON.
    #[arg(long)]
    json: bool,
    /// Print the scale curve instead: the reef (full model, or `--no-minds`) at each of
    /// `--sizes` fishes, each size in a process of its own so that its peak memory is its
    /// own: real-time fishes, µs per fish-step per stage, peak memory and bytes per fish.
    /// Each size runs `--steps` steps or fewer: at most 2,000,000 fish-steps, at least 10.
    #[arg(long, conflicts_with_all = ["scene", "physics_only"])]
    scale: bool,
    /// The fish counts of `--scale`.
    #[arg(long, value_delimiter = ',', default_value = "1000,4000,16000,64000,100000")]
    sizes: Vec<usize>,
}

/// `--precision`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Precision {
    /// Single precision, positions relative to each body.
    Single,
    /// Double precision (the stage of earlier releases).
    Double,
}

#[derive(Debug, Serialize, serde::Deserialize)]
struct Report {
    fish: usize,
    steps: usize,
    threads: usize,
    dt: f64,
    fish_steps_per_s: f64,
    realtime_fish: f64,
    /// Whether the minds and behavior routines ran.
    minds: bool,
    /// Each fish perceived and thought once every this many steps.
    #[serde(default)]
    think_every: u32,
    /// The precision of the bodies' implicit stage (absent in reports before it could be
    /// chosen: double).
    #[serde(default)]
    precision: Option<Precision>,
    stage_seconds: Stages,
    /// Each stage's cost per fish per step, microseconds.
    stage_us_per_fish_step: Stages,
    /// Fishes alive at the end (predators eat prey during the bench).
    fish_alive: usize,
    /// Wall-clock seconds of the timed steps.
    seconds: f64,
    /// Mean number of things each fish perceived in the last step (0 with --physics-only).
    percepts_per_fish: f64,
    /// The process's peak resident memory while stepping, bytes (Linux; 0 where it cannot be
    /// read; the peak of the whole process where the peak cannot be reset).
    peak_rss_bytes: u64,
    /// The peak while the world was built and warmed up, bytes.
    setup_peak_rss_bytes: u64,
    /// Peak resident memory per fish, bytes (the program's own few MiB included).
    rss_bytes_per_fish: f64,
}

pub fn run(a: Args) -> anyhow::Result<()> {
    if a.fish == 0 || a.steps == 0 || a.threads == 0 {
        return Err(crate::run::Invalid("--fish, --steps and --threads must be at least 1".into()).into());
    }
    let most = shoal::scene::limits::MAX_FISHES;
    if let Some(&n) = std::iter::once(&a.fish).chain(&a.sizes).find(|&&n| n as u64 > most) {
        return Err(crate::run::Invalid(format!(
            "{n} fishes: a bench takes at most {most} (the scene limit, as a scene file does)"
        ))
        .into());
    }
    if a.scale {
        return scale(&a);
    }
    let minds = !a.physics_only && !a.no_minds;
    let mut world = match &a.scene {
        Some(p) => shoal::scene::build_world(&crate::run::load_scene(Some(p))?),
        None if a.physics_only => physics_world(a.fish)?,
        None => reef_world(a.fish, minds)?,
    };
    if let Some(k) = a.think_every {
        world.model_mut().think_every = k;
    }
    if let Some(p) = a.precision {
        world.model_mut().set_single_precision(p == Precision::Single);
    }
    let precision = match world.model().species().first() {
        Some(sp) if !sp.body.integrator.single_precision => Precision::Double,
        _ => Precision::Single,
    };
    let fish = if a.scene.is_some() { world.state().live_count() } else { a.fish };
    let minds = minds && world.autonomous();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(a.threads).build()?;
    let turn_every = (2.0 / world.dt()) as usize;
    let run = |world: &mut World, n: usize| {
        for k in 0..n {
            if !minds && k.is_multiple_of(turn_every) {
                // A quarter of the fishes start a turn every two seconds.
                // (Without minds nothing drives the fishes but these commands.)
                for i in 0..world.state().fish.len() {
                    if (i + k / turn_every).is_multiple_of(4) && !world.state().motors[i].turning() {
                        if let Some(id) = world.id(i) {
                            let degrees = if i.is_multiple_of(2) { 45.0 } else { -60.0 };
                            // The fish is live (its handle resolved), so the command succeeds.
                            let _ = world.command(id, Command::Turn { degrees });
                        }
                    }
                }
            }
            pool.install(|| world.step());
        }
    };
    run(&mut world, (a.steps / 10).max(1));
    world.reset_stage_times();
    // The memory figure is the peak while stepping: building the bench's world copies its
    // state once (the fishes' starting speeds go in through a snapshot), which a program
    // building its own world need not do.
    let setup_peak = peak_rss();
    reset_peak_rss();
    let t = Instant::now();
    run(&mut world, a.steps);
    let secs = t.elapsed().as_secs_f64();
    let percepts: usize = world.state().senses.iter().map(|s| s.percepts.len()).sum();
    let fsps = (fish * a.steps) as f64 / secs;
    let per = |t: f64| t / (fish * a.steps) as f64 * 1e6;
    let st = Stages::of(world.stage_times());
    let r = Report {
        fish,
        steps: a.steps,
        threads: a.threads,
        dt: world.dt(),
        fish_steps_per_s: fsps,
        realtime_fish: fsps * world.dt(),
        minds,
        think_every: world.model().think_every,
        precision: Some(precision),
        stage_seconds: st,
        stage_us_per_fish_step: st.map(per),
        fish_alive: world.state().live_count(),
        seconds: secs,
        percepts_per_fish: percepts as f64 / fish.max(1) as f64,
        peak_rss_bytes: peak_rss(),
        setup_peak_rss_bytes: setup_peak,
        rss_bytes_per_fish: peak_rss() as f64 / fish.max(1) as f64,
    };
    if a.json {
        outln!("{}", serde_json::to_string_pretty(&r)?);
    } else {
        outln!(
            "{} fish × {} steps on {} thread(s): {:.0} fish-steps/s, {:.0} fish at real time (dt {:.4} s)",
            r.fish,
            r.steps,
            r.threads,
            r.fish_steps_per_s,
            r.realtime_fish,
            r.dt
        );
        let s = r.stage_us_per_fish_step;
        outln!(
            "µs per fish-step: environment {:.2}, perceive {:.2}, mind {:.2}, behave {:.2}, motor {:.2}, forces {:.2}, integrate {:.2}, resolve {:.2}",
            s.environment, s.perceive, s.mind, s.behave, s.motor, s.forces, s.integrate, s.resolve
        );
    }
    Ok(())
}

/// The process's peak resident set (`VmHWM` of `/proc/self/status`), bytes; 0 where there
/// is no such file.
fn peak_rss() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
            line.split_whitespace().nth(1)?.parse::<u64>().ok()
        })
        .map_or(0, |kb| kb * 1024)
}

/// Resets the peak resident set to the current one (Linux's `clear_refs`, value 5); where it
/// cannot, the peak stays the whole process's.
fn reset_peak_rss() {
    let _ = std::fs::write("/proc/self/clear_refs", "5");
}

/// One row of the scale curve.
#[derive(Debug, Serialize)]
struct ScaleRow {
    #[serde(flatten)]
    report: Report,
    /// µs per fish-step, all stages.
    us_per_fish_step: f64,
    /// This size's cost per fish-step over the smallest size's.
    cost_vs_smallest: f64,
    /// Extra peak memory per extra fish from the smallest size, bytes.
    marginal_bytes_per_fish: f64,
}

/// `--scale`: each size benched by a child process (this binary), its JSON collected.
fn scale(a: &Args) -> anyhow::Result<()> {
    use anyhow::Context;
    let exe = std::env::current_exe().context("finding the shoal binary to run each size")?;
    let mut rows: Vec<ScaleRow> = Vec::new();
    let bar = indicatif::ProgressBar::new(a.sizes.len() as u64).with_style(
        indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} sizes {msg}")
            .expect("a valid template"),
    );
    for &n in &a.sizes {
        if n == 0 {
            return Err(crate::run::Invalid("--sizes must all be at least 1".into()).into());
        }
        let steps = a.steps.min(2_000_000 / n).max(10);
        bar.set_message(format!("{n} fishes × {steps} steps"));
        let mut cmd = std::process::Command::new(&exe);
        cmd.args(["bench", "--json", "--fish", &n.to_string(), "--steps", &steps.to_string()]);
        cmd.args(["--threads", &a.threads.to_string()]);
        if a.no_minds {
            cmd.arg("--no-minds");
        }
        if let Some(k) = a.think_every {
            cmd.args(["--think-every", &k.to_string()]);
        }
        if let Some(p) = a.precision {
            cmd.args(["--precision", if p == Precision::Single { "single" } else { "double" }]);
        }
        let out = cmd.output().with_context(|| format!("running the bench at {n} fishes"))?;
        if !out.status.success() {
            anyhow::bail!("the bench at {n} fishes failed: {}", String::from_utf8_lossy(&out.stderr).trim());
        }
        let report: Report = serde_json::from_slice(&out.stdout)
            .with_context(|| format!("reading the bench's report at {n} fishes"))?;
        let s = report.stage_us_per_fish_step;
        let total =
            s.environment + s.perceive + s.mind + s.behave + s.motor + s.forces + s.integrate + s.resolve;
        let (cost_vs_smallest, marginal) = match rows.first() {
            None => (1.0, 0.0),
            Some(f) => (
                total / f.us_per_fish_step,
                (report.peak_rss_bytes as f64 - f.report.peak_rss_bytes as f64)
                    / (n as f64 - f.report.fish as f64),
            ),
        };
        rows.push(ScaleRow {
            report,
            us_per_fish_step: total,
            cost_vs_smallest,
            marginal_bytes_per_fish: marginal,
        });
        bar.inc(1);
    }
    bar.finish_and_clear();
    if a.json {
        outln!("{}", serde_json::to_string_pretty(&rows)?);
        return Ok(());
    }
    outln!(
        "reef at fixed density, {}, {} thread(s); µs per fish-step by stage",
        if a.no_minds { "no minds" } else { "full model" },
        a.threads
    );
    outln!(
        "{:>7} {:>6} {:>9} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>5} {:>8} {:>8} {:>9}",
        "fishes",
        "steps",
        "realtime",
        "env",
        "perc",
        "mind",
        "behave",
        "motor",
        "forces",
        "integr",
        "resolv",
        "total",
        "×1st",
        "peak MiB",
        "B/fish",
        "marg B/f"
    );
    for r in &rows {
        let (p, s) = (&r.report, r.report.stage_us_per_fish_step);
        outln!(
            "{:>7} {:>6} {:>9.0} {:>6.2} {:>6.2} {:>6.2} {:>6.2} {:>6.2} {:>6.2} {:>6.2} {:>6.2} {:>6.2} {:>5.2} {:>8.1} {:>8.0} {:>9.0}",
            p.fish,
            p.steps,
            p.realtime_fish,
            s.environment,
            s.perceive,
            s.mind,
            s.behave,
            s.motor,
            s.forces,
            s.integrate,
            s.resolve,
            r.us_per_fish_step,
            r.cost_vs_smallest,
            p.peak_rss_bytes as f64 / (1 << 20) as f64,
            p.rss_bytes_per_fish,
            r.marginal_bytes_per_fish
        );
    }
    Ok(())
}

/// Seconds spent in each stage of the step, in stage order.
#[derive(Debug, Clone, Copy, Serialize, serde::Deserialize)]
struct Stages {
    environment: f64,
    perceive: f64,
    mind: f64,
    behave: f64,
    motor: f64,
    forces: f64,
    integrate: f64,
    resolve: f64,
}

impl Stages {
    fn of(s: StageTimes) -> Self {
        Self {
            environment: s.environment,
            perceive: s.perceive,
            mind: s.mind,
            behave: s.behave,
            motor: s.motor,
            forces: s.forces,
            integrate: s.integrate,
            resolve: s.resolve,
        }
    }

    fn map(self, f: impl Fn(f64) -> f64) -> Self {
        Self {
            environment: f(self.environment),
            perceive: f(self.perceive),
            mind: f(self.mind),
            behave: f(self.behave),
            motor: f(self.motor),
            forces: f(self.forces),
            integrate: f(self.integrate),
            resolve: f(self.resolve),
        }
    }
}

/// Independent fishes on a grid two body lengths apart in open water, headings and speeds
/// varied.
fn physics_world(n: usize) -> anyhow::Result<World> {
    let side = (n as f64).cbrt().ceil() as usize;
    let extent = side as f64 * 2.0 + 4.0;
    let tank = Tank::sized(DVec3::splat(extent));
    let mut world = World::with_tank(vec![Species::default_species()], tank, 1)?;
    world.set_physics_only(true);
    for i in 0..n {
        let p = DVec3::new((i % side) as f64, ((i / side) % side) as f64, (i / (side * side)) as f64) * 2.0
            + DVec3::splat(2.0);
        let ang = i as f64 * 2.399;
        let f = world.add_fish(0, p, DVec3::new(ang.cos(), ang.sin(), 0.0))?;
        world.command(f, Command::Swim { speed: 0.3 + 0.7 * ((i * 7919) % 100) as f64 / 99.0 })?;
    }
    Ok(world)
}

/// A reef at a fixed density, whatever the number of fishes: 0.3 m fishes, one per 16 m³
/// of water 10 m deep; a rock per 160 m² of floor, a plant per 32 m², a food particle per
/// ten fishes, and a current with four slow vortices. The floor grows with the fish count.
/// With `minds`, a reef's population of the built-in species, driven by their minds: of
/// every 20 fishes 13 schooling prey, 6 pacifists and 1 predator; without, pacifist bodies
/// on fixed commands.
fn reef_world(n: usize, minds: bool) -> anyhow::Result<World> {
    let depth = 10.0;
    let side = (n as f64 * 16.0 / depth).sqrt();
    let tank = Tank::sized(DVec3::new(side, side, depth));
    let named = |name: &str, length: f64| Species {
        name: name.into(),
        mind: builtin_mind(name),
        ..Species::default_species().with_length(length)
    };
    let species = vec![named("default", 0.3), named("prey", 0.2), named("predator", 0.5)];
    let mut world = World::with_tank(species, tank, 1)?;
    // A deterministic scatter (golden-ratio sequences) so every size is the same reef.
    let frac = |k: usize, a: f64| (k as f64 * a).fract();
    let area = side * side;
    for k in 0..(area / 160.0).ceil() as usize {
        let c = DVec3::new(frac(k, 0.618_034) * side, frac(k, 0.754_878) * side, 0.0);
        world.model_mut().rocks.push(match k % 3 {
            0 => Rock::Sphere { center: c + DVec3::Z * 0.6, radius: 1.2 },
            1 => Rock::Box {
                center: c + DVec3::Z * 0.8,
                half_extents: DVec3::new(1.5, 0.8, 0.8),
                yaw_deg: (k as f64).to_degrees(),
            },
            _ => Rock::Capsule { a: c + DVec3::Z * 0.5, b: c + DVec3::new(2.0, 0.5, 0.5), radius: 0.5 },
        });
    }
    for k in 0..(area / 32.0).ceil() as usize {
        let anchor = DVec3::new(frac(k, 0.569_840) * side, frac(k, 0.362_547) * side, 0.0);
        world.add_plant(PlantConfig::at(anchor, 1.0 + frac(k, 0.3)));
    }
    world.model_mut().current = CurrentField {
        uniform: DVec3::new(0.02, 0.01, 0.0),
        vortices: (0..4)
            .map(|k| Vortex {
                center: DVec3::new(frac(k, 0.414_213) * side, frac(k, 0.732_050) * side, 0.0),
                axis: DVec3::Z,
                strength: 0.05,
                core_radius: 3.0,
                period: 60.0,
            })
            .collect(),
    };
    let mut food = FoodConfig::count(n / 10);
    food.respawn_per_minute = n as f64 / 20.0;
    world.set_food(food);
    for i in 0..n {
        let p =
            DVec3::new(frac(i, 0.618_034) * side, frac(i, 0.754_878) * side, 2.0 + frac(i, 0.569_840) * 7.0);
        let ang = i as f64 * 2.399;
        let sp = if !minds {
            0
        } else {
            match i % 20 {
                0..=12 => 1,
                13..=18 => 0,
                _ => 2,
            }
        };
        world.add_fish(sp, p, DVec3::new(ang.cos(), ang.sin(), 0.0))?;
    }
    // Each fish's starting speed and mouth, written into the state directly: a command would
    // take the fish out of its mind's hands, and the mouth has no command.
    let mut state = world.snapshot();
    for (i, (fish, motor)) in state.fish.iter_mut().zip(state.motors.iter_mut()).enumerate() {
        motor.speed = 0.3 + 0.7 * ((i * 7919) % 100) as f64 / 99.0;
        fish.mouth_open = !minds && i % 3 == 0;
    }
    world.restore(state)?;
    // Without minds nothing but the bench's commands drives the fishes.
    world.set_autonomous(minds);
    Ok(world)
}
