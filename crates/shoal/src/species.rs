//! Species: what the fishes of one kind share — the body model (§2.1), the calibrated motor
//! controllers (§2.3), appearance and senses (§3), and the mind's kind, habits and constants
//! (§4, §5). These are the core types; the scene format (`crate::scene`) deserializes into
//! them and builds them, never the other way round.

use serde::{Deserialize, Serialize};

use crate::body::{BodyModel, BodyParams, IntegratorConfig, Preset};
use crate::motor::{self, MotorParams};

/// Predators hunt, prey school and flee, pacifists court (§6).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum Kind {
    /// Hunts and sucks in prey (§6.1); no fear, no schooling, no mating, no leaving.
    Predator,
    /// Schools and escapes predators (§6.2).
    Prey,
    /// Courts and mates instead of schooling or escaping (§6.3).
    Pacifist,
}

/// A light preference habit (§4.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum LightHabit {
    /// Content where the ambient light is at least [`SpeciesMind::dark_below`].
    Bright,
    /// Content where the ambient light is below [`SpeciesMind::dark_below`].
    Dark,
    /// No preference (`none` in scene files).
    #[serde(rename = "none")]
    Indifferent,
}

/// A temperature preference habit (§4.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum TemperatureHabit {
    /// Content where the water is at least [`SpeciesMind::cold_below`].
    Warm,
    /// Content where the water is below [`SpeciesMind::cold_below`].
    Cold,
    /// No preference (`none` in scene files).
    #[serde(rename = "none")]
    Indifferent,
}

/// Habits (§4.1): the innate character the intention generator reads.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Habits {
    /// Light preference, read by the wander/leave intentions.
    pub likes_light: LightHabit,
    /// Temperature preference, read by the wander/leave intentions.
    pub likes_temperature: TemperatureHabit,
    /// Whether the fish schools (prey only, §6).
    pub schools: bool,
}

/// Mental-state constants and intention thresholds (§4.2, §5).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MindConstants {
    /// Digestion rate p₀ of R(x) = 1 − p₀x, per paper step of 0.055 s (paper: 0.00067).
    pub p0: f64,
    /// Libido rate p₁ of s(x) = p₁x, per paper step of 0.055 s (paper: 0.0025).
    pub p1: f64,
    /// Fear distance constant D₀ of Fⁱ = min(D₀/dⁱ, 1), paper units (paper: 100).
    pub d0: f64,
    /// Appetite α: bigger fishes have a bigger one.
    pub alpha: f64,
    /// Fear threshold f₀ for evasive action, 0.1 ≤ f₀ ≤ 0.5.
    pub f0: f64,
    /// Fear threshold f₁ > f₀ above which a schooling fish escapes instead of schooling.
    pub f1: f64,
    /// Hunger/libido threshold r for eat or mate, 0 < r < 0.5.
    pub r: f64,
    /// Persistence: switch to a new target only if it is this much closer, body lengths
    /// (near 0 = fickle, large = devoted).
    pub persistence: f64,
}

impl Default for MindConstants {
    /// The paper's nominal constants (§4.2) with the built-in pacifist's appetite, thresholds
    /// and persistence.
    fn default() -> Self {
        MindConstants {
            p0: 0.00067,
            p1: 0.0025,
            d0: 100.0,
            alpha: 4.0,
            f0: 0.3,
            f1: 0.6,
            r: 0.3,
            persistence: 1.0,
        }
    }
}

impl Default for Habits {
    /// No light or temperature preference, no schooling.
    fn default() -> Self {
        Habits {
            likes_light: LightHabit::Indifferent,
            likes_temperature: TemperatureHabit::Indifferent,
            schools: false,
        }
    }
}

/// Species-level mind: kind, habits, constants and the collision sensitivity box.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpeciesMind {
    /// Predator, prey or pacifist (§6).
    pub kind: Kind,
    /// The species' habits (§4.1), copied into each fish's own.
    pub habits: Habits,
    /// Mental-state constants and thresholds (§4.2, §5).
    pub constants: MindConstants,
    /// Half extents of the collision sensitivity box `[forward, sideways, vertical]`, body
    /// lengths, about the centre of mass.
    pub sensitivity_box: [f64; 3],
    /// Ambient light below which the water counts as dark, in [0, 1].
    pub dark_below: f64,
    /// Temperature below which the water counts as cold, °C.
    pub cold_below: f64,
}

impl Default for SpeciesMind {
    /// A pacifist with the paper's constants ([`MindConstants::default`]), no habits, and the
    /// built-in pacifist's sensitivity box: what a species built in code gets.
    fn default() -> Self {
        SpeciesMind {
            kind: Kind::Pacifist,
            habits: Habits::default(),
            constants: MindConstants::default(),
            sensitivity_box: [1.0, 0.5, 0.4],
            dark_below: 0.5,
            cold_below: 20.0,
        }
    }
}

