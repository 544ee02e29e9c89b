//! Suck-in of prey (paper §6.1: to suck in prey the fish "opens its mouth and, while the mouth
//! is open, exerts vacuum forces on fishes", added to their external nodal forces).
//!
//! An open predator mouth draws water in, and a prey fish in that flow is carried towards the
//! mouth: each of the prey's nodes within the suction's reach in front of the mouth
//! ([`SpeciesTraits::prey_suction_radius_bl`] of the predator's length) feels the drag of water
//! flowing to the mouth at [`SpeciesTraits::suction_speed_bl`] times `1 − l/reach` (`l` the
//! node's distance from the mouth), relaxing its speed towards that flow in [`SUCTION_TAU_S`].
//! The force acts on the prey only: nothing pushes the predator, which gets there by its own
//! muscles. A prey with a node within [`SpeciesTraits::eat_radius_bl`] of the open mouth is
//! swallowed whole: it is removed from the world and [`super::WorldEvent::PreyEaten`] is
//! emitted. Who may swallow whom: a fish of a predator species, a fish of any other species
//! shorter than [`MAX_PREY_LENGTH_RATIO`] of its own length.

use glam::DVec3;

use super::{SpeciesTraits, World};
use crate::body::integrate::External;
use crate::body::topology::{NODES, SNOUT};
use crate::body::{BodyFrame, BodyModel, BodyState};
use crate::scene::model::Kind;

/// Seconds in which the suction's flow drags a prey node up to the flow's speed (a choice: the
/// paper gives no figure; a fifth of a second makes a prey within reach hard to escape, as the
/// paper's suck-in is).
pub const SUCTION_TAU_S: f64 = 0.2;
/// A predator swallows only fishes shorter than this fraction of its own body length.
pub const MAX_PREY_LENGTH_RATIO: f64 = 0.6;

/// The suction of one open predator mouth on one prey, for one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pull {
    /// Slots of the predator and the prey.
    pub predator: u32,
    pub prey: u32,
    pub mouth: DVec3,
    pub forward: DVec3,
    /// Reach, metres.
    pub radius: f64,
    /// Flow speed at the mouth, metres per second.
    pub speed: f64,
}

/// Whether a fish of species `a` (`kind_a`, length `len_a`) may swallow one of species `b`.
pub fn can_swallow(kind_a: Kind, len_a: f64, kind_b: Kind, len_b: f64) -> bool {
    kind_a == Kind::Predator && kind_b != Kind::Predator && len_b < MAX_PREY_LENGTH_RATIO * len_a
}

fn kind_of(w: &World, species: usize) -> Kind {
    w.species_minds.get(species).map_or(Kind::Pacifist, |m| m.kind)
}

/// Every pull of this step, by open predator mouths on the prey near them (from the spatial
/// index of fish centres), ordered by prey, then predator.
pub(super) fn pulls(w: &World) -> Vec<Pull> {
    let mut out = Vec::new();
    let mut near = Vec::new();
    let max_bl = super::max_body_length(&w.species);
    for (i, f) in w.fish.iter().enumerate().filter(|(_, f)| f.alive && f.mouth_open) {
        let sp = &w.species[f.species];
        if kind_of(w, f.species) != Kind::Predator {
            continue;
        }
        let bl = sp.body.length;
        let mouth = f.body.x[SNOUT];
        let radius = sp.traits.prey_suction_radius_bl * bl;
        let forward = BodyFrame::of(&sp.body, &f.body).forward;
        near.clear();
        w.fish_grid.query(mouth, radius + max_bl, &mut near);
        near.sort_unstable();
        for &j in &near {
            let g = &w.fish[j as usize];
            let gl = w.species[g.species].body.length;
            if !g.alive || !can_swallow(Kind::Predator, bl, kind_of(w, g.species), gl) {
                continue;
            }
            out.push(Pull {
                predator: i as u32,
                prey: j,
                mouth,
                forward,
                radius,
                speed: sp.traits.suction_speed_bl * bl,
            });
        }
    }
    out.sort_by_key(|p| (p.prey, p.predator));
    out
}

/// Adds the suction force of `pull` on the prey's nodes to its active (fin) forces.
pub(super) fn apply(pull: &Pull, model: &BodyModel, st: &BodyState, out: &mut External) {
    for k in 0..NODES {
        let r = pull.mouth - st.x[k];
        let l = r.length();
        if l >= pull.radius || l <= 1e-9 || (-r).dot(pull.forward) < 0.0 {
            continue;
        }
        let dir = r / l;
        let flow = pull.speed * (1.0 - l / pull.radius);
        let slip = flow - st.v[k].dot(dir);
        if slip > 0.0 {
            out.fins[k] += dir * (model.mass[k] * slip / SUCTION_TAU_S);
        }
    }
}

/// Whether the prey `st` is at the open mouth of `traits`' fish of length `length`: one of its
/// nodes within the eat radius.
pub(super) fn at_mouth(traits: &SpeciesTraits, length: f64, mouth: DVec3, st: &BodyState) -> bool {
    let r = traits.eat_radius_bl * length;
    st.x.iter().any(|x| x.distance(mouth) <= r)
}
