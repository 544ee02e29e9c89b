//! The resolve stage: contacts of every body with the seabed, the surface, the walls and the
//! rocks; bodies gone non-finite reset at their last good position; the fish grid and what
//! each fish shows the others rebuilt for the next step ([`Index::refresh_fishes`]); fishes
//! overlapping counted; food and bait at open mouths eaten or hooked; prey at open predator
//! mouths swallowed (§6.1). Also where the suction's pulls are found ([`suction_pulls`]), which the
//! forces stage applies ([`crate::hydro::suction`]).
//!
//! Who may swallow whom: a fish of a predator species, a fish of any other species shorter
//! than [`MAX_PREY_LENGTH_RATIO`] of its own length.

use std::collections::BTreeSet;

use glam::DVec3;
use rayon::prelude::*;

use super::model::WorldModel;
use super::obstacles::{Rock, RockIndex};
use super::state::{WorldEvent, WorldState};
use super::water;
use crate::body::frame::Pose;
use crate::body::topology::{NODES, SNOUT};
use crate::body::{BodyFrame, BodyModel, BodyState};
use crate::hydro::suction::{self, Pull};
use crate::senses::perceive::{Index, Look};
use crate::species::Kind;

/// Distance kept between a node and any surface, as a fraction of the body length.
pub const CONTACT_MARGIN_BL: f64 = 0.01;
/// A predator swallows only fishes shorter than this fraction of its own body length.
pub const MAX_PREY_LENGTH_RATIO: f64 = 0.6;

/// Whether a fish of kind `kind_a` and length `len_a` may swallow one of `kind_b`, `len_b`.
pub fn can_swallow(kind_a: Kind, len_a: f64, kind_b: Kind, len_b: f64) -> bool {
    kind_a == Kind::Predator && kind_b != Kind::Predator && len_b < MAX_PREY_LENGTH_RATIO * len_a
}

/// Every pull of this step, by open predator mouths on the prey near them (from the spatial
/// index of fish centres), ordered by prey, then predator.
/// Appends them to `out` (cleared by the caller).
pub fn suction_pulls(m: &WorldModel, s: &WorldState, index: &Index, out: &mut Vec<Pull>) {
    let mut near = Vec::new();
    let max_bl = m.max_body_length();
    for (i, f) in s.fish.iter().enumerate().filter(|(_, f)| f.alive && f.mouth_open) {
        let sp = &m.species[f.species];
        if sp.mind.kind != Kind::Predator {
            continue;
        }
        let speed = sp.traits.suction_speed_bl * sp.traits.suction_scale * sp.body.length;
        let body = &s.bodies[i];
        let bl = sp.body.length;
        let mouth = body.x[SNOUT];
        let gape = sp.traits.gape_bl * bl;
        let forward = BodyFrame::of(&sp.body, body).forward;
        let mut pull = Pull { predator: i as u32, prey: 0, mouth, forward, gape, speed, total: DVec3::ZERO };
        near.clear();
        // Every prey within reach of the flow or of the mouth (swallowing reads these too).
        let reach = pull.reach().max(sp.traits.eat_radius_bl * bl);
        index.fish.query(mouth, reach + max_bl, &mut near);
        near.sort_unstable();
        for &j in &near {
            let g = &s.fish[j as usize];
            let gs = &m.species[g.species];
            if !g.alive || !can_swallow(Kind::Predator, bl, gs.mind.kind, gs.body.length) {
                continue;
            }
            pull.prey = j;
            pull.total = suction::total(&pull, &gs.body, &s.bodies[j as usize]);
            out.push(pull);
        }
    }
    out.sort_by_key(|p| (p.prey, p.predator));
}

/// The resolve stage's index of the rocks and its list of each fish's outcome (rock contacts,
/// nodes inside a rock, reset), kept across steps so the stage allocates nothing. The fishes'
/// looks go straight into the perceive index's.
#[derive(Debug, Clone, Default)]
pub struct Buffers {
    rocks: RockIndex,
    outcomes: Vec<(u64, u64, bool)>,
    /// By the fish grid's order: whether that fish overlaps one of a higher slot.
    overlaps: Vec<bool>,
}

thread_local! {
    /// Each worker thread's lists of the rocks near the fish it resolves (ids, rocks), kept
    /// across steps.
    static NEAR_ROCKS: std::cell::RefCell<(Vec<u32>, Vec<Rock>)> = Default::default();
    /// Each worker thread's list of the fishes near the one whose overlaps it looks for.
    static NEAR_FISH: std::cell::RefCell<Vec<u32>> = Default::default();
}

