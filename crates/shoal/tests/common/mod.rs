//! Helpers shared by the scenario tests of the minds (`minds.rs`, `predation.rs`,
//! `courtship.rs`). Each test file uses some of them.
#![allow(dead_code)]

use std::path::Path;

use glam::DVec3;
use shoal::body::BodyFrame;
use shoal::scene;
use shoal::world::{Species, World};

/// The built-in species called `name` (its mind; the body of the default species) at
/// `length` metres.
pub fn named(name: &str, length: f64) -> Species {
    Species { name: name.into(), ..Species::default_species().with_length(length) }
}

/// The world of the shipped scene `scenes/NAME` with another seed.
pub fn scene_world(name: &str, seed: u64) -> World {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes").join(name);
    let mut s = scene::load(&path).unwrap_or_else(|e| panic!("{name}: {e}"));
    s.seed = seed;
    scene::build_world(&s)
}

pub fn com(w: &World, i: usize) -> DVec3 {
    BodyFrame::of(&w.species[w.fish[i].species].body, &w.fish[i].body).com
}

pub fn heading_of(w: &World, i: usize) -> DVec3 {
    BodyFrame::of(&w.species[w.fish[i].species].body, &w.fish[i].body).forward
}

/// Moves fish `i` rigidly so that its centre of mass is at `to`, heading along `heading`.
pub fn place(w: &mut World, i: usize, to: DVec3, heading: DVec3) {
    let sp = w.fish[i].species;
    w.fish[i].body = w.species[sp].body.spawn(to, heading);
    let c = com(w, i);
    for x in w.fish[i].body.x.iter_mut() {
        *x += to - c;
    }
    w.fish[i].last_com = to;
}

/// Adds twelve sated fishes of species 0 on a 4 × 3 grid 0.6 m apart from `corner` (at
/// slightly different heights), with headings scattered by `seed`: a school about to form.
pub fn add_twelve(w: &mut World, corner: DVec3, seed: u64) {
    for i in 0..12u64 {
        let a = (i * 5 + seed) as f64 * 0.37;
        let p = corner + DVec3::new((i % 4) as f64 * 0.6, (i / 4) as f64 * 0.6, 0.05 * (i % 3) as f64);
        let f = w.add_fish(0, p, DVec3::new(a.cos(), a.sin(), 0.0));
        w.minds[f.index as usize].stomach = 10.0;
    }
}
