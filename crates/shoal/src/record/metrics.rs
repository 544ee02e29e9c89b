//! The run summary's `events`, `school` and `health` figures, computed from frames alone,
//! so that `shoal run --summary-json` and `shoal metrics REC` agree by construction when both
//! feed the same frames through [`SummaryBuilder`].
//!
//! - `events` counts the frames' [`Event`]s over the whole run.
//! - `school` is measured over the fishes of schooling species, over the second half of the
//!   frames (frame index ≥ ⌊n/2⌋ of n), on frames holding at least two such fishes:
//!   polarization is the length of the mean unit heading (heading = snout minus the mean of
//!   nodes 5–8, the second ring), and the nearest-neighbour distance is taken between body
//!   centres (the unweighted mean of the 23 nodes), in body lengths of the fish measuring
//!   it. Each is averaged over the frame's fishes, then over the measured frames.
//! - `health` counts the health events ([`Event::NonfiniteReset`],
//!   [`Event::ObstaclePenetration`], [`Event::FishInterpenetration`]).

use serde::{Deserialize, Serialize};

use super::{courtship, Event, Frame, FISH_NODES};

/// A species whose fishes school, and its body length (metres, positive) for the neighbour
/// distance.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SchoolingSpecies {
    /// The species' code ([`FishFrame::species`](super::FishFrame::species)).
    pub species: u16,
    /// Its body length, metres.
    pub body_length: f64,
}

/// Entries into each courtship stage.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct CourtshipCounts {
    /// Entries into looping.
    pub looping: u64,
    /// Entries into circling.
    pub circling: u64,
    /// Entries into the spawning ascent.
    pub ascending: u64,
    /// Entries into nuzzling.
    pub nuzzling: u64,
}

/// Event counts over the run.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct EventCounts {
    /// Food particles swallowed ([`Event::FoodEaten`]).
    pub food_eaten: u64,
    /// Prey swallowed by predators ([`Event::PreyEaten`]).
    pub prey_eaten: u64,
    /// Fishes caught on the hook ([`Event::Hooked`]).
    pub hooked: u64,
    /// Pairs that mated ([`Event::Mated`]).
    pub matings: u64,
    /// Entries into each courtship stage ([`Event::CourtshipStage`]).
    pub courtship_stages: CourtshipCounts,
    /// Changes of any fish's intention.
    #[serde(default)]
    pub intention_changes: u64,
}

/// Schooling figures over the second half of the run. Zero when no frame was measured.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct SchoolStats {
    /// Mean over measured frames of the length of the mean unit heading, in [0, 1].
    pub polarization_mean: f64,
    /// Mean over measured frames of the mean nearest-neighbour distance, body lengths.
    pub nn_distance_bl_mean: f64,
    /// Frames measured (second half, at least two schooling fishes).
    pub frames: u64,
    /// Mean number of schooling fishes in a measured frame.
    pub fish_mean: f64,
}

pub use crate::world::Health;

/// The `events`, `school` and `health` parts of the run summary (issue 5, item 9).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Event counts over the whole run.
    pub events: EventCounts,
    /// Schooling figures over the second half of the run.
    pub school: SchoolStats,
    /// Health counters from the health events.
    pub health: Health,
}

/// School figures of one moment (see the module docs for their definitions): the one
/// definition the recorder's summaries, the tests and the examples share.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SchoolSample {
    /// Length of the mean unit heading, in [0, 1] (1: all fishes parallel).
    pub polarization: f64,
    /// Mean distance from each fish's centre to its nearest neighbour's, in the fish's own
    /// body lengths.
    pub nn_bl: f64,
    /// Fishes measured.
    pub fish: usize,
}

/// A point in metres, as a frame (`f32`) or the world (`f64`) holds it.
pub trait Point: Copy {
    /// The coordinates, metres.
    fn xyz(self) -> [f64; 3];
}

impl Point for [f32; 3] {
    fn xyz(self) -> [f64; 3] {
        self.map(f64::from)
    }
}

impl Point for [f64; 3] {
    fn xyz(self) -> [f64; 3] {
        self
    }
}

impl Point for glam::DVec3 {
    fn xyz(self) -> [f64; 3] {
        self.to_array()
    }
}

