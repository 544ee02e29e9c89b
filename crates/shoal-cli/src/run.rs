//! `shoal run`, `shoal resume`, `shoal info`, `shoal metrics`: running scenes headless,
//! recording them, snapshots, and what a recording holds.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;

use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;
use shoal::record::capture;
use shoal::record::run::{schooling, Run, Snapshot};
use shoal::record::{RecordingReader, RecordingWriter, Summary, SummaryBuilder, TrajectoryHasher};
use shoal::scene::{self, Scene};
use shoal::world::World;

#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// Scene file (TOML); the built-in default scene when absent.
    scene: Option<PathBuf>,
    /// Steps to run.
    #[arg(long, conflicts_with = "duration")]
    steps: Option<u64>,
    /// Simulated seconds to run (default 60 when neither this nor --steps is given).
    #[arg(long)]
    duration: Option<f64>,
    /// Seed, replacing the scene's.
    #[arg(long)]
    seed: Option<u64>,
    /// Worker threads, 1 to 1024 (the result does not depend on it).
    #[arg(long, default_value_t = 1, value_parser = parse_threads)]
    threads: usize,
    /// Record to this `.shoal` file, streaming a frame every `--record-every` steps.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Record every K-th step.
    #[arg(long, default_value_t = 1)]
    record_every: u64,
    /// Write the run summary (events, school, health, trajectory hash) as JSON to this file.
    #[arg(long)]
    summary_json: Option<PathBuf>,
    /// Write a snapshot of the world after this many steps (with --snapshot).
    #[arg(long, requires = "snapshot")]
    snapshot_at: Option<u64>,
    /// Write a snapshot every S steps (with --snapshot), each replacing the last whole, so that
    /// a killed run can be continued with --resume-from.
    #[arg(long, requires = "snapshot")]
    snapshot_every: Option<u64>,
    /// Snapshot file to write at --snapshot-at or every --snapshot-every steps.
    #[arg(long)]
    snapshot: Option<PathBuf>,
    /// Continue the run this snapshot was taken of: its scene and seed, with --steps or
    /// --duration counted from the run's start; with --out, the recording's frames after the
    /// snapshot are dropped and the continued run's appended.
    #[arg(long, conflicts_with_all = ["scene", "seed"])]
    resume_from: Option<PathBuf>,
    /// No progress bar or closing line.
    #[arg(long)]
    quiet: bool,
}

#[derive(Debug, clap::Args)]
pub struct ResumeArgs {
    /// A snapshot written by `shoal run --snapshot-at N --snapshot FILE`.
    snapshot: PathBuf,
    /// Steps to run from the snapshot.
    #[arg(long)]
    steps: u64,
    /// Worker threads, 1 to 1024.
    #[arg(long, default_value_t = 1, value_parser = parse_threads)]
    threads: usize,
    /// Write the summary of the resumed steps (its trajectory hash continues the original
    /// run's) as JSON to this file.
    #[arg(long)]
    summary_json: Option<PathBuf>,
    #[arg(long)]
    quiet: bool,
}

#[derive(Debug, clap::Args)]
pub struct InfoArgs {
    /// A `.shoal` recording.
    recording: PathBuf,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Debug, clap::Args)]
pub struct MetricsArgs {
    /// A `.shoal` recording.
    recording: PathBuf,
    /// Print JSON (the only format so far; accepted for scripts).
    #[arg(long)]
    json: bool,
}

use shoal::record::RunSummary;

pub(crate) fn load_scene(path: Option<&Path>) -> anyhow::Result<Scene> {
    match path {
        None => Ok(scene::default_scene()),
        Some(p) => scene::load(p).map_err(|e| match e {
            scene::error::SceneError::Invalid(_) => anyhow::Error::new(Invalid(e.to_string())),
            other => anyhow::Error::new(other),
        }),
    }
}

/// The most worker threads a command takes: more than any machine it runs on has cores, and
/// few enough that a slip of the keyboard (`--threads 100000`) is an error, not a hang while
/// the threads are made.
pub const MAX_THREADS: usize = 1024;

/// `--threads`: a count of worker threads in 1..=[`MAX_THREADS`].
pub fn parse_threads(s: &str) -> Result<usize, String> {
    let n: usize = s.parse().map_err(|e| format!("{e}"))?;
    if (1..=MAX_THREADS).contains(&n) {
        Ok(n)
    } else {
        Err(format!("expected 1 to {MAX_THREADS} worker threads"))
    }
}

