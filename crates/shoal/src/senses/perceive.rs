//! The perceive stage (§3): the spatial indexes of fishes, food and rocks are rebuilt, then
//! each fish's eye sees the fishes, food and rocks around it (rocks occluding), smells food,
//! and reads the temperature and the ambient light.
//!
//! Eyes are visited in the fish grid's cell order, and the fishes they look at are read from
//! a copy of their [`Look`]s in the same order: consecutive eyes look at the same neighbours
//! while those are in cache.

use glam::DVec3;
use rayon::prelude::*;

use super::{
    light_at, Entry, Eye, ObstaclePercept, Percept, PerceptKind, Sensed, SensesTable, Shard, SpatialGrid,
    SHARD,
};
use crate::body::frame::Pose;
use crate::body::topology::{ring, SNOUT, TAIL_BOTTOM, TAIL_TOP};
use crate::body::BodyState;
use crate::fish::Fish;
use crate::species::{Kind, Species};
use crate::world::fields::{LightField, TemperatureField};
use crate::world::food::Food;
use crate::world::obstacles::{Rock, RockIndex};

/// What others can see of a fish: its sample points and identity.
#[derive(Debug, Clone, Default)]
pub struct Look {
    /// Whether the slot holds a live fish.
    pub alive: bool,
    /// Its handle's generation.
    pub generation: u32,
    /// Its species' index.
    pub species: usize,
    /// The species index others see it as ([`Species::kin`]: a form's, the species it is a
    /// form of).
    pub kin: usize,
    /// Vision samples: the snout, the centres of rings R2 and R4, the tail tip.
    pub samples: [DVec3; 4],
    /// Centre of mass, metres.
    pub com: DVec3,
    /// Forward axis of its body frame.
    pub forward: DVec3,
    /// Velocity of its centre of mass, metres per second.
    pub velocity: DVec3,
    /// Body length, metres.
    pub length: f64,
    /// Body colour, sRGB.
    pub color: [u8; 3],
}

impl Look {
    /// The look of `fish` with `body`, of species `sp`.
    pub fn of(sp: &Species, fish: &Fish, body: &BodyState) -> Self {
        Self::posed(sp, fish, body, &Pose::of(&sp.body, body))
    }

    /// The look of `fish` with `body`, whose pose `pose` is already measured.
    fn posed(sp: &Species, fish: &Fish, body: &BodyState, pose: &Pose) -> Self {
        let x = &body.x;
        let centre = |r: usize| {
            let o = ring(r);
            (x[o] + x[o + 1] + x[o + 2] + x[o + 3]) * 0.25
        };
        Self {
            alive: fish.alive,
            generation: fish.generation,
            species: fish.species,
            kin: sp.kin(fish.species),
            samples: [x[SNOUT], centre(1), centre(3), (x[TAIL_TOP] + x[TAIL_BOTTOM]) * 0.5],
            com: pose.com,
            forward: pose.forward,
            velocity: pose.velocity,
            length: sp.body.length,
            color: fish.life.as_deref().map_or(sp.traits.color, |l| l.genome.rgb()),
        }
    }
}

/// The indexes the senses (and the contact stage) query, rebuilt every step from the state:
/// a cache, not state.
#[derive(Debug, Clone, Default)]
pub struct Index {
    /// Fish centres of mass at the end of the last step, by slot.
    pub fish: SpatialGrid,
    /// Food particles, by particle slot.
    pub food: SpatialGrid,
    /// Rocks by seabed column.
    pub rocks: RockIndex,
    /// What each fish shows the others, from the end of the last step, in the fish grid's
    /// order (the order the eyes read them in, so that neighbours' looks lie together): one
    /// copy, found by slot through [`Index::look`] and [`Index::look_mut`].
    looks: Vec<Look>,
    /// Each fish slot's place in `looks`.
    look_at: Vec<u32>,
    /// Each fish's pose by slot, from the same positions as `looks` (written by the resolve
    /// stage as it resolves each body, or here with the looks), read by the mind, behave and
    /// motor stages of the step that perceives from them.
    poses: Vec<Pose>,
    /// Whether `fish` and `looks` were built from the fishes as they are (by the resolve
    /// stage at the end of the last step; anything that adds or moves a fish between steps
    /// calls [`Index::forget_looks`]); the perceive stage rebuilds them otherwise.
    fresh: bool,
    /// The perceive stage's working lists, kept across steps (see [`Lists`]).
    lists: Lists,
}

impl Index {
    /// The look of fish slot `slot`, if the looks are built and hold it.
    pub fn look(&self, slot: usize) -> Option<&Look> {
        self.looks.get(*self.look_at.get(slot)? as usize)
    }

