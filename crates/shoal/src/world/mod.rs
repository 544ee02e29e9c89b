//! The world and its step (DESIGN §1, §8): a bounded water volume with its seabed, rocks,
//! plants, food, the hook and line, the current, temperature and light fields, and the
//! fishes that live in it.

pub mod fields;
pub mod food;
pub mod hook;
pub mod obstacles;
pub mod plants;
pub mod suction;
pub mod water;

use std::time::Instant;

use glam::DVec3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::behavior::{self, Actuators, BodyView};
use crate::body::integrate::External;
use crate::body::topology::{ring, NODES, SNOUT, TAIL_BOTTOM, TAIL_TOP};
use crate::body::{self, BodyFrame, BodyModel, BodyParams, BodyState, IntegratorConfig, Preset, StepScratch};
use crate::hydro::{self, FinCommand};
use crate::mind::{self, Habits, Intention, MindState, SelfView, SpeciesMind, Surroundings};
use crate::motor::{self, MotorParams, MotorState};
use crate::senses::{self, Eye, ObstaclePercept, Percept, PerceptKind, Sensed, Senses, SpatialGrid};
use fields::{CurrentField, LightField, TemperatureField};
use food::{Food, FoodConfig, FoodId};
use hook::Hook;
use obstacles::{Rock, RockIndex};
use plants::{PlantConfig, PlantModel, PlantState, PLANT_NODES};
use water::Tank;

/// How a species looks and senses (paper §3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpeciesTraits {
    /// Body colour, sRGB.
    pub color: [u8; 3],
    /// Vision radius in body lengths, capped by the water's visibility.
    pub vision_radius_bl: f64,
    /// Smell radius for food in body lengths (larger than the vision radius).
    pub smell_radius_bl: f64,
    /// Reach of an open mouth's suction in body lengths.
    pub suction_radius_bl: f64,
    /// Speed at which suction draws food in at the mouth, body lengths per second.
    pub suction_speed_bl: f64,
    /// Distance from the mouth within which a particle is swallowed, body lengths.
    pub eat_radius_bl: f64,
    /// Reach of an open predator mouth's suction on prey fish, body lengths (§6.1's suck-in:
    /// a gulp that draws in a whole fish reaches farther than one that takes a particle).
    #[serde(default = "default_prey_suction")]
    pub prey_suction_radius_bl: f64,
}

fn default_prey_suction() -> f64 {
    1.0
}

impl Default for SpeciesTraits {
    fn default() -> Self {
        Self {
            color: [230, 140, 40],
            vision_radius_bl: 12.0,
            smell_radius_bl: 25.0,
            suction_radius_bl: 0.6,
            suction_speed_bl: 3.0,
            eat_radius_bl: 0.12,
            prey_suction_radius_bl: default_prey_suction(),
        }
    }
}

/// A species: the shared body model, calibrated motor controllers and traits.
#[derive(Debug, Clone)]
pub struct Species {
    pub name: String,
    pub body: BodyModel,
    pub motor: MotorParams,
    pub traits: SpeciesTraits,
}

impl Species {
    /// A species from a preset's body and motor calibration.
    pub fn from_preset(name: &str, preset: Preset, length: f64, integrator: IntegratorConfig) -> Self {
        let body = BodyModel::new(BodyParams::preset(preset), length, integrator);
        Self {
            name: name.to_string(),
            body,
            motor: motor::calibrate::motor_params(preset),
            traits: SpeciesTraits::default(),
        }
    }

    /// The default species: a Shoal-preset fish one body length long at the default step.
    pub fn default_species() -> Self {
        Self::preset_species(Preset::Shoal)
    }

    /// A fish one body length long with the preset's body, motor calibration and integrator.
    pub fn preset_species(preset: Preset) -> Self {
        Self::from_preset(
            &format!("{preset:?}").to_lowercase(),
            preset,
            1.0,
            IntegratorConfig::for_preset(preset),
        )
    }

    /// The same species at another body length, metres.
    pub fn with_length(&self, length: f64) -> Self {
        Self { body: BodyModel::new(self.body.params.clone(), length, self.body.integrator), ..self.clone() }
    }
}

/// A handle to a fish: its slot and the slot's generation, so that an eaten fish's handle
/// never resolves to the fish that later takes its slot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct FishId {
    pub index: u32,
    pub generation: u32,
}

/// One fish: body, motor and senses.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Fish {
    pub species: usize,
    pub generation: u32,
    pub alive: bool,
    /// Sex (§4.1 habits): true for a male.
    pub male: bool,
    pub body: BodyState,
    pub motor: MotorState,
    /// Mouth open: its suction draws food in and food at the mouth is swallowed (§6.1).
    /// Written by the behavior stage.
    pub mouth_open: bool,
    /// External forces on each node for this step. Written by the forces stage.
    pub forces: External,
    /// Fin command of this step. Written by the motor stage.
    pub fins: FinCommand,
    /// Centre of mass at the end of the last finite step. Written by the resolve stage.
    pub last_com: DVec3,
}

/// Something that happened during a step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum WorldEvent {
    FoodEaten {
        fish: FishId,
        food: FoodId,
    },
    Hooked {
        fish: FishId,
    },
    /// A predator sucked in and swallowed a prey (§6.1); the prey is removed.
    PreyEaten {
        predator: FishId,
        prey: FishId,
    },
    /// A fish's intention changed (codes of [`crate::mind::Intention`]).
    IntentionChanged {
        fish: FishId,
        from: u8,
        to: u8,
    },
    /// A fish entered a courtship stage (§6.3; codes of [`crate::record::courtship`]: 0 none
    /// or abandoned, 1 looping, 2 circling, 3 ascending, 4 nuzzling).
    CourtshipStage {
        fish: FishId,
        stage: u8,
    },
    /// A male and a female mated (the end of §6.3's courtship).
    Mated {
        male: FishId,
        female: FishId,
    },
    /// A fish whose state went non-finite was reset to rest at its last good position.
    NonFiniteReset {
        fish: FishId,
    },
    /// Nodes of a fish were still inside a rock after the contacts were resolved.
    ObstaclePenetration {
        fish: FishId,
    },
    /// Two fishes' bodies came to overlap (counted once as they meet, not every step they
    /// stay in contact).
    FishInterpenetration {
        a: FishId,
        b: FishId,
    },
}

