//! The body's own frame, measured from its nodes: centre of mass, forward, up and left axes.

use glam::DVec3;

use super::model::{BodyModel, BodyState};
use super::topology::{ring, NODES, SNOUT};

/// An orthonormal frame attached to the front of the body (snout and rings R1–R2, which the
/// swimming muscles do not bend).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyFrame {
    /// Centre of mass of all 23 nodes, world units (metres).
    pub com: DVec3,
    /// Unit forward axis: from the mean of ring R2 to the snout.
    pub forward: DVec3,
    /// Unit left axis, perpendicular to `forward` and `up`.
    pub left: DVec3,
    /// Unit up (dorsal) axis, from R1–R2's bottom corners to their top corners, made
    /// orthogonal to `forward`.
    pub up: DVec3,
}

fn ring_mean(x: &[DVec3; NODES], r: usize) -> DVec3 {
    let o = ring(r);
    (x[o] + x[o + 1] + x[o + 2] + x[o + 3]) * 0.25
}

impl BodyFrame {
    /// Measures the frame of `st`.
    pub fn of(model: &BodyModel, st: &BodyState) -> Self {
        let x = &st.x;
        let com = (0..NODES).map(|i| x[i] * model.mass[i]).sum::<DVec3>() / model.total_mass;
        let forward = (x[SNOUT] - ring_mean(x, 1)).try_normalize().unwrap_or(DVec3::X);
        // Up: top corners minus bottom corners of R1 and R2.
        let (o1, o2) = (ring(0), ring(1));
        let up_raw =
            (x[o1] + x[o1 + 1] + x[o2] + x[o2 + 1]) - (x[o1 + 2] + x[o1 + 3] + x[o2 + 2] + x[o2 + 3]);
        let left = up_raw.cross(forward).try_normalize().unwrap_or(DVec3::Y);
        let up = forward.cross(left);
        Self { com, forward, left, up }
    }

    /// Roll angle, radians: positive when the fish leans to its right (left side up).
    pub fn roll(&self) -> f64 {
        // Angle between the body's up axis and the vertical plane through the forward axis.
        let lateral = DVec3::Z.cross(self.forward).try_normalize().unwrap_or(DVec3::Y);
        let s = self.up.dot(lateral);
        let c = self.up.dot(self.forward.cross(lateral));
        -s.atan2(c)
    }

    /// Pitch angle, radians: positive nose up.
    pub fn pitch(&self) -> f64 {
        self.forward.z.clamp(-1.0, 1.0).asin()
    }

    /// Heading angle in the horizontal plane, radians (counter-clockwise from +x).
    pub fn yaw(&self) -> f64 {
        self.forward.y.atan2(self.forward.x)
    }
}

/// Mass-weighted mean node velocity.
pub fn com_velocity(model: &BodyModel, st: &BodyState) -> DVec3 {
    (0..NODES).map(|i| st.v[i] * model.mass[i]).sum::<DVec3>() / model.total_mass
}
