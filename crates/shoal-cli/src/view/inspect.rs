//! Inspect messages (one fish's mind, habits and senses) and live habit edits (the paper's
//! §4.1 "simple user interface").

use serde_json::{json, Map, Value};
use shoal::behavior::BEHAVIOR_CODES;
use shoal::genome::{Lineage, PATTERNS, TRAIT_NAMES};
use shoal::mind::{FishHabits, Target, INTENTION_CODES};
use shoal::record::capture::MOTOR_CODES;
use shoal::record::lineage::LifeEntry;
use shoal::record::{Frame, Header};
use shoal::scene::{LightHabit, TemperatureHabit};
use shoal::senses::VIEW_HALF_ANGLE_DEG;
use shoal::world::World;

/// Largest persistence accepted, body lengths.
const MAX_PERSISTENCE_BL: f64 = 100.0;
/// Smallest half extent of the sensitivity box accepted, body lengths.
const MIN_BOX_BL: f64 = 0.01;
/// Largest half extent of the sensitivity box accepted, body lengths.
const MAX_BOX_BL: f64 = 10.0;
/// Largest digestion rate p₀ accepted, per paper step (1: hungry again at once).
const MAX_P0: f64 = 1.0;

fn name(codes: &[&str], code: usize) -> Value {
    codes.get(code).map_or(Value::Null, |s| Value::from(*s))
}

/// A fish's habits as the page shows them: the serde form of [`FishHabits`], the same names as
/// the scene file's.
fn habits_json(h: &FishHabits) -> Value {
    serde_json::to_value(h).unwrap_or(Value::Null)
}

/// How far and how wide fish `species` of `world` sees.
fn view_json(world: &World, species: usize) -> Value {
    let sp = &world.species()[species];
    json!({
        "range": sp.sight(world.model().visibility),
        "angle_deg": 2.0 * VIEW_HALF_ANGLE_DEG,
    })
}

/// A fish's life in a world with life (`docs/life.md`): its serial, generation, parents'
/// serials (`null` for a founder), age, growth stage and genome (the genes by their names in
/// [`TRAIT_NAMES`], the colour and pattern).
fn life_json(l: &Lineage, age_s: f64, stage: Option<String>) -> Value {
    let genes: Map<String, Value> =
        TRAIT_NAMES.iter().zip(l.genome.traits()).map(|(k, v)| (k.to_string(), json!(v))).collect();
    json!({
        "serial": l.serial,
        "generation": l.generation,
        "parents": l.parents,
        "age_s": age_s.max(0.0),
        "stage": stage,
        "genes": genes,
        "color": l.genome.rgb(),
        "pattern": PATTERNS.get(l.genome.pattern as usize).copied(),
    })
}

/// "adult", or "larva, stage k of n".
fn stage_name(stage: u8, stages: u32) -> String {
    if stage == Lineage::ADULT {
        "adult".to_string()
    } else {
        format!("larva, stage {} of {stages}", u32::from(stage) + 1)
    }
}

/// The life of slot `fish` of a live world; `null` in a world without life.
fn live_life(world: &World, fish: usize) -> Value {
    let (Some(l), Some(model)) = (world.state().fish[fish].life.as_ref(), world.model().life()) else {
        return Value::Null;
    };
    let stages = model.config.growth_stages.max(1);
    life_json(l, world.time() - l.born, Some(stage_name(l.stage, stages)))
}

/// The life of fish `fish` at `frame` of a recording, from the latest birth into its slot
/// that the frames up to it carry (`null` if none: a world without life, or a recording of
/// the format's first version); its stage from its age and the scene's `[life]` table, when
/// `start` has one.
fn replay_life(frames: &[Frame], fish: u32, start: Option<&World>) -> Value {
    let Some(frame) = frames.last() else { return Value::Null };
    let born = frames.iter().rev().flat_map(|f| f.life.iter().rev()).find_map(|e| match e {
        LifeEntry::Born { fish: Some(slot), record } if *slot == fish => Some(record.lineage),
        _ => None,
    });
    let Some(l) = born else { return Value::Null };
    let age = frame.time - l.born;
    let stage = start.and_then(|w| w.model().life()).map(|m| {
        let c = &m.config;
        stage_name(if l.adult() { Lineage::ADULT } else { c.stage_at(age) }, c.growth_stages.max(1))
    });
    life_json(&l, age, stage)
}

/// The inspect message of fish slot `fish` of a live world, or why there is none.
pub fn live(world: &World, fish: u32) -> Result<Value, String> {
    let f = world
        .id(fish as usize)
        .and_then(|id| world.fish(id))
        .ok_or_else(|| format!("fish {fish} is not in the world"))?;
    let sp = f.species();
    let state = world.state();
    let mind = Some(f.mind()).filter(|_| world.autonomous());
    let (target, target_kind) = match mind.and_then(|m| m.target) {
        Some(Target::Food { index, generation }) => match state.food.particles.get(index as usize) {
            Some(p) if p.alive && p.generation == generation => {
                (json!([p.pos.x, p.pos.y, p.pos.z]), json!("food"))
            }
            _ => (Value::Null, Value::Null),
        },
        Some(Target::Fish { index, generation }) => match state.fish.get(index as usize) {
            Some(t) if t.alive && t.generation == generation => {
                (json!([t.last_com.x, t.last_com.y, t.last_com.z]), json!("fish"))
            }
            _ => (Value::Null, Value::Null),
        },
        _ => (Value::Null, Value::Null),
    };
    let motor = f.motor().active().name();
    let habits = habits_json(&f.mind().habits);
    Ok(json!({
        "fish": fish,
        "generation": f.id().generation,
        "species": sp.name,
        "male": f.male(),
        "intention": name(&INTENTION_CODES, mind.map_or(0, |m| m.intention.code() as usize)),
        "behavior": name(&BEHAVIOR_CODES, mind.map_or(0, |m| m.behavior as usize)),
        "motor": motor,
        "hunger": mind.map_or(0.0, |m| m.hunger),
        "libido": mind.map_or(0.0, |m| m.libido),
        "fear": mind.map_or(0.0, |m| m.fear),
        "target": target,
        "target_kind": target_kind,
        "habits": habits,
        "view": view_json(world, f.species_index()),
        "body_length": sp.body.length,
        "life": live_life(world, fish as usize),
    }))
}