/// Counters of things that should not happen, over the whole run.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Health {
    pub nonfinite_resets: u64,
    /// Fish nodes found inside a rock after contacts were resolved.
    pub obstacle_penetrations: u64,
    /// Fish nodes that needed pushing out of a rock (contacts resolved).
    pub rock_contacts: u64,
    /// Times two fishes' bodies came to overlap.
    #[serde(default)]
    pub fish_interpenetrations: u64,
}

/// Wall-clock seconds spent in each stage, summed over steps.
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize)]
pub struct StageTimes {
    pub environment: f64,
    pub perceive: f64,
    pub motor: f64,
    pub forces: f64,
    pub integrate: f64,
    pub resolve: f64,
}

/// Wall-clock seconds of the mind and behavior stages (§4–§6), summed over steps; kept beside
/// [`StageTimes`], whose fields the bench reports one by one.
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize)]
pub struct MindStageTimes {
    pub mind: f64,
    pub behave: f64,
}

/// The simulated world.
#[derive(Debug, Clone)]
pub struct World {
    pub species: Vec<Species>,
    pub fish: Vec<Fish>,
    /// What each fish sensed this step, by fish slot. Written by the perceive stage. (Kept
    /// beside the fishes rather than in them: the perceive stage visits fishes in spatial
    /// order, and this small array stays in cache where the fishes would not.)
    pub senses: Vec<Senses>,
    pub tank: Tank,
    pub rocks: Vec<Rock>,
    pub plant_models: Vec<PlantModel>,
    pub plants: Vec<PlantState>,
    pub food: Food,
    pub hook: Option<Hook>,
    pub current: CurrentField,
    pub temperature: TemperatureField,
    pub light: LightField,
    /// How far one can see in this water, metres.
    pub visibility: f64,
    /// Simulated time, seconds.
    pub time: f64,
    pub steps: u64,
    pub stage_times: StageTimes,
    pub mind_stage_times: MindStageTimes,
    /// Each fish's mind, by fish slot. Written by the mind stage (mental state, intention,
    /// focus), the behavior stage (its clocks) and the resolve stage (meals).
    pub minds: Vec<MindState>,
    /// Each species' mind, by species index; a species without one (a world built by hand)
    /// gets the built-in species of its name, or the built-in pacifist.
    pub species_minds: Vec<SpeciesMind>,
    /// Whether the mind and behavior stages run: the fishes are autonomous. Off in a world
    /// built with [`World::new`] or [`World::with_tank`] (the caller drives the motor
    /// controllers); [`World::enable_minds`] turns it on.
    pub autonomous: bool,
    /// Events of the last step.
    pub events: Vec<WorldEvent>,
    pub health: Health,
    /// Run only the motor, forces and integrate stages (for `shoal bench --physics-only`).
    pub physics_only: bool,
    pub seed: u64,
    rng: ChaCha8Rng,
    fish_grid: SpatialGrid,
    food_grid: SpatialGrid,
    rock_index: RockIndex,
    /// What each fish shows the others, computed at the end of each step.
    looks: Vec<Look>,
    /// Pairs of fishes (slots, smaller first) whose bodies overlapped at the last step.
    fish_touching: std::collections::BTreeSet<(u32, u32)>,
}

/// Everything about a world that changes while it runs — what a snapshot stores. The rest
/// (species models, the tank) is rebuilt from the scene; caches (spatial indexes, what the
/// fishes show each other) are recomputed from this state, so a restored world continues
/// bit for bit as the original would have.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WorldState {
    pub fish: Vec<Fish>,
    pub senses: Vec<Senses>,
    pub rocks: Vec<Rock>,
    pub plants: Vec<PlantState>,
    pub food: Food,
    /// The hook with its progress (a scene file's `[hook]` has no progress to store).
    #[serde(with = "hook::snapshot")]
    pub hook: Option<Hook>,
    pub current: CurrentField,
    pub temperature: TemperatureField,
    pub light: LightField,
    pub visibility: f64,
    pub time: f64,
    pub steps: u64,
    pub events: Vec<WorldEvent>,
    pub health: Health,
    pub seed: u64,
    pub rng: ChaCha8Rng,
    /// Pairs of fishes in contact at the last step (so a resumed run counts contacts as the
    /// original would).
    #[serde(default)]
    pub fish_touching: std::collections::BTreeSet<(u32, u32)>,
    /// Each fish's mind (absent in snapshots written before minds existed).
    #[serde(default)]
    pub minds: Vec<MindState>,
    #[serde(default)]
    pub autonomous: bool,
}

/// Distance kept between a node and any surface, as a fraction of the body length.
const CONTACT_MARGIN_BL: f64 = 0.01;

impl World {
    /// A world of the given species in a default tank with no rocks, plants, food or hook.
    pub fn new(species: Vec<Species>) -> Self {
        Self::with_tank(species, Tank::default(), 0)
    }

    /// A world of the given species in `tank`, seeded with `seed`.
    pub fn with_tank(species: Vec<Species>, tank: Tank, seed: u64) -> Self {
        Self {
            species,
            fish: Vec::new(),
            senses: Vec::new(),
            tank,
            rocks: Vec::new(),
            plant_models: Vec::new(),
            plants: Vec::new(),
            food: Food::new(FoodConfig { count: 0, ..FoodConfig::default() }),
            hook: None,
            current: CurrentField::default(),
            temperature: TemperatureField::default(),
            light: LightField::default(),
            visibility: 30.0,
            time: 0.0,
            steps: 0,
            stage_times: StageTimes::default(),
            mind_stage_times: MindStageTimes::default(),
            minds: Vec::new(),
            species_minds: Vec::new(),
            autonomous: false,
            events: Vec::new(),
            health: Health::default(),
            physics_only: false,
            seed,
            rng: ChaCha8Rng::seed_from_u64(seed),
            fish_grid: SpatialGrid::default(),
            food_grid: SpatialGrid::default(),
            rock_index: RockIndex::default(),
            looks: Vec::new(),
            fish_touching: Default::default(),
        }
    }

