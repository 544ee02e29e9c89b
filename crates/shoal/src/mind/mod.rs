//! The mind (paper §4, §5; DESIGN §6): habits, the mental state H, L, F, the intention
//! generator of Fig. 5 with its single-item memory and persistence, and the focuser.
//!
//! Everything here is a pure function of a fish's senses ([`SensesView`]), its body frame and a small
//! [`MindState`]; the world's mind stage calls [`think`] once per fish per step.
//!
//! **Units of the paper's constants.** The paper states its formulas per simulation step and
//! its distances in unnamed units. Shoal reads them as follows (the constants themselves are
//! kept exactly as the paper gives them, in [`crate::species::MindConstants`]):
//!
//! - **Time**: Δt_H and Δt_L are counted in *paper steps* of [`PAPER_STEP_S`] = 0.055 s,
//!   the paper's own time step and the only time scale it states, whatever Shoal's `dt`. So
//!   p₀ = 0.00067 per paper step is 0.0122 per second: a fish that ate its fill (nₑ = α) is
//!   hungry again (H > r = 0.3) after 25 s and fully hungry after 82 s; p₁ = 0.0025 is
//!   0.045 per second, libido saturating 22 s after mating for a sated fish. Counting Shoal
//!   steps instead (1/60 s) would make every fish 3.3 times as ravenous, and would change its
//!   appetite with the time step.
//! - **Distance**: D₀ = 100 is read in centimetres ([`PAPER_LENGTH_M`] = 0.01 m), so D₀ is
//!   one metre: a predator within 1 m makes fear saturate (Fⁱ = 1, 2 body lengths of the
//!   0.5 m built-in predator, 5 of the 0.2 m prey); the built-in prey's f₁ = 0.5 is crossed at
//!   2 m and its f₀ = 0.2 at 5 m, beyond its 2.4 m sight, so any predator it sees makes it
//!   take evasive action, schooling while the predator is over 2 m away and escaping when it
//!   closes in (a school scatters). Read in metres, D₀ would saturate fear across the whole
//!   tank; in millimetres, fear would reach f₀ only at half a metre, too late to flee.
//!
//! **Hunger's nₑ.** The paper's nₑ(t) is "the amount of food consumed"; Shoal keeps it as the
//! food still in the stomach at the last meal: each particle (or prey) eaten sets
//! nₑ ← nₑ·R(Δt_H) + 1 and Δt_H ← 0, so H = 1 − nₑR(Δt_H)/α with R clamped to [0, 1]. A fish
//! starts with an empty stomach (nₑ = 0, H = 1), as the paper's nₑ(0) = 0.

pub mod courtship;
pub mod focus;
mod stage;

use glam::DVec3;
use serde::{Deserialize, Serialize};

use crate::body::BodyFrame;
use crate::senses::{PerceptKind, SensesView};
pub use crate::species::SpeciesMind;
use crate::species::{Habits, Kind, LightHabit, MindConstants as Constants, Species, TemperatureHabit};
use crate::world::water::Tank;
use courtship::CourtshipBox;
pub use focus::{Constraints, Focus};
pub use stage::{think_stage, IntentionChange};

/// The paper's time step, seconds: Δt_H and Δt_L are counted in these.
pub const PAPER_STEP_S: f64 = 0.055;
/// The paper's unit of length, metres (read as centimetres).
pub const PAPER_LENGTH_M: f64 = 0.01;
/// Predator target cost weight β₁ of §6.1: C_k = d_k(1 + β₁S_k + β₂E_k/π), on S_k (1 when
/// prey k is in a school, else 0).
pub const BETA1: f64 = 0.5;
/// Predator target cost weight β₂ of §6.1, on the prey's angle E_k off the heading (radians,
/// so E_k/π is in [0, 1]).
pub const BETA2: f64 = 0.2;
/// Seconds an *escape* goes on after the predator was last seen, from where it was: a prey
/// fleeing straight away puts its predator in the 60° blind cone behind it, and without this
/// it would stop fleeing as soon as it began (a choice: the paper does not say).
pub const ESCAPE_MEMORY_S: f64 = 3.0;
/// What one prey swallowed adds to a predator's stomach nₑ (§6.1; the paper counts food in
/// unnamed units): half the built-in predator's appetite α = 3, so that two prey caught in
/// quick succession, or three within a minute or so, satiate it (H < r = 0.2). A prey counted
/// as one particle's worth would, at the rate the built-in predator catches them (one in 20 to
/// 40 s), be digested (p₀: 1.2% a second) about as fast as it is caught, and no predator would
/// ever be satiated.
pub const PREY_MEAL: f64 = 1.5;
/// Seconds an avoidance of a rock or wall goes on after the obstacle left the collision
/// sensitivity box: the turn away leaves the box at once, and a schooling or chasing fish
/// would otherwise steer straight back at the rock before it has passed it (a choice: the
/// paper does not say).
pub const AVOID_MEMORY_S: f64 = 1.5;
/// Body lengths from the eyes within which a rock makes a schooling fish keep the loose
/// formation ([`MindState::close_formation`]; a choice: a rock about to be met).
pub const CLOSE_FORMATION_CLEAR_BL: f64 = 4.0;
/// Seconds a leaving fish keeps heading for the place it last liked before it gives up and
/// roams (a choice).
pub const COMFORT_MEMORY_S: f64 = 20.0;

