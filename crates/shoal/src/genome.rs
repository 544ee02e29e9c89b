//! Heredity (the paper's closing paragraph: "the evolution of new varieties of artificial
//! fishes through simulated sexual reproduction"): a [`Genome`] per fish, what it inherits
//! from its two parents, and its [`Lineage`] (who its parents were, its generation).
//!
//! The paper is silent on how; the choices, documented in `docs/life.md`:
//!
//! - **Genes.** The traits Shoal already keeps per species and that a fish can carry as its
//!   own: the body length scale (on the species' length), the body colour, the skin pattern,
//!   the habits (light, temperature, schooling; §4.1), the mind constants f₀, f₁, r,
//!   persistence, p₀, p₁ (§4.2, §5) and the collision sensitivity box. A fish's genome
//!   overrides its species' values; its species still gives the body preset, the motor
//!   calibration, the senses' radii, the appetite α and D₀.
//! - **Crossover.** Uniform: each gene (a colour or the box as one gene) is the mother's or
//!   the father's with even odds.
//! - **Mutation.** Each continuous gene mutates with probability `rate`, by a Gaussian step
//!   of relative size `sigma` (multiplicative, `g ← g·exp(σ·N(0, 1))`, so that positive genes
//!   stay positive and a step is the same fraction at any value; colours by `σ·255·N(0, 1)`),
//!   then the gene is clamped to its range ([`Genome::clamp`]); each discrete gene (pattern,
//!   habits) is redrawn uniformly with probability `rate / 4`.
//! - **Randomness.** From the generator passed in: the world's own, so that a run with life is
//!   as deterministic as one without.

use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::species::{Habits, LightHabit, MindConstants, Species, TemperatureHabit};

/// The skin patterns a genome can carry, by index (the names of a scene's `pattern`).
pub const PATTERNS: [&str; 4] = ["plain", "stripes", "spots", "bars"];

/// One fish's hereditary traits. Values are in the units of the species fields they override.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Genome {
    /// Scale on the species' adult body length, in [0.7, 1.4].
    pub length_scale: f64,
    /// Body colour, sRGB components in [0, 255] (what others see).
    pub color: [f64; 3],
    /// Skin pattern, an index into [`PATTERNS`].
    pub pattern: u8,
    /// Light preference (§4.1).
    pub likes_light: LightHabit,
    /// Temperature preference (§4.1).
    pub likes_temperature: TemperatureHabit,
    /// Whether the fish schools (prey only, §6).
    pub schools: bool,
    /// Fear threshold f₀ for evasive action, in [0.05, 0.9].
    pub f0: f64,
    /// Fear threshold f₁ above which a schooling fish escapes, in [0.1, 1] and above f₀.
    pub f1: f64,
    /// Hunger/libido threshold r, in [0.05, 0.9].
    pub r: f64,
    /// Persistence, body lengths, in [0, 5].
    pub persistence: f64,
    /// Digestion rate p₀, per paper step, in [1e-5, 0.01].
    pub p0: f64,
    /// Libido rate p₁, per paper step, in [1e-4, 0.05].
    pub p1: f64,
    /// Half extents of the collision sensitivity box, body lengths, each in [0.1, 3].
    pub sensitivity_box: [f64; 3],
    /// Gain on the swim-MC's contraction amplitudes (§2.3; 1: the species' calibration), in
    /// [0.7, 1.3]: a fish of gain above 1 sweeps its tail wider and swims faster at the same
    /// speed command.
    #[serde(default = "unit_gain")]
    pub swim_gain: f64,
}

fn unit_gain() -> f64 {
    1.0
}

/// How genomes change from parents to child: the `[life]` table's `mutation_rate` and
/// `mutation_sigma`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Mutation {
    /// Probability that a continuous gene mutates, in [0, 1] (discrete genes: a quarter of it).
    pub rate: f64,
    /// Relative size of a mutation step (standard deviation of the log-step), in [0, 1].
    pub sigma: f64,
}

/// Names of the continuous traits [`Genome::traits`] lists, in its order.
pub const TRAIT_NAMES: [&str; 13] = [
    "length_scale",
    "f0",
    "f1",
    "r",
    "persistence",
    "p0",
    "p1",
    "box_forward",
    "box_sideways",
    "box_vertical",
    "schools",
    "color_red",
    "swim_gain",
];

impl Genome {
    /// The genome of a fish exactly like its species: length scale 1 and the species' own
    /// colour, pattern, habits, constants and box.
    pub fn of_species(sp: &Species) -> Self {
        let c = &sp.mind.constants;
        let h = sp.mind.habits;
        Genome {
            length_scale: 1.0,
            color: sp.traits.color.map(f64::from),
            pattern: PATTERNS.iter().position(|p| *p == sp.traits.pattern).unwrap_or(0) as u8,
            likes_light: h.likes_light,
            likes_temperature: h.likes_temperature,
            schools: h.schools,
            f0: c.f0,
            f1: c.f1,
            r: c.r,
            persistence: c.persistence,
            p0: c.p0,
            p1: c.p1,
            sensitivity_box: sp.mind.sensitivity_box,
            swim_gain: 1.0,
        }
    }

