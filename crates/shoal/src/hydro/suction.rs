//! Suck-in of prey (paper §6.1: to suck in prey the fish "opens its mouth and, while the mouth
//! is open, exerts vacuum forces on fishes", added to their external nodal forces).
//!
//! An open predator mouth draws water in, and a prey fish in that flow is carried towards the
//! mouth: each of the prey's nodes within the suction's reach in front of the mouth
//! ([`crate::species::SpeciesTraits::prey_suction_radius_bl`] of the predator's length) feels the drag of water
//! flowing to the mouth at [`crate::species::SpeciesTraits::suction_speed_bl`] times `1 − l/reach` (`l` the
//! node's distance from the mouth), relaxing its speed towards that flow in [`SUCTION_TAU_S`].
//! The force acts on the prey only: nothing pushes the predator, which gets there by its own
//! muscles. A prey with a node within [`crate::species::SpeciesTraits::eat_radius_bl`] of the open mouth is
//! swallowed whole: it is removed from the world and [`crate::world::WorldEvent::PreyEaten`] is
//! emitted. Who may swallow whom: a fish of a predator species, a fish of any other species
//! shorter than [`crate::world::contacts::MAX_PREY_LENGTH_RATIO`] of its own length.

use glam::DVec3;

use crate::body::integrate::External;
use crate::body::topology::NODES;
use crate::body::{BodyModel, BodyState};

/// Seconds in which the suction's flow drags a prey node up to the flow's speed (a choice: the
/// paper gives no figure; a fifth of a second makes a prey within reach hard to escape, as the
/// paper's suck-in is).
pub const SUCTION_TAU_S: f64 = 0.2;

/// The suction of one open predator mouth on one prey, for one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pull {
    /// Slot of the predator whose mouth is open.
    pub predator: u32,
    /// Slot of the prey it pulls.
    pub prey: u32,
    /// The predator's snout (mouth) position, metres.
    pub mouth: DVec3,
    /// The predator's unit forward axis: only prey nodes in front of the mouth are pulled.
    pub forward: DVec3,
    /// Reach, metres.
    pub radius: f64,
    /// Flow speed at the mouth, metres per second.
    pub speed: f64,
}

/// Adds the suction force of `pull` on the prey's nodes to its active (fin) forces.
pub fn apply(pull: &Pull, model: &BodyModel, st: &BodyState, out: &mut External) {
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

/// Whether the prey `st` is at an open mouth: one of its nodes within `eat_radius` metres.
pub fn at_mouth(eat_radius: f64, mouth: DVec3, st: &BodyState) -> bool {
    st.x.iter().any(|x| x.distance(mouth) <= eat_radius)
}