/// The school figures of `fishes`, each its 23 nodes and its body length (metres): `None`
/// for fewer than two fishes. Heading is the snout (node 0) minus the mean of nodes 5–8 (the
/// second ring); the centre is the unweighted mean of the nodes.
pub fn school_sample<'a, P: Point + 'a>(
    fishes: impl IntoIterator<Item = (&'a [P], f64)>,
) -> Option<SchoolSample> {
    let mut centres = Vec::new();
    let mut order = Vec::new();
    school_sample_into(fishes, &mut centres, &mut order)
}

/// [`school_sample`] with the caller's scratch vectors.
fn school_sample_into<'a, P: Point + 'a>(
    fishes: impl IntoIterator<Item = (&'a [P], f64)>,
    centres: &mut Vec<([f64; 3], f64)>,
    order: &mut Vec<usize>,
) -> Option<SchoolSample> {
    centres.clear();
    let mut heading_sum = [0.0f64; 3];
    let mut headings = 0usize;
    for (nodes, bl) in fishes {
        let mean = |nodes: &[P]| {
            let mut m = [0.0f64; 3];
            for p in nodes {
                let p = p.xyz();
                for c in 0..3 {
                    m[c] += p[c];
                }
            }
            m.map(|v| v / nodes.len() as f64)
        };
        let centre = mean(&nodes[..FISH_NODES]);
        let ring2 = mean(&nodes[5..=8]);
        let snout = nodes[0].xyz();
        let h = [0, 1, 2].map(|c| snout[c] - ring2[c]);
        let len = norm(h);
        if len > 0.0 {
            for c in 0..3 {
                heading_sum[c] += h[c] / len;
            }
            headings += 1;
        }
        centres.push((centre, bl));
    }
    if centres.len() < 2 {
        return None;
    }
    let polarization = if headings > 0 { norm(heading_sum) / headings as f64 } else { 0.0 };
    let nn_sum: f64 =
        nearest_distances(centres, order).iter().zip(centres.iter()).map(|(d, (_, bl))| d / bl).sum();
    Some(SchoolSample { polarization, nn_bl: nn_sum / centres.len() as f64, fish: centres.len() })
}

/// The school figures of the live fishes of `species` in `world` (all species when `None`).
pub fn world_school(world: &crate::world::World, species: Option<usize>) -> Option<SchoolSample> {
    school_sample(
        world
            .fishes()
            .filter(|f| species.is_none_or(|s| f.species_index() == s))
            .map(|f| (&f.nodes()[..], f.length())),
    )
}

/// Accumulates a [`Summary`] frame by frame, keeping only three numbers per frame.
#[derive(Debug, Clone)]
pub struct SummaryBuilder {
    /// Body length by species code, `None` for species that do not school.
    body_length: Vec<Option<f64>>,
    events: EventCounts,
    health: Health,
    samples: Vec<Option<SchoolSample>>,
    /// Per-frame scratch: (centre, body length) and unit headings of schooling fishes.
    centres: Vec<([f64; 3], f64)>,
    order: Vec<usize>,
}

impl SummaryBuilder {
    /// A builder that measures schools of the `schooling` species (those with a finite,
    /// positive body length).
    pub fn new(schooling: &[SchoolingSpecies]) -> Self {
        let n = schooling.iter().map(|s| s.species as usize + 1).max().unwrap_or(0);
        let mut body_length = vec![None; n];
        // A length that cannot divide (zero, negative, NaN) would put NaN in the summary's
        // JSON; such a species is left out rather than poison the figures.
        for s in schooling.iter().filter(|s| s.body_length.is_finite() && s.body_length > 0.0) {
            body_length[s.species as usize] = Some(s.body_length);
        }
        Self {
            body_length,
            events: EventCounts::default(),
            health: Health::default(),
            samples: Vec::new(),
            centres: Vec::new(),
            order: Vec::new(),
        }
    }

    /// Adds the next frame.
    pub fn add_frame(&mut self, frame: &Frame) {
        for e in &frame.events {
            let ev = &mut self.events;
            match *e {
                Event::FoodEaten { .. } => ev.food_eaten += 1,
                Event::PreyEaten { .. } => ev.prey_eaten += 1,
                Event::Hooked { .. } => ev.hooked += 1,
                Event::Mated { .. } => ev.matings += 1,
                Event::CourtshipStage { stage, .. } => match stage {
                    courtship::LOOPING => ev.courtship_stages.looping += 1,
                    courtship::CIRCLING => ev.courtship_stages.circling += 1,
                    courtship::ASCENDING => ev.courtship_stages.ascending += 1,
                    courtship::NUZZLING => ev.courtship_stages.nuzzling += 1,
                    _ => {}
                },
                Event::IntentionChanged { .. } => ev.intention_changes += 1,
                Event::NonfiniteReset { .. } => self.health.nonfinite_resets += 1,
                Event::ObstaclePenetration { .. } => self.health.obstacle_penetrations += 1,
                Event::FishInterpenetration { .. } => self.health.fish_interpenetrations += 1,
            }
        }
        let sample = self.school_sample(frame);
        self.samples.push(sample);
    }

    fn school_sample(&mut self, frame: &Frame) -> Option<SchoolSample> {
        let body_length = &self.body_length;
        let fishes = frame.fishes.iter().filter_map(|f| {
            let Some(&Some(bl)) = body_length.get(f.species as usize) else { return None };
            f.nodes.iter().flatten().all(|c| c.is_finite()).then_some((&f.nodes[..], bl))
        });
        school_sample_into(fishes, &mut self.centres, &mut self.order)
    }

    /// The summary of the frames added.
    pub fn finish(&self) -> Summary {
        let second_half = &self.samples[self.samples.len() / 2..];
        let measured: Vec<&SchoolSample> = second_half.iter().flatten().collect();
        let school = if measured.is_empty() {
            SchoolStats::default()
        } else {
            let n = measured.len() as f64;
            SchoolStats {
                polarization_mean: measured.iter().map(|s| s.polarization).sum::<f64>() / n,
                nn_distance_bl_mean: measured.iter().map(|s| s.nn_bl).sum::<f64>() / n,
                frames: measured.len() as u64,
                fish_mean: measured.iter().map(|s| s.fish as f64).sum::<f64>() / n,
            }
        };
        Summary { events: self.events, school, health: self.health }
    }
}

/// The summary of a sequence of frames (see the module docs for each figure's definition).
pub fn summary<'a>(frames: impl IntoIterator<Item = &'a Frame>, schooling: &[SchoolingSpecies]) -> Summary {
    let mut b = SummaryBuilder::new(schooling);
    for f in frames {
        b.add_frame(f);
    }
    b.finish()
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// Distance from each point to its nearest other point (n ≥ 2). Sort and sweep along x: a
/// candidate further away in x than the best distance so far cannot be nearer, which keeps
/// a spread-out school near n log n instead of n².
fn nearest_distances(points: &[([f64; 3], f64)], order: &mut Vec<usize>) -> Vec<f64> {
    order.clear();
    order.extend(0..points.len());
    order.sort_by(|&a, &b| points[a].0[0].total_cmp(&points[b].0[0]));
    let mut best = vec![f64::INFINITY; points.len()];
    for (rank, &i) in order.iter().enumerate() {
        let p = points[i].0;
        let mut best_sq = f64::INFINITY;
        let mut consider = |j: usize| {
            let q = points[j].0;
            let dx = q[0] - p[0];
            if dx * dx > best_sq {
                return false;
            }
            let d2 = dx * dx + (q[1] - p[1]).powi(2) + (q[2] - p[2]).powi(2);
            best_sq = best_sq.min(d2);
            true
        };
        for &j in order[rank + 1..].iter() {
            if !consider(j) {
                break;
            }
        }
        for &j in order[..rank].iter().rev() {
            if !consider(j) {
                break;
            }
        }
        best[i] = best_sq.sqrt();
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sweep_matches_all_pairs() {
        // A deterministic scatter (a linear congruential sequence), with ties in x.
        let mut s = 12345u64;
        let mut next = || {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (s >> 33) as f64 / (1u64 << 31) as f64
        };
        let pts: Vec<([f64; 3], f64)> =
            (0..200).map(|i| ([(i % 7) as f64 * 0.1, next() * 3.0, next() * 3.0], 1.0)).collect();
        let fast = nearest_distances(&pts, &mut Vec::new());
        for (i, (p, _)) in pts.iter().enumerate() {
            let slow = pts
                .iter()
                .enumerate()
                .filter(|&(j, _)| j != i)
                .map(|(_, (q, _))| norm([q[0] - p[0], q[1] - p[1], q[2] - p[2]]))
                .fold(f64::INFINITY, f64::min);
            assert!((fast[i] - slow).abs() <= 1e-12, "point {i}: {} vs {slow}", fast[i]);
        }
    }
}