/// How a species looks and senses (paper §3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct SpeciesTraits {
    /// Body colour, sRGB (what other fishes see).
    pub color: [u8; 3],
    /// Belly colour, sRGB (appearance only).
    #[serde(default = "default_belly")]
    pub belly_color: [u8; 3],
    /// Fin and tail colour, sRGB (appearance only).
    #[serde(default = "default_fin")]
    pub fin_color: [u8; 3],
    /// The skin's pattern, as the scene names it (`plain`, `stripes`, `spots`, `bars`).
    #[serde(default = "default_pattern")]
    pub pattern: String,
    /// Vision radius in body lengths, capped by the water's visibility.
    pub vision_radius_bl: f64,
    /// Smell radius for food in body lengths (larger than the vision radius).
    pub smell_radius_bl: f64,
    /// Reach of an open mouth's suction in body lengths.
    pub suction_radius_bl: f64,
    /// Speed at which suction draws water in at the mouth, body lengths per second (food is
    /// drawn in at it, and prey fish by a predator). The default 3 BL/s gives the built-in
    /// 0.5 m predator 1.5 m/s at its mouth, within the peak speeds measured at suction-feeding
    /// bluegill's mouths, about 0.6–2.3 m/s (Day et al. 2005, their speeds half a gape out
    /// times 3.6).
    pub suction_speed_bl: f64,
    /// Distance from the mouth within which a particle is swallowed, body lengths.
    pub eat_radius_bl: f64,
    /// The mouth's gape (the diameter of its opening), body lengths: it sets the reach of an
    /// open predator mouth's suction on prey fish ([`crate::hydro::suction`]: the flow falls
    /// off within about one gape, and reaches two). Default 0.12 (a choice: a piscivore's wide
    /// mouth, a little under an eighth of its length; the same as the eat radius).
    #[serde(default = "default_gape")]
    pub gape_bl: f64,
    /// Factor on the flow speed of an open predator mouth's suction on prey fish (1: the
    /// species' `suction_speed_bl`; 0: no suction, the prey is taken only where the mouth
    /// reaches it).
    #[serde(default = "default_suction_scale")]
    pub suction_scale: f64,
}

fn default_belly() -> [u8; 3] {
    [246, 231, 193]
}

fn default_fin() -> [u8; 3] {
    [217, 118, 43]
}

fn default_pattern() -> String {
    "plain".into()
}

fn default_gape() -> f64 {
    0.12
}

fn default_suction_scale() -> f64 {
    1.0
}

impl Default for SpeciesTraits {
    fn default() -> Self {
        Self {
            color: [230, 140, 40],
            belly_color: default_belly(),
            fin_color: default_fin(),
            pattern: default_pattern(),
            vision_radius_bl: 12.0,
            smell_radius_bl: 25.0,
            suction_radius_bl: 0.6,
            suction_speed_bl: 3.0,
            eat_radius_bl: 0.12,
            gape_bl: default_gape(),
            suction_scale: default_suction_scale(),
        }
    }
}

/// A species: the shared body model, calibrated motor controllers, traits (appearance,
/// senses, mouth) and mind. Every fish of a species shares it; a world keeps its species in
/// its [`crate::world::WorldModel`].
#[derive(Debug, Clone)]
pub struct Species {
    /// The species' name, as in the scene (or the preset's name for one built in code).
    pub name: String,
    /// The spring-mass body at this species' length (§2.1).
    pub body: BodyModel,
    /// The calibrated motor controllers (§2.3).
    pub motor: MotorParams,
    /// How it looks and senses.
    pub traits: SpeciesTraits,
    /// Its kind, habits, mental-state constants and sensitivity box (§4, §5).
    pub mind: SpeciesMind,
    /// For a *form* of another species (the same species at another body length, which a
    /// world with life makes for larvae and for adults of other sizes: `crate::world::life`),
    /// the index of that species; fishes see a form's fishes as of that species (they school
    /// and court together). `None` for a species in its own right.
    pub form_of: Option<usize>,
}

impl Species {
    /// A species from a preset's body and motor calibration.
    pub fn from_preset(name: &str, preset: Preset, length: f64, integrator: IntegratorConfig) -> Self {
        let body = BodyModel::new(BodyParams::preset(preset), length, integrator);
        Self {
            name: name.to_string(),
            body,
            motor: motor::motor_params(preset),
            traits: SpeciesTraits::default(),
            mind: SpeciesMind::default(),
            form_of: None,
        }
    }

    /// The default species: a Shoal-preset fish one metre long at the default step, with
    /// the pacifist mind of [`SpeciesMind::default`].
    pub fn default_species() -> Self {
        Self::preset_species(Preset::Shoal)
    }

    /// A fish one body length long with the preset's body, motor calibration and integrator.
    pub fn preset_species(preset: Preset) -> Self {
        Self::from_preset(
            &format!("{preset:?}").to_lowercase(),
            preset,
            1.0,
            IntegratorConfig::for_preset(preset),
        )
    }

    /// The same species at another body length, metres.
    pub fn with_length(&self, length: f64) -> Self {
        Self { body: BodyModel::new(self.body.params.clone(), length, self.body.integrator), ..self.clone() }
    }

    /// The species index fishes see a fish of species `own` (this one) as: the species it is
    /// a form of, or `own`.
    pub fn kin(&self, own: usize) -> usize {
        self.form_of.unwrap_or(own)
    }

    /// How far a fish of this species sees in water of `visibility` metres, metres: its vision
    /// radius in body lengths, capped by the water (§3).
    pub fn sight(&self, visibility: f64) -> f64 {
        (self.traits.vision_radius_bl * self.body.length).min(visibility)
    }
}

/// The longest body length among `species`, metres (0 for none).
pub fn max_body_length(species: &[Species]) -> f64 {
    species.iter().map(|s| s.body.length).fold(0.0, f64::max)
}
