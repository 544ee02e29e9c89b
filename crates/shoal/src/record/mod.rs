//! The `.shoal` recording format: write, read, stream (DESIGN §9, "Recordings").
//!
//! A recording is a header (the resolved scene, species appearance, `dt`, seed) followed by
//! one frame per recorded step, appended while the run goes. Every record carries its own
//! length and CRC32, and the writer can flush after each frame, so a run that is killed
//! leaves a file that reads up to its last whole frame. The byte layout, the quantization of
//! fish nodes and its error bound, and the versioning policy are in `docs/recording.md`.
//!
//! The format is defined over the plain data types of this module ([`Header`], [`Frame`] and
//! what they hold), not over the world's internals: the world fills a [`Frame`] each step and
//! hands it to a [`RecordingWriter`]; the viewer, exporters and `shoal info`/`shoal metrics`
//! read [`Frame`]s back through a [`RecordingReader`]. [`summary`] computes the run summary's
//! `events`, `school` and `health` figures from frames, and [`TrajectoryHasher`] is the
//! determinism fingerprint (`trajectory_hash`).

pub mod capture;
mod codec;
mod error;
mod hash;
mod info;
pub mod lineage;
mod metrics;
mod reader;
pub mod run;
mod writer;

use serde::{Deserialize, Serialize};

pub use codec::{POSITION_BITS, STEP_EXPONENT_MAX, STEP_EXPONENT_MIN};
pub use error::RecordError;
pub use hash::{trajectory_hash, TrajectoryHasher};
pub use info::{Info, SpeciesCount};
pub use metrics::{
    school_sample, summary, world_school, CourtshipCounts, EventCounts, Health, Point, SchoolSample,
    SchoolStats, SchoolingSpecies, Summary, SummaryBuilder,
};
pub use reader::{read_all, FrameEntry, FrameIndex, Frames, ReadSummary, Recording, RecordingReader};
pub use run::RunSummary;
pub use writer::RecordingWriter;

/// The first eight bytes of every `.shoal` file. The leading non-ASCII byte and the CR LF
/// pair catch files mangled by 7-bit or text-mode transfers, as in PNG's signature.
pub const MAGIC: [u8; 8] = *b"\x89SHOAL\r\n";

/// The format version this build writes: 2 since frames carry a life section
/// (`docs/recording.md`). It reads [`READ_VERSIONS`].
pub const FORMAT_VERSION: u16 = 2;

/// The format versions this build reads: 1 (frames without a life section) and 2.
pub const READ_VERSIONS: [u16; 2] = [1, 2];

/// Nodes in one fish body (paper §2.1; the same as `body::topology::NODES`, restated here so
/// the format does not depend on the body module).
pub const FISH_NODES: usize = 23;

/// Codes of [`Event::CourtshipStage`]'s `stage`: the four stages of the paper's courtship
/// (§6.3), in order. Fixed by the format so that [`summary`] can count them; any other code
/// (such as [`courtship::NONE`] when a courtship is abandoned) is recorded but not counted.
pub mod courtship {
    use crate::mind::courtship::Stage;
    /// Courtship ended or abandoned.
    pub const NONE: u8 = Stage::None as u8;
    /// The male loops around the female.
    pub const LOOPING: u8 = Stage::Looping as u8;
    /// The pair circle each other.
    pub const CIRCLING: u8 = Stage::Circling as u8;
    /// The spawning ascent.
    pub const ASCENDING: u8 = Stage::Ascending as u8;
    /// Nuzzling until the touches are made.
    pub const NUZZLING: u8 = Stage::Nuzzling as u8;
}

/// What never changes during a run: written once at the start of the file.
///
/// Stored as JSON inside the binary prelude (see `docs/recording.md`), so fields can be added
/// with `#[serde(default)]` without a format version bump.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// The file's format version. Set by the reader from the file's prelude; the writer
    /// ignores it and always writes [`FORMAT_VERSION`].
    #[serde(skip)]
    pub format_version: u16,
    /// The resolved scene (every default filled in), as written by the scene module. Opaque
    /// to the format.
    pub scene: String,
    /// The scene text's syntax: `"toml"` or `"json"`.
    #[serde(default)]
    pub scene_format: String,
    /// What produced the recording, e.g. `"shoal 0.1.0"`.
    #[serde(default)]
    pub software: String,
    /// Appearance of each species; [`FishFrame::species`] indexes this list.
    pub species: Vec<SpeciesAppearance>,
    /// Simulated time per world step, seconds.
    pub dt: f64,
    /// The run's seed.
    pub seed: u64,
    /// Number of fishes at the start of the run (a hint for preallocation; frames may hold
    /// more or fewer).
    pub fish_count: u32,
    /// Whether the scene has plants.
    pub has_plants: bool,
    /// Whether the scene has food.
    pub has_food: bool,
    /// Whether the scene has a fishing hook.
    pub has_hook: bool,
    /// Names of the `u8` codes of [`FishFrame`], so a recording describes itself.
    #[serde(default)]
    pub codes: CodeNames,
}

