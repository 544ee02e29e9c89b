//! Life (the paper's closing paragraph, "the spawning behavior of the female (release of
//! gametes) and the male (fertilization)"; `docs/life.md`): spawning after courtship's
//! mating, eggs, hatching, growth, death by starvation, and the ledger of every fish that
//! lived. Heredity itself is [`crate::genome`].
//!
//! What happens, in the **life** stage that ends a step of a world with life (after resolve):
//!
//! 1. **Deaths.** A prey swallowed this step dies of predation. A fish whose hunger has stayed
//!    at 1 for [`LifeConfig::starve_after`] seconds dies of starvation (its slot is freed as an
//!    eaten fish's is).
//! 2. **Spawning.** A [`WorldEvent::Mated`] of two grown fishes with lineages: the female
//!    releases [`LifeConfig::eggs`] eggs about her centre of mass; the male fertilizes those
//!    within [`LifeConfig::fertilize_radius`] of his. Eggs are food particles
//!    ([`crate::world::food::Particle::egg`]): they sink and drift with the current, and
//!    any fish may eat them (so they count as a meal). Each fertilized egg carries its child's
//!    genome: the parents' crossed and mutated ([`crate::genome::Genome`]).
//! 3. **Eggs.** A fertilized egg hatches [`LifeConfig::hatch_after`] seconds after it was laid
//!    into a larva at the egg's place, heading a random horizontal way, its sex drawn at even
//!    odds; an unfertilized egg is gone after [`LifeConfig::egg_life`] seconds. A world holding
//!    [`LifeConfig::max_fish`] live fishes hatches none (the egg is lost, counted): a safety
//!    limit, which the evolution scene's food keeps the population well under.
//! 4. **Growth.** A larva hatches at [`LifeConfig::larva_scale`] of its adult length (its
//!    genome's length scale times its species') and grows in
//!    [`LifeConfig::growth_stages`] equal stages over [`LifeConfig::grow_after`] seconds. Each
//!    stage rebuilds the body at the same pose: the nodes are scaled about the centre of mass
//!    and the velocities kept, and the fish becomes a fish of its species' *form* at the new
//!    length ([`crate::species::Species::form_of`]): the same body preset, whose masses
//!    (∝ length³), spring constants (∝ length³) and water coefficients (∝ length) are those
//!    [`crate::body::BodyModel::new`] builds for that length, so physics stays honest at
//!    every size. Forms come in a ladder of lengths 2^(k/8) times the species' (k = −14 … 4,
//!    0.30 to 1.41): a body length is the rung nearest to what the genome and the age ask for.
//!    A larva's mind is simplified ([`crate::mind::MindState::larva`]): it eats, flees and
//!    avoids, and neither schools nor courts until grown.
//!
//! Predators (§6: they neither court nor mate) are outside the cycle: they have no lineage,
//! neither hatch nor starve. Every random number comes from the world's generator, in slot
//! and egg order, so a run with life is deterministic for any thread count.

use glam::DVec3;
use rand::Rng;
use serde::{Deserialize, Serialize};

use super::food::FoodId;
use super::{remove_slot, World, WorldEvent};
use crate::body::BodyFrame;
use crate::genome::{gaussian, Genome, Lineage, Mutation};
use crate::mind::FishHabits;
use crate::species::{Kind, Species};

/// The ladder of form lengths: rung k is 2^(k / [`RUNGS_PER_OCTAVE`]) of the species' length.
pub const RUNGS_PER_OCTAVE: f64 = 8.0;
/// The lowest rung (0.30 of the species' length).
pub const LOWEST_RUNG: i32 = -14;
/// The highest rung (1.41 of the species' length).
pub const HIGHEST_RUNG: i32 = 4;