crate::code_enum! {
    /// The set of intentions (Fig. 5), with their recording codes.
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
    #[non_exhaustive]
    pub enum Intention {
        /// No intention yet (a mind that has not run).
        #[default]
        None = 0 => "none",
        /// Avoid a rock, wall or fish in the sensitivity box.
        Avoid = 1 => "avoid",
        /// Flee a predator.
        Escape = 2 => "escape",
        /// School with its own kind.
        School = 3 => "school",
        /// Eat food (or, for a predator, prey).
        Eat = 4 => "eat",
        /// Court and mate (§6.3).
        Mate = 5 => "mate",
        /// Leave for light and temperature to its liking.
        Leave = 6 => "leave",
        /// Wander.
        Wander = 7 => "wander",
    }
}

/// Names of the intention codes, in code order (for recordings).
pub const INTENTION_CODES: [&str; 8] = Intention::NAMES;

/// What an intention is aimed at: a food particle (or the bait) or a fish, by handle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[non_exhaustive]
pub enum Target {
    /// A food particle (the bait among them).
    Food {
        /// Slot of the particle in the world's food.
        index: u32,
        /// Generation of that slot, so a respawned particle is not the same target.
        generation: u32,
    },
    /// A fish (prey or mate).
    Fish {
        /// Slot of the fish.
        index: u32,
        /// Generation of that slot, so a later fish in it is not the same target.
        generation: u32,
    },
}

/// The single-item short-term memory (§5): an interrupted eat or mate intention and its
/// target.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Memory {
    /// The interrupted intention: [`Intention::Eat`] or [`Intention::Mate`].
    pub intention: Intention,
    /// What it was aimed at, resumed with it.
    pub target: Target,
}

/// One fish's habits (§4.1) and its own tunings of the mind, copied from its species when it
/// is added and free to differ per fish (live edits in the viewer). (Sex is `Fish::male` and
/// size the species' body length.) Serialized flat: the [`Habits`] fields beside the rest.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FishHabits {
    /// Light and temperature preferences, schooling: the species' [`Habits`] at first.
    #[serde(flatten)]
    pub innate: Habits,
    /// Switch to a new target only if it is this much closer, body lengths (§5: near 0 =
    /// fickle, large = devoted).
    pub persistence: f64,
    /// Half extents of the collision sensitivity box, body lengths.
    pub sensitivity_box: [f64; 3],
    /// This fish's digestion rate p₀, per paper step (the species' by default; larger is
    /// more ravenous: hungry again sooner after a meal).
    #[serde(default = "default_p0")]
    pub p0: f64,
    /// This fish's own f₀, f₁, r and p₁ where its genome gives them (`crate::genome`); none
    /// (the species' constants) for a fish without one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub thresholds: Option<Thresholds>,
}

/// A fish's own fear, urge and libido constants (§4.2, §5), from its genome.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Thresholds {
    /// Fear threshold f₀ for evasive action.
    pub f0: f64,
    /// Fear threshold f₁ above which a schooling fish escapes instead of schooling.
    pub f1: f64,
    /// Hunger/libido threshold r for eat or mate.
    pub r: f64,
    /// Libido rate p₁, per paper step.
    pub p1: f64,
}

