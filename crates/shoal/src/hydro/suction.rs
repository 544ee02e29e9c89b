//! Suck-in of prey (paper §6.1: to suck in prey the fish "opens its mouth and, while the mouth
//! is open, exerts vacuum forces on fishes", added to their external nodal forces), with the
//! flow of real suction feeders.
//!
//! An open predator mouth draws water in, and a prey fish in that flow is carried towards the
//! mouth. The flow is set by the mouth's gape `D` ([`crate::species::SpeciesTraits::gape_bl`]
//! of the predator's length) and its speed `u₀` at the mouth
//! ([`crate::species::SpeciesTraits::suction_speed_bl`] of the predator's length, times the
//! species' [`crate::species::SpeciesTraits::suction_scale`]): at a distance `x` from the mouth
//! the water flows towards it at
//!
//! `u(x) = u₀ / (1 + (x / (`[`FLOW_SCALE_GAPES`]` · D))³)`,
//!
//! the steep fall-off that particle image velocimetry of suction-feeding bluegill shows (Day,
//! Higham, Cheer & Wainwright 2005, J. Exp. Biol. 208:2661): the speed half a gape in front of
//! the mouth is 1/3.6 of the speed at the mouth, and the flow is significant (over 5 % of it)
//! only within about one gape; the same profile holds along the centre line and at angles to
//! it, so it is taken as a function of the distance alone, in front of the mouth. Beyond
//! [`REACH_GAPES`] gapes (under 1 % of `u₀`) nothing is pulled.
//!
//! Each prey node in that flow feels the drag of the water: its velocity towards the mouth
//! relaxes to the flow's speed in [`SUCTION_TAU_S`] (a node moving away feels the drag of the
//! moving water alone, `m·u/τ`: its face forces already pay that of still water). **The reaction** is on the predator: the
//! water it draws pulls the prey only because the predator's head pushes the water, so the
//! predator's head (snout and first ring, by mass) feels the opposite of the whole pull on the
//! prey, and is drawn toward what it sucks; the pair's momentum is unchanged by the suction.
//! A prey with a node within [`crate::species::SpeciesTraits::eat_radius_bl`] of the open
//! mouth is swallowed whole (the parcel of water a bluegill ingests reaches about a gape in
//! front of its mouth, Day et al. 2005): it is removed from the world and
//! [`crate::world::WorldEvent::PreyEaten`] is emitted. Who may swallow whom: a fish of a
//! predator species, a fish of any other species shorter than
//! [`crate::world::contacts::MAX_PREY_LENGTH_RATIO`] of its own length.
//!
//! What is left out: a real strike's flow lasts tens of milliseconds, peaking as the gape
//! does; here it flows for as long as the mouth is open, at its peak.

use glam::DVec3;

use crate::body::integrate::External;
use crate::body::topology::NODES;
use crate::body::{BodyModel, BodyState};

/// Seconds in which the suction's flow drags a prey node up to the flow's speed (a choice: the
/// paper gives no figure; a fifth of a second makes a prey within reach hard to escape, as the
/// paper's suck-in is).
pub const SUCTION_TAU_S: f64 = 0.2;

/// The distance, in gapes, at which the flow has fallen to half its speed at the mouth: fitted
/// to Day et al. (2005)'s bluegill, whose flow half a gape out is 1/3.6 of that at the mouth
/// and about 5 % one gape out (this law gives 1/3.59 and 4.6 %).
pub const FLOW_SCALE_GAPES: f64 = 0.364;

/// The suction's reach in gapes: beyond it the flow is under 1 % of its speed at the mouth
/// (0.6 % at two gapes) and nothing is pulled.
pub const REACH_GAPES: f64 = 2.0;

/// The flow's speed towards a mouth of gape `gape` metres drawing water in at `mouth_speed`
/// metres per second, at `distance` metres from it.
pub fn flow_speed(mouth_speed: f64, gape: f64, distance: f64) -> f64 {
    let q = distance / (FLOW_SCALE_GAPES * gape);
    mouth_speed / (1.0 + q * q * q)
}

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
    /// The mouth's gape (diameter), metres.
    pub gape: f64,
    /// Flow speed at the mouth, metres per second.
    pub speed: f64,
    /// The whole force on the prey this step, newtons ([`total`] of its nodes' forces): the
    /// predator's head feels its opposite.
    pub total: DVec3,
}

impl Pull {
    /// Reach, metres: [`REACH_GAPES`] gapes.
    pub fn reach(&self) -> f64 {
        REACH_GAPES * self.gape
    }
}

/// The suction's force on each node of the prey `st` (`model` its body), handed to `f` with the
/// node's index.
fn node_forces(pull: &Pull, model: &BodyModel, st: &BodyState, mut f: impl FnMut(usize, DVec3)) {
    let reach = pull.reach();
    for k in 0..NODES {
        let r = pull.mouth - st.x[k];
        let l = r.length();
        if l >= reach || l <= 1e-9 || (-r).dot(pull.forward) < 0.0 {
            continue;
        }
        let dir = r / l;
        // A node moving away from the mouth already pays the drag of still water in its face
        // forces: the flow adds only its own drag, that of water moving at `flow`.
        let slip = flow_speed(pull.speed, pull.gape, l) - st.v[k].dot(dir).max(0.0);
        if slip > 0.0 {
            f(k, dir * (model.mass[k] * slip / SUCTION_TAU_S));
        }
    }
}

/// The whole force of `pull` on the prey `st`, newtons.
pub fn total(pull: &Pull, model: &BodyModel, st: &BodyState) -> DVec3 {
    let mut sum = DVec3::ZERO;
    node_forces(pull, model, st, |_, f| sum += f);
    sum
}

/// Adds the suction force of `pull` on the prey's nodes to its active (fin) forces.
pub fn apply(pull: &Pull, model: &BodyModel, st: &BodyState, out: &mut External) {
    node_forces(pull, model, st, |k, f| out.fins[k] += f);
}

/// Adds the reaction of `pull` to the predator's active forces: the opposite of its whole pull
/// on the prey ([`Pull::total`]), shared by the head (the snout and ring R1) by mass.
pub fn apply_reaction(pull: &Pull, model: &BodyModel, out: &mut External) {
    super::add_to_head(model, -pull.total, &mut out.fins);
}

/// Whether the prey `st` is at an open mouth: one of its nodes within `eat_radius` metres.
pub fn at_mouth(eat_radius: f64, mouth: DVec3, st: &BodyState) -> bool {
    st.x.iter().any(|x| x.distance(mouth) <= eat_radius)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_flow_falls_off_as_measured_in_bluegill() {
        // Day et al. (2005): a half gape out the flow is 1/3.6 of the mouth's; about 5 % one
        // gape out.
        let (u0, d) = (1.5, 0.06);
        assert!((u0 / flow_speed(u0, d, 0.5 * d) - 3.6).abs() < 0.05);
        let one = flow_speed(u0, d, d) / u0;
        assert!((0.04..0.06).contains(&one), "{one}");
        assert!(flow_speed(u0, d, REACH_GAPES * d) / u0 < 0.01);
    }
}