/// The `[life]` table of a scene: spawning, heredity, growth and starvation. A scene without
/// one has no life: fishes neither spawn nor starve (and nothing else changes).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LifeConfig {
    /// Probability that a continuous gene mutates from parents to child, in [0, 1].
    pub mutation_rate: f64,
    /// Relative size of a mutation, in [0, 1] (see [`crate::genome`]).
    pub mutation_sigma: f64,
    /// Whether the founders (the scene's fishes) start with their species' genome mutated
    /// once, so that selection has variation to act on from the start.
    pub founder_variation: bool,
    /// Eggs a female releases at each mating, 1–100.
    pub eggs: u32,
    /// Standard deviation of where eggs are released about the female's centre of mass,
    /// metres.
    pub egg_spread: f64,
    /// Distance from the male's centre of mass within which he fertilizes an egg, metres.
    pub fertilize_radius: f64,
    /// Seconds from laying to hatching of a fertilized egg.
    pub hatch_after: f64,
    /// Seconds an unfertilized egg lasts.
    pub egg_life: f64,
    /// Seconds from hatching to grown.
    pub grow_after: f64,
    /// Stages of growth (the body is rebuilt at each), 1–20.
    pub growth_stages: u32,
    /// A fresh larva's length as a fraction of its adult length, in [0.3, 1].
    pub larva_scale: f64,
    /// Seconds a fish's hunger may stay at 1 before it starves.
    pub starve_after: f64,
    /// No egg hatches while this many fishes live (a safety limit).
    pub max_fish: u32,
}

impl Default for LifeConfig {
    fn default() -> Self {
        LifeConfig {
            mutation_rate: 0.2,
            mutation_sigma: 0.1,
            founder_variation: true,
            eggs: 6,
            egg_spread: 0.1,
            fertilize_radius: 1.0,
            hatch_after: 30.0,
            egg_life: 60.0,
            grow_after: 120.0,
            growth_stages: 4,
            larva_scale: 0.5,
            starve_after: 120.0,
            max_fish: 400,
        }
    }
}

impl LifeConfig {
    /// The mutation rates.
    pub fn mutation(&self) -> Mutation {
        Mutation { rate: self.mutation_rate, sigma: self.mutation_sigma }
    }

    /// The growth stage of a larva `age` seconds after it hatched: one of `growth_stages`
    /// equal stages over `grow_after` seconds, then [`Lineage::ADULT`].
    pub fn stage_at(&self, age: f64) -> u8 {
        let stage_s = self.grow_after / f64::from(self.growth_stages.max(1));
        let stage = (age / stage_s).floor().max(0.0) as u32;
        if stage >= self.growth_stages {
            Lineage::ADULT
        } else {
            stage as u8
        }
    }
}

/// What life adds to the model: its settings and each species' forms.
#[derive(Debug, Clone, PartialEq)]
pub struct LifeModel {
    /// The `[life]` table.
    pub config: LifeConfig,
    /// For each species index that has a life cycle, the world species of each rung of its
    /// ladder (from [`LOWEST_RUNG`]); empty for predators and for forms. Shared, so that the
    /// life stage's copy of the model each step allocates nothing.
    pub forms: std::sync::Arc<[Vec<usize>]>,
}

impl LifeModel {
    /// The species of the rung nearest `scale` times the length of `base`.
    pub fn form(&self, base: usize, scale: f64) -> usize {
        let k = (RUNGS_PER_OCTAVE * scale.max(1e-6).log2()).round() as i32;
        let k = k.clamp(LOWEST_RUNG, HIGHEST_RUNG);
        self.forms[base][(k - LOWEST_RUNG) as usize]
    }
}

/// How a fish died.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum Death {
    /// Swallowed by a predator (§6.1).
    Eaten,
    /// Its hunger stayed at 1 for `starve_after` seconds.
    Starved,
}