/// The paper's p₀ (§4.2), for snapshots written before habits carried their own.
fn default_p0() -> f64 {
    0.00067
}

impl FishHabits {
    /// The habits a fish of a species with mind `sm` starts with.
    pub fn of(sm: &SpeciesMind) -> Self {
        Self {
            innate: sm.habits,
            persistence: sm.constants.persistence,
            sensitivity_box: sm.sensitivity_box,
            p0: sm.constants.p0,
            thresholds: None,
        }
    }

    /// The habits a fish with `genome` starts with.
    pub fn of_genome(g: &crate::genome::Genome) -> Self {
        Self {
            innate: g.habits(),
            persistence: g.persistence,
            sensitivity_box: g.sensitivity_box,
            p0: g.p0,
            thresholds: Some(Thresholds { f0: g.f0, f1: g.f1, r: g.r, p1: g.p1 }),
        }
    }

    /// The species' constants `c` with this fish's own digestion rate and, where it has
    /// them, its own thresholds and libido rate.
    pub fn constants(&self, c: &Constants) -> Constants {
        let c = Constants { p0: self.p0, ..*c };
        match self.thresholds {
            Some(t) => Constants { f0: t.f0, f1: t.f1, r: t.r, p1: t.p1, ..c },
            None => c,
        }
    }
}

/// One fish's mind between steps. Written by the mind stage (mental state, intention, focus)
/// and the behavior stage (its clocks and random stream).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MindState {
    /// Whether this fish's mind drives it (in an autonomous world); when false the mind and
    /// behavior stages leave the fish to whoever sets its motor commands.
    #[serde(default = "yes")]
    pub enabled: bool,
    /// This fish's habits and tunings (§4.1), copied from its species when it was added.
    pub habits: FishHabits,
    /// nₑ: food in the stomach at the last meal, particles (or prey).
    pub stomach: f64,
    /// Δt_H: seconds since the last meal.
    pub since_meal: f64,
    /// Δt_L: seconds since the last mating.
    pub since_mating: f64,
    /// H, hunger in [0, 1] (§4.2), written by the mind stage.
    pub hunger: f64,
    /// L, libido in [0, 1] (§4.2), written by the mind stage; 0 for kinds that do not mate.
    pub libido: f64,
    /// F, fear in [0, 1] (§4.2), written by the mind stage; 0 for predators.
    pub fear: f64,
    /// The intention chosen this step (Fig. 5).
    pub intention: Intention,
    /// Target of the current eat or mate intention.
    pub target: Option<Target>,
    /// The single-item memory (§5): an interrupted eat or mate intention to resume.
    pub memory: Option<Memory>,
    /// The predator last fled from and the seconds the escape still goes on without sight of
    /// it ([`ESCAPE_MEMORY_S`]).
    #[serde(default)]
    pub threat: Option<(DVec3, f64)>,
    /// The rock or wall point last avoided and the seconds the avoidance still goes on after
    /// it left the sensitivity box ([`AVOID_MEMORY_S`]).
    #[serde(default)]
    pub clearing: Option<(DVec3, f64)>,
    /// Where the fish last found the light and temperature to its liking (§4.1 habits);
    /// leaving heads back there.
    #[serde(default)]
    pub comfort: Option<DVec3>,
    /// Seconds since the fish was last content with the light and temperature.
    #[serde(default)]
    pub discomfort: f64,
    /// What the focuser passed to the behavior routines this step.
    pub focus: Focus,
    /// Behavior routine code of this step (see [`crate::behavior::BEHAVIOR_CODES`]).
    pub behavior: u8,
    /// Seconds until the wandering routine picks a new random turn.
    pub wander_timer: f64,
    /// The fish's own random stream (splitmix64 state), so behavior is deterministic and
    /// independent of the thread count.
    pub rng: u64,
    /// The courtship of §6.3 (stage, partner, loops, touches, the partner's signal).
    #[serde(default)]
    pub courtship: CourtshipBox,
    /// A larva (`crate::world::life`): its mind is the simplified one of a young fish, which
    /// eats, flees and avoids but neither schools, courts nor leaves.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub larva: bool,
    /// Whether a schooling fish keeps the close formation this step (§6.2's "more compact
    /// schools"): in formation, no predator in sight (F = 0) and no rock within
    /// [`CLOSE_FORMATION_CLEAR_BL`]. Its box towards fishes is then
    /// [`focus::CLOSE_FORMATION_BOX_SCALE`] of the full box, its pull to the school's centre
    /// [`crate::behavior::CLOSE_SCHOOL_COHESION`] and its turn from a neighbour
    /// [`crate::behavior::CLOSE_SCHOOL_AVOID_FISH_DEG`]; otherwise the loose formation's. A
    /// tight school flows round a rock without parting, and the parting is what lets a school
    /// pass a rock (§6.2) and scatter before a predator, so the loose one is kept there.
    #[serde(default)]
    pub close_formation: bool,
    /// The school's course as it was when a rock came in sight, which a calm schooling fish
    /// keeps to (turned round the rock) until the rock is behind it ([`focus::past_rocks`]).
    #[serde(default)]
    pub course: Option<DVec3>,
    /// A hungry predator that sees no prey: it wanders as a search, fast and straight
    /// ([`crate::behavior::SEARCH_SPEED`]), not as the content fish's slow meander. Set with a
    /// wander intention, read only with it.
    #[serde(default)]
    pub searching: bool,
}

