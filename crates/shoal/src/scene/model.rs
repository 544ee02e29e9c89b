//! The scene data model: serde types that describe a world declaratively (DESIGN §9,
//! issue 4).
//!
//! What the world itself holds is read straight into the world's own types, re-exported
//! here, whose serde form is the file's: [`Rock`], [`Hook`] and its [`HookAction`]s,
//! [`Seabed`], [`FoodConfig`] (the `[food]` table), [`Vortex`], [`Vent`] and [`Region`].
//! The rest (species, populations, plants, the camera) exists only in scenes.
//!
//! Units: metres, seconds, degrees Celsius, metres per second. Positions are world
//! coordinates `[x, y, z]` with the seabed at z = 0 and the surface at z = `world.size[2]`.
//! Every field's default and range is listed in `docs/scenes.md`; the ranges are enforced by
//! `scene::validate`.

use glam::DVec3;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

pub use crate::species::{Habits, Kind, LightHabit, MindConstants as Mind, TemperatureHabit};
pub use crate::world::fields::{CurrentField, LightField, TemperatureField, Vent, Vortex};
pub use crate::world::food::FoodConfig;
pub use crate::world::hook::{Hook, HookAction, DEFAULT_HOOK_SPEED};
pub use crate::world::life::LifeConfig;
pub use crate::world::obstacles::Rock;
pub use crate::world::water::{Region, Seabed};

/// A whole scene: the world, who lives in it, and how the run is stepped.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Scene {
    /// A title for viewers and recordings.
    pub name: String,
    /// Free text.
    pub description: String,
    /// Time step, seconds. Default 1/60.
    pub dt: f64,
    /// Seed of the world's random streams (placement, per-fish streams). Default 0.
    pub seed: u64,
    /// The `[world]` table: the water volume and its fields.
    pub world: WorldDef,
    /// Species defined by the scene; each inherits a built-in species.
    pub species: Vec<SpeciesDef>,
    /// The `[[population]]` tables: who lives in the world and where they start.
    pub population: Vec<Population>,
    /// The `[[rock]]` tables: static obstacles.
    pub rock: Vec<Rock>,
    /// The `[[plant]]` tables: plants anchored on the seabed.
    pub plant: Vec<Plant>,
    /// The `[food]` table; absent means no food ([`FoodConfig::none`]).
    pub food: FoodConfig,
    /// The fishing hook of Plate 1; absent means no hook.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hook: Option<Hook>,
    /// The `[life]` table: spawning, heredity, growth, starvation (`docs/life.md`); absent
    /// means no life.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub life: Option<LifeConfig>,
    /// The `[camera]` table: the scripted camera.
    pub camera: Camera,
}

impl Default for Scene {
    fn default() -> Self {
        Scene {
            name: String::new(),
            description: String::new(),
            dt: 1.0 / 60.0,
            seed: 0,
            world: WorldDef::default(),
            species: Vec::new(),
            population: Vec::new(),
            rock: Vec::new(),
            plant: Vec::new(),
            food: FoodConfig::none(),
            hook: None,
            life: None,
            camera: Camera::default(),
        }
    }
}

/// The water volume and its fields.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WorldDef {
    /// Extent `[x, y, z]`, metres: the water fills `[0, x] × [0, y] × [0, z]` above the
    /// seabed. Default `[10, 10, 6]`.
    pub size: [f64; 3],
    /// The `[world.seabed]` table; absent means flat at z = 0.
    pub seabed: Seabed,
    /// Water visibility, metres: no fish sees farther than this, whatever its size (§3).
    /// Default 8.
    pub visibility: f64,
    /// Factor on the water coefficient of the face and fin forces (1 = the calibrated water).
    /// Default 1.
    pub viscosity: f64,
    /// Each fish perceives and thinks once every this many steps, staggered across the
    /// fishes, its behavior routine steering at every step from the last choice (1–60;
    /// 1 = every step, as in the paper). Default 3.
    pub think_every: u32,
    /// The precision of the bodies' implicit stage: `single` (positions relative to each
    /// body, about twice the iterations' speed) or `double` (the stage of earlier releases,
    /// bit for bit). Default `single`.
    pub precision: Precision,
    /// The most fishes of each kind (its own species; other prey and pacifists; food
    /// particles) a fish attends to: the nearest it sees. Predators in sight are always
    /// attended to. Default 24 (`docs/minds.md`).
    pub attend: u32,
    /// The `[world.current]` table: the water's flow.
    pub current: CurrentField,
    /// The `[world.temperature]` table: the temperature field, °C.
    pub temperature: TemperatureField,
    /// The `[world.light]` table: the light field.
    pub light: LightField,
}

