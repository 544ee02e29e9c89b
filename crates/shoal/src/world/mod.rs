//! The world and its step (DESIGN §1, §8): a bounded water volume with its seabed, rocks,
//! plants, food, the hook and line, the current, temperature and light fields, and the
//! fishes that live in it.
//!
//! A [`World`] is a [`WorldModel`] (what never changes while it runs) and a [`WorldState`]
//! (what does), as MuJoCo keeps `mjModel` and `mjData`. [`World::step`] only sequences the
//! stages; each stage's work lives in the module that owns it (see [`World::step`]).

pub mod contacts;
pub mod environment;
pub mod fields;
pub mod food;
pub mod hook;
pub mod life;
mod model;
pub mod obstacles;
pub mod plants;
mod stage_times;
mod state;
mod view;
pub mod water;

use glam::DVec3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

pub use crate::body::EnergyBound;
pub use crate::fish::{Control, Fish, FishId};
pub use crate::species::{Species, SpeciesTraits};
pub use model::WorldModel;
use stage_times::Clock;
pub use stage_times::StageTimes;
pub use state::{Health, WorldEvent, WorldState};
pub use view::{Command, FishView};

use crate::behavior::{self, courtship::Notice};
use crate::body::{BodyFrame, EnergyLedger};
use crate::hydro::{self, FinCommand, Tie};
use crate::mind::{self, FishHabits, MindState};
use crate::motor::{self, Drive, MotorState};
use crate::senses::perceive::{self, Index};
use crate::senses::{self, SensesTable};
use crate::species::SpeciesMind;
use environment::Fishes;
use food::{Food, FoodConfig};
use hook::Hook;
use hook::HookState;
use plants::{PlantConfig, PlantModel};
use water::Tank;

/// What can go wrong when a caller asks something of a world.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum WorldError {
    /// The handle names no live fish: it was removed (eaten), or never existed.
    #[error("{0} is not a live fish of this world (removed, or from another world)")]
    NoSuchFish(FishId),
    /// A species index beyond the model's species.
    #[error("species {index} does not exist: the world has {count} species")]
    NoSuchSpecies {
        /// The species index asked for.
        index: usize,
        /// Number of species in the model.
        count: usize,
    },
    /// The species do not share one time step.
    #[error("species {index} ({name}) steps by {dt} s but the world by {world_dt} s: all species share the world's time step")]
    TimeStep {
        /// Index of the offending species.
        index: usize,
        /// Its name.
        name: String,
        /// Its integrator's time step, seconds.
        dt: f64,
        /// The world's time step, seconds.
        world_dt: f64,
    },
    /// A snapshot that does not fit this world's model.
    #[error("the snapshot does not fit this world: {0}")]
    Restore(String),
}

/// The simulated world: its model, its state, and the caches rebuilt from the state.
#[derive(Debug, Clone)]
pub struct World {
    model: WorldModel,
    state: WorldState,
    index: Index,
    buffers: Buffers,
    stage_times: StageTimes,
    physics_only: bool,
}

/// The step's working lists and the indexes of the stages that keep their own, held across
/// steps so that a step allocates (almost) nothing once they have grown to the world's size:
/// a long run's memory is then what the world holds, not what the allocator keeps of
/// per-step lists freed on other threads (`benches/results/soak.md`). None of it is state:
/// a snapshot does not hold it and the trajectory does not depend on it.
#[derive(Debug, Clone, Default)]
struct Buffers {
    environment: environment::Indexes,
    resolve: contacts::Buffers,
    thinking: Vec<bool>,
    bad: Vec<usize>,
    pulls: Vec<hydro::suction::Pull>,
    behave: behavior::BehaveLists,
    notices: Vec<Notice>,
    /// The current's vortices at this step's time.
    vortices: Vec<fields::VortexNow>,
}

