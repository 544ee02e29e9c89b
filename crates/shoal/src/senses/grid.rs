//! A uniform grid over the tank, rebuilt every step (DESIGN §5: perception and contacts use
//! a spatial index, never an all-pairs loop). Written by hand: a counting sort into dense
//! cells is a few lines, deterministic, and faster here than a general k-d tree crate.

use glam::DVec3;

/// Points binned into cubic cells of side `cell`.
#[derive(Debug, Clone, Default)]
pub struct SpatialGrid {
    origin: DVec3,
    cell: f64,
    dims: [usize; 3],
    /// `starts[c]..starts[c + 1]` are the entries of cell c in `items`.
    starts: Vec<u32>,
    /// Original index of each entry ("slot"), cell by cell.
    items: Vec<u32>,
    /// Each slot's point, in slot order (so a cell's points are contiguous in memory).
    sorted: Vec<DVec3>,
    /// Working arrays of [`rebuild`](Self::rebuild), kept for the next one: each point's cell,
    /// each cell's next free entry.
    keys: Vec<u32>,
    fill: Vec<u32>,
}

impl SpatialGrid {
    /// Bins `points` over the box from `lo` to `hi` (points outside go to the border cells)
    /// with cells of side `cell` (at least 1/256 of the largest extent, to bound memory).
    pub fn build(points: &[DVec3], lo: DVec3, hi: DVec3, cell: f64) -> Self {
        let mut g = Self::default();
        g.rebuild(points, lo, hi, cell);
        g
    }

    /// [`build`](Self::build) in place, keeping this grid's allocations: a grid rebuilt every
    /// step allocates nothing once its arrays have grown to the world's size.
    pub fn rebuild(&mut self, points: &[DVec3], lo: DVec3, hi: DVec3, cell: f64) {
        let ext = (hi - lo).max(DVec3::splat(1e-9));
        let cell = cell.max(ext.max_element() / 256.0).max(1e-9);
        self.origin = lo;
        self.cell = cell;
        self.dims = [
            ((ext.x / cell).ceil() as usize).max(1),
            ((ext.y / cell).ceil() as usize).max(1),
            ((ext.z / cell).ceil() as usize).max(1),
        ];
        let ncell = self.dims[0] * self.dims[1] * self.dims[2];
        // A counting sort: `starts` counts each cell's points, then holds their prefix sums;
        // `fill` is where each cell's next entry goes.
        let mut keys = std::mem::take(&mut self.keys);
        keys.clear();
        keys.extend(points.iter().map(|p| self.cell_of(*p) as u32));
        self.starts.clear();
        self.starts.resize(ncell + 1, 0);
        for &k in &keys {
            self.starts[k as usize + 1] += 1;
        }
        for c in 0..ncell {
            self.starts[c + 1] += self.starts[c];
        }
        self.fill.clear();
        self.fill.extend_from_slice(&self.starts[..ncell]);
        self.items.clear();
        self.items.resize(points.len(), 0);
        // In index order within each cell, so queries are deterministic.
        for (i, &k) in keys.iter().enumerate() {
            let f = &mut self.fill[k as usize];
            self.items[*f as usize] = i as u32;
            *f += 1;
        }
        self.sorted.clear();
        self.sorted.extend(self.items.iter().map(|&i| points[i as usize]));
        self.keys = keys;
    }

    fn coords(&self, p: DVec3) -> [usize; 3] {
        let q = (p - self.origin) / self.cell;
        [
            (q.x.floor().max(0.0) as usize).min(self.dims[0] - 1),
            (q.y.floor().max(0.0) as usize).min(self.dims[1] - 1),
            (q.z.floor().max(0.0) as usize).min(self.dims[2] - 1),
        ]
    }

    fn cell_of(&self, p: DVec3) -> usize {
        let [x, y, z] = self.coords(p);
        (z * self.dims[1] + y) * self.dims[0] + x
    }

    /// Appends to `out` the indices of all points within `radius` of `p`, in increasing
    /// cell order and index order within a cell.
    pub fn query(&self, p: DVec3, radius: f64, out: &mut Vec<u32>) {
        let start = out.len();
        self.query_slots(p, radius, out);
        for o in &mut out[start..] {
            *o = self.items[*o as usize];
        }
    }

    /// Like [`query`](Self::query) but appends slots (positions in cell order); map a slot to
    /// its point's index with [`item`](Self::item). Data laid out in slot order
    /// ([`slot_order`](Self::slot_order)) is then read contiguously, cell by cell.
    pub fn query_slots(&self, p: DVec3, radius: f64, out: &mut Vec<u32>) {
        if self.sorted.is_empty() {
            return;
        }
        let lo = self.coords(p - DVec3::splat(radius));
        let hi = self.coords(p + DVec3::splat(radius));
        let r2 = radius * radius;
        for z in lo[2]..=hi[2] {
            for y in lo[1]..=hi[1] {
                let row = (z * self.dims[1] + y) * self.dims[0];
                let (a, b) = (self.starts[row + lo[0]] as usize, self.starts[row + hi[0] + 1] as usize);
                for slot in a..b {
                    if self.sorted[slot].distance_squared(p) <= r2 {
                        out.push(slot as u32);
                    }
                }
            }
        }
    }

    /// The original index of the point in `slot`.
    pub fn item(&self, slot: u32) -> usize {
        self.items[slot as usize] as usize
    }

    /// Original indices in slot order.
    pub fn slot_order(&self) -> &[u32] {
        &self.items
    }

    /// Number of binned points.
    pub fn len(&self) -> usize {
        self.items.len()
    }

    /// True if no points are binned.
    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_rebuilt_grid_answers_as_a_fresh_one_and_as_a_search_of_every_point() {
        let cloud = |n: usize, seed: f64| -> Vec<DVec3> {
            (0..n)
                .map(|i| {
                    let f = i as f64 + seed;
                    DVec3::new((f * 7.31) % 10.0, (f * 3.17) % 8.0, (f * 1.93) % 5.0)
                })
                .collect()
        };
        let mut kept = SpatialGrid::default();
        for (n, seed, cell) in
            [(500, 0.0, 1.0), (80, 0.5, 1.0), (900, 0.25, 0.7), (0, 0.0, 1.0), (300, 0.1, 2.0)]
        {
            let pts = cloud(n, seed);
            let hi = DVec3::new(10.0, 8.0, 5.0);
            kept.rebuild(&pts, DVec3::ZERO, hi, cell);
            let fresh = SpatialGrid::build(&pts, DVec3::ZERO, hi, cell);
            assert_eq!(kept.len(), n);
            for q in [DVec3::new(5.0, 4.0, 2.5), DVec3::new(0.1, 7.9, 0.2), DVec3::new(9.0, 1.0, 4.0)] {
                let (mut a, mut b) = (Vec::new(), Vec::new());
                kept.query(q, 1.5, &mut a);
                fresh.query(q, 1.5, &mut b);
                assert_eq!(a, b);
                let mut want: Vec<u32> =
                    (0..n as u32).filter(|&i| pts[i as usize].distance(q) <= 1.5).collect();
                a.sort_unstable();
                want.sort_unstable();
                assert_eq!(a, want, "{n} points, query at {q}");
            }
        }
    }
}
