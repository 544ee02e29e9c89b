//! The fixed topology of the artificial fish (paper §2.1, Fig. 2; DESIGN §3).
//!
//! Node 0 is the snout. Five rings of four nodes follow, R1 = 1–4, R2 = 5–8, R3 = 9–12,
//! R4 = 13–16, R5 = 17–20, each numbered cyclically top-left, top-right, bottom-right,
//! bottom-left (the fish's own left), so node k lines up with node k + 4. Nodes 21 and 22
//! are the upper and lower tips of the caudal fin. 91 springs join them, 12 of which are
//! muscles: the lengthwise springs of the gaps R1→R2, R2→R3 and R3→R4.

/// Number of point masses in one fish.
pub const NODES: usize = 23;
/// Number of springs in one fish.
pub const SPRINGS: usize = 91;
/// Number of muscle springs in one fish.
pub const MUSCLES: usize = 12;
/// Index of the snout (the mouth) node.
pub const SNOUT: usize = 0;
/// Upper caudal-fin tip.
pub const TAIL_TOP: usize = 21;
/// Lower caudal-fin tip.
pub const TAIL_BOTTOM: usize = 22;

/// First node of ring `r` (0-based: ring 0 is R1).
pub const fn ring(r: usize) -> usize {
    1 + 4 * r
}

/// Position of a node within its ring: 0 top-left, 1 top-right, 2 bottom-right, 3 bottom-left.
pub const fn corner(node: usize) -> usize {
    (node - 1) % 4
}

/// True for ring corners on the fish's left side (top-left and bottom-left).
pub const fn is_left_corner(c: usize) -> bool {
    c == 0 || c == 3
}

/// Which of the paper's spring classes a spring belongs to (footnote of §2.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SpringClass {
    /// Ring edges, lengthwise springs of the passive gaps, snout and tail-tip edges (c = 30).
    Structural,
    /// Cross springs resisting shear: ring, face and tail diagonals (c = 38).
    Cross,
    /// Contractile lengthwise springs of gaps 1–3 (c = 28).
    Muscle,
}

/// Body side of a muscle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Side {
    /// The fish's own left (+y in the body frame).
    Left,
    /// The fish's own right (−y in the body frame).
    Right,
}

impl Side {
    /// The other side.
    pub fn other(self) -> Side {
        match self {
            Side::Left => Side::Right,
            Side::Right => Side::Left,
        }
    }
    /// +1 for left, −1 for right (the body's y axis points left).
    pub fn sign(self) -> f64 {
        match self {
            Side::Left => 1.0,
            Side::Right => -1.0,
        }
    }
}

/// One spring of the topology.
#[derive(Debug, Clone, Copy)]
pub struct SpringDef {
    /// First node index.
    pub a: usize,
    /// Second node index.
    pub b: usize,
    /// Its spring class, which sets its spring constant.
    pub class: SpringClass,
    /// For muscles: the gap (1, 2 or 3; gap g joins ring g to ring g + 1) and side.
    pub muscle: Option<(usize, Side)>,
    /// True for the springs within one ring (edges and diagonals): the cross-section.
    pub in_ring: bool,
    /// True for the nine springs of the caudal fin.
    pub in_tail: bool,
}

/// All 91 springs, muscles in gap order (gap 1 left, gap 1 right, …) among them.
pub fn springs() -> Vec<SpringDef> {
    let mut s = Vec::with_capacity(SPRINGS);
    let mut push = |a: usize, b: usize, class, muscle| {
        let in_ring = (1..=20).contains(&a) && (1..=20).contains(&b) && (a - 1) / 4 == (b - 1) / 4;
        s.push(SpringDef { a, b, class, muscle, in_ring, in_tail: a >= TAIL_TOP || b >= TAIL_TOP })
    };
    // Snout to R1.
    for k in 0..4 {
        push(SNOUT, ring(0) + k, SpringClass::Structural, None);
    }
    // Rings: 4 edges and 2 diagonals each.
    for r in 0..5 {
        let o = ring(r);
        for k in 0..4 {
            push(o + k, o + (k + 1) % 4, SpringClass::Structural, None);
        }
        push(o, o + 2, SpringClass::Cross, None);
        push(o + 1, o + 3, SpringClass::Cross, None);
    }
    // Gaps between rings: 4 lengthwise and 8 face diagonals each.
    for g in 0..4 {
        let a = ring(g);
        let b = ring(g + 1);
        for k in 0..4 {
            let side = if is_left_corner(k) { Side::Left } else { Side::Right };
            let muscle = (g < 3).then_some((g + 1, side));
            let class = if muscle.is_some() { SpringClass::Muscle } else { SpringClass::Structural };
            push(a + k, b + k, class, muscle);
        }
        for k in 0..4 {
            let k1 = (k + 1) % 4;
            push(a + k, b + k1, SpringClass::Cross, None);
            push(a + k1, b + k, SpringClass::Cross, None);
        }
    }
    // Tail: each tip to the four R5 nodes; the tip reaching across to the far edge is a cross spring.
    let r5 = ring(4);
    for k in 0..4 {
        let top = k < 2;
        push(TAIL_TOP, r5 + k, if top { SpringClass::Structural } else { SpringClass::Cross }, None);
    }
    for k in 0..4 {
        let top = k < 2;
        push(TAIL_BOTTOM, r5 + k, if top { SpringClass::Cross } else { SpringClass::Structural }, None);
    }
    push(TAIL_TOP, TAIL_BOTTOM, SpringClass::Structural, None);
    debug_assert_eq!(s.len(), SPRINGS);
    s
}

