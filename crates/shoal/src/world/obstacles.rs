//! Static obstacles (paper §1, benchmark of §7; DESIGN §8): rocks as spheres, capsules and
//! boxes, with signed distances for contacts and segment tests for occlusion and shade.

use glam::DVec3;
use serde::{Deserialize, Serialize};

/// The shape of a rock.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "shape", rename_all = "lowercase")]
pub enum Rock {
    Sphere {
        centre: DVec3,
        radius: f64,
    },
    /// A cylinder with hemispherical ends from `a` to `b`.
    Capsule {
        a: DVec3,
        b: DVec3,
        radius: f64,
    },
    /// A box of half extents `half`, turned by `yaw` radians about the vertical.
    Box {
        centre: DVec3,
        half: DVec3,
        yaw: f64,
    },
}

impl Rock {
    /// Signed distance from `p` to the surface (negative inside), metres, and the outward
    /// unit normal of the nearest surface point.
    pub fn distance(&self, p: DVec3) -> (f64, DVec3) {
        match *self {
            Rock::Sphere { centre, radius } => {
                let d = p - centre;
                let l = d.length();
                (l - radius, if l > 0.0 { d / l } else { DVec3::Z })
            }
            Rock::Capsule { a, b, radius } => {
                let q = closest_on_segment(a, b, p);
                let d = p - q;
                let l = d.length();
                (l - radius, if l > 0.0 { d / l } else { DVec3::Z })
            }
            Rock::Box { centre, half, yaw } => {
                let (c, s) = (yaw.cos(), yaw.sin());
                let d = p - centre;
                let local = DVec3::new(c * d.x + s * d.y, -s * d.x + c * d.y, d.z);
                let q = local.abs() - half;
                let outside = q.max(DVec3::ZERO);
                let (dist, n_local) = if outside.length_squared() > 0.0 {
                    let l = outside.length();
                    (l, (outside / l) * local.signum())
                } else {
                    // Inside: nearest face.
                    let (axis, m) = if q.x >= q.y && q.x >= q.z {
                        (DVec3::X, q.x)
                    } else if q.y >= q.z {
                        (DVec3::Y, q.y)
                    } else {
                        (DVec3::Z, q.z)
                    };
                    (m, axis * local.signum())
                };
                let n = DVec3::new(c * n_local.x - s * n_local.y, s * n_local.x + c * n_local.y, n_local.z);
                (dist, n)
            }
        }
    }

    /// A sphere containing the rock: centre and radius.
    pub fn bounding_sphere(&self) -> (DVec3, f64) {
        match *self {
            Rock::Sphere { centre, radius } => (centre, radius),
            Rock::Capsule { a, b, radius } => ((a + b) * 0.5, a.distance(b) * 0.5 + radius),
            Rock::Box { centre, half, .. } => (centre, half.length()),
        }
    }

    /// True if the segment from `p` to `q` passes through the rock.
    pub fn blocks(&self, p: DVec3, q: DVec3) -> bool {
        let (c, r) = self.bounding_sphere();
        if closest_on_segment(p, q, c).distance_squared(c) > r * r {
            return false;
        }
        match *self {
            Rock::Sphere { centre, radius } => closest_on_segment(p, q, centre).distance(centre) < radius,
            Rock::Capsule { a, b, radius } => segment_distance(p, q, a, b) < radius,
            Rock::Box { centre, half, yaw } => {
                let (c, s) = (yaw.cos(), yaw.sin());
                let to_local = |x: DVec3| {
                    let d = x - centre;
                    DVec3::new(c * d.x + s * d.y, -s * d.x + c * d.y, d.z)
                };
                segment_hits_aabb(to_local(p), to_local(q), half)
            }
        }
    }
}