/// One fish in the ledger of all that lived.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LifeRecord {
    /// Its lineage at birth (stage and starvation clock as it hatched).
    pub lineage: Lineage,
    /// Index of its species (the species it is a form of) in the world's species.
    pub species: usize,
    /// True for a male.
    pub male: bool,
    /// When it died, seconds; `None` while it lives.
    pub died: Option<f64>,
    /// How it died.
    pub death: Option<Death>,
    /// Its children that hatched.
    pub children: u32,
}

/// An egg: a food particle and what it will hatch into.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Egg {
    /// Its particle among the world's food (eaten when the handle no longer resolves).
    pub food: FoodId,
    /// When it was laid, seconds.
    pub laid: f64,
    /// The species (not a form) it hatches into.
    pub species: usize,
    /// The mother's serial.
    pub mother: u64,
    /// The father's serial, once fertilized.
    pub father: Option<u64>,
    /// The child's genome, once fertilized.
    pub genome: Option<Genome>,
    /// The child's generation.
    pub generation: u32,
}

/// Counts over the run.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct LifeCounts {
    /// Matings that released eggs.
    pub spawnings: u64,
    /// Eggs released.
    pub eggs_laid: u64,
    /// Eggs fertilized.
    pub eggs_fertilized: u64,
    /// Eggs eaten by fishes.
    pub eggs_eaten: u64,
    /// Unfertilized eggs gone after `egg_life`.
    pub eggs_decayed: u64,
    /// Fertilized eggs that could not hatch because `max_fish` fishes lived.
    pub eggs_crowded: u64,
    /// Larvae hatched.
    pub hatched: u64,
    /// Larvae grown to adults.
    pub grown: u64,
    /// Fishes starved.
    pub starved: u64,
    /// Fishes with a lineage eaten by predators.
    pub eaten: u64,
}

/// Seconds between two entries of the census.
pub const CENSUS_EVERY_S: f64 = 10.0;

/// The population at one time: what the census takes every [`CENSUS_EVERY_S`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Census {
    /// Simulated time, seconds.
    pub time: f64,
    /// Live fishes with a lineage.
    pub alive: u32,
    /// Of them, larvae.
    pub larvae: u32,
    /// Live fishes without one (predators).
    pub others: u32,
    /// Eggs in the water.
    pub eggs: u32,
    /// Food particles in the water (eggs not counted).
    pub food: u32,
    /// The highest generation alive.
    pub max_generation: u32,
    /// The mean generation of those alive.
    pub mean_generation: f64,
}

/// Life's part of the world's state.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct LifeState {
    /// Eggs in the water, in laying order.
    pub eggs: Vec<Egg>,
    /// Every fish that lived, by serial.
    pub ledger: Vec<LifeRecord>,
    /// Counts over the run.
    pub counts: LifeCounts,
    /// The population every [`CENSUS_EVERY_S`] seconds, from time 0.
    pub census: Vec<Census>,
}

/// The forms a world with life makes for each species that has a life cycle: a copy of the
/// species at each rung of the ladder other than its own (rung 0). Appended to `species`;
/// returns each species' ladder.
pub fn make_forms(species: &mut Vec<Species>) -> Vec<Vec<usize>> {
    let n = species.len();
    let mut forms = vec![Vec::new(); n];
    for (b, ladder) in forms.iter_mut().enumerate() {
        if species[b].mind.kind == Kind::Predator || species[b].form_of.is_some() {
            continue;
        }
        for k in LOWEST_RUNG..=HIGHEST_RUNG {
            if k == 0 {
                ladder.push(b);
                continue;
            }
            let scale = (k as f64 / RUNGS_PER_OCTAVE).exp2();
            let base = &species[b];
            let mut f = base.with_length(base.body.length * scale);
            f.name = format!("{}@{:.2}", base.name, scale);
            f.form_of = Some(b);
            species.push(f);
            ladder.push(species.len() - 1);
        }
    }
    forms.resize(species.len(), Vec::new());
    forms
}