impl World {
    /// A world of `model` at time 0 with no fishes, seeded with `seed` (the world's random
    /// stream and each fish's own). Fails if the species do not share the model's time step.
    pub fn new(model: WorldModel, seed: u64) -> Result<Self, WorldError> {
        for (index, s) in model.species.iter().enumerate() {
            if s.body.integrator.dt != model.dt {
                return Err(WorldError::TimeStep {
                    index,
                    name: s.name.clone(),
                    dt: s.body.integrator.dt,
                    world_dt: model.dt,
                });
            }
        }
        let state = WorldState {
            fish: Vec::new(),
            bodies: Vec::new(),
            motors: Vec::new(),
            fins: Vec::new(),
            senses: SensesTable::default(),
            minds: Vec::new(),
            free: Vec::new(),
            plants: Vec::new(),
            food: Food::default(),
            hook: None,
            time: 0.0,
            steps: 0,
            events: Vec::new(),
            health: Health::default(),
            seed,
            rng: ChaCha8Rng::seed_from_u64(seed),
            fish_touching: Default::default(),
            autonomous: true,
            fish_seconds: 0.0,
            energy_retired: Default::default(),
            life: None,
        };
        Ok(World {
            model,
            state,
            index: Index::default(),
            buffers: Buffers::default(),
            stage_times: StageTimes::default(),
            physics_only: false,
        })
    }

    /// A world of `species` in `tank` (see [`World::new`]).
    pub fn with_tank(species: Vec<Species>, tank: Tank, seed: u64) -> Result<Self, WorldError> {
        World::new(WorldModel::new(species, tank), seed)
    }

    /// A world of `species` in the default tank, seed 0 (see [`World::new`]).
    pub fn with_species(species: Vec<Species>) -> Result<Self, WorldError> {
        World::with_tank(species, Tank::default(), 0)
    }

    /// The model: what does not change while the world runs.
    pub fn model(&self) -> &WorldModel {
        &self.model
    }

    /// The model, to change between steps: the tank, rocks, current, temperature, light and
    /// visibility (what the state's arrays depend on is set through the world's own methods).
    pub fn model_mut(&mut self) -> &mut WorldModel {
        &mut self.model
    }

    /// The state: everything that changes while the world runs.
    pub fn state(&self) -> &WorldState {
        &self.state
    }

    /// The species, by index.
    pub fn species(&self) -> &[Species] {
        &self.model.species
    }

    /// The time step, seconds.
    pub fn dt(&self) -> f64 {
        self.model.dt
    }

    /// Simulated time, seconds.
    pub fn time(&self) -> f64 {
        self.state.time
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.state.steps
    }

    /// The world's seed.
    pub fn seed(&self) -> u64 {
        self.state.seed
    }

    /// Events of the last step.
    pub fn events(&self) -> &[WorldEvent] {
        &self.state.events
    }

    /// Counters of things that should not happen, over the whole run.
    pub fn health(&self) -> Health {
        let s = &self.state;
        let ledger = EnergyLedger::total(s.bodies.iter().map(|b| &b.energy).chain([&s.energy_retired]));
        Health { energy_bound: Some(EnergyBound::of(&ledger, s.fish_seconds)), ..s.health }
    }

    /// Wall-clock seconds spent in each stage since the world was made or
    /// [`World::reset_stage_times`].
    pub fn stage_times(&self) -> StageTimes {
        self.stage_times
    }

    /// Zeroes the stage times.
    pub fn reset_stage_times(&mut self) {
        self.stage_times = StageTimes::default();
    }

    /// Whether the fishes are autonomous: their minds drive them (from the start, in a world
    /// built in code or from a scene, paper §4–§6), except a fish the caller commands.
    pub fn autonomous(&self) -> bool {
        self.state.autonomous
    }

    /// Turns the fishes' autonomy on or off: off, the mind and behavior stages do not run and
    /// the caller's motor commands alone drive the fishes (a physics experiment, a
    /// controller's test).
    pub fn set_autonomous(&mut self, on: bool) {
        self.state.autonomous = on;
    }

    /// Runs only the motor, forces and integrate stages (no environment, senses, minds or
    /// contacts): the bodies alone, for `shoal bench --physics-only`.
    pub fn set_physics_only(&mut self, on: bool) {
        self.physics_only = on;
    }