impl Default for WorldDef {
    fn default() -> Self {
        WorldDef {
            size: [10.0, 10.0, 6.0],
            seabed: Seabed::default(),
            visibility: 8.0,
            viscosity: 1.0,
            think_every: 3,
            precision: Precision::Single,
            attend: crate::senses::ATTEND,
            current: CurrentField::default(),
            temperature: TemperatureField::default(),
            light: LightField::default(),
        }
    }
}

impl WorldDef {
    /// The size as a vector, metres.
    pub fn extent(&self) -> DVec3 {
        DVec3::from_array(self.size)
    }

    /// Whether `p` lies in the closed box `[0, size]`.
    pub fn contains(&self, p: [f64; 3]) -> bool {
        (0..3).all(|i| p[i] >= 0.0 && p[i] <= self.size[i])
    }
}

/// The precision of the bodies' implicit stage (`IntegratorConfig::single_precision`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Precision {
    /// Single precision, positions relative to each body.
    Single,
    /// Double precision.
    Double,
}

/// Which constants the body and motor controllers start from (`docs/physics.md`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BodyPreset {
    /// The calibrated Shoal body and controllers.
    Shoal,
    /// The paper's exact constants.
    Paper,
    /// Shoal's body with flat-plate pectoral fins and the controllers calibrated for them.
    Plate,
}

impl From<BodyPreset> for crate::body::Preset {
    fn from(p: BodyPreset) -> Self {
        match p {
            BodyPreset::Shoal => crate::body::Preset::Shoal,
            BodyPreset::Paper => crate::body::Preset::Paper,
            BodyPreset::Plate => crate::body::Preset::Plate,
        }
    }
}

/// Texture of the skin (appearance only).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Pattern {
    /// One color, no markings.
    Plain,
    /// Stripes.
    Stripes,
    /// Spots.
    Spots,
    /// Bars.
    Bars,
}

/// An sRGB color, written `"#rrggbb"` (or `"#rgb"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Color(pub [u8; 3]);

impl Color {
    /// Parses `#rrggbb` or `#rgb`.
    pub fn parse(s: &str) -> Option<Color> {
        let hex = s.strip_prefix('#')?;
        if !hex.bytes().all(|b| b.is_ascii_hexdigit()) {
            return None;
        }
        let digit = |i: usize| u8::from_str_radix(&hex[i..i + 1], 16).ok();
        match hex.len() {
            6 => {
                let byte = |i: usize| u8::from_str_radix(&hex[i..i + 2], 16).ok();
                Some(Color([byte(0)?, byte(2)?, byte(4)?]))
            }
            3 => Some(Color([digit(0)? * 17, digit(1)? * 17, digit(2)? * 17])),
            _ => None,
        }
    }

    /// Components in [0, 1].
    pub fn to_unit(self) -> [f32; 3] {
        self.0.map(|c| c as f32 / 255.0)
    }
}

impl std::fmt::Display for Color {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "#{:02x}{:02x}{:02x}", self.0[0], self.0[1], self.0[2])
    }
}

impl Serialize for Color {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

impl<'de> Deserialize<'de> for Color {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        Color::parse(&s).ok_or_else(|| {
            serde::de::Error::invalid_value(serde::de::Unexpected::Str(&s), &"a hex color like \"#3a7bd5\"")
        })
    }
}

/// Skin colors.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Colors {
    /// Back and flanks.
    pub body: Color,
    /// Underside.
    pub belly: Color,
    /// Fins and tail.
    pub fin: Color,
}

