//! Shapes shared by the recording tests: a fish's 23 nodes laid out as DESIGN §3 lays them.

#![allow(dead_code)]

use shoal::genome::{Genome, Lineage};
use shoal::record::lineage::LifeEntry;
use shoal::record::{courtship, Event, FishFrame, FoodFrame, Frame, HookFrame, PlantFrame, FISH_NODES};
use shoal::scene::LightHabit;
use shoal::world::life::{Census, Death, LifeCounts, LifeRecord};
use shoal::world::Species;

pub fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

pub fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}
/// A fish of length `len` (m) with its snout at `snout`, facing `fwd`, bent sideways by
/// `bend` (body lengths of tail displacement): the body geometry of DESIGN §3 (rings at 0.15,
/// 0.35, 0.60, 0.82, 0.88 body lengths, fin tips at 1.0 ± 0.12).
pub fn fish_shape(snout: [f64; 3], fwd: [f64; 3], len: f64, bend: f64) -> [[f32; 3]; FISH_NODES] {
    let world_up = if fwd[2].abs() < 0.9 { [0.0, 0.0, 1.0] } else { [1.0, 0.0, 0.0] };
    let left = cross(world_up, fwd).map(|c| c / norm(cross(world_up, fwd)));
    let up = cross(fwd, left);
    let rings = [
        (0.15, 0.08, 0.05),
        (0.35, 0.11, 0.07),
        (0.60, 0.08, 0.05),
        (0.82, 0.035, 0.025),
        (0.88, 0.03, 0.02),
    ];
    let at = |axial: f64, dl: f64, du: f64| -> [f32; 3] {
        let side = dl + bend * axial * axial;
        [0, 1, 2].map(|c| (snout[c] + len * (-axial * fwd[c] + side * left[c] + du * up[c])) as f32)
    };
    let mut nodes = [[0.0f32; 3]; FISH_NODES];
    nodes[0] = at(0.0, 0.0, 0.0);
    for (r, &(a, hh, hw)) in rings.iter().enumerate() {
        // Corners: top-left, top-right, bottom-right, bottom-left (the fish's own left).
        for (k, (sl, su)) in [(1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)].into_iter().enumerate() {
            nodes[1 + 4 * r + k] = at(a, sl * hw, su * hh);
        }
    }
    nodes[21] = at(1.0, 0.0, 0.12);
    nodes[22] = at(1.0, 0.0, -0.12);
    nodes
}

/// splitmix64: a tiny deterministic generator, so the test frames are the same every run.
pub struct Rng(pub u64);

impl Rng {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e3779b97f4a7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58476d1ce4e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d049bb133111eb);
        z ^ (z >> 31)
    }
    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn unit_vector(&mut self) -> [f64; 3] {
        loop {
            let v = [self.range(-1.0, 1.0), self.range(-1.0, 1.0), self.range(-1.0, 1.0)];
            let n = norm(v);
            if n > 0.1 && n <= 1.0 {
                return v.map(|c| c / n);
            }
        }
    }
}