    /// Uniform crossover: each gene from `a` or `b` with even odds.
    pub fn cross(a: &Genome, b: &Genome, rng: &mut impl Rng) -> Genome {
        let mut pick = |x: f64, y: f64| if rng.random::<bool>() { x } else { y };
        let length_scale = pick(a.length_scale, b.length_scale);
        let f0 = pick(a.f0, b.f0);
        let f1 = pick(a.f1, b.f1);
        let r = pick(a.r, b.r);
        let persistence = pick(a.persistence, b.persistence);
        let p0 = pick(a.p0, b.p0);
        let p1 = pick(a.p1, b.p1);
        let either = |rng: &mut dyn rand::RngCore| rng.random::<bool>();
        let color = if either(rng) { a.color } else { b.color };
        let sensitivity_box = if either(rng) { a.sensitivity_box } else { b.sensitivity_box };
        let pattern = if either(rng) { a.pattern } else { b.pattern };
        let likes_light = if either(rng) { a.likes_light } else { b.likes_light };
        let likes_temperature = if either(rng) { a.likes_temperature } else { b.likes_temperature };
        let schools = if either(rng) { a.schools } else { b.schools };
        let swim_gain = if either(rng) { a.swim_gain } else { b.swim_gain };
        let mut g = Genome {
            length_scale,
            color,
            pattern,
            likes_light,
            likes_temperature,
            schools,
            f0,
            f1,
            r,
            persistence,
            p0,
            p1,
            sensitivity_box,
            swim_gain,
        };
        g.clamp();
        g
    }

    /// Gaussian mutation at `m`'s rate and size, then [`Genome::clamp`].
    pub fn mutate(&mut self, m: &Mutation, rng: &mut impl Rng) {
        let log_step = |g: &mut f64, rng: &mut dyn rand::RngCore| {
            if rng.random::<f64>() < m.rate {
                *g *= (m.sigma * gaussian(rng)).exp();
            }
        };
        log_step(&mut self.length_scale, rng);
        log_step(&mut self.f0, rng);
        log_step(&mut self.f1, rng);
        log_step(&mut self.r, rng);
        log_step(&mut self.p0, rng);
        log_step(&mut self.p1, rng);
        for b in &mut self.sensitivity_box {
            log_step(b, rng);
        }
        // Persistence may be 0 (fickle): an additive step of σ body lengths.
        if rng.random::<f64>() < m.rate {
            self.persistence += m.sigma * gaussian(rng);
        }
        for c in &mut self.color {
            if rng.random::<f64>() < m.rate {
                *c += m.sigma * 255.0 * gaussian(rng);
            }
        }
        let discrete = m.rate / 4.0;
        if rng.random::<f64>() < discrete {
            self.pattern = rng.random_range(0..PATTERNS.len() as u8);
        }
        if rng.random::<f64>() < discrete {
            self.likes_light =
                [LightHabit::Bright, LightHabit::Dark, LightHabit::Indifferent][rng.random_range(0..3)];
        }
        if rng.random::<f64>() < discrete {
            self.likes_temperature =
                [TemperatureHabit::Warm, TemperatureHabit::Cold, TemperatureHabit::Indifferent]
                    [rng.random_range(0..3)];
        }
        if rng.random::<f64>() < discrete {
            self.schools = rng.random();
        }
        log_step(&mut self.swim_gain, rng);
        self.clamp();
    }

    /// Every gene into its range (documented on each field); f₁ at least f₀ + 0.05.
    pub fn clamp(&mut self) {
        self.length_scale = self.length_scale.clamp(0.7, 1.4);
        self.f0 = self.f0.clamp(0.05, 0.9);
        self.f1 = self.f1.clamp(0.1, 1.0).max(self.f0 + 0.05);
        self.r = self.r.clamp(0.05, 0.9);
        self.persistence = self.persistence.clamp(0.0, 5.0);
        self.p0 = self.p0.clamp(1e-5, 0.01);
        self.p1 = self.p1.clamp(1e-4, 0.05);
        self.sensitivity_box = self.sensitivity_box.map(|b| b.clamp(0.1, 3.0));
        self.color = self.color.map(|c| c.clamp(0.0, 255.0));
        self.swim_gain = self.swim_gain.clamp(0.7, 1.3);
    }

    /// The habits this genome gives.
    pub fn habits(&self) -> Habits {
        Habits {
            likes_light: self.likes_light,
            likes_temperature: self.likes_temperature,
            schools: self.schools,
        }
    }

    /// The species' constants with this genome's f₀, f₁, r, persistence, p₀, p₁.
    pub fn constants(&self, species: &MindConstants) -> MindConstants {
        MindConstants {
            f0: self.f0,
            f1: self.f1,
            r: self.r,
            persistence: self.persistence,
            p0: self.p0,
            p1: self.p1,
            ..*species
        }
    }

    /// The body colour, sRGB.
    pub fn rgb(&self) -> [u8; 3] {
        self.color.map(|c| c.round().clamp(0.0, 255.0) as u8)
    }