    /// Adds a fish at rest at `pos` heading along `heading`; returns its handle.
    pub fn add_fish(&mut self, species: usize, pos: DVec3, heading: DVec3) -> FishId {
        let body = self.species[species].body.spawn(pos, heading);
        let fish = Fish {
            species,
            generation: 0,
            alive: true,
            male: false,
            last_com: BodyFrame::of(&self.species[species].body, &body).com,
            body,
            motor: MotorState::default(),
            mouth_open: false,
            forces: External::default(),
            fins: FinCommand::default(),
        };
        self.fish.push(fish);
        self.senses.push(Senses::default());
        self.fill_species_minds();
        let index = self.fish.len() as u64 - 1;
        let seed = self.seed.wrapping_mul(0x2545_f491_4f6c_dd1d) ^ index.wrapping_mul(0x9e37_79b9_7f4a_7c15);
        self.minds.push(MindState::new(Habits::of(&self.species_minds[species]), seed));
        FishId { index: index as u32, generation: 0 }
    }

    /// Gives every species without a mind the built-in one of its name.
    fn fill_species_minds(&mut self) {
        while self.species_minds.len() < self.species.len() {
            let name = &self.species[self.species_minds.len()].name;
            self.species_minds.push(SpeciesMind::builtin(name));
        }
    }

    /// Sets the mind of species `i` and the habits of its fishes.
    pub fn set_species_mind(&mut self, i: usize, m: SpeciesMind) {
        self.fill_species_minds();
        for (f, st) in self.fish.iter().zip(self.minds.iter_mut()) {
            if f.species == i {
                st.habits = Habits::of(&m);
            }
        }
        self.species_minds[i] = m;
    }

    /// Makes the fishes autonomous: the mind and behavior stages drive their motor
    /// controllers from now on.
    pub fn enable_minds(&mut self) {
        self.fill_species_minds();
        self.autonomous = true;
    }

    /// The live fish of `id`.
    pub fn get(&self, id: FishId) -> Option<&Fish> {
        self.fish.get(id.index as usize).filter(|f| f.alive && f.generation == id.generation)
    }

    /// The live fish of `id`, mutably.
    pub fn get_mut(&mut self, id: FishId) -> Option<&mut Fish> {
        self.fish.get_mut(id.index as usize).filter(|f| f.alive && f.generation == id.generation)
    }

    /// Handle of the fish in slot `i`.
    pub fn id(&self, i: usize) -> FishId {
        FishId { index: i as u32, generation: self.fish[i].generation }
    }

    /// Adds a plant, a clump of `config.blades` chains; returns the index of its first blade.
    pub fn add_plant(&mut self, config: PlantConfig) -> usize {
        let first = self.plants.len();
        for blade in PlantModel::blades(config) {
            let m = PlantModel::new(blade, self.dt());
            self.plants.push(m.upright());
            self.plant_models.push(m);
        }
        first
    }

    /// Sets the food supply and scatters its initial particles.
    pub fn set_food(&mut self, config: FoodConfig) {
        let bait = self.food.particles.iter().any(|p| p.bait);
        self.food = Food::new(config);
        self.food.scatter(config.count, self.tank.size, &mut self.rng);
        if bait {
            if let Some(h) = self.hook.as_mut() {
                h.bait = Some(self.food.spawn(h.pos, true));
            }
        }
    }

    /// Hangs the hook and its bait.
    pub fn set_hook(&mut self, mut hook: Hook) {
        hook.bait = Some(self.food.spawn(hook.pos, true));
        self.hook = Some(hook);
    }

    /// Ties a fish to the hook by its mouth (what sucking in the bait does).
    pub fn hook_fish(&mut self, id: FishId) {
        if let Some(h) = self.hook.as_mut() {
            if h.hooked.is_none() {
                h.hooked = Some(id);
                if let Some(b) = h.bait.take() {
                    self.food.remove(b);
                }
                self.events.push(WorldEvent::Hooked { fish: id });
            }
        }
    }

    /// The time step, seconds (all species share it).
    pub fn dt(&self) -> f64 {
        self.species.first().map_or(IntegratorConfig::default().dt, |s| s.body.integrator.dt)
    }

    /// Water velocity at `p` now.
    pub fn water_at(&self, p: DVec3) -> DVec3 {
        self.current.at(p, self.time)
    }

    /// Light at `p` now, shaded by rocks.
    pub fn light_at(&self, p: DVec3) -> f64 {
        senses::light_at(&self.light, &self.rocks, p, self.tank.depth())
    }

