//! Building a [`World`] from a validated [`Scene`].
//!
//! Choices where the scene and the world differ in grain: a plant's `fronds` are the blades
//! of its clump and its `stiffness` multiplies the blades' default spring constant (blades
//! have a fixed 8 nodes, so `segments` shapes nothing yet); fishes start at rest, heading a
//! random horizontal direction, at random places in their region clear of rocks, drawn from a
//! generator seeded by the scene's seed (separate from the world's own). Scene worlds are
//! autonomous: each species gets its mind from its scene definition.

use glam::DVec3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::model::Scene;
use crate::body::{IntegratorConfig, Preset};
use crate::species::{Species, SpeciesMind};
use crate::world::plants::PlantConfig;
use crate::world::water::Tank;
use crate::world::{World, WorldModel};

use super::model::SpeciesDef;

/// Distinguishes the placement generator's stream from the world's.
const PLACEMENT_STREAM: u64 = 0x5041_4345_4d45_4e54;

/// The world a scene describes, at step 0. The scene must have passed validation
/// ([`super::parse`] and [`super::load`] return only valid scenes).
pub fn build_world(scene: &Scene) -> World {
    let w = &scene.world;
    let size = DVec3::from_array(w.size);
    let tank = Tank { size, seabed: w.seabed.clone(), ..Tank::default() };

    // One world species per (scene species, size) pair met in the populations, in order.
    let mut keys: Vec<(String, u64)> = Vec::new();
    let mut species = Vec::new();
    let mut fish_species = Vec::new();
    for p in &scene.population {
        let def = scene.population_species(p).expect("validated: the species exists");
        let key = (def.name.clone(), p.size.to_bits());
        let index = match keys.iter().position(|k| *k == key) {
            Some(i) => i,
            None => {
                let sp = species_of(&def, def.body_length * p.size, scene.dt);
                keys.push(key);
                species.push(sp);
                species.len() - 1
            }
        };
        fish_species.push(index);
    }
    if species.is_empty() {
        // A world with no fishes still needs the time step.
        let integrator = IntegratorConfig { dt: scene.dt, ..IntegratorConfig::default() };
        species.push(Species::from_preset("default", Preset::Shoal, 1.0, integrator));
    }

    for sp in species.iter_mut() {
        sp.body.integrator.single_precision = w.precision == super::model::Precision::Single;
    }
    let mut model = WorldModel::new(species, tank);
    model.visibility = w.visibility;
    model.think_every = w.think_every;
    model.attend = w.attend;
    model.current = w.current.clone();
    model.temperature = w.temperature.clone();
    model.light = w.light;

    model.rocks.extend_from_slice(&scene.rock);
    let mut world = World::new(model, scene.seed).expect("a scene's species share its time step");
    for p in &scene.plant {
        let (x, y) = (p.position[0], p.position[1]);
        let (floor, _) = world.model().tank.seabed_at(x, y);
        world.add_plant(PlantConfig {
            anchor: DVec3::new(x, y, floor),
            height: p.height,
            blades: p.fronds.max(1) as usize,
            stiffness: PlantConfig::default().stiffness * p.stiffness,
            ..PlantConfig::default()
        });
    }

    let mut rng = ChaCha8Rng::seed_from_u64(scene.seed ^ PLACEMENT_STREAM);
    for (p, &si) in scene.population.iter().zip(&fish_species) {
        let region = p.region_in(w);
        let (lo, hi) = (DVec3::from_array(region.min), DVec3::from_array(region.max));
        let bl = world.species()[si].body.length;
        let males = p.males();
        for k in 0..p.count {
            let pos = place(&world, lo, hi, bl, &mut rng);
            let a = rng.random_range(0.0..std::f64::consts::TAU);
            let id = world.add_fish(si, pos, DVec3::new(a.cos(), a.sin(), 0.0)).expect("the species exists");
            world.set_male(id, k < males).expect("the fish was just added");
        }
    }

    if let Some(life) = scene.life {
        world.enable_life(life);
    }
    if let Some(h) = &scene.hook {
        world.set_hook(h.clone());
    }
    world.set_food(scene.food);
    world
}

/// A random place in the box from `lo` to `hi`, a body length inside the water and clear of
/// every rock by a body length (up to 64 tries; the last try is used if none is clear).
fn place(world: &World, lo: DVec3, hi: DVec3, bl: f64, rng: &mut ChaCha8Rng) -> DVec3 {
    let size = world.model().tank.size;
    let lo = lo.max(DVec3::splat(bl * 0.7));
    let hi = hi.min(size - DVec3::splat(bl * 0.7)).max(lo);
    let mut p = (lo + hi) * 0.5;
    for _ in 0..64 {
        let u = DVec3::new(rng.random::<f64>(), rng.random::<f64>(), rng.random::<f64>());
        p = lo + (hi - lo) * u;
        let (floor, _) = world.model().tank.seabed_at(p.x, p.y);
        let clear = p.z > floor + 0.7 * bl && world.model().rocks.iter().all(|r| r.distance(p).0 > bl);
        if clear {
            break;
        }
    }
    p
}

/// The mind of a scene species: its kind, habits, constants and sensitivity box, with the
/// light and temperature thresholds of [`SpeciesMind::default`].
pub fn species_mind(def: &SpeciesDef) -> SpeciesMind {
    SpeciesMind {
        kind: def.kind,
        habits: def.habits,
        constants: def.mind,
        sensitivity_box: def.sensitivity_box,
        ..SpeciesMind::default()
    }
}

/// The world species of a scene species at body length `length` metres and time step `dt`
/// seconds: its preset's body and calibrated controllers, its colours, pattern and mind.
pub fn species_of(def: &SpeciesDef, length: f64, dt: f64) -> Species {
    let preset: Preset = def.preset.into();
    let integrator = IntegratorConfig { dt, ..IntegratorConfig::for_preset(preset) };
    let mut sp = Species::from_preset(&def.name, preset, length, integrator);
    sp.traits.color = def.colors.body.0;
    sp.traits.belly_color = def.colors.belly.0;
    sp.traits.fin_color = def.colors.fin.0;
    sp.traits.pattern = format!("{:?}", def.pattern).to_lowercase();
    sp.traits.gape_bl = def.mouth.gape;
    sp.traits.suction_scale = def.mouth.suction;
    sp.mind = species_mind(def);
    sp
}
