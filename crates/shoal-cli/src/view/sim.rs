//! The simulation (or replay) thread of `shoal view`: steps at real time, broadcasts at most
//! `fps` frames a second (each with every event since the previous one), answers the pages'
//! commands and streams inspect messages to the pages that asked for them.

use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;
use std::time::{Duration, Instant};

use axum::extract::ws::Message;
use shoal::record::lineage::{LifeEntry, LifeLog};
use shoal::record::{capture, encode_frame_payload, Event, Frame, Header};
use shoal::scene;
use shoal::world::{World, WorldEvent};
use tokio::sync::{broadcast, mpsc};

use super::{error_message, inspect, Command, Control, MSG_FRAME, MSG_HEADER, MSG_STATUS};
use crate::run::Invalid;

/// How often inspect messages go out to the pages that asked.
const INSPECT_PERIOD: Duration = Duration::from_millis(200);
/// How often the status goes out (and whenever it changes).
const STATUS_PERIOD: Duration = Duration::from_secs(1);
/// Fastest replay or simulation speed, × real time.
pub const MAX_SPEED: f64 = 16.0;

/// What the server shows.
pub enum Source {
    Live { world: Box<World>, header: Header },
    Replay { frames: Vec<Frame>, header: Header },
}

impl Source {
    pub fn scene(path: Option<&Path>) -> anyhow::Result<Self> {
        let scene = crate::run::load_scene(path)?;
        let world = scene::build_world(&scene);
        let header = capture::header(&scene, &world);
        Ok(Source::Live { world: Box::new(world), header })
    }