    /// The look of fish slot `slot` to change in place (a fish removed: `alive` cleared).
    pub fn look_mut(&mut self, slot: usize) -> Option<&mut Look> {
        self.looks.get_mut(*self.look_at.get(slot)? as usize)
    }

    /// The looks in the fish grid's order (`fish.slot_order()` gives each one's slot).
    pub fn looks(&self) -> &[Look] {
        &self.looks
    }

    /// Every fish's pose, by slot, from the positions the looks were built from: after the
    /// perceive stage, the fishes as they are until the physics stage moves them.
    pub fn poses(&self) -> &[Pose] {
        &self.poses
    }

    /// The poses to write by slot (the resolve stage, as it resolves each body), sized for
    /// `n` fish slots.
    pub(crate) fn poses_mut(&mut self, n: usize) -> &mut [Pose] {
        self.poses.resize(n, Pose::default());
        &mut self.poses
    }

    /// Drops the looks and the fish grid's claim to be current: the next perceive stage
    /// builds both afresh (after fishes were added, moved or restored between steps).
    pub fn forget_looks(&mut self) {
        self.looks.clear();
        self.look_at.clear();
        self.poses.clear();
        self.fresh = false;
    }

    /// Rebuilds the fish grid from the fishes' centres of mass (`last_com`), binned by the
    /// farthest sight in the world, and every fish's look in the grid's order, in parallel,
    /// each live fish's from its pose by slot (the poses of the bodies as they are: measured
    /// by the caller, or here, afresh, if there are not as many as fishes).
    pub fn refresh_fishes(
        &mut self,
        species: &[Species],
        fish: &[Fish],
        bodies: &[BodyState],
        size: DVec3,
        visibility: f64,
    ) {
        let points = &mut self.lists.points;
        points.clear();
        points.extend(fish.iter().map(|f| f.last_com));
        self.fish.rebuild(points, DVec3::ZERO, size, fish_cell(species, visibility));
        let order = self.fish.slot_order();
        self.looks.resize_with(order.len(), Look::default);
        if self.poses.len() != fish.len() {
            self.poses.resize(fish.len(), Pose::default());
            self.poses.par_iter_mut().zip(fish.par_iter().zip(bodies)).for_each(|(pose, (f, body))| {
                if f.alive {
                    *pose = Pose::of(&species[f.species].body, body);
                }
            });
        }
        let poses = &self.poses;
        self.looks.par_iter_mut().zip(order.par_iter()).for_each(|(look, &i)| {
            let (f, body) = (&fish[i as usize], &bodies[i as usize]);
            let sp = &species[f.species];
            *look =
                if f.alive { Look::posed(sp, f, body, &poses[i as usize]) } else { Look::of(sp, f, body) };
        });
        self.look_at.clear();
        self.look_at.resize(fish.len(), u32::MAX);
        for (k, &i) in order.iter().enumerate() {
            self.look_at[i as usize] = k as u32;
        }
        self.fresh = true;
    }
}

/// The fish grid's cell: the farthest any species sees (at least 0.5 m).
fn fish_cell(species: &[Species], visibility: f64) -> f64 {
    species.iter().map(|s| s.sight(visibility)).fold(0.5, f64::max)
}

/// The perceive stage's lists, kept across steps so that it allocates nothing once they have
/// grown to the world's size: the points to bin.
#[derive(Debug, Clone, Default)]
struct Lists {
    points: Vec<DVec3>,
}

/// One worker thread's lists for the eyes it fills (fishes near, rock ids, rocks in sight,
/// attention's keys, what the eye sees before attention, the rocks overhead), kept across steps.
#[derive(Default)]
struct EyeLists {
    near: Vec<u32>,
    rock_ids: Vec<u32>,
    rocks: Vec<Rock>,
    keys: Vec<(f32, u32)>,
    seen: Vec<Percept>,
    above: Vec<Rock>,
}

thread_local! {
    static EYE_LISTS: std::cell::RefCell<EyeLists> = Default::default();
}

/// Gives back a list's spare room once it is more than twice what the list holds, keeping
/// half again as much: a shard whose fishes once saw a crowd does not keep room for it for the
/// rest of the run, so a long run's memory follows what the fishes see now instead of
/// ratcheting up to the most they ever saw (capacity only: nothing seen changes).
fn trim<T>(v: &mut Vec<T>) {
    let n = v.len();
    if v.capacity() > 2 * n + 16 {
        v.shrink_to(n + n / 2 + 8);
    }
}