/// Invalid input (a bad argument, scene, recording or snapshot): reported as it is, exit
/// code 2.
#[derive(Debug)]
pub struct Invalid(pub String);

impl std::fmt::Display for Invalid {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Invalid {}

fn progress(total: u64, quiet: bool) -> ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let pb = ProgressBar::new(total);
    pb.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} steps  {per_sec}  {msg}  ETA {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    pb
}

fn stop_flag() -> Arc<AtomicBool> {
    let stop = Arc::new(AtomicBool::new(false));
    let s = stop.clone();
    // Ctrl-C ends the loop after the current step; the recording is then closed cleanly. A
    // second handler cannot be installed (tests run many commands in one process), so its
    // failure is ignored.
    let _ = ctrlc::set_handler(move || s.store(true, Ordering::SeqCst));
    stop
}

/// When and where a run writes snapshots.
struct Snapshots<'a> {
    at: Option<u64>,
    every: Option<u64>,
    path: &'a Path,
    /// The resolved scene, TOML.
    scene: String,
}

impl Snapshots<'_> {
    fn due(&self, step: u64) -> bool {
        self.at == Some(step) || self.every.is_some_and(|e| step.is_multiple_of(e))
    }
}

struct Loop<'a> {
    run: Run,
    writer: Option<(RecordingWriter<std::io::BufWriter<std::fs::File>>, &'a Path)>,
    snapshot: Option<Snapshots<'a>>,
}

impl Loop<'_> {
    fn run(&mut self, steps: u64, threads: usize, quiet: bool) -> anyhow::Result<bool> {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build()?;
        let stop = stop_flag();
        let pb = progress(steps, quiet);
        let start = Instant::now();
        let mut interrupted = false;
        for k in 0..steps {
            if stop.load(Ordering::SeqCst) {
                interrupted = true;
                break;
            }
            let frame = pool.install(|| self.run.step(k + 1 == steps));
            if let (Some(frame), Some((w, path))) = (frame, self.writer.as_mut()) {
                w.write_frame(&frame).with_context(|| format!("writing {}", path.display()))?;
            }
            let world = &self.run.world;
            if let Some(snap) = &self.snapshot {
                if snap.due(world.steps()) {
                    write_snapshot(snap.path, &snap.scene, world, self.run.hash_state())?;
                }
            }
            if k % 16 == 0 {
                pb.set_position(k + 1);
                pb.set_message(format!("t = {:.1} s", world.time()));
            }
        }
        pb.finish_and_clear();
        if let Some((w, path)) = self.writer.take() {
            w.finish().with_context(|| format!("writing {}", path.display()))?;
        }
        if !quiet {
            let secs = start.elapsed().as_secs_f64();
            eprintln!(
                "{} {} steps ({:.1} s simulated) in {:.1} s{}",
                if interrupted { "stopped after" } else { "ran" },
                self.run.world.steps(),
                self.run.world.time(),
                secs,
                if interrupted { " (interrupted; the recording is complete up to here)" } else { "" }
            );
        }
        Ok(interrupted)
    }
}

/// Writes a snapshot beside `path`, then renames it over `path`: a run killed while writing
/// leaves the previous snapshot whole.
fn write_snapshot(path: &Path, scene: &str, world: &World, hash_state: u64) -> anyhow::Result<()> {
    let text = serde_json::to_string(&Snapshot::of(scene.to_string(), world, hash_state))?;
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".part");
    let tmp = PathBuf::from(tmp);
    std::fs::write(&tmp, text)
        .and_then(|()| std::fs::rename(&tmp, path))
        .with_context(|| format!("writing snapshot {}", path.display()))
}

/// Reads a snapshot: the scene, the world in the snapshot's state, and the trajectory hash
/// so far.
fn read_snapshot(path: &Path) -> anyhow::Result<(Scene, World, TrajectoryHasher)> {
    let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let at = |e: String| Invalid(format!("{}: {e}", path.display()));
    let snap = Snapshot::from_json(&text).map_err(at)?;
    let hash_state = snap.hash_state;
    let (scene, world) = snap.world().map_err(at)?;
    Ok((scene, world, TrajectoryHasher::from_state(hash_state)))
}