impl MindState {
    /// A fresh mind: an empty stomach (H = 1), no intention, a random stream from `seed`.
    pub fn new(habits: FishHabits, seed: u64) -> Self {
        Self {
            enabled: true,
            habits,
            stomach: 0.0,
            since_meal: 0.0,
            since_mating: 0.0,
            hunger: 1.0,
            libido: 0.0,
            fear: 0.0,
            intention: Intention::None,
            target: None,
            memory: None,
            threat: None,
            clearing: None,
            comfort: None,
            discomfort: 0.0,
            focus: Focus::None,
            behavior: 0,
            wander_timer: 0.0,
            rng: seed ^ 0x9e37_79b9_7f4a_7c15,
            courtship: CourtshipBox::default(),
            larva: false,
            close_formation: false,
            course: None,
            searching: false,
        }
    }

    /// A uniform number in [0, 1) from the fish's own stream.
    pub fn random(&mut self) -> f64 {
        self.rng = self.rng.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.rng;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }

    /// The fish ate `amount` (particles or prey): nₑ ← nₑR(Δt_H) + amount, Δt_H ← 0.
    pub fn eat(&mut self, c: &Constants, amount: f64) {
        let c = &self.habits.constants(c);
        self.stomach = self.stomach * digestion(c, self.since_meal) + amount;
        self.since_meal = 0.0;
        self.hunger = hunger(c, self.stomach, self.since_meal);
    }

    /// The fish mated: Δt_L ← 0.
    pub fn mated(&mut self) {
        self.since_mating = 0.0;
    }
}

fn yes() -> bool {
    true
}

/// R(Δt) = 1 − p₀Δt with Δt in paper steps, clamped to [0, 1]: the fraction of a meal still
/// undigested `seconds` after it.
pub fn digestion(c: &Constants, seconds: f64) -> f64 {
    (1.0 - c.p0 * seconds / PAPER_STEP_S).clamp(0.0, 1.0)
}

/// H = min[1 − nₑR(Δt_H)/α, 1], clamped below at 0.
pub fn hunger(c: &Constants, stomach: f64, since_meal: f64) -> f64 {
    (1.0 - stomach * digestion(c, since_meal) / c.alpha).clamp(0.0, 1.0)
}

/// L = min[s(Δt_L)(1 − H), 1] with s(x) = p₁x, x in paper steps.
pub fn libido(c: &Constants, since_mating: f64, hunger: f64) -> f64 {
    (c.p1 * since_mating / PAPER_STEP_S * (1.0 - hunger)).clamp(0.0, 1.0)
}

/// Fear of one predator at `distance` metres: Fⁱ = min(D₀/dⁱ, 1), D₀ in paper units.
pub fn fear_of(c: &Constants, distance: f64) -> f64 {
    let d0 = c.d0 * PAPER_LENGTH_M;
    if distance <= d0 {
        1.0
    } else {
        d0 / distance
    }
}

