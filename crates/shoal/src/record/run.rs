//! A headless run of a scene: the world stepped, its trajectory hashed and its summary
//! accumulated, as `shoal run` does it and the Python package's `shoal.run` returns it (one
//! definition, so both report the same figures for the same scene and seed).

use serde::{Deserialize, Serialize};

use super::capture;
use super::{Frame, SchoolingSpecies, Summary, SummaryBuilder, TrajectoryHasher};
use crate::scene::{self, Scene};
use crate::world::{World, WorldEvent, WorldState};

/// The run summary of `shoal run --summary-json` (the names are read by other tools).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RunSummary {
    /// Steps taken (the world's step counter at the end).
    pub steps: u64,
    /// Fish slots at the start.
    pub fish: usize,
    /// The scene's seed.
    pub seed: u64,
    /// Event counts, school figures and health counters.
    #[serde(flatten)]
    pub summary: Summary,
    /// The determinism fingerprint of the trajectory ([`TrajectoryHasher`]).
    pub trajectory_hash: String,
    /// True if the run was stopped early (Ctrl-C).
    pub interrupted: bool,
    /// In a run with life: its counts, census and ledger (`docs/life.md`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub life: Option<super::lineage::LifeReport>,
}

/// The species of `world` that school (by the scene's species definitions or the built-in
/// ones), with their body lengths: what the summary's school figures measure.
pub fn schooling(scene: &Scene, world: &World) -> Vec<SchoolingSpecies> {
    world
        .species()
        .iter()
        .enumerate()
        .filter(|(_, sp)| {
            scene
                .species
                .iter()
                .chain(scene::species::builtin_species().iter())
                .find(|d| d.name == sp.name)
                .is_some_and(|d| d.habits.schools)
        })
        .map(|(i, sp)| SchoolingSpecies { species: i as u16, body_length: sp.body.length })
        .collect()
}

/// Feeds one step into the trajectory hash: the step number, every live fish's nodes, then
/// every plant node and live food particle, all as exact f64 bits (`docs/recording.md`).
pub fn hash_step(h: &mut TrajectoryHasher, world: &World) {
    h.begin_step(world.steps());
    for f in world.fishes() {
        for p in f.nodes() {
            h.add_position(p.to_array());
        }
    }
    let state = world.state();
    for p in state.plants.iter().flat_map(|p| p.x.iter()) {
        h.add_position(p.to_array());
    }
    for p in state.food.particles.iter().filter(|p| p.alive) {
        h.add_position(p.pos.to_array());
    }
}

/// A world being run: each [`Run::step`] steps it, hashes the step and, every
/// `record_every` steps, captures a frame (with the events since the last one) into the
/// summary and hands it back for a recording.
#[derive(Debug)]
pub struct Run {
    /// The world run.
    pub world: World,
    hasher: TrajectoryHasher,
    summary: SummaryBuilder,
    pending: Vec<WorldEvent>,
    life: super::lineage::LifeLog,
    record_every: u64,
    fish: usize,
    seed: u64,
}

impl Run {
    /// A run of `world` (built from `scene`), capturing a frame every `record_every` steps
    /// (at least 1).
    pub fn new(scene: &Scene, world: World, record_every: u64) -> Self {
        Self::resume(scene, world, record_every, TrajectoryHasher::new())
    }

    /// A run that continues a trajectory hash (a resumed snapshot's). A world that has
    /// stepped is taken to be resumed at a recorded frame: the life its frames carried before
    /// is not carried again.
    pub fn resume(scene: &Scene, world: World, record_every: u64, hasher: TrajectoryHasher) -> Self {
        let summary = SummaryBuilder::new(&schooling(scene, &world));
        let fish = world.state().fish.len();
        let seed = world.seed();
        let life = if world.steps() > 0 {
            super::lineage::LifeLog::caught_up(&world)
        } else {
            super::lineage::LifeLog::default()
        };
        Run {
            world,
            hasher,
            summary,
            pending: Vec::new(),
            life,
            record_every: record_every.max(1),
            fish,
            seed,
        }
    }

    /// Adds a frame read back from a recording to the summary: a run resumed from a
    /// snapshot adds the recorded frames before it, so that its summary is the whole run's.
    pub fn add_recorded_frame(&mut self, frame: &Frame) {
        self.summary.add_frame(frame);
    }