/// The point of segment `a`–`b` nearest to `p`.
pub fn closest_on_segment(a: DVec3, b: DVec3, p: DVec3) -> DVec3 {
    let ab = b - a;
    let l2 = ab.length_squared();
    if l2 <= 0.0 {
        return a;
    }
    a + ab * ((p - a).dot(ab) / l2).clamp(0.0, 1.0)
}

/// Distance between segments `p`–`q` and `a`–`b` (Ericson, Real-Time Collision Detection §5.1.9).
pub fn segment_distance(p: DVec3, q: DVec3, a: DVec3, b: DVec3) -> f64 {
    let d1 = q - p;
    let d2 = b - a;
    let r = p - a;
    let (aa, e, f) = (d1.dot(d1), d2.dot(d2), d2.dot(r));
    let (s, t);
    if aa <= 1e-18 && e <= 1e-18 {
        return p.distance(a);
    }
    if aa <= 1e-18 {
        s = 0.0;
        t = (f / e).clamp(0.0, 1.0);
    } else {
        let c = d1.dot(r);
        if e <= 1e-18 {
            t = 0.0;
            s = (-c / aa).clamp(0.0, 1.0);
        } else {
            let bb = d1.dot(d2);
            let denom = aa * e - bb * bb;
            let mut s0 = if denom > 1e-18 { ((bb * f - c * e) / denom).clamp(0.0, 1.0) } else { 0.0 };
            let mut t0 = (bb * s0 + f) / e;
            if t0 < 0.0 {
                t0 = 0.0;
                s0 = (-c / aa).clamp(0.0, 1.0);
            } else if t0 > 1.0 {
                t0 = 1.0;
                s0 = ((bb - c) / aa).clamp(0.0, 1.0);
            }
            s = s0;
            t = t0;
        }
    }
    (p + d1 * s).distance(a + d2 * t)
}

