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

/// The centre of ring `r` (0-based: 0 is R1) of a body at positions `x`.
pub fn ring_mean(x: &[DVec3; NODES], r: usize) -> DVec3 {
    let o = ring(r);
    (x[o] + x[o + 1] + x[o + 2] + x[o + 3]) * 0.25
}

/// Whether a body at positions `x` is folded onto itself: its head (the snout against ring
/// R2's centre) pointing more than 90° from its tail (ring R3's centre against ring R5's)
/// (`docs/physics.md`, "C-starts").
pub fn folded(x: &[DVec3; NODES]) -> bool {
    (x[SNOUT] - ring_mean(x, 1)).dot(ring_mean(x, 2) - ring_mean(x, 4)) < 0.0
}

impl BodyFrame {
    /// Measures the frame of `st`.
    pub fn of(model: &BodyModel, st: &BodyState) -> Self {
        let x = &st.x;
        let com = com(model, st);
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

/// A body's frame, the velocity of its centre of mass and its snout, measured once a step
/// from its nodes (by the resolve stage, where the body has just been read) for the stages
/// that steer it (mind, behave, motor), so that each does not read the body's nodes again:
/// the same values, bit for bit, as [`BodyFrame::of`], [`com_velocity`] and the snout node.
/// 120 bytes: the frame's up axis is not kept but made again from the forward and left axes,
/// exactly as [`BodyFrame::of`] makes it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Centre of mass, metres.
    pub com: DVec3,
    /// The frame's unit forward axis.
    pub forward: DVec3,
    /// The frame's unit left axis.
    pub left: DVec3,
    /// Velocity of its centre of mass, metres per second.
    pub velocity: DVec3,
    /// Position of its snout node, metres.
    pub snout: DVec3,
}

impl Pose {
    /// Measures the pose of `st`.
    pub fn of(model: &BodyModel, st: &BodyState) -> Self {
        let f = BodyFrame::of(model, st);
        Self {
            com: f.com,
            forward: f.forward,
            left: f.left,
            velocity: com_velocity(model, st),
            snout: st.x[SNOUT],
        }
    }

    /// The body's frame: [`BodyFrame::of`] the body this pose was measured from.
    pub fn frame(&self) -> BodyFrame {
        BodyFrame { com: self.com, forward: self.forward, left: self.left, up: self.forward.cross(self.left) }
    }
}

impl Default for Pose {
    fn default() -> Self {
        Self {
            com: DVec3::ZERO,
            forward: DVec3::X,
            left: DVec3::Y,
            velocity: DVec3::ZERO,
            snout: DVec3::ZERO,
        }
    }
}

/// The centre of mass (mass-weighted mean of the node positions), as [`BodyFrame::of`]
/// measures it.
pub fn com(model: &BodyModel, st: &BodyState) -> DVec3 {
    (0..NODES).map(|i| st.x[i] * model.mass[i]).sum::<DVec3>() / model.total_mass
}

/// Mass-weighted mean node velocity.
pub fn com_velocity(model: &BodyModel, st: &BodyState) -> DVec3 {
    (0..NODES).map(|i| st.v[i] * model.mass[i]).sum::<DVec3>() / model.total_mass
}