/// Opens the recording `path` to continue it after step `step`: drops the frames after that
/// step (a killed run's, and any cut-off record), feeds the ones kept to `run`'s summary and
/// returns a writer at their end. The recording must be of the snapshot's scene and reach its
/// step.
fn continue_recording(
    path: &Path,
    scene_text: &str,
    step: u64,
    run: &mut Run,
) -> anyhow::Result<RecordingWriter<std::io::BufWriter<std::fs::File>>> {
    let bad = |why: String| anyhow::Error::new(Invalid(format!("{}: {why}", path.display())));
    let mut r = open_recording(path)?;
    if r.header().scene != scene_text {
        return Err(bad("this recording is of another scene or seed than the snapshot".into()));
    }
    let entries = r.index().map_err(|e| bad(e.to_string()))?.entries.clone();
    let kept = entries.iter().take_while(|e| e.step <= step).count();
    let last = kept.checked_sub(1).map(|i| entries[i].step);
    if step > 0 && last != Some(step) {
        let ends = last.map_or("before its first frame".to_string(), |s| format!("at step {s}"));
        return Err(bad(format!("the recording ends {ends}, not at the snapshot's step {step}")));
    }
    for i in 0..kept {
        run.add_recorded_frame(&r.read_frame(i).map_err(|e| bad(e.to_string()))?);
    }
    // Where the last frame kept ends: its record is a 12-byte head and its payload.
    let end = match kept.checked_sub(1) {
        Some(i) => entries[i].offset + 12 + u64::from(entries[i].len),
        None => r.header_len(),
    };
    drop(r);
    let write = |e: std::io::Error| anyhow::Error::new(e).context(format!("writing {}", path.display()));
    let mut file = std::fs::OpenOptions::new().write(true).open(path).map_err(write)?;
    file.set_len(end).map_err(write)?;
    std::io::Seek::seek(&mut file, std::io::SeekFrom::Start(end)).map_err(write)?;
    Ok(RecordingWriter::resume(std::io::BufWriter::new(file), kept as u64, end))
}

fn write_summary(path: Option<&Path>, s: &RunSummary) -> anyhow::Result<()> {
    if let Some(p) = path {
        std::fs::write(p, serde_json::to_string_pretty(s)?)
            .with_context(|| format!("writing {}", p.display()))?;
    }
    Ok(())
}

pub fn run(a: RunArgs) -> anyhow::Result<()> {
    let (scene, world, hasher) = match &a.resume_from {
        Some(p) => read_snapshot(p)?,
        None => {
            let mut scene = load_scene(a.scene.as_deref())?;
            if let Some(seed) = a.seed {
                scene.seed = seed;
            }
            let world = scene::build_world(&scene);
            (scene, world, TrajectoryHasher::new())
        }
    };
    let usage = |why: String| anyhow::Error::new(Invalid(why));
    if a.record_every == 0 {
        return Err(usage("--record-every must be at least 1".into()));
    }
    let steps = match (a.steps, a.duration) {
        (Some(n), _) => n,
        (None, Some(d)) if d.is_finite() && d >= 0.0 => (d / world.dt()).round() as u64,
        (None, Some(d)) => {
            return Err(usage(format!("--duration must be a finite number of seconds ≥ 0, got {d}")))
        }
        (None, None) => (60.0 / world.dt()).round() as u64,
    };
    let done = world.steps();
    if let Some(at) = a.snapshot_at {
        if at <= done || at > steps {
            return Err(usage(format!(
                "--snapshot-at {at} is outside the run: it must be between {} and the run's {steps} steps",
                done + 1
            )));
        }
    }
    if let Some(e) = a.snapshot_every {
        if e == 0 || !e.is_multiple_of(a.record_every) {
            return Err(usage(format!(
                "--snapshot-every {e} must be a multiple of --record-every {} (a resumed recording starts at a frame)",
                a.record_every
            )));
        }
    }
    if a.snapshot.is_some() && a.snapshot_at.is_none() && a.snapshot_every.is_none() {
        return Err(usage("--snapshot needs --snapshot-at N or --snapshot-every S".into()));
    }
    if a.resume_from.is_some() {
        if done > steps {
            return Err(usage(format!("the snapshot is at step {done}, past the run's {steps} steps")));
        }
        if !done.is_multiple_of(a.record_every) {
            return Err(usage(format!(
                "the snapshot is at step {done}, not a multiple of --record-every {}",
                a.record_every
            )));
        }
    }
    // The files written at the end or midway are created now, so that a path that cannot be
    // written fails before the run rather than after it.
    // (Opened to append, so that nothing there is lost: the snapshot may be the one resumed.)
    for p in [&a.summary_json, &a.snapshot].into_iter().flatten() {
        let open = std::fs::OpenOptions::new().append(true).create(true).open(p);
        open.with_context(|| format!("writing {}", p.display()))?;
    }
    let scene_text = scene.to_toml().context("writing the resolved scene")?;
    let mut run = Run::resume(&scene, world, a.record_every, hasher);
    let writer = match &a.out {
        Some(p) if a.resume_from.is_some() && p.exists() => Some((
            continue_recording(p, &capture::header(&scene, &run.world).scene, done, &mut run)?,
            p.as_path(),
        )),
        Some(p) => Some((
            RecordingWriter::create(p, &capture::header(&scene, &run.world))
                .with_context(|| format!("creating {}", p.display()))?,
            p.as_path(),
        )),
        None => None,
    };
    let mut lp = Loop {
        run,
        writer,
        snapshot: a.snapshot.as_deref().map(|path| Snapshots {
            at: a.snapshot_at,
            every: a.snapshot_every,
            path,
            scene: scene_text.clone(),
        }),
    };
    let interrupted = lp.run(steps - done, a.threads, a.quiet)?;
    let s = lp.run.summary(interrupted);
    write_summary(a.summary_json.as_deref(), &s)
}

