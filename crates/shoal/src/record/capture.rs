//! From a running [`World`] to recording frames: what a run records each step.

use super::{
    CodeNames, Event, FishFrame, FoodFrame, Frame, Header, HookFrame, PlantFrame, SpeciesAppearance,
};
use crate::body::topology::NODES;
use crate::motor::ActiveMc;
use crate::scene::Scene;
use crate::world::{World, WorldEvent};

/// Names of the motor codes in [`FishFrame::motor`].
pub const MOTOR_CODES: [&str; 5] = ActiveMc::NAMES;

/// The header of a recording of `world`, built from `scene` (its resolved text is stored).
pub fn header(scene: &Scene, world: &World) -> Header {
    let st = world.state();
    let species = world
        .species()
        .iter()
        .map(|sp| SpeciesAppearance {
            name: sp.name.clone(),
            kind: format!("{:?}", sp.mind.kind).to_lowercase(),
            body_length: sp.body.length,
            colors: vec![sp.traits.color, sp.traits.belly_color, sp.traits.fin_color],
            pattern: sp.traits.pattern.clone(),
        })
        .collect();
    Header {
        scene: scene.to_toml().unwrap_or_default(),
        scene_format: "toml".into(),
        species,
        dt: world.dt(),
        seed: scene.seed,
        fish_count: st.fish.len() as u32,
        has_plants: !st.plants.is_empty(),
        has_food: world.model().food().count > 0,
        has_hook: world.model().hook().is_some(),
        codes: CodeNames {
            intentions: crate::mind::INTENTION_CODES.iter().map(|s| s.to_string()).collect(),
            behaviors: crate::behavior::BEHAVIOR_CODES.iter().map(|s| s.to_string()).collect(),
            motors: MOTOR_CODES.iter().map(|s| s.to_string()).collect(),
        },
        ..Header::default()
    }
}

fn f32x3(p: glam::DVec3) -> [f32; 3] {
    [p.x as f32, p.y as f32, p.z as f32]
}

/// The frame of `world` after its last step, with `events` (everything since the previous
/// recorded frame).
pub fn frame(world: &World, events: &[WorldEvent]) -> Frame {
    let st = world.state();
    let fishes = st
        .fish
        .iter()
        .enumerate()
        .filter(|(_, f)| f.alive)
        .map(|(i, f)| {
            let mut nodes = [[0.0f32; 3]; NODES];
            for (n, p) in nodes.iter_mut().zip(&st.bodies[i].x) {
                *n = f32x3(*p);
            }
            let mind = st.minds.get(i).filter(|_| world.autonomous());
            FishFrame {
                id: i as u32,
                generation: f.generation,
                species: f.species as u16,
                nodes,
                intention: mind.map_or(0, |m| m.intention.code()),
                behavior: mind.map_or(0, |m| m.behavior),
                motor: st.motors[i].active().code(),
                hunger: mind.map_or(0.0, |m| m.hunger as f32),
                libido: mind.map_or(0.0, |m| m.libido as f32),
                fear: mind.map_or(0.0, |m| m.fear as f32),
            }
        })
        .collect();
    let plants = st
        .plants
        .iter()
        .enumerate()
        .map(|(i, p)| PlantFrame { id: i as u32, nodes: p.x.iter().map(|x| f32x3(*x)).collect() })
        .collect();
    let food = st
        .food
        .particles
        .iter()
        .enumerate()
        .filter(|(_, p)| p.alive && !p.bait)
        .map(|(i, p)| FoodFrame { id: i as u32, pos: f32x3(p.pos) })
        .collect();
    let hook = world.model().hook().zip(st.hook.as_ref()).map(|(line, h)| HookFrame {
        line_top: f32x3(line.line_top(world.model().tank.depth())),
        hook: f32x3(h.pos),
        hooked_fish: h.hooked.map(|f| f.index),
    });
    let events = events.iter().filter_map(|e| event(*e)).collect();
    Frame { step: world.steps(), time: world.time(), fishes, plants, food, hook, events, life: Vec::new() }
}

/// A world event as a recording names it (fishes by slot); `None` for the life stage's
/// events, which the recording format does not carry (a run's summary counts them).
pub fn event(e: WorldEvent) -> Option<Event> {
    Some(match e {
        WorldEvent::FoodEaten { fish, food } => Event::FoodEaten { fish: fish.index, food: food.index },
        WorldEvent::Hooked { fish } => Event::Hooked { fish: fish.index },
        WorldEvent::PreyEaten { predator, prey } => {
            Event::PreyEaten { predator: predator.index, prey: prey.index }
        }
        WorldEvent::IntentionChanged { fish, from, to } => {
            Event::IntentionChanged { fish: fish.index, from, to }
        }
        WorldEvent::CourtshipStage { fish, stage } => Event::CourtshipStage { fish: fish.index, stage },
        WorldEvent::Mated { male, female } => Event::Mated { male: male.index, female: female.index },
        WorldEvent::NonFiniteReset { fish } => Event::NonfiniteReset { fish: fish.index },
        WorldEvent::ObstaclePenetration { fish } => Event::ObstaclePenetration { fish: fish.index },
        WorldEvent::FishInterpenetration { a, b } => Event::FishInterpenetration { a: a.index, b: b.index },
        WorldEvent::Spawned { .. }
        | WorldEvent::Hatched { .. }
        | WorldEvent::Grew { .. }
        | WorldEvent::Starved { .. } => return None,
    })
}