/// One face of the hydrodynamic surface: three nodes and a weight on its area.
///
/// Each body quad is split both ways into four triangles of weight ½, so that the face
/// forces have no handedness (a single split along one diagonal rolls the fish, DESIGN §3).
#[derive(Debug, Clone, Copy)]
pub struct FaceDef {
    /// The three node indices (not yet oriented; [`BodyModel`](super::BodyModel) orients them).
    pub nodes: [usize; 3],
    /// Multiplies the face's area in the water force: 1 for a whole triangle, ½ for each
    /// triangle of a both-way quad split.
    pub weight: f64,
}

/// The triangulated outer surface: 4 snout triangles, 16 body quads split both ways, and the
/// two faces of each caudal-fin lobe (only outer faces; the fin wedge has no inner faces).
pub fn faces() -> Vec<FaceDef> {
    let mut f = Vec::new();
    for k in 0..4 {
        let k1 = (k + 1) % 4;
        f.push(FaceDef { nodes: [SNOUT, ring(0) + k, ring(0) + k1], weight: 1.0 });
    }
    for g in 0..4 {
        let a = ring(g);
        let b = ring(g + 1);
        for k in 0..4 {
            let k1 = (k + 1) % 4;
            let (p, q, r, s) = (a + k, a + k1, b + k1, b + k);
            f.push(FaceDef { nodes: [p, q, r], weight: 0.5 });
            f.push(FaceDef { nodes: [p, r, s], weight: 0.5 });
            f.push(FaceDef { nodes: [p, q, s], weight: 0.5 });
            f.push(FaceDef { nodes: [q, r, s], weight: 0.5 });
        }
    }
    let r5 = ring(4);
    // Left faces use the left corners (top-left r5, bottom-left r5+3), right faces the right ones.
    for tip in [TAIL_TOP, TAIL_BOTTOM] {
        f.push(FaceDef { nodes: [r5, r5 + 3, tip], weight: 1.0 });
        f.push(FaceDef { nodes: [r5 + 1, r5 + 2, tip], weight: 1.0 });
    }
    f
}

/// The 12 midsection nodes (1–12) on which the pectoral fins act (§2.4), split by side.
pub fn midsection(side: Side) -> [usize; 6] {
    let mut out = [0; 6];
    let mut n = 0;
    for node in 1..=12 {
        let left = is_left_corner(corner(node));
        if left == (side == Side::Left) {
            out[n] = node;
            n += 1;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn topology_has_the_papers_counts() {
        let s = springs();
        assert_eq!(s.len(), 91);
        assert_eq!(s.iter().filter(|s| s.class == SpringClass::Muscle).count(), 12);
        assert_eq!(s.iter().filter(|s| s.muscle.is_some()).count(), 12);
        // No spring twice, none from a node to itself.
        let mut pairs: Vec<_> = s.iter().map(|s| (s.a.min(s.b), s.a.max(s.b))).collect();
        pairs.sort();
        pairs.dedup();
        assert_eq!(pairs.len(), 91);
        assert!(s.iter().all(|s| s.a != s.b && s.a < NODES && s.b < NODES));
        // Every node is connected.
        for n in 0..NODES {
            assert!(s.iter().any(|s| s.a == n || s.b == n), "node {n} unconnected");
        }
    }

    #[test]
    fn midsection_sides_split_nodes_1_to_12() {
        let mut all: Vec<usize> = midsection(Side::Left).into_iter().chain(midsection(Side::Right)).collect();
        all.sort();
        assert_eq!(all, (1..=12).collect::<Vec<_>>());
    }
}
