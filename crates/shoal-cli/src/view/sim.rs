//! The simulation (or replay) thread of `shoal view`: steps at real time and broadcasts
//! frames.

use std::path::Path;
use std::sync::Arc;
use std::time::{Duration, Instant};

use shoal::record::{capture, encode_frame_payload, Frame, Header, RecordingReader};
use shoal::scene;
use shoal::world::World;
use tokio::sync::{broadcast, mpsc};

use super::{Command, MSG_FRAME, MSG_HEADER, MSG_STATUS};
use crate::run::Invalid;

/// What the server shows.
pub enum Source {
    Live { world: Box<World>, header: Header },
    Replay { frames: Vec<Frame>, header: Header },
}

impl Source {
    pub fn scene(path: Option<&Path>) -> anyhow::Result<Self> {
        let scene = match path {
            None => scene::default_scene(),
            Some(p) => scene::load(p).map_err(|e| match e {
                scene::error::SceneError::Invalid(_) => anyhow::Error::new(Invalid(e.to_string())),
                other => anyhow::Error::new(other),
            })?,
        };
        let world = scene::build_world(&scene);
        let header = capture::header(&scene, &world);
        Ok(Source::Live { world: Box::new(world), header })
    }

    pub fn replay(path: &Path) -> anyhow::Result<Self> {
        let mut r = RecordingReader::open(path).map_err(|e| Invalid(format!("{}: {e}", path.display())))?;
        let header = r.header().clone();
        let mut frames = Vec::new();
        while let Some(f) = r.next_frame().map_err(|e| Invalid(format!("{}: {e}", path.display())))? {
            frames.push(f);
        }
        Ok(Source::Replay { frames, header })
    }

    /// The header message sent to each page as it connects.
    pub fn header_message(&self) -> Vec<u8> {
        let h = match self {
            Source::Live { header, .. } | Source::Replay { header, .. } => header,
        };
        let mut m = vec![MSG_HEADER];
        m.extend(serde_json::to_vec(h).unwrap_or_default());
        m
    }
}

fn frame_message(f: &Frame) -> Arc<Vec<u8>> {
    let mut m = vec![MSG_FRAME];
    m.extend(encode_frame_payload(f));
    Arc::new(m)
}

fn status_message(steps_per_s: f64, paused: bool, speed: f64, frame: usize, frames: usize) -> Arc<Vec<u8>> {
    let mut m = vec![MSG_STATUS];
    let s = serde_json::json!({"steps_per_s": steps_per_s, "paused": paused, "speed": speed, "frame": frame, "frames": frames});
    m.extend(serde_json::to_vec(&s).unwrap_or_default());
    Arc::new(m)
}

/// Starts the thread. It never waits for a page: sending on the broadcast channel does not
/// block, and pages that lag skip frames.
pub fn spawn(
    source: Source,
    out: broadcast::Sender<Arc<Vec<u8>>>,
    mut commands: mpsc::UnboundedReceiver<Command>,
) {
    std::thread::spawn(move || {
        let mut paused = false;
        let mut speed = 1.0f64;
        let mut single = false;
        let mut cursor = 0usize;
        let (mut world, frames, dt) = match source {
            Source::Live { world, header } => (Some(world), Vec::new(), header.dt),
            Source::Replay { frames, header } => (None, frames, header.dt),
        };
        let record_dt = if frames.len() >= 2 { (frames[1].time - frames[0].time).max(dt) } else { dt };
        let mut next = Instant::now();
        let mut last_status = Instant::now();
        let mut steps_since = 0u64;
        let mut pending = Vec::new();
        loop {
            while let Ok(c) = commands.try_recv() {
                match c {
                    Command::Pause => paused = true,
                    Command::Play => paused = false,
                    Command::Step => single = true,
                    Command::Speed { value } if value.is_finite() && value > 0.0 => speed = value.min(16.0),
                    Command::Seek { frame } => {
                        cursor = frame.min(frames.len().saturating_sub(1));
                        if let Some(f) = frames.get(cursor) {
                            let _ = out.send(frame_message(f));
                        }
                    }
                    Command::Speed { .. } => {}
                }
            }
            let tick = if world.is_some() { dt } else { record_dt };
            if !paused || single {
                single = false;
                if let Some(w) = world.as_mut() {
                    w.step();
                    pending.extend_from_slice(&w.events);
                    let f = capture::frame(w, &pending);
                    pending.clear();
                    let _ = out.send(frame_message(&f));
                } else if let Some(f) = frames.get(cursor) {
                    let _ = out.send(frame_message(f));
                    cursor = (cursor + 1).min(frames.len());
                    if cursor == frames.len() {
                        paused = true;
                        cursor = frames.len() - 1;
                    }
                }
                steps_since += 1;
            }
            if last_status.elapsed() >= Duration::from_secs(1) {
                let rate = steps_since as f64 / last_status.elapsed().as_secs_f64();
                let _ = out.send(status_message(rate, paused, speed, cursor, frames.len()));
                steps_since = 0;
                last_status = Instant::now();
            }
            next += Duration::from_secs_f64(tick / speed);
            let now = Instant::now();
            if next > now {
                std::thread::sleep(next - now);
            } else if now - next > Duration::from_millis(250) {
                // Behind real time (a heavy scene): do not try to catch up in a burst.
                next = now;
            }
        }
    });
}