    /// Advances the world by one time step. Stages, in order, each timed:
    ///
    /// 1. **environment** (DESIGN §8): the hook's script and its bait, food drift, suction
    ///    of open mouths and respawning, plants (pushed by the current and by fishes);
    /// 2. **perceive** (§3): the spatial index is rebuilt; each fish's vision, smell,
    ///    temperature and ambient light;
    /// 3. **motor** (§2.3, §2.4): controllers → muscle contractions and fin angles;
    /// 4. **forces** (§2.2, §2.4): hydrodynamic face forces in the current, pectoral fins, the
    ///    hook's tie;
    /// 5. **integrate** (§2.1): the prefactored implicit step of every body;
    /// 6. **resolve**: contacts with seabed, surface, walls and rocks; non-finite bodies reset;
    ///    eating and hooking; events.
    ///
    /// Between perceive and motor, when the fishes are autonomous ([`World::autonomous`]):
    /// **mind** (§4, §5: mental state, intention, focus) and **behave** (§5.1: the routines
    /// command the motor controllers and mouths), timed in [`World::mind_stage_times`]; after
    /// resolve, meals go into the eaters' stomachs. Fishes are
    /// independent within each parallel stage and collected in index order; everything that
    /// couples them (eating, hooking) runs serially in index order, so the result does not
    /// depend on the thread count.
    pub fn step(&mut self) {
        self.events.clear();
        let t0 = Instant::now();
        if !self.physics_only {
            self.environment();
        }
        let t1 = Instant::now();
        if !self.physics_only {
            self.perceive();
        }
        let tm = Instant::now();
        let minds_on = self.autonomous && !self.physics_only;
        if minds_on {
            self.think();
        }
        let tb = Instant::now();
        if minds_on {
            self.behave();
        }
        let t2 = Instant::now();
        let species = &self.species;
        self.fish.par_iter_mut().filter(|f| f.alive).for_each(|f| {
            let sp = &species[f.species];
            let frame = BodyFrame::of(&sp.body, &f.body);
            let dt = sp.body.integrator.dt;
            f.fins =
                motor::motor_step(&sp.motor, &sp.body, &mut f.motor, &frame, dt, &mut f.body.contraction);
        });
        let t3 = Instant::now();
        self.forces();
        let t4 = Instant::now();
        let species = &self.species;
        self.fish.par_iter_mut().filter(|f| f.alive).for_each_init(StepScratch::default, |scratch, f| {
            let sp = &species[f.species];
            body::step(&sp.body, &mut f.body, &f.forces, scratch);
        });
        let t5 = Instant::now();
        if !self.physics_only {
            self.resolve();
            if minds_on {
                self.digest_meals();
            }
        }
        let t6 = Instant::now();

        let st = &mut self.stage_times;
        st.environment += (t1 - t0).as_secs_f64();
        st.perceive += (tm - t1).as_secs_f64();
        self.mind_stage_times.mind += (tb - tm).as_secs_f64();
        self.mind_stage_times.behave += (t2 - tb).as_secs_f64();
        st.motor += (t3 - t2).as_secs_f64();
        st.forces += (t4 - t3).as_secs_f64();
        st.integrate += (t5 - t4).as_secs_f64();
        st.resolve += (t6 - t5).as_secs_f64();
        self.steps += 1;
        self.time = self.steps as f64 * self.dt();
    }

    /// The mind stage (§4, §5): each fish's mental state, intention and focus, from its
    /// senses of this step. Parallel over fishes; each reads only its own state and senses.
    fn think(&mut self) {
        self.fill_species_minds();
        let dt = self.dt();
        let males: Vec<bool> = self.fish.iter().map(|f| f.male).collect();
        let (species, species_minds, tank) = (&self.species, &self.species_minds, &self.tank);
        let before: Vec<Intention> = self.minds.iter().map(|m| m.intention).collect();
        let (fish, senses) = (&self.fish, &self.senses);
        self.minds.par_iter_mut().enumerate().for_each(|(i, st)| {
            let f = &fish[i];
            if !f.alive || !st.enabled {
                return;
            }
            let sp = &species[f.species];
            let frame = BodyFrame::of(&sp.body, &f.body);
            let me = SelfView {
                index: i as u32,
                frame: &frame,
                snout: f.body.x[SNOUT],
                velocity: body::frame::com_velocity(&sp.body, &f.body),
                length: sp.body.length,
                male: f.male,
                species: f.species,
            };
            let around = Surroundings { senses: &senses[i], species: species_minds, tank, males: &males };
            mind::think(st, &me, &species_minds[f.species], &around, dt);
        });
        // Intention changes, in fish order (deterministic whatever the thread count).
        for (i, (st, was)) in self.minds.iter().zip(before).enumerate() {
            if st.intention != was && self.fish[i].alive {
                let fish = self.id(i);
                self.events.push(WorldEvent::IntentionChanged {
                    fish,
                    from: was.code(),
                    to: st.intention.code(),
                });
            }
        }
    }

    /// The behavior stage (§5.1, §6): each fish's routine commands its motor controllers
    /// and mouth. Parallel over fishes.
    fn behave(&mut self) {
        let dt = self.dt();
        // §6.3's signal between partners, and the stages before, serially in fish order.
        behavior::courtship::exchange(&mut self.minds, &self.fish);
        let stages: Vec<_> = self.minds.iter().map(|m| m.courtship.stage).collect();
        let species = &self.species;
        self.fish
            .par_iter_mut()
            .zip(self.minds.par_iter_mut())
            .filter(|(f, st)| f.alive && st.enabled)
            .for_each(|(f, st)| {
                let sp = &species[f.species];
                let frame = BodyFrame::of(&sp.body, &f.body);
                let view = BodyView {
                    frame: &frame,
                    snout: f.body.x[SNOUT],
                    velocity: body::frame::com_velocity(&sp.body, &f.body),
                    length: sp.body.length,
                };
                let mut act =
                    Actuators { params: &sp.motor, motor: &mut f.motor, mouth_open: &mut f.mouth_open };
                behavior::behave(st, &view, &sp.traits, &mut act, dt);
            });
        // Courtship stage changes and matings, in fish order.
        behavior::courtship::settle(&mut self.minds, &stages, &self.fish, &mut self.events);
    }

    /// Meals of this step into the eaters' stomachs (nₑ of §4.2), in event order.
    fn digest_meals(&mut self) {
        for e in &self.events {
            let (i, amount) = match *e {
                WorldEvent::FoodEaten { fish, .. } => (fish.index as usize, 1.0),
                WorldEvent::PreyEaten { predator, .. } => (predator.index as usize, mind::PREY_MEAL),
                _ => continue,
            };
            let c = self.species_minds[self.fish[i].species].constants;
            self.minds[i].eat(&c, amount);
        }
    }