/// Keeps, of the percepts of each class `class` gives (`None`: always kept), the `attend`
/// nearest (by distance, then slot: a total order, so the same percepts are kept whatever the
/// thread count), leaving the kept ones in the order they were perceived. Nothing changes
/// where no class holds more than `attend`.
fn attend_nearest(
    v: &mut Vec<Percept>,
    attend: usize,
    keys: &mut Vec<(f32, u32)>,
    class: impl Fn(&Percept) -> Option<u8>,
) {
    for c in 0..3u8 {
        keys.clear();
        keys.extend(v.iter().filter(|p| class(p) == Some(c)).map(|p| (p.distance, p.index)));
        if keys.len() <= attend {
            continue;
        }
        let order = |a: &(f32, u32), b: &(f32, u32)| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1));
        let (_, &mut last, _) = keys.select_nth_unstable_by(attend - 1, order);
        v.retain(|p| class(p) != Some(c) || order(&(p.distance, p.index), &last).is_le());
    }
}

/// What the eyes look at.
#[derive(Debug, Clone, Copy)]
pub struct Surroundings<'a> {
    /// The species, by index.
    pub species: &'a [Species],
    /// The fish slots.
    pub fish: &'a [Fish],
    /// The bodies, by slot.
    pub bodies: &'a [BodyState],
    /// The food particles.
    pub food: &'a Food,
    /// The rocks.
    pub rocks: &'a [Rock],
    /// The tank's extent, metres.
    pub size: DVec3,
    /// The water's visibility, metres.
    pub visibility: f64,
    /// The most fishes of each kind, and food particles, each fish attends to (`world.attend`).
    pub attend: usize,
    /// The temperature field.
    pub temperature: &'a TemperatureField,
    /// The light field.
    pub light: &'a LightField,
}

/// The perceive stage: rebuilds `index` and fills the `senses` of each live fish whose
/// `thinking[slot]` is set (by slot; the others' senses are empty for this step).
pub fn perceive(index: &mut Index, w: &Surroundings, senses: &mut SensesTable, thinking: &[bool]) {
    let max_r = fish_cell(w.species, w.visibility);
    if !(index.fresh && index.look_at.len() == w.fish.len() && index.poses.len() == w.fish.len()) {
        // Fishes added or moved since the last resolve stage (or the first step): their poses
        // measured afresh with the looks.
        index.poses.clear();
        index.refresh_fishes(w.species, w.fish, w.bodies, w.size, w.visibility);
    }
    // Read by this step; the next resolve stage builds them again.
    index.fresh = false;
    let points = &mut index.lists.points;
    points.clear();
    points.extend(w.food.particles.iter().map(|p| p.pos));
    index.food.rebuild(points, DVec3::ZERO, w.size, max_r);
    index.rocks.update(w.rocks, w.size.x, w.size.y, 0.5 * max_r);

    let grid = &index.fish;
    let sorted = &index.looks;
    let (food_grid, rock_index) = (&index.food, &index.rocks);
    let max_bl = crate::species::max_body_length(w.species);
    // The eyes in the grid's order, SHARD at a time: each shard's percepts and obstacles go
    // one after another into its own lists (kept across steps), each fish's entry says where.
    let order = grid.slot_order();
    let n = order.len();
    senses.shards.resize_with(n.div_ceil(SHARD), Shard::default);
    senses.entries.resize(n, Entry::default());
    senses.entry_of.clear();
    senses.entry_of.resize(w.fish.len(), u32::MAX);
    for (slot, &i) in order.iter().enumerate() {
        senses.entry_of[i as usize] = slot as u32;
    }
    senses.shards.par_iter_mut().zip(senses.entries.par_chunks_mut(SHARD)).enumerate().for_each(
        |(s, (shard, entries))| {
            shard.percepts.clear();
            shard.obstacles.clear();
            EYE_LISTS.with_borrow_mut(|eye_lists| {
                for (k, e) in entries.iter_mut().enumerate() {
                    let slot = s * SHARD + k;
                    let i = order[slot] as usize;
                    *e = Entry {
                        p: shard.percepts.len() as u32,
                        o: shard.obstacles.len() as u32,
                        ..Entry::default()
                    };
                    if !(sorted[slot].alive && thinking[i]) {
                        continue;
                    }
                    let (temperature, light) = look_around(
                        w,
                        &sorted[slot],
                        i,
                        shard,
                        eye_lists,
                        (grid, sorted, food_grid, rock_index),
                        max_bl,
                    );
                    e.np = shard.percepts.len() as u32 - e.p;
                    e.no = shard.obstacles.len() as u32 - e.o;
                    e.temperature = temperature;
                    e.light = light;
                }
            });
            trim(&mut shard.percepts);
            trim(&mut shard.obstacles);
        },
    );
}

/// The indexes an eye reads: the fish grid, the looks in its slot order, the food grid, the
/// rocks' index.
type Indexes<'a> = (&'a SpatialGrid, &'a [Look], &'a SpatialGrid, &'a RockIndex);

