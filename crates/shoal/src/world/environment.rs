//! The environment stage (DESIGN §8): the hook's script and its bait ([`hook_stage`]), food
//! drifting in the current, drawn in by open mouths and respawning ([`food_stage`]), and the
//! plants pushed by the current and by the fishes that swim through them ([`plants_stage`]).
//! It reads the fishes but never moves them.

use glam::DVec3;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use super::fields::CurrentNow;
use super::food::{Food, FoodConfig};
use super::hook::{Hook, HookState};
use super::obstacles::{Rock, RockIndex};
use super::plants::{PlantModel, PlantState, PLANT_NODES};
use super::water::{self, Tank};
use crate::body::topology::SNOUT;
use crate::body::{BodyFrame, BodyState};
use crate::fish::Fish;
use crate::senses::SpatialGrid;
use crate::species::Species;

/// The environment stage's indexes and working lists, kept across steps so that the stage
/// allocates nothing once they have grown to the world's size (the rocks' index is rebuilt
/// only when the rocks change).
#[derive(Debug, Clone, Default)]
pub struct Indexes {
    food: SpatialGrid,
    fish: SpatialGrid,
    rocks: RockIndex,
    points: Vec<DVec3>,
    near: Vec<u32>,
}

thread_local! {
    /// Each worker thread's lists for the plant blades and food particles it steps (rock
    /// ids, rocks within reach, fishes near), kept across steps.
    static PLANT_SCRATCH: std::cell::RefCell<(Vec<u32>, Vec<Rock>, Vec<u32>)> = Default::default();
}

/// The fishes as the environment sees them.
#[derive(Debug, Clone, Copy)]
pub struct Fishes<'a> {
    /// The species, by index.
    pub species: &'a [Species],
    /// The fish slots.
    pub fish: &'a [Fish],
    /// The bodies, by slot.
    pub bodies: &'a [BodyState],
}

/// The hook follows its script; the bait rides on it.
pub fn hook_stage(hook: Option<&Hook>, state: Option<&mut HookState>, food: &mut Food, dt: f64, depth: f64) {
    let (Some(hook), Some(h)) = (hook, state) else { return };
    h.advance(hook, dt, depth);
    if let Some(b) = h.bait {
        if let Some(p) = food.particles.get_mut(b.index as usize) {
            p.pos = h.pos;
            p.vel = h.vel;
        }
    }
}

/// Food drifts in the current; open mouths draw it in (through an index of the food, never
/// fish × food); particles stay in the water and out of rocks; eaten food respawns.
#[allow(clippy::too_many_arguments)]
pub fn food_stage(
    food: &mut Food,
    config: &FoodConfig,
    fishes: Fishes,
    tank: &Tank,
    rocks: &[Rock],
    current: &CurrentNow,
    dt: f64,
    rng: &mut ChaCha8Rng,
    index: &mut Indexes,
) {
    food.drift(config, dt, |p| current.at(p));
    let Indexes { food: food_grid, rocks: rock_index, points, near, .. } = index;
    points.clear();
    points.extend(food.particles.iter().map(|p| p.pos));
    food_grid.rebuild(points, DVec3::ZERO, tank.size, 1.0);
    for (f, body) in fishes.fish.iter().zip(fishes.bodies).filter(|(f, _)| f.alive && f.mouth_open) {
        let sp = &fishes.species[f.species];
        let frame = BodyFrame::of(&sp.body, body);
        let bl = sp.body.length;
        let radius = sp.traits.suction_radius_bl * bl;
        near.clear();
        food_grid.query(body.x[SNOUT], radius, near);
        food.suck(near, body.x[SNOUT], frame.forward, radius, sp.traits.suction_speed_bl * bl, dt);
    }
    // Each particle is kept out of the rocks near it only (a reef has a rock per 160 m²):
    // those whose footprint reaches within half a metre, in the rocks' order, which is all
    // the rocks that can touch it unless one step drives it half a metre into a rock.
    // In parallel: each particle on its own, with its worker's lists.
    rock_index.update(rocks, tank.size.x, tank.size.y, 2.0);
    let rock_index = &*rock_index;
    food.particles.par_iter_mut().filter(|p| p.alive && !p.bait).for_each(|p| {
        PLANT_SCRATCH.with_borrow_mut(|(ids, near_rocks, _)| {
            ids.clear();
            rock_index.near(p.pos.x, p.pos.y, 0.5, ids);
            near_rocks.clear();
            near_rocks.extend(ids.iter().map(|&r| rocks[r as usize]));
            let mut v = p.vel;
            water::resolve_point(tank, near_rocks, 0.005, &mut p.pos, &mut v);
            p.vel = v;
        })
    });
    food.respawn(config, dt, tank.size, rng);
}