    /// Adds a fish of `species` at rest at `pos`, heading along `heading`, with its species'
    /// habits; returns its handle. A slot freed by a removed fish is reused (with its
    /// generation one higher).
    pub fn add_fish(&mut self, species: usize, pos: DVec3, heading: DVec3) -> Result<FishId, WorldError> {
        let count = self.model.species.len();
        let sp =
            self.model.species.get(species).ok_or(WorldError::NoSuchSpecies { index: species, count })?;
        let body = sp.body.spawn(pos, heading);
        let (slot, generation) = match self.state.free.first().copied() {
            Some(slot) => {
                self.state.free.remove(0);
                (slot as usize, self.state.fish[slot as usize].generation + 1)
            }
            None => (self.state.fish.len(), 0),
        };
        let seed = self.state.seed.wrapping_mul(0x2545_f491_4f6c_dd1d)
            ^ (slot as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15)
            ^ u64::from(generation).wrapping_mul(0xd1b5_4a32_d192_ed03);
        let fish = Fish {
            species,
            generation,
            alive: true,
            male: false,
            mouth_open: false,
            last_com: BodyFrame::of(&sp.body, &body).com,
            control: Control::Controllers,
            life: None,
        };
        let mind = MindState::new(FishHabits::of(&sp.mind), seed);
        let s = &mut self.state;
        if slot == s.fish.len() {
            s.fish.push(fish);
            s.bodies.push(body);
            s.motors.push(MotorState::default());
            s.fins.push(FinCommand::default());
            s.senses.push();
            s.minds.push(mind);
        } else {
            let old = s.bodies[slot].energy;
            s.energy_retired = EnergyLedger::total([&s.energy_retired, &old]);
            s.fish[slot] = fish;
            s.bodies[slot] = body;
            s.motors[slot] = MotorState::default();
            s.fins[slot] = FinCommand::default();
            s.senses.forget(slot);
            s.minds[slot] = mind;
        }
        self.index.forget_looks();
        Ok(FishId { index: slot as u32, generation })
    }

    /// Removes a fish (its slot is reused by the next fish added); its handle no longer
    /// resolves.
    pub fn remove_fish(&mut self, id: FishId) -> Result<(), WorldError> {
        let i = self.slot(id)?;
        remove_slot(&mut self.state, i);
        if let Some(l) = self.index.look_mut(i) {
            l.alive = false;
        }
        Ok(())
    }

    /// Sets a fish's sex.
    pub fn set_male(&mut self, id: FishId, male: bool) -> Result<(), WorldError> {
        let i = self.slot(id)?;
        self.state.fish[i].male = male;
        Ok(())
    }

    /// Sets the mind of species `i` and the habits of its fishes.
    pub fn set_species_mind(&mut self, i: usize, m: SpeciesMind) -> Result<(), WorldError> {
        let count = self.model.species.len();
        let sp = self.model.species.get_mut(i).ok_or(WorldError::NoSuchSpecies { index: i, count })?;
        for (f, st) in self.state.fish.iter().zip(self.state.minds.iter_mut()) {
            if f.species == i {
                st.habits = FishHabits::of(&m);
            }
        }
        sp.mind = m;
        Ok(())
    }

    /// Adds a plant, a clump of `config.blades` chains; returns the index of its first blade.
    pub fn add_plant(&mut self, config: PlantConfig) -> usize {
        let first = self.state.plants.len();
        for blade in PlantModel::blades(config) {
            let m = PlantModel::new(blade, self.model.dt);
            self.state.plants.push(m.upright());
            self.model.plant_models.push(m);
        }
        first
    }

    /// Sets the food supply and scatters its initial particles (the bait, if any, is kept).
    pub fn set_food(&mut self, config: FoodConfig) {
        let s = &mut self.state;
        let bait = s.food.particles.iter().any(|p| p.bait);
        self.model.food = config;
        s.food = Food::default();
        s.food.scatter(&config, config.count, self.model.tank.size, &mut s.rng);
        if bait {
            if let Some(h) = s.hook.as_mut() {
                h.bait = Some(s.food.spawn(h.pos, true));
            }
        }
    }

    /// Drops a food particle at `pos`; returns its handle.
    pub fn add_food(&mut self, pos: DVec3) -> food::FoodId {
        self.state.food.spawn(pos, false)
    }

    /// Hangs `hook` at the surface; when it is `baited`, a bait particle rides on it.
    pub fn set_hook(&mut self, hook: Hook) {
        let mut st = HookState::hung(&hook, self.model.tank.depth());
        if hook.baited {
            st.bait = Some(self.state.food.spawn(st.pos, true));
        }
        self.model.hook = Some(hook);
        self.state.hook = Some(st);
    }

    /// Ties a fish to the hook by its mouth (what sucking in the bait does).
    pub fn hook_fish(&mut self, id: FishId) -> Result<(), WorldError> {
        self.slot(id)?;
        contacts::hook_fish(&mut self.state, id);
        Ok(())
    }

