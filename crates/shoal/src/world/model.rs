//! The world's model (MuJoCo's `mjModel`): everything that stays the same while a world
//! runs — species, the tank, rocks, plant blades' models, the fields, the water's
//! visibility and the time step. Stages read it; none writes it.

use super::fields::{CurrentField, LightField, TemperatureField};
use super::food::FoodConfig;
use super::hook::Hook;
use super::obstacles::Rock;
use super::plants::PlantModel;
use super::water::Tank;
use crate::body::IntegratorConfig;
use crate::species::Species;

/// What does not change while the world runs. Build one in code (then
/// [`crate::world::World::new`]) or from a scene ([`crate::scene::build_world`]). The fields
/// that the state's arrays depend on (species, plant blades, food settings, the hook, the
/// time step) are read through accessors and set through the world
/// ([`crate::world::World::add_plant`], [`crate::world::World::set_food`],
/// [`crate::world::World::set_hook`], [`crate::world::World::set_species_mind`]); the rest
/// (tank, rocks, fields, visibility) may be changed between steps with
/// [`crate::world::World::model_mut`].
#[derive(Debug, Clone)]
#[non_exhaustive]
pub struct WorldModel {
    /// The species, indexed by [`crate::fish::Fish::species`].
    pub(crate) species: Vec<Species>,
    /// The water volume and its seabed.
    pub tank: Tank,
    /// Static obstacles.
    pub rocks: Vec<Rock>,
    /// Each plant blade's chain model, by blade (added with
    /// [`crate::world::World::add_plant`]).
    pub(crate) plant_models: Vec<PlantModel>,
    /// The water's velocity field.
    pub current: CurrentField,
    /// The temperature field.
    pub temperature: TemperatureField,
    /// Light from the surface.
    pub light: LightField,
    /// How far one can see in this water, metres.
    pub visibility: f64,
    /// Each fish perceives and thinks (its mental state, intention and focus) once every
    /// this many steps, the fishes staggered so that a 1/k share of them thinks at each
    /// step; its behavior routine steers at every step from the last choice, against the
    /// body as it is then (DESIGN §7; `docs/scenes.md`, `world.think_every`). Default 3:
    /// 20 looks a second at the default step, the reaction time of tens of milliseconds of
    /// real fishes (1 is every step, as the paper's fishes do at its coarser step).
    pub think_every: u32,
    /// The most fishes of each kind, and food particles, a fish attends to of those it
    /// perceives: the nearest (predators always; [`crate::senses::ATTEND`] by default).
    pub attend: u32,
    /// The time step, seconds, shared by every species' integrator.
    pub(crate) dt: f64,
    /// The food supply's settings (set with [`crate::world::World::set_food`]).
    pub(crate) food: FoodConfig,
    /// The hook, its line and script, if any (hung with [`crate::world::World::set_hook`]).
    pub(crate) hook: Option<Hook>,
    /// Life's settings and each species' forms, in a world with life (set with
    /// [`crate::world::World::enable_life`]).
    pub(crate) life: Option<super::life::LifeModel>,
}

impl WorldModel {
    /// A model of the given species in `tank`, with no rocks or plants, still water, the
    /// default fields, 30 m visibility and the first species' time step (1/60 s when there is
    /// none).
    pub fn new(species: Vec<Species>, tank: Tank) -> Self {
        let dt = species.first().map_or(IntegratorConfig::default().dt, |s| s.body.integrator.dt);
        WorldModel {
            species,
            tank,
            rocks: Vec::new(),
            plant_models: Vec::new(),
            current: CurrentField::default(),
            temperature: TemperatureField::default(),
            light: LightField::default(),
            visibility: 30.0,
            think_every: 3,
            attend: crate::senses::ATTEND,
            dt,
            food: FoodConfig { count: 0, ..FoodConfig::default() },
            hook: None,
            life: None,
        }
    }

    /// Sets the precision of every species' implicit body stage
    /// ([`crate::body::IntegratorConfig::single_precision`]; a scene's `world.precision`):
    /// single (the default) or, with `false`, double, the stage of earlier releases bit for
    /// bit. Species made later from these (by size or by life) keep it.
    pub fn set_single_precision(&mut self, single: bool) {
        for sp in &mut self.species {
            sp.body.integrator.single_precision = single;
        }
    }

    /// The species, indexed by [`crate::fish::Fish::species`].
    pub fn species(&self) -> &[Species] {
        &self.species
    }

    /// Each plant blade's chain model, by blade.
    pub fn plant_models(&self) -> &[PlantModel] {
        &self.plant_models
    }

    /// The time step, seconds.
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// The food supply's settings.
    pub fn food(&self) -> &FoodConfig {
        &self.food
    }

    /// The hook's line and script, if the world has a hook.
    pub fn hook(&self) -> Option<&Hook> {
        self.hook.as_ref()
    }

    /// Life's settings and forms, if the world has life.
    pub fn life(&self) -> Option<&super::life::LifeModel> {
        self.life.as_ref()
    }

    /// The longest body length of any species, metres.
    pub fn max_body_length(&self) -> f64 {
        crate::species::max_body_length(&self.species)
    }
}
