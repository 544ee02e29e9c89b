//! `shoal render SCENE|REC --out film.mp4` (or `--still T --out still.png`): films drawn by
//! the viewer's own page (`docs/film.md`).
//!
//! The frames come from a recording, or from running a scene headless as the film goes. For
//! each film frame (every 1/fps s of simulated time) the frame on screen at that time — the
//! last one recorded at or before it — is sent, in the server's protocol, to a small Node
//! script (`viewer/film/render.mjs`) that drives the built page in Debian's headless
//! Chromium in film mode: the page draws that frame at its own simulated time (camera script,
//! caustics) and the script returns a PNG of the view. The PNGs go to ffmpeg (H.264, yuv420p,
//! `+faststart`, so the file plays in browsers), or, for a still, to the output file. Nothing
//! depends on the wall clock: a slow machine makes the same film, only later.

use std::io::{BufRead, BufReader, Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::Instant;

use anyhow::{bail, Context};
use shoal::record::{capture, encode_frame_payload, Frame, Header, RecordingReader, MAGIC};
use shoal::scene::{self, Scene};
use shoal::world::World;

use crate::run::{open_recording, Invalid};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// A scene file (TOML), run as the film goes, or a `.shoal` recording.
    input: PathBuf,
    /// The film (MP4), or with --still the picture (PNG).
    #[arg(long)]
    out: PathBuf,
    /// Picture size in pixels, WIDTHxHEIGHT (even numbers, as H.264 in yuv420p needs).
    #[arg(long, default_value = "1280x720")]
    size: String,
    /// Film frames per second (of simulated time).
    #[arg(long, default_value_t = 30)]
    fps: u32,
    /// First simulated second of the film (default: the start).
    #[arg(long)]
    from: Option<f64>,
    /// Where the film ends, simulated seconds (default: a recording's end; for a scene, its
    /// camera script's last keyframe, or 10 s after --from when it has none). The film holds
    /// (to − from)·fps frames, the first at --from.
    #[arg(long)]
    to: Option<f64>,
    /// Draw one picture, at this simulated second, instead of a film.
    #[arg(long, conflicts_with_all = ["from", "to"])]
    still: Option<f64>,
    /// The viewer directory: its built page (`dist/`, `make page`), the render script
    /// (`film/render.mjs`) and its packages (`node_modules/`, `npm ci`).
    #[arg(long, default_value = "viewer")]
    viewer: PathBuf,
    /// No progress bar or closing line.
    #[arg(long)]
    quiet: bool,
}

/// Where the frames come from.
// Only one is ever made, so the size difference between the variants costs nothing.
#[allow(clippy::large_enum_variant)]
enum Source {
    Recording {
        reader: RecordingReader<BufReader<std::fs::File>>,
        current: Option<Frame>,
        ahead: Option<Frame>,
        path: PathBuf,
    },
    Scene {
        world: World,
    },
}

impl Source {
    /// The frame on screen at time `t`: the last at or before it (the first, before the first).
    fn frame_at(&mut self, t: f64) -> anyhow::Result<Frame> {
        match self {
            Source::Recording { reader, current, ahead, path } => {
                let bad = |e: shoal::record::RecordError| Invalid(format!("{}: {e}", path.display()));
                loop {
                    if ahead.is_none() {
                        *ahead = reader.next_frame().map_err(bad)?;
                    }
                    match ahead.take() {
                        Some(f) if current.is_none() || f.time <= t + 1e-9 => *current = Some(f),
                        other => {
                            *ahead = other;
                            break;
                        }
                    }
                }
                current
                    .clone()
                    .ok_or_else(|| Invalid(format!("{}: the recording has no frames", path.display())).into())
            }
            Source::Scene { world } => {
                let dt = world.dt();
                while world.time() + dt / 2.0 <= t {
                    world.step();
                }
                Ok(capture::frame(world, &[]))
            }
        }
    }
}

fn parse_size(s: &str) -> anyhow::Result<(u32, u32)> {
    let (w, h) = s.split_once('x').context("--size must be WIDTHxHEIGHT, e.g. 1280x720")?;
    let (w, h): (u32, u32) =
        (w.parse().context("--size: the width")?, h.parse().context("--size: the height")?);
    if !(16..=7680).contains(&w) || !(16..=4320).contains(&h) || w % 2 != 0 || h % 2 != 0 {
        bail!("--size {s}: width and height must be even numbers from 16 to 7680 × 4320 (H.264 in yuv420p needs even sizes)");
    }
    Ok((w, h))
}

/// Fails with what to install when a program is not there.
fn need(program: &str, what: &str) -> anyhow::Result<()> {
    match Command::new(program).arg("-version").stdout(Stdio::null()).stderr(Stdio::null()).status() {
        Ok(_) => Ok(()),
        Err(_) => bail!("shoal render needs {what}: `{program}` was not found on PATH"),
    }
}