    /// The slot of a live fish.
    /// Resets a fish's body by hand, as the world resets one that went non-finite (not
    /// counted, no event): at rest in its rest shape at its last centre of mass, heading +x,
    /// its energy accounts and muscle contractions kept. Its mind and motor controllers go on.
    pub fn reset_fish(&mut self, id: FishId) -> Result<(), WorldError> {
        let i = self.slot(id)?;
        let sp = &self.model.species[self.state.fish[i].species];
        contacts::respawn(&sp.body, self.state.fish[i].last_com, &mut self.state.bodies[i]);
        self.index.forget_looks();
        Ok(())
    }

    fn slot(&self, id: FishId) -> Result<usize, WorldError> {
        self.state.resolve(id).ok_or(WorldError::NoSuchFish(id))
    }

    /// Water velocity at `p` now, metres per second.
    pub fn water_at(&self, p: DVec3) -> DVec3 {
        self.model.current.at(p, self.state.time)
    }

    /// Light at `p` now, shaded by rocks, in [0, 1].
    pub fn light_at(&self, p: DVec3) -> f64 {
        senses::light_at(&self.model.light, &self.model.rocks, p, self.model.tank.depth())
    }

    /// Advances the world by one time step. The stages, in order, each timed into
    /// [`World::stage_times`]:
    ///
    /// 1. **environment** (DESIGN §8, [`environment`]): the hook's script and its bait, food
    ///    drift, suction of food by open mouths and respawning, plants;
    /// 2. **perceive** (§3, [`crate::senses::perceive`]): the spatial indexes; each fish's
    ///    vision, smell, temperature and ambient light;
    /// 3. **mind** (§4, §5, [`crate::mind::think_stage`]): mental state, intention, focus;
    ///    intention changes become events;
    /// 4. **behave** (§5.1, §6, [`crate::behavior::behave_stage`]): the courtship signal, the
    ///    routines command the motor controllers and mouths; courtship stages and matings
    ///    become events;
    /// 5. **motor** (§2.3, §2.4, [`crate::motor::motor_stage`]): controllers → muscle
    ///    contractions and fin angles (or the caller's own, under direct control);
    /// 6. **forces** (§2.2, §2.4, §6.1, [`crate::hydro::physics_stage`]): face forces in the
    ///    current, pectoral fins, suction of open predator mouths on prey, the hook's tie;
    /// 7. **integrate** (§2.1, [`crate::hydro::physics_stage`]): the prefactored implicit
    ///    step of every body. Forces and integrate are one pass over the bodies, a batch of
    ///    bodies stepped as soon as its forces are known, timed as two stages;
    /// 8. **resolve** ([`contacts`]): contacts with seabed, surface, walls and rocks;
    ///    non-finite bodies reset; overlaps counted; eating, hooking, swallowing; then meals
    ///    into the eaters' stomachs;
    /// 9. **life** ([`life`], in a world with life only; timed with resolve): deaths,
    ///    spawning, eggs, hatching, growth.
    ///
    /// Mind and behave run when the fishes are autonomous ([`World::set_autonomous`]); only
    /// motor, forces and integrate run with [`World::set_physics_only`]. Fishes are
    /// independent within each parallel stage and collected in slot order; everything that
    /// couples them (eating, hooking, swallowing, the courtship signal) runs serially in slot
    /// order, so the result does not depend on the thread count.
    pub fn step(&mut self) {
        let (m, s, buf) = (&self.model, &mut self.state, &mut self.buffers);
        let full = !self.physics_only;
        let minds_on = s.autonomous && full;
        s.events.clear();
        let mut clock = Clock::start();
        // Who perceives and thinks this step: every fish when `think_every` is 1, a staggered
        // 1/k share of them otherwise, each over the k steps since it last did. Every fish's
        // behavior routine runs at every step.
        let k = u64::from(m.think_every.max(1));
        buf.thinking.clear();
        buf.thinking.extend((0..s.fish.len() as u64).map(|i| (s.steps + i) % k == 0));
        let thinking = &buf.thinking;
        let think_dt = m.dt * k as f64;

        // Quarantine: a body made non-finite between steps (a restored snapshot, a program
        // writing the state) is reset before any stage reads it, as resolve resets one that
        // goes non-finite within a step — counted, with an event — so that its neighbours
        // never see it.
        buf.bad.clear();
        buf.bad.extend(s.live().filter(|&i| !contacts::finite(&s.bodies[i])));
        for &i in &buf.bad {
            let f = &s.fish[i];
            contacts::respawn(&m.species[f.species].body, f.last_com, &mut s.bodies[i]);
            s.health.nonfinite_resets += 1;
            s.events.push(WorldEvent::NonFiniteReset { fish: f.id(i) });
        }
        if !buf.bad.is_empty() {
            self.index.forget_looks();
        }

        // The current at this step's time, for every point the stages sample it at.
        let current = m.current.now(s.time, &mut buf.vortices);
        if full {
            environment::hook_stage(m.hook.as_ref(), s.hook.as_mut(), &mut s.food, m.dt, m.tank.depth());
            let fishes = Fishes { species: &m.species, fish: &s.fish, bodies: &s.bodies };
            environment::food_stage(
                &mut s.food,
                &m.food,
                fishes,
                &m.tank,
                &m.rocks,
                &current,
                m.dt,
                &mut s.rng,
                &mut buf.environment,
            );
            environment::plants_stage(
                &mut s.plants,
                &m.plant_models,
                fishes,
                &m.tank,
                &m.rocks,
                &current,
                &mut buf.environment,
            );
        }
        self.stage_times.environment += clock.lap();

        if full {
            let around = perceive::Surroundings {
                species: &m.species,
                fish: &s.fish,
                bodies: &s.bodies,
                food: &s.food,
                rocks: &m.rocks,
                size: m.tank.size,
                visibility: m.visibility,
                attend: m.attend as usize,
                temperature: &m.temperature,
                light: &m.light,
            };
            perceive::perceive(&mut self.index, &around, &mut s.senses, thinking);
        }
        self.stage_times.perceive += clock.lap();

        if minds_on {
            let changes = mind::think_stage(
                &mut s.minds,
                &s.fish,
                self.index.poses(),
                &s.senses,
                &m.species,
                &m.tank,
                thinking,
                think_dt,
            );
            for c in changes {
                let fish = s.fish[c.slot].id(c.slot);
                s.events.push(WorldEvent::IntentionChanged { fish, from: c.from.code(), to: c.to.code() });
            }
        }
        self.stage_times.mind += clock.lap();

        if minds_on {
            buf.notices.clear();
            behavior::behave_stage(
                &mut s.minds,
                &mut s.fish,
                &mut s.motors,
                self.index.poses(),
                &m.species,
                m.dt,
                &mut buf.behave,
                &mut buf.notices,
                &|p| current.at(p),
            );
            for &n in &buf.notices {
                s.events.push(match n {
                    Notice::Stage { fish, stage } => {
                        WorldEvent::CourtshipStage { fish: s.fish[fish].id(fish), stage: stage.code() }
                    }
                    Notice::Mated { male, female } => {
                        WorldEvent::Mated { male: s.fish[male].id(male), female: s.fish[female].id(female) }
                    }
                });
            }
        }
        self.stage_times.behave += clock.lap();

        let fish = &s.fish;
        // The perceive stage (full worlds only) has measured every body's pose as it is now.
        let poses = full.then(|| self.index.poses());
        motor::motor_stage(&mut s.bodies, &mut s.motors, &mut s.fins, poses, m.dt, |i| {
            let f = &fish[i];
            let sp = &m.species[f.species];
            match &f.control {
                _ if !f.alive => Drive::Off,
                Control::Controllers => Drive::Controllers(&sp.motor, &sp.body),
                Control::Direct { muscles, fins } => Drive::Direct(**muscles, **fins),
            }
        });
        self.stage_times.motor += clock.lap();

        buf.pulls.clear();
        if full {
            contacts::suction_pulls(m, s, &self.index, &mut buf.pulls);
        }
        let pulls = &buf.pulls;
        let tie = m.hook.as_ref().zip(s.hook.as_ref()).and_then(|(hook, h)| {
            let slot = s.resolve(h.hooked?)?;
            Some(Tie {
                slot,
                pos: h.pos,
                vel: h.vel,
                stiffness: hook.tie_stiffness,
                damping: hook.tie_damping,
            })
        });
        let model_of = |i: usize| fish[i].alive.then(|| &m.species[fish[i].species].body);
        let work = hydro::physics_stage(
            &mut s.bodies,
            &s.fins,
            |p| current.at(p),
            pulls,
            tie.as_ref(),
            poses,
            model_of,
        );
        // One pass, timed as its two stages: the wall time divided as the workers' time was.
        let wall = clock.lap();
        let share = work.forces / (work.forces + work.integrate).max(1e-300);
        self.stage_times.forces += wall * share;
        self.stage_times.integrate += wall * (1.0 - share);

        if full {
            contacts::resolve(m, s, &mut self.index, &mut buf.resolve);
            if minds_on {
                digest_meals(m, s);
            }
        }
        if minds_on {
            // Life's stage is timed with resolve (it is small).
            self.life_stage();
        }
        self.stage_times.resolve += clock.lap();
        let s = &mut self.state;

        s.steps += 1;
        s.time = s.steps as f64 * self.model.dt;
        s.fish_seconds += s.live_count() as f64 * self.model.dt;
    }