/// F = min[Σ Fⁱ, 1] over the distances to sighted predators, with the index and fear Fᵐ of
/// the most dangerous (the largest Fⁱ, the first among equals).
pub fn fear(c: &Constants, distances: impl IntoIterator<Item = f64>) -> (f64, Option<(usize, f64)>) {
    let mut sum = 0.0;
    let mut most: Option<(usize, f64)> = None;
    for (i, d) in distances.into_iter().enumerate() {
        let f = fear_of(c, d);
        sum += f;
        if most.is_none_or(|(_, m)| f > m) {
            most = Some((i, f));
        }
    }
    (sum.min(1.0), most)
}

/// Whether the ambient light and temperature suit the habits (§5: wander if content,
/// otherwise leave).
pub fn content(h: &FishHabits, sm: &SpeciesMind, light: f64, temperature: f64) -> bool {
    let light_ok = match h.innate.likes_light {
        LightHabit::Bright => light >= sm.dark_below,
        LightHabit::Dark => light < sm.dark_below,
        LightHabit::Indifferent => true,
    };
    let temp_ok = match h.innate.likes_temperature {
        TemperatureHabit::Warm => temperature >= sm.cold_below,
        TemperatureHabit::Cold => temperature < sm.cold_below,
        TemperatureHabit::Indifferent => true,
    };
    light_ok && temp_ok
}

/// What the mind knows of the fish's own body this step.
#[derive(Debug, Clone, Copy)]
pub struct SelfView<'a> {
    /// Slot of this fish (its own percepts never include itself).
    pub index: u32,
    /// The body's own frame this step.
    pub frame: &'a BodyFrame,
    /// The snout (eye and mouth), metres.
    pub snout: DVec3,
    /// Centre-of-mass velocity, m/s.
    pub velocity: DVec3,
    /// Body length, metres.
    pub length: f64,
    /// Sex: true for a male.
    pub male: bool,
    /// Index of its species in the world's species.
    pub species: usize,
}

/// Everything the mind reads besides the fish's own state.
#[derive(Debug, Clone, Copy)]
pub struct Surroundings<'a> {
    /// This fish's percepts and sensor readings of this step (§3).
    pub senses: SensesView<'a>,
    /// Minds of every species of the world, by species index.
    pub species: &'a [Species],
    /// The water volume's bounds.
    pub tank: &'a Tank,
    /// Sex of every fish slot (true for a male), for mate choice.
    pub males: &'a [bool],
}

/// The school focus ([`focus::school`]) with the heading followed past rocks
/// ([`focus::past_rocks`]).
fn school_focus(st: &mut MindState, me: &SelfView, world: &Surroundings) -> Option<Focus> {
    let mut f = focus::school(me, world)?;
    if let Focus::School { heading, .. } = &mut f {
        *heading = focus::past_rocks(me, world, *heading, &mut st.course, st.fear <= 0.0);
    }
    Some(f)
}

/// Which intentions a kind of fish can have (§6): predators have no fear, school, mate or
/// leave; pacifists mate but neither school nor escape; prey do all.
pub fn allows(kind: Kind, i: Intention) -> bool {
    match kind {
        Kind::Predator => {
            !matches!(i, Intention::Escape | Intention::School | Intention::Mate | Intention::Leave)
        }
        Kind::Pacifist => !matches!(i, Intention::Escape | Intention::School),
        Kind::Prey => true,
    }
}