/// Slab test of segment `p`–`q` against the box |x| ≤ half.
fn segment_hits_aabb(p: DVec3, q: DVec3, half: DVec3) -> bool {
    let d = q - p;
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for k in 0..3 {
        let (pk, dk, hk) = (p[k], d[k], half[k]);
        if dk.abs() < 1e-15 {
            if pk.abs() > hk {
                return false;
            }
        } else {
            let (mut a, mut b) = ((-hk - pk) / dk, (hk - pk) / dk);
            if a > b {
                std::mem::swap(&mut a, &mut b);
            }
            t0 = t0.max(a);
            t1 = t1.min(b);
            if t0 > t1 {
                return false;
            }
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn signed_distances_of_each_shape() {
        let s = Rock::Sphere { centre: DVec3::ZERO, radius: 1.0 };
        assert!((s.distance(DVec3::new(2.0, 0.0, 0.0)).0 - 1.0).abs() < 1e-12);
        assert!(s.distance(DVec3::new(0.5, 0.0, 0.0)).0 < 0.0);
        let c = Rock::Capsule { a: DVec3::ZERO, b: DVec3::new(0.0, 0.0, 2.0), radius: 0.5 };
        let (d, n) = c.distance(DVec3::new(1.0, 0.0, 1.0));
        assert!((d - 0.5).abs() < 1e-12 && (n - DVec3::X).length() < 1e-12);
        let b = Rock::Box {
            centre: DVec3::ZERO,
            half: DVec3::new(2.0, 1.0, 1.0),
            yaw: std::f64::consts::FRAC_PI_2,
        };
        // Turned 90°: the long side now lies along y.
        assert!(b.distance(DVec3::new(0.0, 1.9, 0.0)).0 < 0.0);
        assert!(b.distance(DVec3::new(1.9, 0.0, 0.0)).0 > 0.0);
        let (d, n) = b.distance(DVec3::new(0.0, 0.0, 1.5));
        assert!((d - 0.5).abs() < 1e-12 && (n - DVec3::Z).length() < 1e-9);
    }

    #[test]
    fn segments_are_blocked_only_through_the_rock() {
        for r in [
            Rock::Sphere { centre: DVec3::ZERO, radius: 1.0 },
            Rock::Capsule { a: DVec3::new(0.0, 0.0, -1.0), b: DVec3::new(0.0, 0.0, 1.0), radius: 1.0 },
            Rock::Box { centre: DVec3::ZERO, half: DVec3::splat(1.0), yaw: 0.3 },
        ] {
            assert!(r.blocks(DVec3::new(-3.0, 0.0, 0.0), DVec3::new(3.0, 0.0, 0.0)), "{r:?}");
            assert!(!r.blocks(DVec3::new(-3.0, 2.0, 0.0), DVec3::new(3.0, 2.0, 0.0)), "{r:?}");
            assert!(!r.blocks(DVec3::new(-3.0, 0.0, 0.0), DVec3::new(-2.0, 0.0, 0.0)), "{r:?}");
        }
    }
}

/// Rocks binned by the columns of a 2-D grid over the seabed, so that a fish looks only at
/// the rocks near it (for occlusion, shade and contacts) however many the world has.
#[derive(Debug, Clone, Default)]
pub struct RockIndex {
    cell: f64,
    nx: usize,
    ny: usize,
    /// `starts[c]..starts[c + 1]` index `items` for column cell c.
    starts: Vec<u32>,
    items: Vec<u32>,
}

impl RockIndex {
    /// Bins `rocks` over the floor of a tank of horizontal extent `size` (x, y).
    pub fn build(rocks: &[Rock], size_x: f64, size_y: f64, cell: f64) -> Self {
        let cell = cell.max(size_x.max(size_y) / 256.0).max(1e-6);
        let nx = ((size_x / cell).ceil() as usize).max(1);
        let ny = ((size_y / cell).ceil() as usize).max(1);
        let mut buckets: Vec<Vec<u32>> = vec![Vec::new(); nx * ny];
        for (i, r) in rocks.iter().enumerate() {
            let (c, rad) = r.bounding_sphere();
            let (x0, x1) = (Self::clamp_cell(c.x - rad, cell, nx), Self::clamp_cell(c.x + rad, cell, nx));
            let (y0, y1) = (Self::clamp_cell(c.y - rad, cell, ny), Self::clamp_cell(c.y + rad, cell, ny));
            for y in y0..=y1 {
                for x in x0..=x1 {
                    buckets[y * nx + x].push(i as u32);
                }
            }
        }
        let mut starts = Vec::with_capacity(nx * ny + 1);
        let mut items = Vec::new();
        starts.push(0);
        for b in buckets {
            items.extend(b);
            starts.push(items.len() as u32);
        }
        Self { cell, nx, ny, starts, items }
    }

    fn clamp_cell(v: f64, cell: f64, n: usize) -> usize {
        ((v / cell).floor().max(0.0) as usize).min(n - 1)
    }

    /// Appends to `out`, sorted and without repeats, the rocks whose footprint may reach within
    /// `radius` of (x, y).
    pub fn near(&self, x: f64, y: f64, radius: f64, out: &mut Vec<u32>) {
        if self.starts.is_empty() {
            return;
        }
        let start = out.len();
        let (x0, x1) = (
            Self::clamp_cell(x - radius, self.cell, self.nx),
            Self::clamp_cell(x + radius, self.cell, self.nx),
        );
        let (y0, y1) = (
            Self::clamp_cell(y - radius, self.cell, self.ny),
            Self::clamp_cell(y + radius, self.cell, self.ny),
        );
        for cy in y0..=y1 {
            for cx in x0..=x1 {
                let c = cy * self.nx + cx;
                out.extend_from_slice(&self.items[self.starts[c] as usize..self.starts[c + 1] as usize]);
            }
        }
        out[start..].sort_unstable();
        let mut w = start;
        for r in start..out.len() {
            if r == start || out[r] != out[w - 1] {
                out[w] = out[r];
                w += 1;
            }
        }
        out.truncate(w);
    }
}
