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
}

impl SpatialGrid {
    /// Bins `points` over the box from `lo` to `hi` (points outside go to the border cells)
    /// with cells of side `cell` (at least 1/256 of the largest extent, to bound memory).
    pub fn build(points: &[DVec3], lo: DVec3, hi: DVec3, cell: f64) -> Self {
        let ext = (hi - lo).max(DVec3::splat(1e-9));
        let cell = cell.max(ext.max_element() / 256.0).max(1e-9);
        let dims = [
            ((ext.x / cell).ceil() as usize).max(1),
            ((ext.y / cell).ceil() as usize).max(1),
            ((ext.z / cell).ceil() as usize).max(1),
        ];
        let mut g =
            Self { origin: lo, cell, dims, starts: Vec::new(), items: Vec::new(), sorted: Vec::new() };
        let ncell = dims[0] * dims[1] * dims[2];
        let keys: Vec<usize> = points.iter().map(|p| g.cell_of(*p)).collect();
        let mut counts = vec![0u32; ncell + 1];
        for &k in &keys {
            counts[k + 1] += 1;
        }
        for c in 0..ncell {
            counts[c + 1] += counts[c];
        }
        let mut fill = counts.clone();
        let mut items = vec![0u32; points.len()];
        // In index order within each cell, so queries are deterministic.
        for (i, &k) in keys.iter().enumerate() {
            items[fill[k] as usize] = i as u32;
            fill[k] += 1;
        }
        g.sorted = items.iter().map(|&i| points[i as usize]).collect();
        g.starts = counts;
        g.items = items;
        g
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