/// Plants: pushed by the fish nodes that reach into them (one-way: the plants are light and
/// soft, the fish hardly feels them), then stepped in the current, then kept out of rocks,
/// the seabed and the walls. Parallel over blades.
#[allow(clippy::too_many_arguments)]
pub fn plants_stage(
    plants: &mut [PlantState],
    models: &[PlantModel],
    fishes: Fishes,
    tank: &Tank,
    rocks: &[Rock],
    current: &CurrentNow,
    index: &mut Indexes,
) {
    index.points.clear();
    index.points.extend(fishes.fish.iter().map(|f| f.last_com));
    index.fish.rebuild(&index.points, DVec3::ZERO, tank.size, 1.0);
    index.rocks.update(rocks, tank.size.x, tank.size.y, 2.0);
    let around = Around { fishes, tank, rocks, current, fish_grid: &index.fish, rock_index: &index.rocks };
    plants
        .par_iter_mut()
        .zip(models.par_iter())
        .for_each(|(st, m)| PLANT_SCRATCH.with_borrow_mut(|lists| step_blade(st, m, &around, lists)));
}

/// What a plant blade's step reads.
struct Around<'a> {
    fishes: Fishes<'a>,
    tank: &'a Tank,
    rocks: &'a [Rock],
    current: &'a CurrentNow<'a>,
    fish_grid: &'a SpatialGrid,
    rock_index: &'a RockIndex,
}

/// One plant blade's step (see [`plants_stage`]), with its worker's lists.
fn step_blade(
    st: &mut PlantState,
    m: &PlantModel,
    w: &Around,
    (ids, near_rocks, near): &mut (Vec<u32>, Vec<Rock>, Vec<u32>),
) {
    let Around { fishes, tank, rocks, current, fish_grid, rock_index } = *w;
    let mut push = [DVec3::ZERO; PLANT_NODES];
    let reach = m.config.height;
    near.clear();
    fish_grid.query(m.config.anchor + DVec3::Z * 0.5 * m.config.height, reach + 1.0, near);
    for &fi in near.iter() {
        let f = &fishes.fish[fi as usize];
        if !f.alive {
            continue;
        }
        let bl = fishes.species[f.species].body.length;
        let r = 0.08 * bl;
        for x in fishes.bodies[fi as usize].x.iter() {
            for (i, p) in st.x.iter().enumerate().skip(1) {
                let d = *p - *x;
                let l = d.length();
                if l < r && l > 0.0 {
                    push[i] += d / l * (m.mass[i] * 400.0 * (r - l) / r);
                }
            }
        }
    }
    m.step(st, |p| current.at(p), &push);
    // The index's candidates are a superset of the rocks within reach, in rock order.
    ids.clear();
    rock_index.near(m.config.anchor.x, m.config.anchor.y, m.config.height, ids);
    near_rocks.clear();
    near_rocks.extend(ids.iter().map(|&r| &rocks[r as usize]).filter(|r| {
        let (c, rad) = r.bounding_sphere();
        c.distance(m.config.anchor) < rad + m.config.height
    }));
    for k in 1..PLANT_NODES {
        water::resolve_point(tank, near_rocks, 0.005, &mut st.x[k], &mut st.v[k]);
    }
}