    fn environment(&mut self) {
        let dt = self.dt();
        let depth = self.tank.depth();
        if let Some(h) = self.hook.as_mut() {
            h.advance(dt, depth);
            if let Some(b) = h.bait {
                if let Some(p) = self.food.particles.get_mut(b.index as usize) {
                    p.pos = h.pos;
                    p.vel = h.vel;
                }
            }
        }
        let (current, time) = (&self.current, self.time);
        self.food.drift(dt, |p| current.at(p, time));
        // Suction of open mouths, through an index of the food (never fish × food).
        let food_pts: Vec<DVec3> = self.food.particles.iter().map(|p| p.pos).collect();
        let food_grid = SpatialGrid::build(&food_pts, DVec3::ZERO, self.tank.size, 1.0);
        let mut near = Vec::new();
        for f in self.fish.iter().filter(|f| f.alive && f.mouth_open) {
            let sp = &self.species[f.species];
            let frame = BodyFrame::of(&sp.body, &f.body);
            let bl = sp.body.length;
            let radius = sp.traits.suction_radius_bl * bl;
            near.clear();
            food_grid.query(f.body.x[SNOUT], radius, &mut near);
            self.food.suck(
                &near,
                f.body.x[SNOUT],
                frame.forward,
                radius,
                sp.traits.suction_speed_bl * bl,
                dt,
            );
        }
        for p in self.food.particles.iter_mut().filter(|p| p.alive && !p.bait) {
            let mut v = p.vel;
            water::resolve_point(&self.tank, &self.rocks, 0.005, &mut p.pos, &mut v);
            p.vel = v;
        }
        let size = self.tank.size;
        self.food.respawn(dt, size, &mut self.rng);

        // Plants: pushed by the fish nodes that reach into them (one-way: the plants are
        // light and soft, the fish hardly feels them), then stepped.
        let fish_grid = SpatialGrid::build(
            &self.fish.iter().map(|f| f.last_com).collect::<Vec<_>>(),
            DVec3::ZERO,
            self.tank.size,
            1.0,
        );
        let (fish, species) = (&self.fish, &self.species);
        let (tank, rocks) = (&self.tank, &self.rocks);
        self.plants.par_iter_mut().zip(self.plant_models.par_iter()).for_each(|(st, m)| {
            let mut push = [DVec3::ZERO; PLANT_NODES];
            let reach = m.config.height;
            let mut near = Vec::new();
            fish_grid.query(m.config.anchor + DVec3::Z * 0.5 * m.config.height, reach + 1.0, &mut near);
            for &fi in &near {
                let f = &fish[fi as usize];
                if !f.alive {
                    continue;
                }
                let bl = species[f.species].body.length;
                let r = 0.08 * bl;
                for x in f.body.x.iter() {
                    for (i, p) in st.x.iter().enumerate().skip(1) {
                        let d = *p - *x;
                        let l = d.length();
                        if l < r && l > 0.0 {
                            push[i] += d / l * (m.mass[i] * 400.0 * (r - l) / r);
                        }
                    }
                }
            }
            m.step(st, |p| current.at(p, time), &push);
            // Blades never end up inside a rock, the seabed or the walls.
            let near: Vec<Rock> = rocks
                .iter()
                .filter(|r| {
                    let (c, rad) = r.bounding_sphere();
                    c.distance(m.config.anchor) < rad + m.config.height
                })
                .copied()
                .collect();
            for k in 1..PLANT_NODES {
                water::resolve_point(tank, &near, 0.005, &mut st.x[k], &mut st.v[k]);
            }
        });
    }

