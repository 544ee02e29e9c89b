//! Helpers shared by the scenario tests of the minds (`minds.rs`, `predation.rs`,
//! `courtship.rs`). Each test file uses some of them.
#![allow(dead_code)]

use std::path::Path;

use glam::DVec3;
use shoal::body::BodyFrame;
use shoal::scene;
use shoal::world::food::FoodId;
use shoal::world::{FishId, Species, World, WorldState};

/// The built-in species called `name` (its mind; the body of the default species) at
/// `length` metres.
pub fn named(name: &str, length: f64) -> Species {
    Species {
        name: name.into(),
        mind: scene::species::builtin_mind(name),
        ..Species::default_species().with_length(length)
    }
}

/// The world of the shipped scene `scenes/NAME` with another seed.
pub fn scene_world(name: &str, seed: u64) -> World {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes").join(name);
    let mut s = scene::load(&path).unwrap_or_else(|e| panic!("{name}: {e}"));
    s.seed = seed;
    scene::build_world(&s)
}

/// The handle of the live fish in slot `i`.
pub fn id(w: &World, i: usize) -> FishId {
    w.id(i).unwrap_or_else(|| panic!("no live fish in slot {i}"))
}

pub fn com(w: &World, i: usize) -> DVec3 {
    let st = w.state();
    BodyFrame::of(&w.species()[st.fish[i].species].body, &st.bodies[i]).com
}

pub fn heading_of(w: &World, i: usize) -> DVec3 {
    let st = w.state();
    BodyFrame::of(&w.species()[st.fish[i].species].body, &st.bodies[i]).forward
}

/// Changes the world's state between steps by `edit`, through a snapshot (the world has no
/// setter for what the tests change by hand: a fish's body, its mouth, a food particle).
pub fn edit_state<R>(w: &mut World, edit: impl FnOnce(&World, &mut WorldState) -> R) -> R {
    let mut s = w.snapshot();
    let r = edit(w, &mut s);
    w.restore(s).unwrap();
    r
}

/// Moves fish `i` rigidly so that its centre of mass is at `to`, heading along `heading`.
pub fn place(w: &mut World, i: usize, to: DVec3, heading: DVec3) {
    edit_state(w, |w, s| {
        let model = &w.species()[s.fish[i].species].body;
        let mut body = model.spawn(to, heading);
        let c = BodyFrame::of(model, &body).com;
        for x in body.x.iter_mut() {
            *x += to - c;
        }
        s.bodies[i] = body;
        s.fish[i].last_com = to;
    });
}

/// Drops a food particle (not bait) at `pos`.
pub fn spawn_food(w: &mut World, pos: DVec3) -> FoodId {
    edit_state(w, |_, s| s.food.spawn(pos, false))
}

/// Adds twelve sated fishes of species 0 on a 4 × 3 grid 0.6 m apart from `corner` (at
/// slightly different heights), with headings scattered by `seed`: a school about to form.
pub fn add_twelve(w: &mut World, corner: DVec3, seed: u64) {
    for i in 0..12u64 {
        let a = (i * 5 + seed) as f64 * 0.37;
        let p = corner + DVec3::new((i % 4) as f64 * 0.6, (i / 4) as f64 * 0.6, 0.05 * (i % 3) as f64);
        let f = w.add_fish(0, p, DVec3::new(a.cos(), a.sin(), 0.0)).unwrap();
        w.mind_mut(f).unwrap().stomach = 10.0;
    }
}