pub fn resume(a: ResumeArgs) -> anyhow::Result<()> {
    let (scene, world, hasher) = read_snapshot(&a.snapshot)?;
    if let Some(p) = &a.summary_json {
        std::fs::File::create(p).with_context(|| format!("writing {}", p.display()))?;
    }
    let run = Run::resume(&scene, world, 1, hasher);
    let mut lp = Loop { run, writer: None, snapshot: None };
    let interrupted = lp.run(a.steps, a.threads, a.quiet)?;
    let s = lp.run.summary(interrupted);
    write_summary(a.summary_json.as_deref(), &s)
}

/// Opens a recording: an unreadable file is an I/O error naming it, a damaged or foreign one
/// [`Invalid`] (exit code 2) naming it and what is wrong.
pub fn open_recording(path: &Path) -> anyhow::Result<RecordingReader<std::io::BufReader<std::fs::File>>> {
    RecordingReader::open(path).map_err(|e| match e {
        shoal::record::RecordError::Io { .. } => {
            anyhow::Error::new(e).context(format!("reading {}", path.display()))
        }
        other => anyhow::Error::new(Invalid(format!("{}: {other}", path.display()))),
    })
}

pub fn info(a: InfoArgs) -> anyhow::Result<()> {
    let mut r = open_recording(&a.recording)?;
    let info = r.info().map_err(|e| Invalid(format!("{}: {e}", a.recording.display())))?;
    if a.json {
        outln!("{}", serde_json::to_string_pretty(&info)?);
        return Ok(());
    }
    outln!("{}: {} (format v{})", a.recording.display(), info.software, info.format_version);
    outln!("seed {}, dt {:.4} s", info.seed, info.dt);
    outln!(
        "{} frames, steps {}–{}, {:.1} s",
        info.frames,
        info.first_step.map_or("-".into(), |s| s.to_string()),
        info.last_step.map_or("-".into(), |s| s.to_string()),
        info.duration
    );
    for s in &info.species {
        outln!("  {:<16} {:<9} {} fishes at the start, {} at the end", s.name, s.kind, s.first, s.last);
    }
    if info.truncated {
        outln!("cut off: {} bytes after the last whole frame were ignored", info.bytes_ignored);
    }
    Ok(())
}

pub fn metrics(a: MetricsArgs) -> anyhow::Result<()> {
    let mut r = open_recording(&a.recording)?;
    let header = r.header().clone();
    let scene = scene::parse(&header.scene, &format!("{} (scene)", a.recording.display()))
        .map_err(|e| Invalid(e.to_string()))?;
    let world = scene::build_world(&scene);
    let mut b = SummaryBuilder::new(&schooling(&scene, &world));
    let mut frames = 0u64;
    let mut last_step = 0;
    while let Some(f) = r.next_frame().map_err(|e| Invalid(format!("{}: {e}", a.recording.display())))? {
        b.add_frame(&f);
        frames += 1;
        last_step = f.step;
    }
    let read = r.summary();
    #[derive(Serialize)]
    struct Out {
        steps: u64,
        frames: u64,
        truncated: bool,
        #[serde(flatten)]
        summary: Summary,
    }
    let out = Out { steps: last_step, frames, truncated: read.truncated, summary: b.finish() };
    let _ = a.json;
    outln!("{}", serde_json::to_string_pretty(&out)?);
    Ok(())
}