    /// The continuous traits (and schooling as 0 or 1), in [`TRAIT_NAMES`] order: what a
    /// lineage's means per generation are taken of.
    pub fn traits(&self) -> [f64; 13] {
        let b = self.sensitivity_box;
        [
            self.length_scale,
            self.f0,
            self.f1,
            self.r,
            self.persistence,
            self.p0,
            self.p1,
            b[0],
            b[1],
            b[2],
            f64::from(u8::from(self.schools)),
            self.color[0],
            self.swim_gain,
        ]
    }
}

/// A standard normal deviate (Box–Muller, one of the pair).
pub fn gaussian(rng: &mut (impl Rng + ?Sized)) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>();
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// Who a fish is in the life of its world: a serial number no other fish of the run shares
/// (a slot and its generation are reused; this is not), its parents' serials, its generation
/// (founders 0, a child one more than the elder of its parents' generations), when it was
/// hatched and its genome.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Lineage {
    /// Serial number, from 0 in the order fishes enter the world.
    pub serial: u64,
    /// The mother's and the father's serials; `None` for a founder.
    pub parents: Option<[u64; 2]>,
    /// Founders 0; a child max(mother's, father's) + 1.
    pub generation: u32,
    /// Simulated time it hatched (founders: 0), seconds.
    pub born: f64,
    /// Its genome.
    pub genome: Genome,
    /// Growth stage: 0 is a fresh larva, [`Lineage::ADULT`] a grown fish.
    pub stage: u8,
    /// Seconds its hunger has stayed at 1 (starvation's clock).
    pub starving: f64,
}

impl Lineage {
    /// The growth stage of an adult.
    pub const ADULT: u8 = u8::MAX;

    /// Whether the fish is grown.
    pub fn adult(&self) -> bool {
        self.stage == Self::ADULT
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn two() -> (Genome, Genome) {
        let a = Genome::of_species(&crate::species::Species::default_species());
        let b = Genome { length_scale: 1.3, f0: 0.1, r: 0.6, color: [10.0, 20.0, 30.0], schools: true, ..a };
        (a, b)
    }

    #[test]
    fn crossover_takes_each_gene_from_either_parent_about_half_the_time() {
        let (a, b) = two();
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let n = 4000;
        let mut from_b = [0usize; 4];
        for _ in 0..n {
            let c = Genome::cross(&a, &b, &mut rng);
            for (k, (x, y)) in
                [(c.length_scale, b.length_scale), (c.f0, b.f0), (c.r, b.r), (c.color[0], b.color[0])]
                    .into_iter()
                    .enumerate()
            {
                assert!(
                    x == y || x == [a.length_scale, a.f0, a.r, a.color[0]][k],
                    "gene {k} from neither parent"
                );
                from_b[k] += usize::from(x == y);
            }
        }
        // Binomial(4000, ½): sd 32; allow about 3 sd.
        for k in from_b {
            assert!((k as f64 - n as f64 / 2.0).abs() < 100.0, "{from_b:?}");
        }
    }

    #[test]
    fn mutation_moves_genes_at_its_rate_by_its_size() {
        let (a, _) = two();
        let m = Mutation { rate: 0.3, sigma: 0.1 };
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let n = 4000;
        let (mut moved, mut logs) = (0usize, Vec::new());
        for _ in 0..n {
            let mut g = a;
            g.mutate(&m, &mut rng);
            if g.p1 != a.p1 {
                moved += 1;
                logs.push((g.p1 / a.p1).ln());
            }
        }
        // Binomial(4000, 0.3): sd 29.
        assert!((moved as f64 - 0.3 * n as f64).abs() < 90.0, "moved {moved}");
        let mean = logs.iter().sum::<f64>() / logs.len() as f64;
        let sd = (logs.iter().map(|l| (l - mean).powi(2)).sum::<f64>() / logs.len() as f64).sqrt();
        // ~1200 samples: the mean's sd is 0.003, the sd's about 0.002.
        assert!(mean.abs() < 0.01, "mean log-step {mean}");
        assert!((sd - 0.1).abs() < 0.01, "sd of the log-step {sd}");
    }

    #[test]
    fn no_mutation_at_rate_zero_and_genes_stay_in_range() {
        let (a, b) = two();
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut g = a;
        g.mutate(&Mutation { rate: 0.0, sigma: 0.5 }, &mut rng);
        assert_eq!(g, a);
        let wild = Mutation { rate: 1.0, sigma: 1.0 };
        let mut g = Genome::cross(&a, &b, &mut rng);
        for _ in 0..500 {
            g.mutate(&wild, &mut rng);
            assert!((0.7..=1.4).contains(&g.length_scale) && g.f1 > g.f0 && g.persistence >= 0.0, "{g:?}");
            assert!(g.sensitivity_box.iter().all(|b| (0.1..=3.0).contains(b)));
        }
    }

    #[test]
    fn the_same_seed_breeds_the_same_child() {
        let (a, b) = two();
        let m = Mutation { rate: 0.5, sigma: 0.2 };
        let child = |seed| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let mut c = Genome::cross(&a, &b, &mut rng);
            c.mutate(&m, &mut rng);
            c
        };
        assert_eq!(child(7), child(7));
        assert_ne!(child(7), child(8));
    }
}