/// The mouth of a species: its gape and the strength of its suction (only predators suck in
/// fishes; every species draws food in, `crate::hydro::suction`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Mouth {
    /// The gape (the mouth opening's diameter), body lengths: the suction on prey fishes
    /// falls off within about one gape and reaches two.
    pub gape: f64,
    /// Factor on the flow speed of the suction on prey fishes (0: none).
    pub suction: f64,
}

/// A species as resolved: a built-in species with the scene's overrides applied.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpeciesDef {
    /// Unique name, referenced by populations.
    pub name: String,
    /// The built-in species this one starts from.
    pub inherits: String,
    /// Predator, prey or pacifist (§6).
    pub kind: Kind,
    /// Which body and motor constants it starts from.
    pub preset: BodyPreset,
    /// Body length, metres (the unit of the fish model).
    pub body_length: f64,
    /// Skin colors.
    pub colors: Colors,
    /// Skin texture (appearance only).
    pub pattern: Pattern,
    /// Habits: light and temperature preferences, schooling (§4.1).
    pub habits: Habits,
    /// Mental-state constants and thresholds (§4.2, §5).
    pub mind: Mind,
    /// Half extents of the collision sensitivity box around the body `[forward, sideways,
    /// vertical]`, body lengths (§5: large = timid, tight = courageous).
    pub sensitivity_box: [f64; 3],
    /// The mouth: gape and suction.
    pub mouth: Mouth,
}

// `Region` is the world's ([`crate::world::water::Region`]); the whole-world box is reckoned
// here, beside the scene's `WorldDef`.
impl Region {
    /// The whole water volume of `world`.
    pub fn whole(world: &WorldDef) -> Region {
        Region { min: [0.0; 3], max: world.size }
    }
}

/// Fishes of one species placed at random in a region.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Population {
    /// A species of the scene, or a built-in one.
    pub species: String,
    /// How many fishes.
    pub count: u64,
    /// Where they start; absent = the whole water volume.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub region: Option<Region>,
    /// Fraction of males; `round(count × sex_ratio)` of them are male. Default 0.5.
    #[serde(default = "half")]
    pub sex_ratio: f64,
    /// Scale on the species' body length for these fishes. Default 1.
    #[serde(default = "one")]
    pub size: f64,
}

impl Population {
    /// The start region, the whole water volume when none is given.
    pub fn region_in(&self, world: &WorldDef) -> Region {
        self.region.unwrap_or_else(|| Region::whole(world))
    }

    /// How many of the fishes are male.
    pub fn males(&self) -> u64 {
        (self.count as f64 * self.sex_ratio).round() as u64
    }
}

fn half() -> f64 {
    0.5
}

fn one() -> f64 {
    1.0
}

/// A plant anchored on the seabed: a stem of segments with fronds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Plant {
    /// Anchor `[x, y]`, metres; the plant stands on the seabed there.
    pub position: [f64; 2],
    /// Height of the stem at rest, metres. Default 1.
    #[serde(default = "one")]
    pub height: f64,
    /// Segments of the stem. Default 8.
    #[serde(default = "default_segments")]
    pub segments: u32,
    /// Fronds (leaves) along the stem. Default 3.
    #[serde(default = "default_fronds")]
    pub fronds: u32,
    /// Factor on the stem's spring stiffness (1 = a kelp-like stem). Default 1.
    #[serde(default = "one")]
    pub stiffness: f64,
}

fn default_segments() -> u32 {
    8
}

fn default_fronds() -> u32 {
    3
}

/// The scripted camera: keyframes interpolated in time.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Camera {
    /// Keyframes in increasing time; empty = the viewer's own camera.
    pub script: Vec<CameraKey>,
}

/// A camera keyframe.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraKey {
    /// Seconds from the start.
    pub time: f64,
    /// Eye position, metres (may be outside the water).
    pub position: [f64; 3],
    /// Point looked at, metres.
    pub look_at: [f64; 3],
    /// Vertical field of view, degrees. Default 50.
    #[serde(default = "default_fov")]
    pub fov_deg: f64,
}

fn default_fov() -> f64 {
    50.0
}
