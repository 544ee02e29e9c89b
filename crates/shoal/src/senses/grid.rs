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
    items: Vec<u32>,
    points: Vec<DVec3>,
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
            Self { origin: lo, cell, dims, starts: Vec::new(), items: Vec::new(), points: points.to_vec() };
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
        if self.points.is_empty() {
            return;
        }
        let lo = self.coords(p - DVec3::splat(radius));
        let hi = self.coords(p + DVec3::splat(radius));
        let r2 = radius * radius;
        for z in lo[2]..=hi[2] {
            for y in lo[1]..=hi[1] {
                let row = (z * self.dims[1] + y) * self.dims[0];
                let (a, b) = (self.starts[row + lo[0]] as usize, self.starts[row + hi[0] + 1] as usize);
                for &i in &self.items[a..b] {
                    if self.points[i as usize].distance_squared(p) <= r2 {
                        out.push(i);
                    }
                }
            }
        }
    }

    /// The binned points.
    pub fn points(&self) -> &[DVec3] {
        &self.points
    }
}
