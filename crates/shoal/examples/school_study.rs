//! Schooling study: 12 (or N) schooling prey in open water; polarization, nearest-neighbour
//! distance and the share of each intention over time, for a few seeds.
//!
//! `cargo run --release -p shoal --example school_study [N] [SECONDS]`

use glam::DVec3;
use shoal::body::BodyFrame;
use shoal::mind::{Intention, INTENTION_CODES};
use shoal::scene::species::builtin_mind;
use shoal::world::water::Tank;
use shoal::world::{Species, World};

/// Polarization and nearest-neighbour distance (body lengths): the recorder's definition.
fn metrics(w: &World) -> (f64, f64) {
    let s = shoal::record::world_school(w, None).expect("at least two fishes");
    (s.polarization, s.nn_bl)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: u64 = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(12);
    let secs: f64 = args.get(2).and_then(|a| a.parse().ok()).unwrap_or(60.0);
    for seed in 0..4u64 {
        let tank = Tank::sized(DVec3::new(20.0, 20.0, 10.0));
        let sp = Species {
            name: "prey".into(),
            mind: builtin_mind("prey"),
            ..Species::default_species().with_length(0.2)
        };
        let mut w = World::with_tank(vec![sp], tank, seed).unwrap();
        for i in 0..n {
            let a = (i * 5 + seed) as f64 * 0.37;
            let p = DVec3::new(
                9.0 + (i % 4) as f64 * 0.6,
                9.0 + (i / 4) as f64 * 0.6,
                5.0 + 0.05 * (i % 3) as f64,
            );
            let f = w.add_fish(0, p, DVec3::new(a.cos(), a.sin(), 0.0)).unwrap();
            w.mind_mut(f).unwrap().stomach = 10.0;
        }
        let steps = (secs * 60.0) as usize;
        let mut line = format!("seed {seed}:");
        let (mut pol, mut nn, mut k2) = (0.0, 0.0, 0);
        let mut counts = [0usize; 8];
        let mut touches = 0usize;
        for k in 0..steps {
            w.step();
            touches += if k < steps / 2 { 0 } else { 1 }
                * w.events()
                    .iter()
                    .filter(|e| matches!(e, shoal::world::WorldEvent::FishInterpenetration { .. }))
                    .count();
            for m in &w.state().minds {
                counts[m.intention as usize] += 1;
            }
            if k % 600 == 599 {
                let (p, d) = metrics(&w);
                let st = w.state();
                let c: DVec3 = (0..st.fish.len())
                    .map(|i| BodyFrame::of(&w.species()[0].body, &st.bodies[i]).com)
                    .sum::<DVec3>()
                    / st.fish.len() as f64;
                let wall = c.x.min(20.0 - c.x).min(c.y).min(20.0 - c.y).min(c.z).min(10.0 - c.z);
                line += &format!(" {p:.2}/{d:.1}/w{wall:.1}");
            }
            if k >= steps / 2 && k % 30 == 0 {
                let (p, d) = metrics(&w);
                pol += p;
                nn += d;
                k2 += 1;
            }
        }
        let total: usize = counts.iter().sum();
        let shares: Vec<String> = counts
            .iter()
            .enumerate()
            .filter(|(_, &c)| c > 0)
            .map(|(i, &c)| format!("{} {:.2}", INTENTION_CODES[i], c as f64 / total as f64))
            .collect();
        println!(
            "{line}\n   2nd half: polarization {:.3}, nn {:.2} BL; {}; {:.2} interpenetrations per 60 fish-s (2nd half)",
            pol / k2 as f64,
            nn / k2 as f64,
            shares.join(", "),
            touches as f64 / (n as f64 * secs / 120.0)
        );
        let _ = Intention::School;
    }
}