    // Out of line so that profilers can attribute the stage (benches/results/world-reef.md).
    #[inline(never)]
    fn perceive(&mut self) {
        let coms: Vec<DVec3> = self.fish.iter().map(|f| f.last_com).collect();
        let max_r = self
            .species
            .iter()
            .map(|s| (s.traits.vision_radius_bl * s.body.length).min(self.visibility))
            .fold(0.5, f64::max);
        self.fish_grid = SpatialGrid::build(&coms, DVec3::ZERO, self.tank.size, max_r);
        let food_pts: Vec<DVec3> = self.food.particles.iter().map(|p| p.pos).collect();
        self.food_grid = SpatialGrid::build(&food_pts, DVec3::ZERO, self.tank.size, max_r);
        self.rock_index = RockIndex::build(&self.rocks, self.tank.size.x, self.tank.size.y, 0.5 * max_r);

        // Read-only views of everything the fishes look at, gathered before the parallel pass.
        if self.looks.len() != self.fish.len() {
            // Fishes added since the last resolve stage (or the first step).
            self.looks = self.fish.iter().map(|f| Look::of(&self.species[f.species], f)).collect();
        }
        let looks = &self.looks;
        // The same, in the grid's cell order: neighbours are then read from contiguous memory.
        let sorted: Vec<Look> =
            self.fish_grid.slot_order().iter().map(|&i| looks[i as usize].clone()).collect();
        let sorted = &sorted;
        let (species, all_rocks, food, grid, food_grid) =
            (&self.species, &self.rocks, &self.food, &self.fish_grid, &self.food_grid);
        let rock_index = &self.rock_index;
        let (visibility, depth) = (self.visibility, self.tank.depth());
        let (temperature, light) = (&self.temperature, &self.light);
        let scratch = || (Vec::new(), Vec::new(), Vec::new());
        // Eyes are visited in the grid's cell order too, so consecutive eyes look at the same
        // neighbours while they are in cache; each fish's senses are taken out, filled and put
        // back, keeping their allocations.
        let order: Vec<usize> = grid.slot_order().iter().map(|&i| i as usize).collect();
        let mut taken: Vec<(usize, Senses)> =
            order.iter().map(|&i| (i, std::mem::take(&mut self.senses[i]))).collect();
        taken.par_iter_mut().enumerate().filter(|(slot, _)| sorted[*slot].alive).for_each_init(
            scratch,
            |(near, rock_ids, rocks), (my_slot, (i, senses))| {
                let i = *i;
                let me = &sorted[my_slot];
                let sp = &species[me.species];
                let bl = sp.body.length;
                let eye = Eye {
                    pos: me.samples[0],
                    forward: me.forward,
                    radius: (sp.traits.vision_radius_bl * bl).min(visibility),
                };
                // Only the rocks whose footprint reaches within sight can hide, shade or be seen.
                rock_ids.clear();
                rock_index.near(eye.pos.x, eye.pos.y, eye.radius, rock_ids);
                rock_ids.retain(|&r| {
                    let (c, rad) = all_rocks[r as usize].bounding_sphere();
                    c.distance(eye.pos) - rad <= eye.radius
                });
                rocks.clear();
                rocks.extend(rock_ids.iter().map(|&r| all_rocks[r as usize]));
                let rocks: &[Rock] = rocks;
                senses.percepts.clear();
                senses.obstacles.clear();
                near.clear();
                // Fish centres within the radius plus a body length, so a fish whose centre is
                // just out of range but whose snout is in range is still considered.
                grid.query_slots(eye.pos, eye.radius + max_body_length(species), near);
                for &slot in near.iter() {
                    let j = grid.item(slot);
                    let o = &sorted[slot as usize];
                    if j == i || !o.alive {
                        continue;
                    }
                    if let Some(d) = eye.sees(&o.samples, rocks) {
                        senses.percepts.push(Percept {
                            kind: PerceptKind::Fish,
                            sensed: Sensed::Sight,
                            index: j as u32,
                            generation: o.generation,
                            species: o.species as u16,
                            distance: d as f32,
                            direction: (o.com - eye.pos).normalize_or_zero().as_vec3(),
                            position: o.com,
                            size: o.length as f32,
                            color: o.color,
                            velocity: o.velocity.as_vec3(),
                        });
                    }
                }
                near.clear();
                let smell = sp.traits.smell_radius_bl * bl;
                food_grid.query(eye.pos, smell.max(eye.radius), near);
                for &k in near.iter() {
                    let p = &food.particles[k as usize];
                    if !p.alive {
                        continue;
                    }
                    let seen = eye.sees(&[p.pos], rocks);
                    let d = p.pos.distance(eye.pos);
                    let sensed = match seen {
                        Some(_) => Sensed::Sight,
                        None if d <= smell => Sensed::Smell,
                        None => continue,
                    };
                    senses.percepts.push(Percept {
                        kind: if p.bait { PerceptKind::Bait } else { PerceptKind::Food },
                        sensed,
                        index: k,
                        generation: p.generation,
                        species: 0,
                        distance: d as f32,
                        direction: (p.pos - eye.pos).normalize_or_zero().as_vec3(),
                        position: p.pos,
                        size: 0.01,
                        color: [120, 200, 90],
                        velocity: p.vel.as_vec3(),
                    });
                }
                for (&ri, r) in rock_ids.iter().zip(rocks) {
                    let (d, n) = r.distance(eye.pos);
                    if d <= eye.radius {
                        senses.obstacles.push(ObstaclePercept { rock: ri, distance: d, direction: -n });
                    }
                }
                senses.temperature = temperature.at(me.com, depth);
                // Shade: the rocks over the eye's column (any height), from the same index.
                rock_ids.clear();
                rock_index.near(eye.pos.x, eye.pos.y, 0.0, rock_ids);
                let above: Vec<Rock> = rock_ids.iter().map(|&r| all_rocks[r as usize]).collect();
                senses.light = senses::light_at(light, &above, eye.pos, depth);
            },
        );
        for (i, senses) in taken {
            self.senses[i] = senses;
        }
    }

    fn forces(&mut self) {
        // Suck-in of prey by open predator mouths (§6.1), found serially in fish order.
        let pulls = if self.physics_only { Vec::new() } else { suction::pulls(self) };
        let pulls = &pulls;
        let species = &self.species;
        let (current, time) = (&self.current, self.time);
        let hook = self.hook.as_ref();
        self.fish.par_iter_mut().enumerate().filter(|(_, f)| f.alive).for_each(|(i, f)| {
            let sp = &species[f.species];
            // The current is sampled at the body's centre: it varies over metres, a body is
            // a fraction of one.
            let com = BodyFrame::of(&sp.body, &f.body).com;
            let u = current.at(com, time);
            fish_forces(&sp.body, &f.body, &f.fins, u, Some(sp.body.integrator.dt), &mut f.forces);
            let from = pulls.partition_point(|p| (p.prey as usize) < i);
            for p in pulls[from..].iter().take_while(|p| p.prey as usize == i) {
                suction::apply(p, &sp.body, &f.body, &mut f.forces);
            }
            if let Some(h) = hook {
                if h.hooked.is_some_and(|id| id.index as usize == i && id.generation == f.generation) {
                    // The hook holds the mouth; its pull is shared by the head (the snout and
                    // ring R1, in proportion to their masses), whose inertia keeps the tie
                    // stable with forces held over the step.
                    let m = sp.body.total_mass;
                    let d = h.pos - f.body.x[SNOUT];
                    let dv = h.vel - f.body.v[SNOUT];
                    let pull = (d * h.tie_stiffness + dv * h.tie_damping) * m;
                    let head = SNOUT..ring(1);
                    let head_mass: f64 = head.clone().map(|n| sp.body.mass[n]).sum();
                    for n in head {
                        f.forces.force[n] += pull * (sp.body.mass[n] / head_mass);
                    }
                }
            }
        });
    }