    /// A copy of the state: a snapshot, which [`World::restore`] puts back.
    pub fn snapshot(&self) -> WorldState {
        self.state.clone()
    }

    /// Puts this world into `state`, a snapshot of a world of the same model. Fails, leaving
    /// the world as it was, if the state does not fit the model (a fish of a species the
    /// model lacks, a different number of plant blades, arrays of different lengths).
    pub fn restore(&mut self, state: WorldState) -> Result<(), WorldError> {
        let n = state.fish.len();
        if let Some(f) = state.fish.iter().find(|f| f.species >= self.model.species.len()) {
            return Err(WorldError::Restore(format!(
                "a fish of species {} but the model has {}",
                f.species,
                self.model.species.len()
            )));
        }
        if state.plants.len() != self.model.plant_models.len() {
            return Err(WorldError::Restore(format!(
                "{} plant blades but the model has {}",
                state.plants.len(),
                self.model.plant_models.len()
            )));
        }
        let lens = [
            ("bodies", state.bodies.len()),
            ("motors", state.motors.len()),
            ("fins", state.fins.len()),
            ("minds", state.minds.len()),
        ];
        if let Some((what, len)) = lens.iter().find(|(_, l)| *l != n) {
            return Err(WorldError::Restore(format!("{len} {what} for {n} fish slots")));
        }
        if state.hook.is_some() != self.model.hook.is_some() {
            return Err(WorldError::Restore(
                "a hook's progress but the model has no hook, or the other way".into(),
            ));
        }
        if let Some(&slot) = state.free.iter().find(|&&f| f as usize >= n || state.fish[f as usize].alive) {
            return Err(WorldError::Restore(format!("free slot {slot} is not an empty slot")));
        }
        self.state = state;
        self.state.senses.reset(n);
        self.index = Index::default();
        Ok(())
    }

