//! The environment stage (DESIGN §8): the hook's script and its bait ([`hook_stage`]), food
//! drifting in the current, drawn in by open mouths and respawning ([`food_stage`]), and the
//! plants pushed by the current and by the fishes that swim through them ([`plants_stage`]).
//! It reads the fishes but never moves them.

use glam::DVec3;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use super::fields::CurrentField;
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
    current: &CurrentField,
    time: f64,
    dt: f64,
    rng: &mut ChaCha8Rng,
) {
    food.drift(config, dt, |p| current.at(p, time));
    let food_pts: Vec<DVec3> = food.particles.iter().map(|p| p.pos).collect();
    let food_grid = SpatialGrid::build(&food_pts, DVec3::ZERO, tank.size, 1.0);
    let mut near = Vec::new();
    for (f, body) in fishes.fish.iter().zip(fishes.bodies).filter(|(f, _)| f.alive && f.mouth_open) {
        let sp = &fishes.species[f.species];
        let frame = BodyFrame::of(&sp.body, body);
        let bl = sp.body.length;
        let radius = sp.traits.suction_radius_bl * bl;
        near.clear();
        food_grid.query(body.x[SNOUT], radius, &mut near);
        food.suck(&near, body.x[SNOUT], frame.forward, radius, sp.traits.suction_speed_bl * bl, dt);
    }
    // Each particle is kept out of the rocks near it only (a reef has a rock per 160 m²):
    // those whose footprint reaches within half a metre, in the rocks' order, which is all
    // the rocks that can touch it unless one step drives it half a metre into a rock.
    let rock_index = RockIndex::build(rocks, tank.size.x, tank.size.y, 2.0);
    let (mut ids, mut near_rocks) = (Vec::new(), Vec::new());
    for p in food.particles.iter_mut().filter(|p| p.alive && !p.bait) {
        ids.clear();
        rock_index.near(p.pos.x, p.pos.y, 0.5, &mut ids);
        near_rocks.clear();
        near_rocks.extend(ids.iter().map(|&r| rocks[r as usize]));
        let mut v = p.vel;
        water::resolve_point(tank, &near_rocks, 0.005, &mut p.pos, &mut v);
        p.vel = v;
    }
    food.respawn(config, dt, tank.size, rng);
}

/// Plants: pushed by the fish nodes that reach into them (one-way: the plants are light and
/// soft, the fish hardly feels them), then stepped in the current, then kept out of rocks,
/// the seabed and the walls. Parallel over blades.
pub fn plants_stage(
    plants: &mut [PlantState],
    models: &[PlantModel],
    fishes: Fishes,
    tank: &Tank,
    rocks: &[Rock],
    current: &CurrentField,
    time: f64,
) {
    let fish_grid = SpatialGrid::build(
        &fishes.fish.iter().map(|f| f.last_com).collect::<Vec<_>>(),
        DVec3::ZERO,
        tank.size,
        1.0,
    );
    let rock_index = RockIndex::build(rocks, tank.size.x, tank.size.y, 2.0);
    plants.par_iter_mut().zip(models.par_iter()).for_each(|(st, m)| {
        let mut push = [DVec3::ZERO; PLANT_NODES];
        let reach = m.config.height;
        let mut near = Vec::new();
        fish_grid.query(m.config.anchor + DVec3::Z * 0.5 * m.config.height, reach + 1.0, &mut near);
        for &fi in &near {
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
        m.step(st, |p| current.at(p, time), &push);
        // The index's candidates are a superset of the rocks within reach, in rock order.
        let mut ids = Vec::new();
        rock_index.near(m.config.anchor.x, m.config.anchor.y, m.config.height, &mut ids);
        let near: Vec<Rock> = ids
            .iter()
            .map(|&r| &rocks[r as usize])
            .filter(|r| {
                let (c, rad) = r.bounding_sphere();
                c.distance(m.config.anchor) < rad + m.config.height
            })
            .copied()
            .collect();
        for k in 1..PLANT_NODES {
            water::resolve_point(tank, &near, 0.005, &mut st.x[k], &mut st.v[k]);
        }
    });
}