/// Whether every node lies where [`water::resolve_point`] finds no contact with a flat seabed,
/// the walls or the surface: at least `margin` inside each (its tests, negated).
fn clear_of_the_box(tank: &water::Tank, margin: f64, x: &[DVec3; NODES]) -> bool {
    if tank.seabed.grid().is_some() {
        return false;
    }
    let (hi_x, hi_y, hi_z) = (tank.size.x - margin, tank.size.y - margin, tank.size.z - margin);
    x.iter()
        .all(|p| p.x >= margin && p.x <= hi_x && p.y >= margin && p.y <= hi_y && p.z >= margin && p.z <= hi_z)
}

/// The resolve stage (see the module doc), in this order: contacts and resets (parallel over
/// fishes), fish overlaps, eating and hooking in slot order, swallowing in prey order.
/// `buffers` are the stage's own index of the rocks and its list of each fish's outcome, kept
/// across steps.
pub fn resolve(m: &WorldModel, s: &mut WorldState, index: &mut Index, buffers: &mut Buffers) {
    let species = &m.species;
    let (tank, rocks) = (&m.tank, &m.rocks);
    let max_bl = m.max_body_length();
    let Buffers { rocks: rock_index, outcomes, overlaps } = buffers;
    rock_index.update(rocks, tank.size.x, tank.size.y, 2.0 * max_bl.max(0.1));
    let rock_index = &*rock_index;
    let poses = index.poses_mut(s.fish.len());
    s.fish
        .par_iter_mut()
        .zip(s.bodies.par_iter_mut())
        .zip(poses.par_iter_mut())
        .map(|((f, body), pose)| {
            let sp = &species[f.species];
            if !f.alive {
                return (0, 0, false);
            }
            if !finite(body) {
                respawn(&sp.body, f.last_com, body);
                *pose = Pose::of(&sp.body, body);
                return (0, 0, true);
            }
            let bl = sp.body.length;
            let margin = CONTACT_MARGIN_BL * bl;
            let com = crate::body::frame::com(&sp.body, body);
            let (contacts, inside) = NEAR_ROCKS.with_borrow_mut(|(ids, near)| {
                ids.clear();
                rock_index.near(com.x, com.y, 1.2 * bl, ids);
                near.clear();
                near.extend(ids.iter().map(|&r| rocks[r as usize]).filter(|r| {
                    let (c, rad) = r.bounding_sphere();
                    c.distance(com) < rad + 1.2 * bl
                }));
                // Far from every rock, above a flat seabed and inside the walls and the surface
                // by more than the margin, no node has a contact to resolve: `resolve_point`
                // would change nothing (most fishes, most steps).
                if near.is_empty() && clear_of_the_box(tank, margin, &body.x) {
                    return (0, 0);
                }
                let mut contacts = 0;
                for k in 0..NODES {
                    let (_, rock) = water::resolve_point(tank, near, margin, &mut body.x[k], &mut body.v[k]);
                    contacts += u64::from(rock);
                }
                let inside =
                    (0..NODES).filter(|&k| near.iter().any(|r| r.distance(body.x[k]).0 < 0.0)).count();
                (contacts, inside)
            });
            // Measured here, where the body has just been read, for the next step's stages.
            *pose = Pose::of(&sp.body, body);
            f.last_com = pose.com;
            (contacts, inside as u64, false)
        })
        .collect_into_vec(outcomes);
    // The fish grid and what others will see of each fish next step, from where the fishes
    // are now (the next perceive stage reads both; the overlaps and the suction below query
    // them).
    index.refresh_fishes(species, &s.fish, &s.bodies, tank.size, m.visibility);
    for (i, (contacts, inside, reset)) in outcomes.drain(..).enumerate() {
        s.health.rock_contacts += contacts;
        s.health.obstacle_penetrations += u64::from(inside > 0);
        let id = s.fish[i].id(i);
        if inside > 0 {
            s.events.push(WorldEvent::ObstaclePenetration { fish: id });
        }
        if reset {
            s.health.nonfinite_resets += 1;
            s.events.push(WorldEvent::NonFiniteReset { fish: id });
        }
    }
    fish_contacts(m, s, index, overlaps);
    eat(m, s, index);
    swallow_prey(m, s, index);
}

/// Whether a body's node positions and velocities are all finite.
pub(crate) fn finite(body: &BodyState) -> bool {
    body.x.iter().chain(body.v.iter()).all(|p| p.is_finite())
}

/// The non-finite reset: `body` put back at rest in its rest shape at `com`, heading +x, its
/// energy accounts and (where finite) its muscle contractions kept.
pub(crate) fn respawn(model: &BodyModel, com: DVec3, body: &mut BodyState) {
    let fresh = model.spawn(com, DVec3::X);
    let contraction =
        if body.contraction.iter().all(|c| c.is_finite()) { body.contraction } else { fresh.contraction };
    let energy = body.energy;
    *body = fresh;
    body.contraction = contraction;
    body.energy = energy;
}