impl World {
    /// Turns life on: makes each species' forms and gives every live fish of a species with
    /// a life cycle a founder's lineage (generation 0, its species' genome, mutated once when
    /// `config.founder_variation`), its habits and body form from that genome. Call it once,
    /// after the founders are added and before the first step.
    pub fn enable_life(&mut self, config: LifeConfig) {
        let forms = make_forms(&mut self.model.species);
        self.model.life = Some(LifeModel { config, forms: forms.into() });
        self.state.life = Some(LifeState::default());
        let founders: Vec<usize> = self.state.live().collect();
        for i in founders {
            let species = self.state.fish[i].species;
            if self.model.life.as_ref().is_some_and(|l| l.forms[species].is_empty()) {
                continue;
            }
            let mut genome = Genome::of_species(&self.model.species[species]);
            if config.founder_variation {
                genome.mutate(&config.mutation(), &mut self.state.rng);
            }
            let lineage = Lineage {
                serial: 0,
                parents: None,
                generation: 0,
                born: self.state.time,
                genome,
                stage: Lineage::ADULT,
                starving: 0.0,
            };
            self.enter(i, species, lineage);
            let form = self.model.life.as_ref().expect("just set").form(species, genome.length_scale);
            regrow(self, i, form);
        }
    }

    /// Gives slot `i` (a fish of `species`, not a form) its lineage and genome's habits, and
    /// enters it in the ledger.
    fn enter(&mut self, i: usize, species: usize, mut lineage: Lineage) {
        let s = &mut self.state;
        let life = s.life.as_mut().expect("a world with life");
        lineage.serial = life.ledger.len() as u64;
        life.ledger.push(LifeRecord {
            lineage,
            species,
            male: s.fish[i].male,
            died: None,
            death: None,
            children: 0,
        });
        s.fish[i].life = Some(Box::new(lineage));
        s.minds[i].habits = FishHabits::of_genome(&lineage.genome);
        s.minds[i].larva = !lineage.adult();
        s.motors[i].swim_gain = lineage.genome.swim_gain;
    }