/// A realistic frame: `n` fishes of 0.1–1.5 m anywhere in a 100 m world, with some respawned
/// (generation > 0), two species, plants, food, the hook and one event of every kind.
pub fn frame(rng: &mut Rng, step: u64, n: usize) -> Frame {
    let fishes = (0..n as u32)
        .map(|id| FishFrame {
            id,
            generation: if id % 17 == 3 { 2 } else { 0 },
            species: if id < n as u32 / 2 { 0 } else { 1 },
            nodes: fish_shape(
                [rng.range(-50.0, 50.0), rng.range(-15.0, 15.0), rng.range(-50.0, 50.0)],
                rng.unit_vector(),
                rng.range(0.1, 1.5),
                rng.range(-0.3, 0.3),
            ),
            intention: (id % 7) as u8,
            behavior: (id % 8) as u8,
            motor: (id % 3) as u8,
            hunger: rng.range(0.0, 1.0) as f32,
            libido: rng.range(0.0, 1.0) as f32,
            fear: rng.range(0.0, 1.0) as f32,
        })
        .collect();
    let plants = (0..3)
        .map(|id| PlantFrame {
            id,
            // A long plant, a one-node sprout and an empty one: the edge cases of a node block.
            nodes: (0..[8, 1, 0][id as usize])
                .map(|k| [id as f32, k as f32 * 0.25 + rng.range(0.0, 0.01) as f32, -20.0])
                .collect(),
        })
        .collect();
    let food = (0..5)
        .map(|id| FoodFrame {
            id: id * 3,
            pos: [rng.range(-50.0, 50.0) as f32, 1.0, rng.range(-1.0, 1.0) as f32],
        })
        .collect();
    Frame {
        step,
        time: step as f64 / 60.0,
        fishes,
        plants,
        food,
        hook: Some(HookFrame {
            line_top: [1.0, 15.0, 2.0],
            hook: [1.0, 3.5, 2.0],
            hooked_fish: if step & 1 == 0 { Some(7) } else { None },
        }),
        events: vec![
            Event::FoodEaten { fish: 1, food: 3 },
            Event::PreyEaten { predator: 30, prey: 2 },
            Event::Hooked { fish: 7 },
            Event::IntentionChanged { fish: 4, from: 0, to: 1 },
            Event::CourtshipStage { fish: 5, stage: courtship::CIRCLING },
            Event::Mated { male: 5, female: 6 },
            Event::NonfiniteReset { fish: 9 },
            Event::ObstaclePenetration { fish: 10 },
            Event::FishInterpenetration { a: 11, b: u32::MAX },
        ],
        life: life(rng, step),
    }
}

/// One life entry of every kind: a fish born (a founder on even steps, a child of two
/// serials otherwise) with a genome of random genes, a death, a census and the counts.
fn life(rng: &mut Rng, step: u64) -> Vec<LifeEntry> {
    let mut genome = Genome::of_species(&Species::default_species());
    genome.f0 = rng.range(0.05, 0.9);
    genome.color = [rng.range(0.0, 255.0), 17.0, 255.0];
    genome.swim_gain = rng.range(0.7, 1.3);
    genome.likes_light = [LightHabit::Bright, LightHabit::Dark, LightHabit::Indifferent][step as usize % 3];
    genome.schools = step.is_multiple_of(2);
    let lineage = Lineage {
        serial: step * 3,
        parents: (step % 2 == 1).then_some([step, u64::MAX]),
        generation: step as u32,
        born: rng.range(0.0, 1e4),
        genome,
        stage: (step % 5) as u8,
        starving: rng.range(0.0, 60.0),
    };
    let record = LifeRecord {
        lineage,
        species: 1,
        male: step.is_multiple_of(3),
        died: None,
        death: None,
        children: 0,
    };
    vec![
        LifeEntry::Born { fish: (!step.is_multiple_of(4)).then_some(step as u32), record },
        LifeEntry::Died {
            serial: step,
            time: rng.range(0.0, 1e4),
            death: if step.is_multiple_of(2) { Death::Eaten } else { Death::Starved },
        },
        LifeEntry::Census(Census {
            time: step as f64 * 10.0,
            alive: 40,
            larvae: 3,
            others: 1,
            eggs: 5,
            food: 60,
            max_generation: 4,
            mean_generation: rng.range(0.0, 4.0),
        }),
        LifeEntry::Counts(LifeCounts {
            spawnings: step,
            eggs_laid: 4 * step,
            eaten: u64::MAX,
            ..Default::default()
        }),
    ]
}

pub fn frames(n_frames: u64, n_fish: usize) -> Vec<Frame> {
    let mut rng = Rng(42);
    (0..n_frames).map(|s| frame(&mut rng, s, n_fish)).collect()
}