impl Default for Header {
    fn default() -> Self {
        Self {
            format_version: FORMAT_VERSION,
            scene: String::new(),
            scene_format: "toml".into(),
            software: format!("shoal {}", env!("CARGO_PKG_VERSION")),
            species: Vec::new(),
            dt: 1.0 / 60.0,
            seed: 0,
            fish_count: 0,
            has_plants: false,
            has_food: false,
            has_hook: false,
            codes: CodeNames::default(),
        }
    }
}

/// How one species looks: what a viewer or exporter needs to draw its fishes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpeciesAppearance {
    /// The species' name, as in the scene file.
    pub name: String,
    /// `"predator"`, `"prey"` or `"pacifist"` (opaque to the format).
    pub kind: String,
    /// Body length, metres.
    pub body_length: f64,
    /// Colors, sRGB: body, belly, fins (as the world's recordings write them).
    pub colors: Vec<[u8; 3]>,
    /// Pattern name, as in the scene file.
    pub pattern: String,
}

/// Names of the per-fish `u8` codes: entry `i` of each list names code `i`. Empty lists mean
/// the writer did not name them.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct CodeNames {
    /// Names of [`FishFrame::intention`]'s codes.
    #[serde(default)]
    pub intentions: Vec<String>,
    /// Names of [`FishFrame::behavior`]'s codes.
    #[serde(default)]
    pub behaviors: Vec<String>,
    /// Names of [`FishFrame::motor`]'s codes.
    #[serde(default)]
    pub motors: Vec<String>,
}

/// One recorded step.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Frame {
    /// World step index (0 before the first step).
    pub step: u64,
    /// Simulated time, seconds.
    pub time: f64,
    /// The live fishes, in slot order.
    pub fishes: Vec<FishFrame>,
    /// The plant blades (each an anchored chain), in the world's order.
    pub plants: Vec<PlantFrame>,
    /// The live food particles (the bait is in `hook`).
    pub food: Vec<FoodFrame>,
    /// The fishing line and hook, if the scene has one.
    pub hook: Option<HookFrame>,
    /// What happened since the previous recorded frame (all of it, when frames are recorded
    /// less often than every step), in the order it happened.
    pub events: Vec<Event>,
    /// What changed in the life of the world since the previous recorded frame, in a world
    /// with life (`docs/life.md`): births, deaths, censuses, counts. Empty otherwise, and in
    /// recordings of the format's first version.
    pub life: Vec<lineage::LifeEntry>,
}

/// One fish in one frame.
#[derive(Debug, Clone, PartialEq)]
pub struct FishFrame {
    /// The fish's slot index.
    pub id: u32,
    /// The slot's generation: it changes when an eaten fish's slot is reused.
    pub generation: u32,
    /// Index into [`Header::species`].
    pub species: u16,
    /// World positions of the 23 body nodes, metres (node 0 the snout). Stored quantized:
    /// see `docs/recording.md` for the bound.
    pub nodes: [[f32; 3]; FISH_NODES],
    /// Intention code (named by [`CodeNames::intentions`]).
    pub intention: u8,
    /// Behavior-routine code (named by [`CodeNames::behaviors`]).
    pub behavior: u8,
    /// Motor-controller code (named by [`CodeNames::motors`]).
    pub motor: u8,
    /// Hunger H in [0, 1] (§4.2), stored to 1/255; 0 unless the world is autonomous.
    pub hunger: f32,
    /// Libido L in [0, 1] (§4.2), stored to 1/255; 0 unless the world is autonomous.
    pub libido: f32,
    /// Fear F in [0, 1] (§4.2), stored to 1/255; 0 unless the world is autonomous.
    pub fear: f32,
}

/// One plant: an anchored chain of nodes.
#[derive(Debug, Clone, PartialEq)]
pub struct PlantFrame {
    /// The blade's index in the world.
    pub id: u32,
    /// Node world positions, metres, anchor first. Quantized as fish nodes are.
    pub nodes: Vec<[f32; 3]>,
}

/// One food particle.
#[derive(Debug, Clone, PartialEq)]
pub struct FoodFrame {
    /// The particle's slot index.
    pub id: u32,
    /// World position, metres (stored exactly).
    pub pos: [f32; 3],
}