    /// The life stage (see the module's header).
    pub(super) fn life_stage(&mut self) {
        let Some(lm) = self.model.life.clone() else { return };
        let cfg = lm.config;
        let (dt, now) = (self.model.dt, self.state.time + self.model.dt);
        let due = self.state.life.as_ref().map_or(0, |l| l.census.len()) as f64 * CENSUS_EVERY_S;
        if self.state.time >= due - 0.5 * dt {
            self.take_census();
        }

        // 1. Deaths: of predation this step, then of starvation.
        let eaten: Vec<usize> = self
            .state
            .events
            .iter()
            .filter_map(|e| match e {
                WorldEvent::PreyEaten { prey, .. } => Some(prey.slot()),
                _ => None,
            })
            .collect();
        for i in eaten {
            if let Some(l) = self.state.fish[i].life.as_deref().copied() {
                self.died(l.serial, now, Death::Eaten);
            }
        }
        let live: Vec<usize> = self.state.live().collect();
        for &i in &live {
            let hungry = self.state.minds[i].hunger >= 1.0;
            let fish = self.state.fish[i].id(i);
            let Some(l) = self.state.fish[i].life.as_mut() else { continue };
            l.starving = if hungry { l.starving + dt } else { 0.0 };
            if l.starving > cfg.starve_after {
                let serial = l.serial;
                remove_slot(&mut self.state, i);
                if let Some(look) = self.index.look_mut(i) {
                    look.alive = false;
                }
                self.died(serial, now, Death::Starved);
                self.state.events.push(WorldEvent::Starved { fish });
            }
        }

        // 2. Spawning.
        let matings: Vec<(usize, usize)> = self
            .state
            .events
            .iter()
            .filter_map(|e| match e {
                WorldEvent::Mated { male, female } => Some((male.slot(), female.slot())),
                _ => None,
            })
            .collect();
        for (m, f) in matings {
            self.spawn(&lm, m, f, now);
        }

        // 3. Eggs.
        let eggs = std::mem::take(&mut self.state.life.as_mut().expect("life").eggs);
        let mut kept = Vec::with_capacity(eggs.len());
        for egg in eggs {
            let Some(p) = self.state.food.get(egg.food).copied() else {
                self.counts().eggs_eaten += 1;
                continue;
            };
            let age = now - egg.laid;
            match (egg.father, egg.genome) {
                (Some(father), Some(genome)) if age >= cfg.hatch_after => {
                    self.state.food.remove(egg.food);
                    if self.state.live_count() >= cfg.max_fish as usize {
                        self.counts().eggs_crowded += 1;
                        continue;
                    }
                    self.hatch(&lm, &egg, father, genome, p.pos, now);
                }
                (None, _) if age >= cfg.egg_life => {
                    self.state.food.remove(egg.food);
                    self.counts().eggs_decayed += 1;
                }
                _ => kept.push(egg),
            }
        }
        self.state.life.as_mut().expect("life").eggs = kept;

        // 4. Growth.
        let live: Vec<usize> = self.state.live().collect();
        for i in live {
            let Some(l) = self.state.fish[i].life.as_deref().copied() else { continue };
            if l.adult() {
                continue;
            }
            // A larva's stage is below ADULT, so a grown fish always passes.
            let new_stage = cfg.stage_at(now - l.born);
            if new_stage <= l.stage {
                continue;
            }
            let grown = new_stage == Lineage::ADULT;
            let base = self.model.species[self.state.fish[i].species].kin(self.state.fish[i].species);
            let frac = if grown { 1.0 } else { f64::from(new_stage) / f64::from(cfg.growth_stages) };
            let scale = l.genome.length_scale * (cfg.larva_scale + (1.0 - cfg.larva_scale) * frac);
            regrow(self, i, lm.form(base, scale));
            let fish = self.state.fish[i].id(i);
            if let Some(l) = self.state.fish[i].life.as_mut() {
                l.stage = new_stage;
            }
            if grown {
                self.state.minds[i].larva = false;
                self.counts().grown += 1;
            }
            self.state.events.push(WorldEvent::Grew { fish, stage: new_stage });
        }
    }

    fn take_census(&mut self) {
        let s = &self.state;
        let mut c = Census { time: s.time, ..Census::default() };
        let mut generations = 0.0;
        for i in s.live() {
            match s.fish[i].life.as_deref().copied() {
                Some(l) => {
                    c.alive += 1;
                    c.larvae += u32::from(!l.adult());
                    c.max_generation = c.max_generation.max(l.generation);
                    generations += f64::from(l.generation);
                }
                None => c.others += 1,
            }
        }
        c.mean_generation = if c.alive > 0 { generations / f64::from(c.alive) } else { 0.0 };
        c.food = s.food.live() as u32;
        let life = self.state.life.as_mut().expect("a world with life");
        c.eggs = life.eggs.len() as u32;
        life.census.push(c);
    }

    fn counts(&mut self) -> &mut LifeCounts {
        &mut self.state.life.as_mut().expect("a world with life").counts
    }

    fn died(&mut self, serial: u64, now: f64, death: Death) {
        let life = self.state.life.as_mut().expect("a world with life");
        if let Some(r) = life.ledger.get_mut(serial as usize) {
            if r.died.is_none() {
                r.died = Some(now);
                r.death = Some(death);
                match death {
                    Death::Eaten => life.counts.eaten += 1,
                    Death::Starved => life.counts.starved += 1,
                }
            }
        }
    }

