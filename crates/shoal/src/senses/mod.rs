//! Perception (paper §3; DESIGN §5): the vision sensor, smell, the temperature sensor and
//! ambient light, over a spatial index.
//!
//! - **Vision** is cyclopean from the snout: a point is in view if it is within the fish's
//!   vision radius V_r (its species' radius in body lengths, capped by the water's
//!   visibility) and makes less than 150° with the forward axis (a 300° view volume). An
//!   object is seen if any of its sample points is in view and the segment from the eye to it
//!   crosses no rock. Fishes are sampled at the snout, the centres of rings R2 and R4 and the
//!   tail tip. Other fishes' bodies do not occlude (a choice: it would make each percept
//!   cost a test against every fish between, and fishes are thin).
//! - **Smell** senses food (and bait) within a larger radius, through rocks and behind.
//! - **Temperature** is the field at the body's centre of mass.
//! - **Ambient light** is the light field at the eye: the light from above, attenuated with
//!   depth, reduced to the shade fraction when a rock stands between the eye and the surface.

pub mod grid;
pub mod perceive;

use glam::{DVec3, Vec3};
use serde::{Deserialize, Serialize};

pub use grid::SpatialGrid;

use crate::world::obstacles::Rock;

/// Vision half-angle from the forward axis, degrees (§3: a 300° view volume).
pub const VIEW_HALF_ANGLE_DEG: f64 = 150.0;

/// What kind of thing a percept is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[non_exhaustive]
pub enum PerceptKind {
    /// Another fish.
    Fish,
    /// A food particle.
    Food,
    /// The bait on the hook.
    Bait,
}

/// How many of the fishes of each kind, and of the food particles, a fish attends to by
/// default: the nearest it perceives (`world.attend`). The paper is silent; a real fish in a
/// school responds to a few nearest neighbours, not to the whole school (a topological
/// neighbourhood: Ballerini et al. 2008, PNAS 105:1232, about seven for starlings; Katz et al.
/// 2011, PNAS 108:18720, for golden shiners), and 24 keeps every school of up to 25 fishes
/// exactly as with no limit while it bounds what a fish in a school of hundreds holds (the
/// percepts were the one state that grew with a reef's gathering schools). Predators in sight
/// are always attended to: none is ever crowded out by its prey.
pub const ATTEND: u32 = 24;

/// How a percept was sensed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[non_exhaustive]
pub enum Sensed {
    /// Seen: in the view volume and not hidden by a rock.
    Sight,
    /// Smelled only (food out of sight).
    Smell,
}

/// One perceived object (§3: identity, kind, species, distance, direction, size, colour,
/// velocity; the direction is [`Percept::direction_from`] the eye, from the position kept).
/// Compact (single-precision distance, size and velocity, 64 bytes): a fish perceives tens of
/// things every step, and at ten thousand fishes the percepts are the perceive stage's
/// largest memory traffic.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Percept {
    /// Fish, food or bait.
    pub kind: PerceptKind,
    /// Seen or only smelled.
    pub sensed: Sensed,
    /// Species index (fishes only).
    pub species: u16,
    /// Slot of the fish or food particle.
    pub index: u32,
    /// Generation of that slot (with `index`, the object's handle).
    pub generation: u32,
    /// Distance from the eye to the object's nearest visible sample point, metres.
    pub distance: f32,
    /// Body length of a fish, diameter of food, metres.
    pub size: f32,
    /// Colour, sRGB: a fish's species colour; food and bait are green.
    pub color: [u8; 3],
    /// Velocity, metres per second.
    pub velocity: Vec3,
    /// The object's centre, metres.
    pub position: DVec3,
}

impl Percept {
    /// Unit direction from `eye` to the object's centre (zero if they coincide).
    pub fn direction_from(&self, eye: DVec3) -> DVec3 {
        (self.position - eye).normalize_or_zero()
    }
}

/// A rock near the fish.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ObstaclePercept {
    /// Index of the rock in the world's rocks.
    pub rock: u32,
    /// Distance from the eye to the rock's surface, metres.
    pub distance: f64,
    /// Unit direction from the eye to the nearest surface point.
    pub direction: DVec3,
    /// The centre of the rock's outline as the eye sees it in the horizontal plane, at the
    /// eye's height, metres ([`Rock::outline`]).
    pub outline_center: DVec3,
    /// The radius of that outline, metres (0 if the eye is above or below the rock).
    pub outline_radius: f64,
}

/// Everything a fish sensed, owned: what a caller builds to think with (the minds' tests, the
/// senses a mind narrows for one routine). The world keeps its fishes' senses in a
/// [`SensesTable`]; [`Senses::view`] reads this one as the minds read those.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Senses {
    /// The fishes seen and the food and bait seen or smelled.
    pub percepts: Vec<Percept>,
    /// The rocks whose surface is within the vision radius (in any direction).
    pub obstacles: Vec<ObstaclePercept>,
    /// Water temperature at the body's centre, °C.
    pub temperature: f64,
    /// Ambient light at the eye, in [0, 1].
    pub light: f64,
}

impl Senses {
    /// These senses as the minds read them.
    pub fn view(&self) -> SensesView<'_> {
        SensesView {
            percepts: &self.percepts,
            obstacles: &self.obstacles,
            temperature: self.temperature,
            light: self.light,
        }
    }
}

/// Everything a fish sensed at a step, borrowed (from a [`SensesTable`] or a [`Senses`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SensesView<'a> {
    /// The fishes seen and the food and bait seen or smelled.
    pub percepts: &'a [Percept],
    /// The rocks whose surface is within the vision radius (in any direction).
    pub obstacles: &'a [ObstaclePercept],
    /// Water temperature at the body's centre, °C (0 where nothing was sensed).
    pub temperature: f64,
    /// Ambient light at the eye, in [0, 1] (0 where nothing was sensed).
    pub light: f64,
}