/// Food and bait at open mouths, in slot order: food is eaten (`FoodEaten`), the bait hooks
/// the fish (`Hooked`).
fn eat(m: &WorldModel, s: &mut WorldState, index: &Index) {
    let mut near = Vec::new();
    for i in 0..s.fish.len() {
        let f = &s.fish[i];
        if !f.alive || !f.mouth_open {
            continue;
        }
        let sp = &m.species[f.species];
        let mouth = s.bodies[i].x[SNOUT];
        let r = sp.traits.eat_radius_bl * sp.body.length;
        near.clear();
        index.food.query(mouth, r + 0.5, &mut near);
        let fid = f.id(i);
        for &k in &near {
            let k = k as usize;
            let p = &s.food.particles[k];
            if !p.alive || p.pos.distance(mouth) > r {
                continue;
            }
            if p.bait {
                hook_fish(s, fid);
            } else {
                let food = s.food.id(k);
                s.food.remove(food);
                s.events.push(WorldEvent::FoodEaten { fish: fid, food });
            }
        }
    }
}

/// Ties a fish to the hook by its mouth (what sucking in the bait does), if the hook holds no
/// fish yet; the bait is used up.
pub fn hook_fish(s: &mut WorldState, id: crate::fish::FishId) {
    if let Some(h) = s.hook.as_mut() {
        if h.hooked.is_none() {
            h.hooked = Some(id);
            if let Some(b) = h.bait.take() {
                s.food.remove(b);
            }
            s.events.push(WorldEvent::Hooked { fish: id });
        }
    }
}

/// Prey at an open predator mouth are swallowed, in prey order and, for a prey at two mouths,
/// by the first predator: each is removed (its slot freed) and `PreyEaten` emitted.
fn swallow_prey(m: &WorldModel, s: &mut WorldState, index: &mut Index) {
    let mut pulls = Vec::new();
    suction_pulls(m, s, index, &mut pulls);
    for p in pulls {
        let (i, j) = (p.predator as usize, p.prey as usize);
        let sp = &m.species[s.fish[i].species];
        if !s.fish[j].alive
            || !suction::at_mouth(sp.traits.eat_radius_bl * sp.body.length, p.mouth, &s.bodies[j])
        {
            continue;
        }
        let (predator, prey) = (s.fish[i].id(i), s.fish[j].id(j));
        super::remove_slot(s, j);
        if let Some(look) = index.look_mut(j) {
            look.alive = false;
        }
        s.events.push(WorldEvent::PreyEaten { predator, prey });
    }
}

/// Counts fishes whose bodies overlap: two fishes are in contact when any of their sample
/// points (snout, centres of R2 and R4, tail tip) come within a tenth of their mean body
/// length. An event is recorded as a pair comes into contact. Pairs come from the spatial
/// index, never from all pairs: first, in parallel, which fishes overlap one of a higher
/// slot (`overlaps`, by the grid's order); then their pairs, in the grid's order (the set of
/// pairs is the same in any order).
fn fish_contacts(m: &WorldModel, s: &mut WorldState, index: &Index, overlaps: &mut Vec<bool>) {
    let max_bl = m.max_body_length();
    let (looks, order) = (index.looks(), index.fish.slot_order());
    // The fishes of a higher slot that fish `i` (at `a`) overlaps, from the grid's `near`.
    let partners = |a: &Look, i: usize, near: &mut Vec<u32>| {
        near.clear();
        if a.alive {
            index.fish.query_slots(a.com, 1.5 * max_bl, near);
        }
        near.retain(|&q| {
            let (b, j) = (&looks[q as usize], order[q as usize] as usize);
            let r = 0.05 * (a.length + b.length);
            j > i
                && b.alive
                && a.samples.iter().any(|p| b.samples.iter().any(|q| p.distance_squared(*q) < r * r))
        });
    };
    looks
        .par_iter()
        .zip(order.par_iter())
        .map(|(a, &i)| {
            NEAR_FISH.with_borrow_mut(|near| {
                partners(a, i as usize, near);
                !near.is_empty()
            })
        })
        .collect_into_vec(overlaps);
    let mut now = BTreeSet::new();
    let mut near = Vec::new();
    for (k, _) in overlaps.iter().enumerate().filter(|(_, &o)| o) {
        let i = order[k] as usize;
        partners(&looks[k], i, &mut near);
        now.extend(near.iter().map(|&q| (i as u32, order[q as usize])));
    }
    for &(i, j) in now.difference(&s.fish_touching) {
        let (a, b) = (s.fish[i as usize].id(i as usize), s.fish[j as usize].id(j as usize));
        s.health.fish_interpenetrations += 1;
        s.events.push(WorldEvent::FishInterpenetration { a, b });
    }
    s.fish_touching = now;
}