/// Adds to `out` what the eye of fish `i`, whose look is `me`, sees and smells (its percepts,
/// then the rocks in sight); returns the temperature and the light it senses.
#[allow(clippy::too_many_arguments)]
fn look_around(
    w: &Surroundings,
    me: &Look,
    i: usize,
    out: &mut Shard,
    lists: &mut EyeLists,
    (grid, sorted, food_grid, rock_index): Indexes,
    max_bl: f64,
) -> (f64, f64) {
    let EyeLists { near, rock_ids, rocks, keys, seen, above } = lists;
    let depth = w.size.z;
    let sp = &w.species[me.species];
    let bl = sp.body.length;
    let eye = Eye { pos: me.samples[0], forward: me.forward, radius: sp.sight(w.visibility) };
    // Only the rocks whose footprint reaches within sight can hide, shade or be seen.
    rock_ids.clear();
    rock_index.near(eye.pos.x, eye.pos.y, eye.radius, rock_ids);
    rock_ids.retain(|&r| {
        let (c, rad) = w.rocks[r as usize].bounding_sphere();
        c.distance(eye.pos) - rad <= eye.radius
    });
    rocks.clear();
    rocks.extend(rock_ids.iter().map(|&r| w.rocks[r as usize]));
    let rocks: &[Rock] = rocks;
    // What the eye sees goes to the worker's list first; attention then copies what it keeps
    // into the shard's.
    seen.clear();
    near.clear();
    // Fish centres within the radius plus a body length, so a fish whose centre is
    // just out of range but whose snout is in range is still considered.
    grid.query_slots(eye.pos, eye.radius + max_bl, near);
    for &slot in near.iter() {
        let j = grid.item(slot);
        let o = &sorted[slot as usize];
        if j == i || !o.alive {
            continue;
        }
        if let Some(d) = eye.sees(&o.samples, rocks) {
            seen.push(Percept {
                kind: PerceptKind::Fish,
                sensed: Sensed::Sight,
                index: j as u32,
                generation: o.generation,
                species: o.kin as u16,
                distance: d as f32,
                position: o.com,
                size: o.length as f32,
                color: o.color,
                velocity: o.velocity.as_vec3(),
            });
        }
    }
    near.clear();
    let smell = sp.traits.smell_radius_bl * bl;
    food_grid.query(eye.pos, smell.max(eye.radius), near);
    for &k in near.iter() {
        let p = &w.food.particles[k as usize];
        if !p.alive {
            continue;
        }
        let sighted = eye.sees(&[p.pos], rocks);
        let d = p.pos.distance(eye.pos);
        let sensed = match sighted {
            Some(_) => Sensed::Sight,
            None if d <= smell => Sensed::Smell,
            None => continue,
        };
        seen.push(Percept {
            kind: if p.bait { PerceptKind::Bait } else { PerceptKind::Food },
            sensed,
            index: k,
            generation: p.generation,
            species: 0,
            distance: d as f32,
            position: p.pos,
            size: 0.01,
            color: [120, 200, 90],
            velocity: p.vel.as_vec3(),
        });
    }
    // Attention (`world.attend`): the nearest of the fishes of its own species, of the
    // other prey and pacifists, and of the food; every predator and bait in sight.
    attend_nearest(seen, w.attend.max(1), keys, |p| match p.kind {
        PerceptKind::Fish if p.species as usize == me.species => Some(0),
        PerceptKind::Fish if w.species[p.species as usize].mind.kind != Kind::Predator => Some(1),
        PerceptKind::Food => Some(2),
        _ => None,
    });
    grow_for(&mut out.percepts, seen.len());
    out.percepts.extend_from_slice(seen);
    grow_for(&mut out.obstacles, rock_ids.len());
    for (&ri, r) in rock_ids.iter().zip(rocks) {
        let (d, n) = r.distance(eye.pos);
        if d <= eye.radius {
            let (outline_center, outline_radius) = r.outline(eye.pos);
            out.obstacles.push(ObstaclePercept {
                rock: ri,
                distance: d,
                direction: -n,
                outline_center,
                outline_radius,
            });
        }
    }
    let temperature = w.temperature.at(me.com, depth);
    // Shade: the rocks over the eye's column (any height), from the same index.
    rock_ids.clear();
    rock_index.near(eye.pos.x, eye.pos.y, 0.0, rock_ids);
    above.clear();
    above.extend(rock_ids.iter().map(|&r| w.rocks[r as usize]));
    (temperature, light_at(w.light, above, eye.pos, depth))
}

/// Makes room in `v` for `more` items, growing it by an eighth at a time rather than doubling:
/// a shard's lists grow to what its fishes see and then hardly move, so doubling would leave
/// them up to half empty for the rest of the run.
fn grow_for<T>(v: &mut Vec<T>, more: usize) {
    if v.len() + more > v.capacity() {
        v.reserve_exact(more.max(v.capacity() / 8 + 8));
    }
}