fn is_recording(path: &Path) -> anyhow::Result<bool> {
    let mut f = std::fs::File::open(path).with_context(|| format!("reading {}", path.display()))?;
    let mut magic = [0u8; 8];
    let n = f.read(&mut magic).with_context(|| format!("reading {}", path.display()))?;
    Ok(n == 8 && magic == MAGIC)
}

fn load_scene(path: &Path) -> anyhow::Result<Scene> {
    scene::load(path).map_err(|e| match e {
        scene::error::SceneError::Invalid(_) => anyhow::Error::new(Invalid(e.to_string())),
        other => anyhow::Error::new(other),
    })
}

pub fn run(a: Args) -> anyhow::Result<()> {
    let (w, h) = parse_size(&a.size)?;
    if a.fps == 0 || a.fps > 240 {
        bail!("--fps must be from 1 to 240, got {}", a.fps);
    }
    for (name, v) in [("--from", a.from), ("--to", a.to), ("--still", a.still)] {
        if v.is_some_and(|x| !x.is_finite() || x < 0.0) {
            bail!("{name} must be a number of seconds ≥ 0");
        }
    }
    // The tools, before any work.
    let script = a.viewer.join("film/render.mjs");
    let page = a.viewer.join("dist");
    if !page.join("index.html").exists() {
        bail!(
            "no built page in {}: build it with `make page` (or point --viewer at the viewer directory)",
            page.display()
        );
    }
    if !script.exists() {
        bail!("no render script at {} (point --viewer at the viewer directory)", script.display());
    }
    if !a.viewer.join("node_modules/playwright-core").exists() {
        bail!("the viewer's packages are not installed: run `npm ci` in {}", a.viewer.display());
    }
    need("node", "Node.js (20.19 or later) to drive the browser")?;
    let chromium = std::env::var("CHROMIUM").unwrap_or_else(|_| "/usr/bin/chromium".into());
    if !Path::new(&chromium).exists() {
        bail!("shoal render needs Debian's Chromium at {chromium} (apt-get install chromium; or set CHROMIUM to its path)");
    }
    if a.still.is_none() {
        need("ffmpeg", "ffmpeg (with libx264) to encode the film")?;
    }

    // The frames and the film's times.
    let (header, mut source, start, end): (Header, Source, f64, f64) = if is_recording(&a.input)? {
        let mut reader = open_recording(&a.input)?;
        let header = reader.header().clone();
        let bad = |e: shoal::record::RecordError| Invalid(format!("{}: {e}", a.input.display()));
        let idx = reader.index().map_err(bad)?;
        let (Some(first), Some(last)) = (idx.entries.first(), idx.entries.last()) else {
            bail!(Invalid(format!("{}: the recording has no frames", a.input.display())));
        };
        let (t0, t1) = (first.time, last.time);
        let source = Source::Recording { reader, current: None, ahead: None, path: a.input.clone() };
        (header, source, a.from.unwrap_or(t0), a.to.unwrap_or(t1))
    } else {
        let scene = load_scene(&a.input)?;
        let world = scene::build_world(&scene);
        let header = capture::header(&scene, &world);
        let from = a.from.unwrap_or(0.0);
        let last_key = scene.camera.script.last().map(|k| k.time).filter(|&t| t > from);
        let to = a.to.unwrap_or(last_key.unwrap_or(from + 10.0));
        (header, Source::Scene { world }, from, to)
    };
    let times: Vec<f64> = match a.still {
        Some(t) => vec![t],
        None => {
            if end < start {
                bail!("the film would end ({end:.2} s) before it starts ({start:.2} s)");
            }
            // Frames at start + i/fps for i < (end − start)·fps: a 3 s film is 90 frames at 30 fps.
            let n = (((end - start) * a.fps as f64).round() as usize).max(1);
            (0..n).map(|i| start + i as f64 / a.fps as f64).collect()
        }
    };

    // The page in the browser.
    let mut node = Command::new("node")
        .arg(&script)
        .arg("--page")
        .arg(&page)
        .arg("--size")
        .arg(format!("{w}x{h}"))
        .env("CHROMIUM", &chromium)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .context("starting node")?;
    let node_err = Arc::new(Mutex::new(String::new()));
    let err_text = node_err.clone();
    let node_stderr = node.stderr.take().context("node's stderr")?;
    let stderr_thread = std::thread::spawn(move || {
        for line in BufReader::new(node_stderr).lines().map_while(Result::ok) {
            if line.starts_with("warning:") {
                eprintln!("{line}");
            } else if line != "ready" {
                let mut e = err_text.lock().unwrap_or_else(|p| p.into_inner());
                e.push_str(&line);
                e.push('\n');
            }
        }
    });
    let mut ffmpeg = match a.still {
        Some(_) => None,
        None => Some(
            Command::new("ffmpeg")
                .args([
                    "-hide_banner",
                    "-loglevel",
                    "error",
                    "-y",
                    "-f",
                    "image2pipe",
                    "-c:v",
                    "png",
                    "-framerate",
                ])
                .arg(a.fps.to_string())
                .args([
                    "-i", "-", "-c:v", "libx264", "-preset", "medium", "-crf", "20", "-pix_fmt", "yuv420p",
                ])
                .args(["-movflags", "+faststart"])
                .arg(&a.out)
                .stdin(Stdio::piped())
                .stderr(Stdio::piped())
                .spawn()
                .context("starting ffmpeg")?,
        ),
    };

    // Frames to the page on their own thread (a scene is stepped there), pictures back here.
    let mut to_page: ChildStdin = node.stdin.take().context("node's stdin")?;
    let film_times = times.clone();
    let feeder = std::thread::spawn(move || -> anyhow::Result<()> {
        let mut send = |m: &[u8]| -> std::io::Result<()> {
            to_page.write_all(&(m.len() as u32).to_le_bytes())?;
            to_page.write_all(m)
        };
        let mut hm = vec![crate::view::MSG_HEADER];
        hm.extend(serde_json::to_vec(&header)?);
        if send(&hm).is_err() {
            return Ok(()); // the page is gone; its error is reported below
        }
        for &t in &film_times {
            let f = source.frame_at(t)?;
            let mut m = vec![crate::view::MSG_FRAME];
            m.extend(encode_frame_payload(&f));
            if send(&m).is_err() {
                return Ok(());
            }
        }
        Ok(())
    });

    let pb = crate::export::bar(times.len() as u64, "frames", a.quiet || a.still.is_some());
    let started = Instant::now();
    let mut from_page = BufReader::new(node.stdout.take().context("node's stdout")?);
    let mut drawn = 0usize;
    let result = (|| -> anyhow::Result<()> {
        for _ in &times {
            let mut len = [0u8; 4];
            if from_page.read_exact(&mut len).is_err() {
                bail!("the page stopped after {drawn} of {} frames", times.len());
            }
            let mut png = vec![0u8; u32::from_le_bytes(len) as usize];
            from_page.read_exact(&mut png).context("reading a picture from the page")?;
            match ffmpeg.as_mut() {
                Some(ff) => ff
                    .stdin
                    .as_mut()
                    .context("ffmpeg's stdin")?
                    .write_all(&png)
                    .context("ffmpeg stopped taking frames")?,
                None => {
                    std::fs::write(&a.out, &png).with_context(|| format!("writing {}", a.out.display()))?
                }
            }
            drawn += 1;
            pb.inc(1);
        }
        Ok(())
    })();
    pb.finish_and_clear();
    if result.is_err() {
        // Unblock the frame thread, which may be waiting on a page that no longer reads.
        let _ = node.kill();
    }
    let fed = feeder.join().map_err(|_| anyhow::anyhow!("the frame thread panicked"))?;
    let node_status = finish(&mut node);
    let _ = stderr_thread.join();
    let page_error = node_err.lock().unwrap_or_else(|p| p.into_inner()).trim().to_string();
    fed?;
    if let Err(e) = result {
        let why = if page_error.is_empty() {
            format!("the page's script ended with {node_status}")
        } else {
            page_error
        };
        if let Some(mut ff) = ffmpeg {
            let _ = ff.kill();
            let _ = ff.wait();
        }
        bail!("{e}: {why}");
    }
    if let Some(mut ff) = ffmpeg {
        drop(ff.stdin.take());
        let mut err = String::new();
        if let Some(mut s) = ff.stderr.take() {
            let _ = s.read_to_string(&mut err);
        }
        let st = ff.wait().context("waiting for ffmpeg")?;
        if !st.success() {
            bail!("ffmpeg could not write {}: {}", a.out.display(), err.trim());
        }
    }
    if !a.quiet {
        let secs = started.elapsed().as_secs_f64();
        eprintln!(
            "rendered {} frame{} at {w}×{h}{} in {secs:.1} s ({:.2} frames/s) → {}",
            drawn,
            if drawn == 1 { "" } else { "s" },
            if a.still.is_none() {
                format!(", {} fps, {:.2}–{:.2} s", a.fps, times[0], times[times.len() - 1])
            } else {
                String::new()
            },
            drawn as f64 / secs.max(1e-9),
            a.out.display()
        );
    }
    Ok(())
}

/// Waits for the page's script to end (its stdin is closed once all frames are sent).
fn finish(node: &mut Child) -> String {
    match node.wait() {
        Ok(s) => s.to_string(),
        Err(e) => e.to_string(),
    }
}