    /// The female in slot `f` releases her eggs; the male in slot `m` fertilizes those near
    /// him.
    fn spawn(&mut self, lm: &LifeModel, m: usize, f: usize, now: f64) {
        let s = &self.state;
        let (Some(mother), Some(father)) =
            (s.fish[f].life.as_deref().copied(), s.fish[m].life.as_deref().copied())
        else {
            return;
        };
        if !(s.fish[f].alive && s.fish[m].alive && mother.adult() && father.adult()) {
            return;
        }
        let sp = |i: usize| &self.model.species[s.fish[i].species];
        let centre = BodyFrame::of(&sp(f).body, &s.bodies[f]).com;
        let his = BodyFrame::of(&sp(m).body, &s.bodies[m]).com;
        let species = sp(f).kin(s.fish[f].species);
        let cfg = lm.config;
        let (mut laid, mut fertilized) = (0u32, 0u32);
        for _ in 0..cfg.eggs {
            let rng = &mut self.state.rng;
            let offset = DVec3::new(gaussian(rng), gaussian(rng), gaussian(rng)) * cfg.egg_spread;
            let pos = self.model.tank.clamp_inside(centre + offset, 0.01);
            let food = self.state.food.spawn_egg(pos);
            let mut egg = Egg {
                food,
                laid: now,
                species,
                mother: mother.serial,
                father: None,
                genome: None,
                generation: mother.generation.max(father.generation) + 1,
            };
            if pos.distance(his) <= cfg.fertilize_radius {
                let mut g = Genome::cross(&mother.genome, &father.genome, rng);
                g.mutate(&cfg.mutation(), rng);
                egg.father = Some(father.serial);
                egg.genome = Some(g);
                fertilized += 1;
            }
            laid += 1;
            self.state.life.as_mut().expect("life").eggs.push(egg);
        }
        let c = self.counts();
        c.spawnings += 1;
        c.eggs_laid += u64::from(laid);
        c.eggs_fertilized += u64::from(fertilized);
        let (female, male) = (self.state.fish[f].id(f), self.state.fish[m].id(m));
        self.state.events.push(WorldEvent::Spawned { female, male, eggs: laid, fertilized });
    }

    /// A larva hatches from `egg` at `pos`.
    fn hatch(&mut self, lm: &LifeModel, egg: &Egg, father: u64, genome: Genome, pos: DVec3, now: f64) {
        let a = self.state.rng.random_range(0.0..std::f64::consts::TAU);
        let male = self.state.rng.random::<bool>();
        let form = lm.form(egg.species, genome.length_scale * lm.config.larva_scale);
        let bl = self.model.species[form].body.length;
        let pos = self.model.tank.clamp_inside(pos, 0.6 * bl);
        let Ok(id) = self.add_fish(form, pos, DVec3::new(a.cos(), a.sin(), 0.0)) else { return };
        let i = id.slot();
        self.state.fish[i].male = male;
        let lineage = Lineage {
            serial: 0,
            parents: Some([egg.mother, father]),
            generation: egg.generation,
            born: now,
            genome,
            stage: 0,
            starving: 0.0,
        };
        self.enter(i, egg.species, lineage);
        let life = self.state.life.as_mut().expect("life");
        for parent in [egg.mother, father] {
            if let Some(r) = life.ledger.get_mut(parent as usize) {
                r.children += 1;
            }
        }
        life.counts.hatched += 1;
        self.state.events.push(WorldEvent::Hatched { fish: id });
    }
}

/// Rebuilds the body of the fish in slot `i` as a fish of species `form` at the same pose:
/// nodes scaled about the centre of mass by the ratio of the lengths, velocities and
/// contractions kept.
fn regrow(w: &mut World, i: usize, form: usize) {
    let old = w.state.fish[i].species;
    if old == form {
        return;
    }
    let (from, to) = (&w.model.species[old].body, &w.model.species[form].body);
    let ratio = to.length / from.length;
    let body = &mut w.state.bodies[i];
    let com = BodyFrame::of(from, body).com;
    for x in body.x.iter_mut() {
        *x = com + (*x - com) * ratio;
    }
    w.state.fish[i].species = form;
    w.state.fish[i].last_com = BodyFrame::of(to, &w.state.bodies[i]).com;
    w.index.forget_looks();
}