/// The fishing line and hook (Plate 1).
#[derive(Debug, Clone, PartialEq)]
pub struct HookFrame {
    /// Where the line leaves the surface, metres.
    pub line_top: [f32; 3],
    /// The hook (and its bait), metres.
    pub hook: [f32; 3],
    /// The fish on the hook, by id.
    pub hooked_fish: Option<u32>,
}

/// Something that happened during a step. Fishes and food are named by id; intentions and
/// courtship stages by their `u8` codes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[non_exhaustive]
pub enum Event {
    /// A fish swallowed a food particle.
    FoodEaten {
        /// The fish's id.
        fish: u32,
        /// The particle's id.
        food: u32,
    },
    /// A predator swallowed a prey (§6.1).
    PreyEaten {
        /// The predator's id.
        predator: u32,
        /// The prey's id (removed from later frames).
        prey: u32,
    },
    /// A fish sucked in the bait and is on the hook.
    Hooked {
        /// The fish's id.
        fish: u32,
    },
    /// A fish's intention changed.
    IntentionChanged {
        /// The fish's id.
        fish: u32,
        /// The intention code before (named by [`CodeNames::intentions`]).
        from: u8,
        /// The intention code after.
        to: u8,
    },
    /// A fish entered a courtship stage (codes in [`courtship`]).
    CourtshipStage {
        /// The fish's id.
        fish: u32,
        /// The stage's code.
        stage: u8,
    },
    /// A male and a female mated (the end of §6.3's courtship).
    Mated {
        /// The male's id.
        male: u32,
        /// The female's id.
        female: u32,
    },
    /// A body went non-finite and was reset (counted in `health.nonfinite_resets`).
    NonfiniteReset {
        /// The fish's id.
        fish: u32,
    },
    /// A fish was found inside an obstacle (`health.obstacle_penetrations`).
    ObstaclePenetration {
        /// The fish's id.
        fish: u32,
    },
    /// Two fishes' bodies overlapped (`health.fish_interpenetrations`).
    FishInterpenetration {
        /// One fish's id.
        a: u32,
        /// The other fish's id.
        b: u32,
    },
}

impl Event {
    /// The event's name in snake case, as scripts and the Python package name it
    /// (`prey_eaten`, `intention_changed`, …).
    pub fn kind(&self) -> &'static str {
        match self {
            Event::FoodEaten { .. } => "food_eaten",
            Event::PreyEaten { .. } => "prey_eaten",
            Event::Hooked { .. } => "hooked",
            Event::IntentionChanged { .. } => "intention_changed",
            Event::CourtshipStage { .. } => "courtship_stage",
            Event::Mated { .. } => "mated",
            Event::NonfiniteReset { .. } => "nonfinite_reset",
            Event::ObstaclePenetration { .. } => "obstacle_penetration",
            Event::FishInterpenetration { .. } => "fish_interpenetration",
        }
    }

    /// The fish the event is about (the predator, the male, the first of two) and the other
    /// party where there is one: a fish id, or a food particle's id for `food_eaten`.
    pub fn parties(&self) -> (u32, Option<u32>) {
        match *self {
            Event::FoodEaten { fish, food } => (fish, Some(food)),
            Event::PreyEaten { predator, prey } => (predator, Some(prey)),
            Event::Mated { male, female } => (male, Some(female)),
            Event::FishInterpenetration { a, b } => (a, Some(b)),
            Event::Hooked { fish }
            | Event::IntentionChanged { fish, .. }
            | Event::CourtshipStage { fish, .. }
            | Event::NonfiniteReset { fish }
            | Event::ObstaclePenetration { fish } => (fish, None),
        }
    }
}

/// `frame` as a recording holds it: encoded and decoded again, so its fish and plant nodes
/// carry the format's quantization. A run computes its summary from these, so that
/// `shoal metrics` on the recording gives exactly the same figures.
pub fn as_recorded(frame: &Frame) -> Frame {
    let mut bytes = Vec::new();
    codec::encode_frame(frame, &mut bytes);
    codec::decode_frame(&bytes).unwrap_or_else(|_| frame.clone())
}

/// The encoded payload of one frame, exactly as a recording stores it (without the record's
/// length and checksums). The viewer's wire protocol sends these, so the recording format
/// is the protocol's one source of truth.
pub fn encode_frame_payload(frame: &Frame) -> Vec<u8> {
    let mut bytes = Vec::new();
    codec::encode_frame(frame, &mut bytes);
    bytes
}

/// Decodes a payload made by [`encode_frame_payload`]; `None` if it is malformed.
pub fn decode_frame_payload(bytes: &[u8]) -> Option<Frame> {
    codec::decode_frame(bytes).ok()
}