impl SensesView<'_> {
    /// An owned copy.
    pub fn to_owned(&self) -> Senses {
        Senses {
            percepts: self.percepts.to_vec(),
            obstacles: self.obstacles.to_vec(),
            temperature: self.temperature,
            light: self.light,
        }
    }
}

/// Fishes whose senses share one shard of a [`SensesTable`]: that many consecutive eyes of the
/// perceive stage's order (the fish grid's), filled by one worker.
pub const SHARD: usize = 64;

/// Where one fish's senses are in its shard, and its two readings.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct Entry {
    pub(crate) p: u32,
    pub(crate) np: u32,
    pub(crate) o: u32,
    pub(crate) no: u32,
    pub(crate) temperature: f64,
    pub(crate) light: f64,
}

/// The percepts and obstacles of one shard's fishes, one after another.
#[derive(Debug, Clone, PartialEq, Default)]
pub(crate) struct Shard {
    pub(crate) percepts: Vec<Percept>,
    pub(crate) obstacles: Vec<ObstaclePercept>,
}

/// What every fish sensed at this step, by slot ([`SensesTable::get`]). Written by the
/// perceive stage; a fish that did not perceive this step (not alive, or not its turn under
/// `world.think_every`) has empty senses.
///
/// Stored as one list of percepts and one of obstacles per [`SHARD`] fishes, grown a little at
/// a time and kept across steps, rather than a list per fish: a fish holds a dozen percepts
/// on the reef but up to `3 × world.attend + 8`, and a list per fish kept room for the most
/// (5.8 KB a fish at the default attention) so that its memory stayed flat; a shard's lists
/// hold what its 64 fishes see, which varies far less than what one fish sees, so they stay
/// flat with a tenth of the room (`benches/results/speed.md`).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SensesTable {
    pub(crate) shards: Vec<Shard>,
    pub(crate) entries: Vec<Entry>,
    /// Each fish slot's entry, or `u32::MAX` for none.
    pub(crate) entry_of: Vec<u32>,
}

impl SensesTable {
    /// The number of fish slots.
    pub fn len(&self) -> usize {
        self.entry_of.len()
    }

    /// True when there are no fish slots.
    pub fn is_empty(&self) -> bool {
        self.entry_of.is_empty()
    }

    /// What the fish in `slot` sensed at this step (empty if it did not perceive). Panics if
    /// `slot` is out of range, as indexing does.
    pub fn get(&self, slot: usize) -> SensesView<'_> {
        let e = self.entry_of[slot];
        if e == u32::MAX {
            return SensesView::default();
        }
        let (shard, e) = (&self.shards[e as usize / SHARD], &self.entries[e as usize]);
        SensesView {
            percepts: &shard.percepts[e.p as usize..(e.p + e.np) as usize],
            obstacles: &shard.obstacles[e.o as usize..(e.o + e.no) as usize],
            temperature: e.temperature,
            light: e.light,
        }
    }

    /// Every slot's senses, in slot order.
    pub fn iter(&self) -> impl Iterator<Item = SensesView<'_>> + '_ {
        (0..self.len()).map(|i| self.get(i))
    }

    /// Makes room for `n` fish slots, each with nothing sensed.
    pub(crate) fn reset(&mut self, n: usize) {
        self.entry_of.clear();
        self.entry_of.resize(n, u32::MAX);
    }

    /// Adds a slot with nothing sensed.
    pub(crate) fn push(&mut self) {
        self.entry_of.push(u32::MAX);
    }

    /// Forgets what the fish in `slot` sensed.
    pub(crate) fn forget(&mut self, slot: usize) {
        self.entry_of[slot] = u32::MAX;
    }
}

/// The geometry of one looking fish.
#[derive(Debug, Clone, Copy)]
pub struct Eye {
    /// The eye's position (the snout), metres.
    pub pos: DVec3,
    /// Unit forward axis of the body frame: the axis of the view cone.
    pub forward: DVec3,
    /// Vision radius, metres.
    pub radius: f64,
}

impl Eye {
    /// True if `p` is within the view volume (radius and the 300° cone).
    pub fn in_view(&self, p: DVec3) -> bool {
        let d = p - self.pos;
        let l2 = d.length_squared();
        if l2 > self.radius * self.radius {
            return false;
        }
        if l2 < 1e-18 {
            return true;
        }
        let cos = d.dot(self.forward) / l2.sqrt();
        cos > VIEW_HALF_ANGLE_DEG.to_radians().cos()
    }

    /// Distance to the nearest of `samples` that is in view and not hidden by a rock.
    pub fn sees(&self, samples: &[DVec3], rocks: &[Rock]) -> Option<f64> {
        let mut best: Option<f64> = None;
        for &s in samples {
            if !self.in_view(s) {
                continue;
            }
            let d = s.distance(self.pos);
            if best.is_some_and(|b| b <= d) {
                continue;
            }
            if rocks.iter().all(|r| !r.blocks(self.pos, s)) {
                best = Some(d);
            }
        }
        best
    }
}

/// Light at `p` in water `depth` deep: the open-water light, shaded if any rock stands
/// between `p` and the surface above it.
pub fn light_at(light: &crate::world::fields::LightField, rocks: &[Rock], p: DVec3, depth: f64) -> f64 {
    let open = light.open_water(p, depth);
    let above = DVec3::new(p.x, p.y, depth);
    if rocks.iter().any(|r| r.blocks(p, above)) {
        open * light.shade
    } else {
        open
    }
}