    /// Whether every live fish's nodes are inside the water and outside every rock.
    pub fn all_nodes_clear(&self) -> bool {
        let m = &self.model;
        self.state.live().all(|i| {
            self.state.bodies[i]
                .x
                .iter()
                .all(|&p| m.tank.contains(p) && m.rocks.iter().all(|r| r.distance(p).0 >= 0.0))
        })
    }
}

/// Frees slot `i`: the fish is gone, and the next fish added takes the slot.
pub(crate) fn remove_slot(s: &mut WorldState, i: usize) {
    s.fish[i].alive = false;
    s.free.push(i as u32);
    // Nobody reads a removed fish's courtship either: given back.
    s.minds[i].courtship = Default::default();
    // Nobody reads a removed fish's senses; dropped, so that a long run in which many fishes
    // are eaten does not keep each one's last percepts.
    s.senses.forget(i);
}

/// Meals of this step into the eaters' stomachs (nₑ of §4.2), in event order.
fn digest_meals(m: &WorldModel, s: &mut WorldState) {
    for e in &s.events {
        let (i, amount) = match *e {
            WorldEvent::FoodEaten { fish, .. } => (fish.slot(), 1.0),
            WorldEvent::PreyEaten { predator, .. } => (predator.slot(), mind::PREY_MEAL),
            _ => continue,
        };
        let c = m.species[s.fish[i].species].mind.constants;
        s.minds[i].eat(&c, amount);
    }
}

#[cfg(test)]
mod tests;