    /// The state of the trajectory hash so far (what a snapshot stores).
    pub fn hash_state(&self) -> u64 {
        self.hasher.finish()
    }

    /// One step. `last` marks the run's final step, whose frame is always captured. Returns
    /// the frame when one was captured (for a recording writer).
    pub fn step(&mut self, last: bool) -> Option<Frame> {
        self.world.step();
        hash_step(&mut self.hasher, &self.world);
        self.pending.extend_from_slice(self.world.events());
        if !(self.world.steps().is_multiple_of(self.record_every) || last) {
            return None;
        }
        let mut frame = capture::frame(&self.world, &self.pending);
        frame.life = self.life.entries(&self.world);
        self.pending.clear();
        self.summary.add_frame(&super::as_recorded(&frame));
        Some(frame)
    }

    /// The summary of the steps run so far: the recorded frames' figures, with the
    /// counters only the world keeps (rock contacts, the energy bound) added to its health.
    pub fn summary(&self, interrupted: bool) -> RunSummary {
        let mut summary = self.summary.finish();
        let world = self.world.health();
        summary.health.rock_contacts = world.rock_contacts;
        summary.health.energy_bound = world.energy_bound;
        RunSummary {
            steps: self.world.steps(),
            fish: self.fish,
            seed: self.seed,
            summary,
            trajectory_hash: self.hasher.hex(),
            interrupted,
            life: super::lineage::LifeReport::of(&self.world),
        }
    }
}

/// The name in a snapshot's `format` field.
pub const SNAPSHOT_FORMAT: &str = "shoal-snapshot";
/// The snapshot layout's version: 2 since the world's state holds its fishes' bodies, motors,
/// fins and forces as arrays by slot (version 1 kept them per fish, with the fields in it).
pub const SNAPSHOT_VERSION: u32 = 2;

/// A snapshot (JSON): the resolved scene and everything that changed, plus the trajectory
/// hash so far. `shoal run --snapshot`, `shoal resume` and the Python package's
/// `World.snapshot` share it.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Snapshot {
    /// Always [`SNAPSHOT_FORMAT`].
    pub format: String,
    /// [`SNAPSHOT_VERSION`] when written by this build.
    pub version: u32,
    /// The resolved scene, TOML.
    pub scene: String,
    /// The scene's seed.
    pub seed: u64,
    /// The trajectory hash's state at the snapshot (0 where no hash was kept).
    pub hash_state: u64,
    /// The world's state.
    pub state: WorldState,
}

impl Snapshot {
    /// A snapshot of `world`, built from the scene `scene` (resolved TOML).
    pub fn of(scene: String, world: &World, hash_state: u64) -> Self {
        Snapshot {
            format: SNAPSHOT_FORMAT.into(),
            version: SNAPSHOT_VERSION,
            scene,
            seed: world.seed(),
            hash_state,
            state: world.snapshot(),
        }
    }

    /// Reads a snapshot, checking its format and version first (so that a snapshot of
    /// another version says so rather than failing on a field this version lacks). The
    /// error is a sentence for the user.
    pub fn from_json(text: &str) -> Result<Self, String> {
        let not_snapshot = |e: serde_json::Error| format!("not a Shoal snapshot: {e}");
        let value: serde_json::Value = serde_json::from_str(text).map_err(not_snapshot)?;
        let (format, version) =
            (value["format"].as_str().unwrap_or(""), value["version"].as_u64().unwrap_or(0));
        if format != SNAPSHOT_FORMAT || version != u64::from(SNAPSHOT_VERSION) {
            return Err(format!(
                "unsupported snapshot {format} v{version} (this build reads v{SNAPSHOT_VERSION})"
            ));
        }
        serde_json::from_value(value).map_err(not_snapshot)
    }

    /// The scene and the world it builds, put back in the snapshot's state.
    pub fn world(self) -> Result<(Scene, World), String> {
        let scene = scene::parse(&self.scene, "(the snapshot's scene)").map_err(|e| e.to_string())?;
        let mut world = scene::build_world(&scene);
        world.restore(self.state).map_err(|e| e.to_string())?;
        Ok((scene, world))
    }
}
