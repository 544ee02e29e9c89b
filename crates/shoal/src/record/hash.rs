//! The determinism fingerprint, `trajectory_hash` (DESIGN §9, "Determinism").
//!
//! 64-bit FNV-1a over the exact bits of every fish node position, step by step, in the
//! order the world holds its fishes. Two runs hash alike only if every node of every fish
//! is bit-identical at every hashed step, so the hash is the test of "same scene and seed,
//! same trajectory, for any thread count". It is fed from the world's own `f64` state, not
//! from a recording's quantized `f32` frames, which could not tell bit-level differences
//! apart.
//!
//! The byte stream hashed, per step: the step index as a `u64` (little-endian), then for each
//! fish each node's x, y, z as `f64` bits (little-endian), nodes in index order. FNV-1a is
//! chosen for being tiny, stable across platforms and versions, and defined by its spec
//! (offset basis 0xcbf29ce484222325, prime 0x100000001b3); it is not a cryptographic hash.

const OFFSET_BASIS: u64 = 0xcbf2_9ce4_8422_2325;
const PRIME: u64 = 0x0000_0100_0000_01b3;

/// Incremental FNV-1a 64 over a trajectory.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TrajectoryHasher {
    state: u64,
}

impl Default for TrajectoryHasher {
    fn default() -> Self {
        Self::new()
    }
}

impl TrajectoryHasher {
    /// A hasher with nothing fed yet (the FNV-1a offset basis).
    pub fn new() -> Self {
        Self { state: OFFSET_BASIS }
    }

    /// Feeds raw bytes (FNV-1a).
    pub fn write_bytes(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.state = (self.state ^ b as u64).wrapping_mul(PRIME);
        }
    }

    /// Marks the start of step `step`; call before that step's fishes.
    pub fn begin_step(&mut self, step: u64) {
        self.write_bytes(&step.to_le_bytes());
    }

    /// Feeds one position's exact bits.
    pub fn add_position(&mut self, p: [f64; 3]) {
        for c in p {
            self.write_bytes(&c.to_bits().to_le_bytes());
        }
    }

    /// Feeds one fish's nodes, in node order.
    pub fn add_fish(&mut self, nodes: &[[f64; 3]]) {
        for &p in nodes {
            self.add_position(p);
        }
    }

    /// A hasher that continues from `state` (a previous [`finish`](Self::finish)), so a resumed
    /// run ends with the hash of the uninterrupted one.
    pub fn from_state(state: u64) -> Self {
        Self { state }
    }

    /// The hash so far.
    pub fn finish(&self) -> u64 {
        self.state
    }

    /// The hash so far as 16 lower-case hex digits: the run summary's `trajectory_hash`.
    pub fn hex(&self) -> String {
        format!("{:016x}", self.state)
    }
}

/// The hash of a whole trajectory: for each step (numbered from 0 in iteration order), its
/// fishes, each a slice of node positions.
pub fn trajectory_hash<S, F>(steps: S) -> String
where
    S: IntoIterator,
    S::Item: IntoIterator<Item = F>,
    F: AsRef<[[f64; 3]]>,
{
    let mut h = TrajectoryHasher::new();
    for (i, fishes) in steps.into_iter().enumerate() {
        h.begin_step(i as u64);
        for nodes in fishes {
            h.add_fish(nodes.as_ref());
        }
    }
    h.hex()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fnv(bytes: &[u8]) -> u64 {
        let mut h = TrajectoryHasher::new();
        h.write_bytes(bytes);
        h.finish()
    }

    #[test]
    fn matches_the_published_fnv1a_64_vectors() {
        assert_eq!(fnv(b""), 0xcbf29ce484222325);
        assert_eq!(fnv(b"a"), 0xaf63dc4c8601ec8c);
        assert_eq!(fnv(b"foobar"), 0x85944171f73967e8);
    }
}