    pub fn replay(path: &Path) -> anyhow::Result<Self> {
        let mut r = crate::run::open_recording(path)?;
        let header = r.header().clone();
        let mut frames = Vec::new();
        while let Some(f) = r.next_frame().map_err(|e| Invalid(format!("{}: {e}", path.display())))? {
            frames.push(f);
        }
        if frames.is_empty() {
            return Err(Invalid(format!("{}: the recording holds no frame", path.display())).into());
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

/// A frame message: the type byte, then the frame exactly as a recording stores it.
pub fn frame_message(f: &Frame) -> Arc<Vec<u8>> {
    let mut m = vec![MSG_FRAME];
    m.extend(encode_frame_payload(f));
    Arc::new(m)
}

/// A binary message: `kind`, then `value` as JSON.
pub fn json_message(kind: u8, value: &serde_json::Value) -> Vec<u8> {
    let mut m = vec![kind];
    m.extend(serde_json::to_vec(value).unwrap_or_default());
    m
}

/// What is shown: a live world, or a recording and the frame under the cursor.
enum Shown {
    Live {
        world: Box<World>,
        /// Events since the last frame sent.
        pending: Vec<WorldEvent>,
        /// What of the world's life the frames sent so far carried.
        life: LifeLog,
    },
    Replay {
        frames: Vec<Frame>,
        header: Box<Header>,
        cursor: usize,
        /// Events of the frames passed since the last frame sent.
        pending: Vec<Event>,
        /// Life entries of the frames passed since the last frame sent.
        pending_life: Vec<LifeEntry>,
        /// The recording's scene at its start, for what frames do not carry (sex, habits,
        /// vision); `None` when the header's scene cannot be rebuilt.
        start: Option<Box<World>>,
    },
}

struct Page {
    tx: mpsc::Sender<Message>,
    inspect: Option<u32>,
}

struct Sim {
    shown: Shown,
    out: broadcast::Sender<Arc<Vec<u8>>>,
    pages: HashMap<u64, Page>,
    paused: bool,
    speed: f64,
    single: bool,
    /// A frame is due: something changed since the last one sent.
    dirty: bool,
    steps_per_s: f64,
    /// Frames sent per second of wall time, over the last second.
    frames_per_s: f64,
    frames_sent: u64,
    /// Set when the status changed (pause, speed, seek) and should go out now.
    status_due: bool,
    /// A seek moved the cursor, and the frame there has not gone out yet.
    sought: bool,
}

/// Starts the thread. It never waits for a page: sending on the broadcast channel does not
/// block, pages that lag skip frames, and a page's own queue drops what does not fit.
pub fn spawn(
    source: Source,
    out: broadcast::Sender<Arc<Vec<u8>>>,
    control: mpsc::UnboundedReceiver<Control>,
    fps: f64,
) {
    std::thread::spawn(move || run(source, out, control, fps));
}

fn run(
    source: Source,
    out: broadcast::Sender<Arc<Vec<u8>>>,
    mut control: mpsc::UnboundedReceiver<Control>,
    fps: f64,
) {
    let (shown, tick) = match source {
        Source::Live { world, header } => {
            (Shown::Live { world, pending: Vec::new(), life: LifeLog::default() }, header.dt)
        }
        Source::Replay { frames, header } => {
            let record_dt =
                if frames.len() >= 2 { (frames[1].time - frames[0].time).max(header.dt) } else { header.dt };
            let start = scene::parse(&header.scene, "recording header")
                .ok()
                .map(|s| Box::new(scene::build_world(&s)))
                .filter(|w| !header.species.is_empty() && w.species().len() == header.species.len());
            let pending = frames[0].events.clone();
            let pending_life = frames[0].life.clone();
            (
                Shown::Replay { frames, header: Box::new(header), cursor: 0, pending, pending_life, start },
                record_dt,
            )
        }
    };
    // A recording's own timing is not trusted to be sane: an absurd step would stall the
    // loop or make it spin.
    let tick = if tick.is_finite() { tick.clamp(1e-4, 10.0) } else { 1.0 / 60.0 };
    let mut sim = Sim {
        shown,
        out,
        pages: HashMap::new(),
        paused: false,
        speed: 1.0,
        single: false,
        dirty: true,
        steps_per_s: 0.0,
        frames_per_s: 0.0,
        frames_sent: 0,
        status_due: false,
        sought: false,
    };
    let frame_period = Duration::from_secs_f64(1.0 / fps);
    let mut next = Instant::now();
    let mut next_frame = Instant::now();
    let mut next_inspect = Instant::now();
    let mut last_status = Instant::now();
    let mut steps_since = 0u64;
    loop {
        loop {
            match control.try_recv() {
                Ok(c) => sim.control(c),
                Err(mpsc::error::TryRecvError::Empty) => break,
                // The server is gone.
                Err(mpsc::error::TryRecvError::Disconnected) => return,
            }
        }
        // A seek shows the frame sought before moving on from it.
        if (!sim.paused || sim.single) && !sim.sought {
            sim.single = false;
            if sim.advance() {
                steps_since += 1;
            }
        }
        let step_period = Duration::from_secs_f64(tick / sim.speed);
        let now = Instant::now();
        // Frames are due on a schedule one period apart, each sent with the step nearest to
        // it (half a step of slack either way), so that steps of 1/60 s give exactly 30
        // frames a second. A frame sent later than that moves the schedule on rather than
        // letting the next follow sooner: any span of T seconds holds at most
        // fps × (T + one step) + 1 frames.
        if sim.dirty && now + step_period / 2 >= next_frame {
            sim.send_frame();
            next_frame = (next_frame + frame_period).max(now + frame_period.saturating_sub(step_period / 2));
        }
        if last_status.elapsed() >= STATUS_PERIOD {
            let span = last_status.elapsed().as_secs_f64();
            sim.steps_per_s = steps_since as f64 / span;
            sim.frames_per_s = std::mem::take(&mut sim.frames_sent) as f64 / span;
            steps_since = 0;
            last_status = Instant::now();
            sim.status_due = true;
        }
        if sim.status_due {
            sim.status_due = false;
            let _ = sim.out.send(Arc::new(sim.status()));
        }
        if now >= next_inspect {
            next_inspect = now + INSPECT_PERIOD;
            let asked: Vec<(u64, u32)> =
                sim.pages.iter().filter_map(|(&c, p)| p.inspect.map(|f| (c, f))).collect();
            for (c, f) in asked {
                sim.send_inspect(c, f);
            }
        }
        next += step_period;
        let now = Instant::now();
        if next > now {
            std::thread::sleep(next - now);
        } else if now - next > Duration::from_millis(250) {
            // Behind real time (a heavy scene): do not try to catch up in a burst.
            next = now;
        }
    }
}

impl Sim {
    /// One world step, or the next recorded frame; false at the end of a recording.
    fn advance(&mut self) -> bool {
        match &mut self.shown {
            Shown::Live { world, pending, .. } => {
                world.step();
                pending.extend_from_slice(world.events());
            }
            Shown::Replay { frames, cursor, pending, pending_life, .. } => {
                if *cursor + 1 >= frames.len() {
                    if !self.paused {
                        self.paused = true;
                        self.status_due = true;
                    }
                    return false;
                }
                *cursor += 1;
                pending.extend_from_slice(&frames[*cursor].events);
                pending_life.extend_from_slice(&frames[*cursor].life);
            }
        }
        self.dirty = true;
        true
    }

    fn send_frame(&mut self) {
        self.dirty = false;
        self.sought = false;
        let m = match &mut self.shown {
            Shown::Live { world, pending, life } => {
                let mut f = capture::frame(world, pending);
                f.life = life.entries(world);
                pending.clear();
                frame_message(&f)
            }
            Shown::Replay { frames, cursor, pending, pending_life, .. } => {
                let f = &frames[*cursor];
                let m = if pending.as_slice() == f.events.as_slice()
                    && pending_life.as_slice() == f.life.as_slice()
                {
                    frame_message(f)
                } else {
                    let mut f = f.clone();
                    f.events = std::mem::take(pending);
                    f.life = std::mem::take(pending_life);
                    frame_message(&f)
                };
                pending.clear();
                pending_life.clear();
                m
            }
        };
        let _ = self.out.send(m);
        self.frames_sent += 1;
    }

    fn status(&self) -> Vec<u8> {
        let (mode, time, fish, frame, frames) = match &self.shown {
            Shown::Live { world, .. } => {
                ("live", world.time(), world.state().live_count(), world.steps() as usize, 0)
            }
            Shown::Replay { frames, cursor, .. } => {
                let f = &frames[*cursor];
                ("replay", f.time, f.fishes.len(), *cursor, frames.len())
            }
        };
        json_message(
            MSG_STATUS,
            &serde_json::json!({
                "mode": mode,
                "time": time,
                "fish": fish,
                "steps_per_s": self.steps_per_s,
                "frames_per_s": self.frames_per_s,
                "paused": self.paused,
                "speed": self.speed,
                "frame": frame,
                "frames": frames,
            }),
        )
    }

    /// Queues `m` for one page; dropped when that page's queue is full (it is not reading).
    fn reply(&self, client: u64, m: Message) {
        if let Some(p) = self.pages.get(&client) {
            let _ = p.tx.try_send(m);
        }
    }

    fn error(&self, client: u64, message: &str) {
        self.reply(client, error_message(message));
    }

    fn send_inspect(&mut self, client: u64, fish: u32) {
        let r = match &self.shown {
            Shown::Live { world, .. } => inspect::live(world, fish),
            Shown::Replay { frames, header, cursor, start, .. } => {
                inspect::replay(&frames[..=*cursor], header, start.as_deref(), fish)
            }
        };
        match r {
            Ok(v) => self.reply(client, Message::Binary(json_message(super::MSG_INSPECT, &v).into())),
            Err(e) => {
                // The fish is gone (eaten, or not in this frame): say so once and stop.
                self.error(client, &e);
                if let Some(p) = self.pages.get_mut(&client) {
                    p.inspect = None;
                }
            }
        }
    }

    fn control(&mut self, c: Control) {
        match c {
            Control::Join { client, tx } => {
                let _ = tx.try_send(Message::Binary(self.status().into()));
                self.pages.insert(client, Page { tx, inspect: None });
            }
            Control::Leave { client } => {
                self.pages.remove(&client);
            }
            Control::Command { client, command } => self.command(client, command),
        }
    }

    fn command(&mut self, client: u64, c: Command) {
        match c {
            Command::Pause => {
                self.paused = true;
                self.status_due = true;
            }
            Command::Play => {
                self.paused = false;
                self.status_due = true;
            }
            Command::Step => self.single = true,
            Command::Speed { value } => {
                if value.is_finite() && value > 0.0 && value <= MAX_SPEED {
                    self.speed = value;
                    self.status_due = true;
                } else {
                    self.error(client, &format!("speed {value} is not in (0, {MAX_SPEED}]"));
                }
            }
            Command::Seek { frame } => match &mut self.shown {
                Shown::Live { .. } => self.error(client, "seek works only when replaying a recording"),
                Shown::Replay { frames, cursor, pending, pending_life, .. } => {
                    if frame >= frames.len() {
                        let last = frames.len() - 1;
                        self.error(client, &format!("frame {frame} is past the last frame, {last}"));
                    } else {
                        *cursor = frame;
                        *pending = frames[frame].events.clone();
                        *pending_life = frames[frame].life.clone();
                        self.dirty = true;
                        self.sought = true;
                        self.status_due = true;
                    }
                }
            },
            Command::Inspect { fish } => {
                if let Some(p) = self.pages.get_mut(&client) {
                    p.inspect = fish;
                }
                if let Some(f) = fish {
                    self.send_inspect(client, f);
                }
            }
            Command::Habits { fish, habits } => match &mut self.shown {
                Shown::Replay { .. } => self.error(client, "habits can be changed only in a live world"),
                Shown::Live { world, .. } => {
                    let problems = inspect::edit_habits(world, fish, &habits);
                    if !problems.is_empty() {
                        self.error(client, &format!("habits of fish {fish}: {}", problems.join("; ")));
                    }
                    if self.pages.get(&client).is_some_and(|p| p.inspect == Some(fish)) {
                        self.send_inspect(client, fish);
                    }
                }
            },
        }
    }
}