/// One step of the mind: advances the clocks by `dt`, updates H, L, F, chooses the intention
/// (Fig. 5, specialized by kind, §6) and focuses perception on what it needs.
///
/// The order: *avoid* if anything is in the collision sensitivity box; else, if F > f₀,
/// *school* (F_m < f₁ and the fish schools) or *escape*; else, if max(H, L) > r, *eat* or
/// *mate* (only with a target in sight: a hungry fish that perceives no food goes on); else a
/// schooling fish that sees a schoolmate *schools* (the inceptive school of §6.2, which
/// Fig. 5 leaves to the prey's own generator); else *wander* when content with the light and
/// temperature, *leave* when not.
pub fn think(st: &mut MindState, me: &SelfView, sm: &SpeciesMind, world: &Surroundings, dt: f64) {
    // The species' constants, with this fish's own digestion rate (and its genome's
    // thresholds, if it has one).
    let c = &st.habits.constants(&sm.constants);
    st.since_meal += dt;
    st.since_mating += dt;
    let kind = sm.kind;
    let larva = st.larva;
    // A larva's mind is the simplified one: it eats, flees and avoids (the life issue).
    let allows = |kind: Kind, i: Intention| {
        allows(kind, i) && !(larva && matches!(i, Intention::Mate | Intention::School | Intention::Leave))
    };
    st.hunger = hunger(c, st.stomach, st.since_meal);
    st.libido = if allows(kind, Intention::Mate) { libido(c, st.since_mating, st.hunger) } else { 0.0 };

    // Fear of sighted predators (predators fear none).
    let predators: Vec<usize> = if kind == Kind::Predator {
        Vec::new()
    } else {
        world
            .senses
            .percepts
            .iter()
            .enumerate()
            .filter(|(_, p)| {
                p.kind == PerceptKind::Fish
                    && world.species.get(p.species as usize).is_some_and(|s| s.mind.kind == Kind::Predator)
            })
            .map(|(i, _)| i)
            .collect()
    };
    let (f, most) = fear(c, predators.iter().map(|&i| world.senses.percepts[i].distance as f64));
    st.fear = f;

    let previous = st.intention;
    let previous_target = st.target;

    // 1. Avoid.
    let in_formation = previous == Intention::School;
    if !matches!(previous, Intention::School | Intention::Avoid) {
        st.course = None;
    }
    // The courtship's circuits are counted whatever the intention (§6.3); while nuzzling the
    // box is tight to the body towards fishes.
    st.courtship.observe(me, world.senses);
    st.courtship.set_headroom(world.tank.size.z - me.frame.com.z);
    st.courtship.set_room(world.tank.size, me.frame.com, me.length);
    let tight = st.courtship.tight_senses(me, world.senses);
    let seen = &Surroundings { senses: tight.as_ref().map_or(world.senses, |t| t.view()), ..*world };
    // The close formation in open water: no predator in sight and no rock near.
    let close = in_formation
        && st.habits.innate.schools
        && f <= 0.0
        && world.senses.obstacles.iter().all(|o| o.distance > CLOSE_FORMATION_CLEAR_BL * me.length);
    st.close_formation = close;
    // A hunting predator does not steer clear of prey (§6.1: it means to suck them in).
    let hunting = previous == Intention::Eat && matches!(previous_target, Some(Target::Fish { .. }))
        || matches!(st.memory, Some(Memory { intention: Intention::Eat, target: Target::Fish { .. } }));
    let hunted = (hunting && kind == Kind::Predator).then(|| focus::without_prey(seen.senses, world));
    let seen = &Surroundings { senses: hunted.as_ref().map_or(seen.senses, |t| t.view()), ..*seen };
    let avoid = focus::collision(me, &st.habits, seen, in_formation, close);
    // ...and strikes at a prey nearer than the rock or wall it would turn from: the prey it
    // hunted, or, while it turns from an obstacle, the prey it remembers hunting (so that a
    // turn begun at one step's swing of the head is given up as the prey comes back ahead).
    let prey = match (previous, st.memory) {
        (Intention::Eat, _) => previous_target,
        (_, Some(Memory { intention: Intention::Eat, target: t @ Target::Fish { .. } })) => Some(t),
        _ => None,
    };
    // A fish eating keeps on at the food it is after in the same way: food that the water
    // carried against a wall is picked off it, as fishes graze surfaces (Shoal's: the paper
    // is silent), instead of being turned from again and again while the fish stays hungry.
    let food = match (previous, previous_target, st.memory) {
        (Intention::Eat, Some(t @ Target::Food { .. }), _) => Some(t),
        (_, _, Some(Memory { intention: Intention::Eat, target: t @ Target::Food { .. } })) => Some(t),
        _ => None,
    };
    let striking = |a: &Focus| {
        hunting && kind == Kind::Predator && focus::strike(me, a, world, prey)
            || food.is_some() && focus::strike(me, a, world, food)
    };
    let avoid = avoid.filter(|a| !striking(a));
    if let Some(avoid) = avoid {
        if matches!(previous, Intention::Eat | Intention::Mate) {
            if let Some(t) = previous_target {
                st.memory = Some(Memory { intention: previous, target: t });
            }
        }
        st.intention = Intention::Avoid;
        st.focus = avoid;
        st.clearing = match avoid {
            Focus::Avoid { point, fish: false, .. } => Some((point, AVOID_MEMORY_S)),
            _ => st.clearing,
        };
        return;
    }
    if let Some((point, left)) = st.clearing.take() {
        let clear =
            Focus::Avoid { point, velocity: DVec3::ZERO, fish: false, constraints: Constraints::default() };
        // A predator clearing a wall or rock strikes at its prey as soon as it may.
        if left > dt && previous == Intention::Avoid && !striking(&clear) {
            st.clearing = Some((point, left - dt));
            st.intention = Intention::Avoid;
            st.focus = clear;
            return;
        }
    }

    // 2. Escape or school.
    if allows(kind, Intention::Escape) && f > c.f0 {
        let (m, fm) = most.expect("fear above f0 needs a predator");
        let p = &world.senses.percepts[predators[m]];
        if matches!(previous, Intention::Eat | Intention::Mate) {
            if let Some(t) = previous_target {
                st.memory = Some(Memory { intention: previous, target: t });
            }
        }
        if fm < c.f1 && st.habits.innate.schools && !larva {
            if let Some(school) = school_focus(st, me, world) {
                st.intention = Intention::School;
                st.focus = school;
                return;
            }
        }
        st.intention = Intention::Escape;
        let neighbour = focus::nearest_schoolmate(me, world);
        st.focus = Focus::Escape { predator: p.position, velocity: p.velocity.as_dvec3(), neighbour };
        st.threat = Some((p.position, ESCAPE_MEMORY_S));
        return;
    }
    if let Some((at, left)) = st.threat {
        if left > dt && allows(kind, Intention::Escape) && predators.is_empty() {
            st.threat = Some((at, left - dt));
            st.intention = Intention::Escape;
            st.focus = Focus::Escape { predator: at, velocity: DVec3::ZERO, neighbour: None };
            return;
        }
    }
    st.threat = None;

    // 3. Eat or mate: resume the remembered intention if its target is still perceived.
    let urge = st.hunger.max(st.libido);
    if urge > c.r {
        let want = if st.hunger >= st.libido { Intention::Eat } else { Intention::Mate };
        if let Some(mem) = st.memory.take() {
            if mem.intention == want {
                if let Some(fc) = focus::locate(world, mem.target, want == Intention::Mate) {
                    st.intention = want;
                    st.target = Some(mem.target);
                    st.focus = fc;
                    return;
                }
            }
        }
        let current = if previous == want { previous_target } else { None };
        let chosen = match want {
            Intention::Eat => focus::food(me, &st.habits, kind, world, current),
            // A courting fish keeps its partner in mind while it is out of sight (§6.3).
            _ => {
                let current = st.courtship.partner.or(current);
                let chosen = focus::mate(me, &st.habits, world, world.males, current, &st.courtship);
                st.courtship.recall(chosen, dt)
            }
        };
        if let Some((t, fc)) = chosen {
            st.intention = want;
            st.target = Some(t);
            st.focus = fc;
            return;
        }
    } else {
        st.memory = None;
    }
    st.target = None;

    // 4. School with schoolmates in sight.
    if allows(kind, Intention::School) && st.habits.innate.schools {
        if let Some(school) = school_focus(st, me, world) {
            st.intention = Intention::School;
            st.focus = school;
            return;
        }
    }

    // 5. Wander or leave: a fish content with where it is remembers the place, and one that
    // is not heads back for the last such place (a choice: the paper's leaving routine "is
    // similar to wandering"; without the memory a fish that strays out of the shade it
    // likes finds it again only by chance).
    let ok = content(&st.habits, sm, world.senses.light, world.senses.temperature);
    if ok {
        st.comfort = Some(me.frame.com);
        st.discomfort = 0.0;
    } else {
        st.discomfort += dt;
        // A place not found again in this time is no longer to the fish's liking, or out
        // of reach: forget it and roam.
        if st.discomfort > COMFORT_MEMORY_S {
            st.comfort = None;
        }
    }
    st.intention = if ok || !allows(kind, Intention::Leave) { Intention::Wander } else { Intention::Leave };
    st.focus = Focus::None;
    // A hungry predator that sees no prey searches (a choice; the paper's hungry fish that
    // perceives no food wanders as any other).
    st.searching = kind == Kind::Predator && st.hunger > c.r;
}

#[cfg(test)]
mod tests;