/// The inspect message of fish `fish` in the last of `frames` (a recording's, from its first
/// to the one shown): its codes and H, L, F from the frame, no target (recordings do not keep
/// it); sex, habits and vision from `start` (the recording's world as its scene built it)
/// while the slot still holds the fish it started with, else `null`; its life from the
/// frames' life sections.
pub fn replay(frames: &[Frame], header: &Header, start: Option<&World>, fish: u32) -> Result<Value, String> {
    let Some(frame) = frames.last() else { return Err("the recording holds no frame".into()) };
    let f = frame
        .fishes
        .iter()
        .find(|f| f.id == fish)
        .ok_or_else(|| format!("fish {fish} is not in frame {}", frame.step))?;
    let species = header.species.get(f.species as usize);
    let named = |names: &[String], own: &[&str], code: u8| -> Value {
        names.get(code as usize).map(|s| Value::from(s.as_str())).unwrap_or_else(|| name(own, code as usize))
    };
    let original = start
        .and_then(|w| w.state().fish.get(fish as usize).map(|s| (w, s)))
        .filter(|(_, s)| s.generation == f.generation && s.species == f.species as usize);
    Ok(json!({
        "fish": fish,
        "generation": f.generation,
        "species": species.map(|s| s.name.clone()),
        "male": original.map(|(_, s)| s.male),
        "intention": named(&header.codes.intentions, &INTENTION_CODES, f.intention),
        "behavior": named(&header.codes.behaviors, &BEHAVIOR_CODES, f.behavior),
        "motor": named(&header.codes.motors, &MOTOR_CODES, f.motor),
        "hunger": f.hunger,
        "libido": f.libido,
        "fear": f.fear,
        "target": Value::Null,
        "target_kind": Value::Null,
        "habits": original
            .and_then(|(w, _)| w.state().minds.get(fish as usize))
            .map_or(Value::Null, |m| habits_json(&m.habits)),
        "view": original.map_or(Value::Null, |(w, s)| view_json(w, s.species)),
        "body_length": species.map(|s| s.body_length),
        "life": replay_life(frames, fish, start),
    }))
}

fn number(v: &Value, lo: f64, hi: f64) -> Result<f64, String> {
    match v.as_f64() {
        Some(x) if x.is_finite() && (lo..=hi).contains(&x) => Ok(x),
        _ => Err(format!("{v} is not a number in [{lo}, {hi}]")),
    }
}

fn light(v: &Value) -> Result<LightHabit, String> {
    match v.as_str() {
        Some("bright") => Ok(LightHabit::Bright),
        Some("dark") => Ok(LightHabit::Dark),
        Some("none") => Ok(LightHabit::Indifferent),
        _ => Err(format!("{v} is not \"bright\", \"dark\" or \"none\"")),
    }
}

fn temperature(v: &Value) -> Result<TemperatureHabit, String> {
    match v.as_str() {
        Some("warm") => Ok(TemperatureHabit::Warm),
        Some("cold") => Ok(TemperatureHabit::Cold),
        Some("none") => Ok(TemperatureHabit::Indifferent),
        _ => Err(format!("{v} is not \"warm\", \"cold\" or \"none\"")),
    }
}

fn half_extents(v: &Value) -> Result<[f64; 3], String> {
    match v.as_array().map(|a| a.as_slice()) {
        Some([a, b, c]) => Ok([
            number(a, MIN_BOX_BL, MAX_BOX_BL)?,
            number(b, MIN_BOX_BL, MAX_BOX_BL)?,
            number(c, MIN_BOX_BL, MAX_BOX_BL)?,
        ]),
        _ => Err(format!("{v} is not three half extents [forward, sideways, vertical]")),
    }
}

/// Applies each valid entry of `edits` to fish `fish`'s habits; returns what was wrong with
/// the others (left unapplied), or why none could be applied.
pub fn edit_habits(world: &mut World, fish: u32, edits: &Map<String, Value>) -> Vec<String> {
    let Some(id) = world.id(fish as usize) else {
        return vec![format!("fish {fish} is not in the world")];
    };
    let Some(h) = world.mind_mut(id).map(|m| &mut m.habits) else {
        return vec![format!("fish {fish} has no mind")];
    };
    let mut problems = Vec::new();
    for (key, v) in edits {
        let r: Result<(), String> = match key.as_str() {
            "likes_light" => light(v).map(|x| h.innate.likes_light = x),
            "likes_temperature" => temperature(v).map(|x| h.innate.likes_temperature = x),
            "schools" => {
                v.as_bool().ok_or_else(|| format!("{v} is not true or false")).map(|b| h.innate.schools = b)
            }
            "persistence" => number(v, 0.0, MAX_PERSISTENCE_BL).map(|x| h.persistence = x),
            "p0" => number(v, 0.0, MAX_P0).map(|x| h.p0 = x),
            "sensitivity_box" => half_extents(v).map(|x| h.sensitivity_box = x),
            _ => Err(
                "no such habit (likes_light, likes_temperature, schools, persistence, p0, sensitivity_box)"
                    .into(),
            ),
        };
        if let Err(e) = r {
            problems.push(format!("{key}: {e}"));
        }
    }
    problems
}
