//! The water volume (DESIGN §8): a box from the seabed up to the surface, and the contacts
//! that keep every node inside it and outside the rocks.

use glam::DVec3;
use serde::{Deserialize, Serialize};

use super::obstacles::Rock;

/// The seabed: flat, or a height field over the box's floor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum Seabed {
    /// Flat at height `z`, metres.
    Flat { z: f64 },
    /// Heights (metres) on an `nx` × `ny` grid spanning the box's floor, row-major in x,
    /// bilinearly interpolated.
    Heights { nx: usize, ny: usize, heights: Vec<f64> },
}

impl Default for Seabed {
    fn default() -> Self {
        Seabed::Flat { z: 0.0 }
    }
}

/// The bounded water volume: x in [0, size.x], y in [0, size.y], seabed up to the surface at
/// z = size.z.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Tank {
    /// Extent, metres.
    pub size: DVec3,
    pub seabed: Seabed,
    /// Fraction of a node's sliding velocity kept at each contact step (1: frictionless).
    pub friction_keep: f64,
}

impl Default for Tank {
    fn default() -> Self {
        Self { size: DVec3::new(20.0, 20.0, 10.0), seabed: Seabed::default(), friction_keep: 0.8 }
    }
}

impl Tank {
    /// Height of the seabed under (x, y) and its upward normal.
    pub fn seabed_at(&self, x: f64, y: f64) -> (f64, DVec3) {
        match &self.seabed {
            Seabed::Flat { z } => (*z, DVec3::Z),
            Seabed::Heights { nx, ny, heights } => {
                let (nx, ny) = (*nx, *ny);
                if nx < 2 || ny < 2 || heights.len() != nx * ny {
                    return (0.0, DVec3::Z);
                }
                let gx = (x / self.size.x).clamp(0.0, 1.0) * (nx - 1) as f64;
                let gy = (y / self.size.y).clamp(0.0, 1.0) * (ny - 1) as f64;
                let (i, j) = ((gx as usize).min(nx - 2), (gy as usize).min(ny - 2));
                let (fx, fy) = (gx - i as f64, gy - j as f64);
                let h = |a: usize, b: usize| heights[b * nx + a];
                let (h00, h10, h01, h11) = (h(i, j), h(i + 1, j), h(i, j + 1), h(i + 1, j + 1));
                let z = h00 * (1.0 - fx) * (1.0 - fy)
                    + h10 * fx * (1.0 - fy)
                    + h01 * (1.0 - fx) * fy
                    + h11 * fx * fy;
                let cx = self.size.x / (nx - 1) as f64;
                let cy = self.size.y / (ny - 1) as f64;
                let dzdx = ((h10 - h00) * (1.0 - fy) + (h11 - h01) * fy) / cx;
                let dzdy = ((h01 - h00) * (1.0 - fx) + (h11 - h10) * fx) / cy;
                (z, DVec3::new(-dzdx, -dzdy, 1.0).normalize())
            }
        }
    }

    /// Depth of the water column (surface height), metres.
    pub fn depth(&self) -> f64 {
        self.size.z
    }

    /// True if `p` is inside the water (above the seabed, below the surface, within the walls).
    pub fn contains(&self, p: DVec3) -> bool {
        p.x >= 0.0
            && p.y >= 0.0
            && p.x <= self.size.x
            && p.y <= self.size.y
            && p.z <= self.size.z
            && p.z >= self.seabed_at(p.x, p.y).0
    }
}

/// Resolves the contacts of one moving point: pushes it out of the seabed, the surface, the
/// walls and any rock by `margin`, removes its velocity into the contact and keeps
/// `friction_keep` of its sliding velocity. Returns true if any contact was resolved and
/// whether a rock was involved.
pub fn resolve_point(tank: &Tank, rocks: &[Rock], margin: f64, x: &mut DVec3, v: &mut DVec3) -> (bool, bool) {
    let mut touched = false;
    let mut rock_touched = false;
    let push = |x: &mut DVec3, v: &mut DVec3, n: DVec3, depth: f64| {
        *x += n * depth;
        let vn = v.dot(n);
        if vn < 0.0 {
            *v -= n * vn;
            let vt = *v;
            *v = vt * tank.friction_keep;
        }
    };
    // Rocks first; the box last, so the box always wins.
    for r in rocks {
        let (d, n) = r.distance(*x);
        if d < margin {
            push(x, v, n, margin - d);
            touched = true;
            rock_touched = true;
        }
    }
    let (floor, up) = tank.seabed_at(x.x, x.y);
    if x.z < floor + margin {
        let depth = (floor + margin - x.z) * up.z;
        push(x, v, up, depth);
        x.z = x.z.max(floor + margin);
        touched = true;
    }
    let walls = [
        (DVec3::X, margin - x.x),
        (-DVec3::X, x.x - (tank.size.x - margin)),
        (DVec3::Y, margin - x.y),
        (-DVec3::Y, x.y - (tank.size.y - margin)),
        (-DVec3::Z, x.z - (tank.size.z - margin)),
    ];
    for (n, depth) in walls {
        if depth > 0.0 {
            push(x, v, n, depth);
            touched = true;
        }
    }
    (touched, rock_touched)
}