    fn resolve(&mut self) {
        let species = &self.species;
        let (tank, rocks) = (&self.tank, &self.rocks);
        let max_bl = max_body_length(species);
        self.rock_index = RockIndex::build(rocks, tank.size.x, tank.size.y, 2.0 * max_bl.max(0.1));
        let rock_index = &self.rock_index;
        let counts: Vec<(u64, u64, bool, Look)> = self
            .fish
            .par_iter_mut()
            .map(|f| {
                if !f.alive {
                    return (0, 0, false, Look::of(&species[f.species], f));
                }
                let sp = &species[f.species];
                let finite = f.body.x.iter().chain(f.body.v.iter()).all(|p| p.is_finite());
                if !finite {
                    let heading = DVec3::X;
                    let contraction = f.body.contraction;
                    f.body = sp.body.spawn(f.last_com, heading);
                    f.body.contraction = contraction;
                    return (0, 0, true, Look::of(sp, f));
                }
                let bl = sp.body.length;
                let margin = CONTACT_MARGIN_BL * bl;
                let com = BodyFrame::of(&sp.body, &f.body).com;
                let mut ids = Vec::new();
                rock_index.near(com.x, com.y, 1.2 * bl, &mut ids);
                let near: Vec<Rock> = ids
                    .iter()
                    .map(|&r| rocks[r as usize])
                    .filter(|r| {
                        let (c, rad) = r.bounding_sphere();
                        c.distance(com) < rad + 1.2 * bl
                    })
                    .collect();
                let mut contacts = 0;
                for k in 0..NODES {
                    let (_, rock) =
                        water::resolve_point(tank, &near, margin, &mut f.body.x[k], &mut f.body.v[k]);
                    contacts += u64::from(rock);
                }
                let inside =
                    (0..NODES).filter(|&k| near.iter().any(|r| r.distance(f.body.x[k]).0 < 0.0)).count();
                f.last_com = BodyFrame::of(&sp.body, &f.body).com;
                // What others will see of this fish next step, while its nodes are in cache.
                (contacts, inside as u64, false, Look::of(sp, f))
            })
            .collect();
        self.looks.clear();
        for (i, (contacts, inside, reset, look)) in counts.into_iter().enumerate() {
            self.looks.push(look);
            self.health.rock_contacts += contacts;
            self.health.obstacle_penetrations += inside;
            if inside > 0 {
                let id = self.id(i);
                self.events.push(WorldEvent::ObstaclePenetration { fish: id });
            }
            if reset {
                self.health.nonfinite_resets += 1;
                let id = self.id(i);
                self.events.push(WorldEvent::NonFiniteReset { fish: id });
            }
        }
        self.fish_contacts();
        // Eating and hooking, in fish order.
        for i in 0..self.fish.len() {
            let f = &self.fish[i];
            if !f.alive || !f.mouth_open {
                continue;
            }
            let sp = &self.species[f.species];
            let mouth = f.body.x[SNOUT];
            let r = sp.traits.eat_radius_bl * sp.body.length;
            let mut near = Vec::new();
            self.food_grid.query(mouth, r + 0.5, &mut near);
            for k in near {
                let k = k as usize;
                let p = &self.food.particles[k];
                if !p.alive || p.pos.distance(mouth) > r {
                    continue;
                }
                let fid = self.id(i);
                if p.bait {
                    self.hook_fish(fid);
                } else {
                    let food = self.food.id(k);
                    self.food.remove(food);
                    self.events.push(WorldEvent::FoodEaten { fish: fid, food });
                }
            }
        }
        self.swallow_prey();
    }

    /// Prey at an open predator mouth are swallowed (§6.1; [`suction`]), in prey order and,
    /// for a prey at two mouths, by the first predator: each is removed and `PreyEaten`
    /// emitted.
    fn swallow_prey(&mut self) {
        for p in suction::pulls(self) {
            let (i, j) = (p.predator as usize, p.prey as usize);
            let sp = &self.species[self.fish[i].species];
            let prey = &self.fish[j];
            if !prey.alive || !suction::at_mouth(&sp.traits, sp.body.length, p.mouth, &prey.body) {
                continue;
            }
            let (predator, prey) = (self.id(i), self.id(j));
            self.fish[j].alive = false;
            if let Some(look) = self.looks.get_mut(j) {
                look.alive = false;
            }
            self.events.push(WorldEvent::PreyEaten { predator, prey });
        }
    }

    /// Counts fishes whose bodies overlap: two fishes are in contact when any of their sample
    /// points (snout, centres of R2 and R4, tail tip) come within a tenth of their mean body
    /// length. An event is recorded as a pair comes into contact. Pairs come from the spatial
    /// index, never from all pairs.
    fn fish_contacts(&mut self) {
        let max_bl = max_body_length(&self.species);
        let mut now = std::collections::BTreeSet::new();
        let mut near = Vec::new();
        for i in 0..self.looks.len().min(self.fish.len()) {
            let a = &self.looks[i];
            if !a.alive {
                continue;
            }
            near.clear();
            // The index holds last step's centres; fishes moved far less than a body length.
            self.fish_grid.query(a.com, 1.5 * max_bl, &mut near);
            for &j in &near {
                let j = j as usize;
                if j <= i || j >= self.looks.len() || !self.looks[j].alive {
                    continue;
                }
                let b = &self.looks[j];
                let r = 0.05 * (a.length + b.length);
                let touching =
                    a.samples.iter().any(|p| b.samples.iter().any(|q| p.distance_squared(*q) < r * r));
                if touching {
                    now.insert((i as u32, j as u32));
                }
            }
        }
        for &(i, j) in now.difference(&self.fish_touching) {
            let (a, b) = (self.id(i as usize), self.id(j as usize));
            self.health.fish_interpenetrations += 1;
            self.events.push(WorldEvent::FishInterpenetration { a, b });
        }
        self.fish_touching = now;
    }

    /// A copy of everything that changes while the world runs.
    pub fn state(&self) -> WorldState {
        WorldState {
            fish: self.fish.clone(),
            senses: self.senses.clone(),
            rocks: self.rocks.clone(),
            plants: self.plants.clone(),
            food: self.food.clone(),
            hook: self.hook.clone(),
            current: self.current.clone(),
            temperature: self.temperature.clone(),
            light: self.light,
            visibility: self.visibility,
            time: self.time,
            steps: self.steps,
            events: self.events.clone(),
            health: self.health,
            seed: self.seed,
            rng: self.rng.clone(),
            fish_touching: self.fish_touching.clone(),
            minds: self.minds.clone(),
            autonomous: self.autonomous,
        }
    }

    /// Puts a world built from the same scene into `state`. Fails if the state does not fit
    /// (a fish of a species this world lacks, a different number of plants).
    pub fn restore(&mut self, state: WorldState) -> Result<(), String> {
        if let Some(f) = state.fish.iter().find(|f| f.species >= self.species.len()) {
            return Err(format!("a fish of species {} but the scene has {}", f.species, self.species.len()));
        }
        if state.plants.len() != self.plant_models.len() {
            return Err(format!(
                "{} plant blades but the scene has {}",
                state.plants.len(),
                self.plant_models.len()
            ));
        }
        if state.senses.len() != state.fish.len() {
            return Err("senses and fishes differ in number".into());
        }
        let s = state;
        self.fish = s.fish;
        self.senses = s.senses;
        self.rocks = s.rocks;
        self.plants = s.plants;
        self.food = s.food;
        self.hook = s.hook;
        self.current = s.current;
        self.temperature = s.temperature;
        self.light = s.light;
        self.visibility = s.visibility;
        self.time = s.time;
        self.steps = s.steps;
        self.events = s.events;
        self.health = s.health;
        self.seed = s.seed;
        self.rng = s.rng;
        self.fish_touching = s.fish_touching;
        self.autonomous = s.autonomous;
        self.fill_species_minds();
        self.minds = if s.minds.len() == self.fish.len() {
            s.minds
        } else {
            (0..self.fish.len())
                .map(|i| {
                    let sm = &self.species_minds[self.fish[i].species];
                    MindState::new(Habits::of(sm), self.seed ^ i as u64)
                })
                .collect()
        };
        self.looks.clear();
        Ok(())
    }

    /// Fish nodes are all inside the water and outside every rock.
    pub fn all_nodes_clear(&self) -> bool {
        self.fish.iter().filter(|f| f.alive).all(|f| {
            f.body
                .x
                .iter()
                .all(|&p| self.tank.contains(p) && self.rocks.iter().all(|r| r.distance(p).0 >= 0.0))
        })
    }
}

fn max_body_length(species: &[Species]) -> f64 {
    species.iter().map(|s| s.body.length).fold(0.0, f64::max)
}

/// What others can see of a fish: its sample points and identity.
#[derive(Debug, Clone)]
struct Look {
    alive: bool,
    generation: u32,
    species: usize,
    samples: [DVec3; 4],
    com: DVec3,
    forward: DVec3,
    velocity: DVec3,
    length: f64,
    color: [u8; 3],
}

impl Look {
    fn of(sp: &Species, f: &Fish) -> Self {
        let x = &f.body.x;
        let centre = |r: usize| {
            let o = ring(r);
            (x[o] + x[o + 1] + x[o + 2] + x[o + 3]) * 0.25
        };
        let frame = BodyFrame::of(&sp.body, &f.body);
        Self {
            alive: f.alive,
            generation: f.generation,
            species: f.species,
            samples: [x[SNOUT], centre(1), centre(3), (x[TAIL_TOP] + x[TAIL_BOTTOM]) * 0.5],
            com: frame.com,
            forward: frame.forward,
            velocity: body::frame::com_velocity(&sp.body, &f.body),
            length: sp.body.length,
            color: sp.traits.color,
        }
    }
}

/// External forces on one body: water face forces and pectoral fins, in a uniform current.
///
/// `step`: the time step the forces will be held over (see [`hydro::add_face_forces`]), or
/// `None` for the plain law.
pub fn fish_forces(
    model: &BodyModel,
    st: &BodyState,
    fins: &FinCommand,
    current: DVec3,
    step: Option<f64>,
    out: &mut External,
) {
    *out = External::default();
    hydro::add_face_forces(model, st, |_| current, step, out);
    let frame = BodyFrame::of(model, st);
    let vrel = body::frame::com_velocity(model, st) - current;
    hydro::add_fin_forces(model, &frame, vrel, fins, &mut out.fins);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn swimming_world() -> World {
        let mut w = World::new(vec![Species::default_species()]);
        for i in 0..24 {
            let a = i as f64 * 0.7;
            let f = w.add_fish(0, DVec3::new(i as f64 * 3.0, 0.0, 0.0), DVec3::new(a.cos(), a.sin(), 0.0));
            w.fish[f.index as usize].motor.speed = 0.2 + 0.8 * (i % 5) as f64 / 4.0;
        }
        let motor = w.species[0].motor.clone();
        w.fish[3].motor.request_turn(&motor, 60.0);
        w.fish[7].motor.request_turn(&motor, -135.0);
        w
    }

    fn run_on(threads: usize, steps: usize) -> World {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        let mut w = swimming_world();
        for _ in 0..steps {
            pool.install(|| w.step());
        }
        w
    }

    #[test]
    fn world_step_is_identical_for_any_thread_count() {
        let one = run_on(1, 300);
        let two = run_on(2, 300);
        for (a, b) in one.fish.iter().zip(&two.fish) {
            // Bit-identical, not merely close.
            assert_eq!(a.body, b.body);
            assert_eq!(a.motor, b.motor);
        }
        // And the fishes did move.
        let moved = one.fish[0].body.x[0].distance(swimming_world().fish[0].body.x[0]);
        assert!(moved > 0.3, "fish 0 moved only {moved}");
    }

    #[test]
    fn world_fish_swim_like_the_calibration_swimmer() {
        // The world's step and the calibration's single-fish step are the same physics.
        let mut w = World::new(vec![Species::default_species()]);
        w.physics_only = true;
        w.add_fish(0, DVec3::ZERO, DVec3::X);
        w.fish[0].motor.speed = 0.7;
        let mut s = crate::motor::calibrate::Swimmer::new(Species::default_species());
        s.motor.speed = 0.7;
        for _ in 0..200 {
            w.step();
            s.step();
        }
        assert_eq!(w.fish[0].body, s.body);
    }
}
