//! The world and the senses (paper §1, §3; DESIGN §5, §8), measured in the real world.

use glam::DVec3;
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use shoal::body::topology::{NODES, SNOUT};
use shoal::body::BodyFrame;
use shoal::senses::{Eye, PerceptKind, SpatialGrid};
use shoal::world::fields::{CurrentField, Vent};
use shoal::world::food::FoodConfig;
use shoal::world::hook::{Hook, HookAction};
use shoal::world::obstacles::Rock;
use shoal::world::plants::{PlantConfig, STEM_NODES};
use shoal::world::water::Tank;
use shoal::world::{Command, FishId, Species, World};

const BL: f64 = 0.3;

fn species() -> Species {
    Species::default_species().with_length(BL)
}

fn tank_world() -> World {
    World::with_tank(vec![species()], Tank::sized(DVec3::new(20.0, 20.0, 10.0)), 7).unwrap()
}

/// A fish at `pos` heading +x, and whether a second fish placed at `angle_deg` from that
/// heading at `dist` metres is seen by the first.
fn seen_at(angle_deg: f64, dist: f64, rocks: Vec<Rock>) -> bool {
    let mut w = tank_world();
    w.model_mut().rocks = rocks;
    let me = w.add_fish(0, DVec3::new(10.0, 10.0, 5.0), DVec3::X).unwrap();
    let eye = w.fish(me).unwrap().body().x[SNOUT];
    let a = angle_deg.to_radians();
    // Place the other fish so that its centre of mass is at the given angle and distance.
    let target = eye + DVec3::new(a.cos(), a.sin(), 0.0) * dist;
    let other = w.add_fish(0, target, DVec3::Y).unwrap();
    let com = BodyFrame::of(&w.species()[0].body, w.fish(other).unwrap().body()).com;
    let shift = target - com;
    w.translate_fish(other, shift).unwrap();
    w.step();
    w.state()
        .senses
        .get(me.index as usize)
        .percepts
        .iter()
        .any(|p| p.kind == PerceptKind::Fish && p.index == other.index)
}

#[test]
fn vision_covers_300_degrees_within_its_radius() {
    let vr = species().traits.vision_radius_bl * BL;
    // A small fish far enough that its whole body is at nearly the same angle.
    assert!(seen_at(140.0, 0.6 * vr, vec![]), "140° within V_r not seen");
    assert!(seen_at(-140.0, 0.6 * vr, vec![]), "−140° within V_r not seen");
    assert!(!seen_at(160.0, 0.6 * vr, vec![]), "160° seen");
    assert!(!seen_at(-160.0, 0.6 * vr, vec![]), "−160° seen");
    assert!(seen_at(0.0, 0.9 * vr, vec![]), "ahead within V_r not seen");
    assert!(!seen_at(0.0, vr + 2.0 * BL, vec![]), "beyond V_r seen");
    // The cone itself, exactly.
    let eye = Eye { pos: DVec3::ZERO, forward: DVec3::X, radius: 1.0 };
    let at = |deg: f64, r: f64| DVec3::new(deg.to_radians().cos(), deg.to_radians().sin(), 0.0) * r;
    assert!(eye.in_view(at(149.0, 0.5)) && !eye.in_view(at(151.0, 0.5)) && !eye.in_view(at(0.0, 1.01)));
}

#[test]
fn a_fish_wholly_behind_a_rock_is_not_seen_and_a_partly_hidden_one_is() {
    // The other fish 2 m ahead, crossing the line of sight; a rock between.
    let big = Rock::Sphere { center: DVec3::new(11.2, 10.0, 5.0), radius: 0.5 };
    assert!(seen_at(0.0, 2.0, vec![]), "not seen in the open");
    assert!(!seen_at(0.0, 2.0, vec![big]), "seen through a rock");
    // A small rock covers the centre of the body but not its snout or tail.
    let small = Rock::Sphere { center: DVec3::new(11.2, 10.0, 5.0), radius: 0.06 };
    assert!(seen_at(0.0, 2.0, vec![small]), "a fish showing its head and tail was not seen");
}

#[test]
fn temperature_is_read_at_the_body_centre_and_light_is_lower_in_shade() {
    let mut w = tank_world();
    // Every fish senses at the first step (the sensor, not the rate, is tested here).
    w.model_mut().think_every = 1;
    w.model_mut().temperature.vents.push(Vent {
        position: DVec3::new(4.0, 4.0, 1.0),
        radius: 1.5,
        extra: 6.0,
    });
    // A rock roof over (15, 15).
    w.model_mut().rocks.push(Rock::Box {
        center: DVec3::new(15.0, 15.0, 4.0),
        half_extents: DVec3::new(1.5, 1.5, 0.3),
        yaw_deg: 0.0,
    });
    let warm = w.add_fish(0, DVec3::new(4.0, 4.0, 1.2), DVec3::X).unwrap();
    let open = w.add_fish(0, DVec3::new(8.0, 15.0, 2.0), DVec3::X).unwrap();
    let shaded = w.add_fish(0, DVec3::new(15.0, 15.0, 2.0), DVec3::X).unwrap();
    w.step();
    for id in [warm, open, shaded] {
        let f = w.fish(id).unwrap();
        let com = BodyFrame::of(&w.species()[0].body, f.body()).com;
        let expect = w.model().temperature.at(com, w.model().tank.depth());
        let sensed = w.state().senses.get(id.index as usize);
        assert!(
            (sensed.temperature - expect).abs() < 1e-12,
            "sensor {} field {}",
            sensed.temperature,
            expect
        );
    }
    let sensed = |id: FishId| w.state().senses.get(id.index as usize);
    assert!(sensed(warm).temperature > sensed(open).temperature + 3.0);
    let (lo, ls) = (sensed(open).light, sensed(shaded).light);
    assert!(ls < 0.5 * lo, "shade {ls:.3} vs open {lo:.3} at the same depth");
}

#[test]
fn a_plant_in_the_world_bends_with_the_current_and_returns_upright() {
    let mut w = tank_world();
    let p = w.add_plant(PlantConfig::at(DVec3::new(10.0, 10.0, 0.0), 1.2));
    w.model_mut().current = CurrentField::uniform(DVec3::new(0.25, 0.0, 0.0));
    for _ in 0..1200 {
        w.step();
    }
    let m = w.model().plant_models()[p].clone();
    let tip = w.state().plants[p].x[STEM_NODES - 1] - m.config.anchor;
    assert!(tip.x > 0.15 * m.config.height, "tip moved {:.3} m downstream", tip.x);
    w.model_mut().current = CurrentField::default();
    for _ in 0..1800 {
        w.step();
    }
    let off = m.tip_offset(&w.state().plants[p]);
    assert!(off < 0.05 * m.config.height, "tip {off:.3} m from upright 30 s after the current stopped");
}

#[test]
fn food_drifts_with_a_uniform_current() {
    let mut w = tank_world();
    w.set_food(FoodConfig::fixed(10));
    let u = DVec3::new(0.2, -0.1, 0.0);
    w.model_mut().current = CurrentField::uniform(u);
    for _ in 0..60 {
        w.step();
    }
    let start: Vec<DVec3> = w.state().food.particles.iter().map(|p| p.pos).collect();
    let steps = 300;
    for _ in 0..steps {
        w.step();
    }
    let t = steps as f64 * w.dt();
    for (p, s) in w.state().food.particles.iter().zip(&start) {
        let v = (p.pos - *s) / t;
        assert!((v - u).length() < 0.05 * u.length(), "particle moved at {v}, current {u}");
    }
}

#[test]
fn an_open_mouth_sucks_in_food_and_the_event_is_recorded() {
    let mut w = tank_world();
    let f = w.add_fish(0, DVec3::new(10.0, 10.0, 5.0), DVec3::X).unwrap();
    w.set_food(FoodConfig::count(0));
    let mouth = w.fish(f).unwrap().body().x[SNOUT];
    let food = w.add_food(mouth + DVec3::X * 0.1);
    let far = w.add_food(mouth + DVec3::X * 2.0);
    w.command(w.id(0).unwrap(), Command::Mouth { open: true }).unwrap();
    let mut eaten = None;
    for k in 0..120 {
        w.step();
        if let Some(e) = w.events().iter().find(|e| matches!(e, shoal::world::WorldEvent::FoodEaten { .. })) {
            eaten = Some((k, *e));
            break;
        }
    }
    let (_, e) = eaten.expect("the food in front of the mouth was not eaten within 2 s");
    assert_eq!(e, shoal::world::WorldEvent::FoodEaten { fish: f, food });
    assert!(w.state().food.get(food).is_none(), "eaten food still alive");
    assert!(w.state().food.get(far).is_some(), "food out of reach was eaten");
}

fn no_penetration_run(mut w: World, fish: FishId, seconds: f64) -> (u64, usize) {
    let mut worst_inside = 0;
    let n = (seconds / w.dt()) as usize;
    for _ in 0..n {
        w.step();
        let f = w.fish(fish).unwrap();
        let inside = f
            .body()
            .x
            .iter()
            .filter(|&&p| {
                !w.model().tank.contains(p) || w.model().rocks.iter().any(|r| r.distance(p).0 < 0.0)
            })
            .count();
        worst_inside = worst_inside.max(inside);
        assert!(f.body().x.iter().all(|p| p.is_finite()));
    }
    (w.health().rock_contacts, worst_inside)
}

#[test]
fn a_fish_at_top_speed_never_enters_a_rock_or_the_seabed() {
    // Straight at a rock, no avoidance.
    let mut w = tank_world();
    w.model_mut().rocks.push(Rock::Sphere { center: DVec3::new(12.0, 10.0, 5.0), radius: 1.0 });
    let f = w.add_fish(0, DVec3::new(6.0, 10.0, 5.0), DVec3::X).unwrap();
    w.command(f, Command::Swim { speed: 1.0 }).unwrap();
    let (contacts, inside) = no_penetration_run(w, f, 60.0);
    assert!(contacts > 0, "the fish never reached the rock");
    assert_eq!(inside, 0, "nodes inside the rock");

    // A box and a capsule as well.
    for rock in [
        Rock::Box {
            center: DVec3::new(12.0, 10.0, 5.0),
            half_extents: DVec3::new(0.5, 2.0, 2.0),
            yaw_deg: 0.4f64.to_degrees(),
        },
        Rock::Capsule { a: DVec3::new(12.0, 8.0, 5.0), b: DVec3::new(12.0, 12.0, 5.0), radius: 0.4 },
    ] {
        let mut w = tank_world();
        w.model_mut().rocks.push(rock);
        let f = w.add_fish(0, DVec3::new(9.0, 10.0, 5.0), DVec3::X).unwrap();
        w.command(f, Command::Swim { speed: 1.0 }).unwrap();
        let (contacts, inside) = no_penetration_run(w, f, 60.0);
        assert!(contacts > 0 && inside == 0, "{rock:?}: contacts {contacts}, inside {inside}");
    }

    // Diving into the seabed at full speed.
    let mut w = tank_world();
    let f = w.add_fish(0, DVec3::new(10.0, 10.0, 1.0), DVec3::X).unwrap();
    {
        w.command(f, Command::Swim { speed: 1.0 }).unwrap();
        w.command(f, Command::Pitch { amount: -1.0 }).unwrap();
    }
    let (mut lowest, mut deepest) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..(60.0 / w.dt()) as usize {
        w.step();
        let f = w.fish(f).unwrap();
        for p in &f.body().x {
            lowest = lowest.min(p.z);
        }
        deepest = deepest.min(BodyFrame::of(&w.species()[0].body, f.body()).com.z);
    }
    eprintln!("lowest node {lowest:.4} m, deepest centre {deepest:.3} m");
    assert!(lowest >= 0.0, "a node went {lowest} m below the seabed");
    // It reached the seabed (measured: a node within 0.003 m of it, the centre at 0.10 m, about
    // the body's half depth; where it ends the dive depends on how it pitches off the bottom).
    assert!(
        lowest < 0.02 && deepest < 0.2,
        "the fish never reached the seabed (lowest node {lowest:.3} m, centre {deepest:.2} m)"
    );
}

#[test]
fn the_hook_drags_a_tied_fish_to_the_surface() {
    let mut w = tank_world();
    w.set_hook(Hook::new(
        10.0,
        10.0,
        vec![
            HookAction::Descend { depth: 6.0, speed: 0.5 },
            HookAction::Wait { seconds: 2.0 },
            HookAction::Rise { speed: 0.3 },
        ],
    ));
    // Let the hook reach its depth, put a fish at the bait and tie it there.
    while w.state().hook.as_ref().unwrap().stage == 0 {
        w.step();
    }
    let bait = w.state().hook.as_ref().unwrap().pos;
    // The centre of mass goes behind the bait by the snout's offset, so the mouth is at it.
    let snout = w.species()[0].body.rest[SNOUT];
    let f = w.add_fish(0, bait - snout, DVec3::X).unwrap();
    let fish_mouth = w.fish(f).unwrap().body().x[SNOUT];
    assert!(fish_mouth.distance(bait) < 0.05);
    w.hook_fish(f).unwrap();
    assert!(w.events().contains(&shoal::world::WorldEvent::Hooked { fish: f }));
    assert!(w.state().food.particles.iter().all(|p| !(p.bait && p.alive)), "the bait is still there");
    // The fish struggles: full speed and turning.
    let (mut worst_gap, mut folded): (f64, usize) = (0.0, 0);
    for k in 0..(40.0 / w.dt()) as usize {
        {
            w.command(f, Command::Swim { speed: 1.0 }).unwrap();
            if k % 120 == 0 {
                w.command(f, Command::Turn { degrees: if k % 240 == 0 { 90.0 } else { -90.0 } }).unwrap();
            }
        }
        w.step();
        let fish = w.fish(f).unwrap();
        assert!(fish.body().x.iter().all(|p| p.is_finite()), "non-finite fish at step {k}");
        let hook = w.state().hook.as_ref().unwrap().pos;
        assert!(hook.is_finite());
        worst_gap = worst_gap.max(fish.body().x[SNOUT].distance(hook));
        // Folded onto itself, as `shoal calibrate`'s C-starts measure it.
        folded += usize::from(shoal::body::frame::folded(&fish.body().x));
    }
    // A measurement (docs/physics.md, "C-starts"): the fish pulled round by its mouth while it
    // turns against the line folds as a C-start folds it.
    eprintln!("folded {:.1} s of the 40 s on the line", folded as f64 * w.dt());
    let hook = w.state().hook.as_ref().unwrap();
    assert!(hook.finished(w.model().hook().unwrap()), "the line has not risen yet");
    let com = BodyFrame::of(&w.species()[0].body, w.fish(f).unwrap().body()).com;
    assert!(
        w.model().tank.depth() - com.z < 1.5 * BL,
        "the fish's centre is {:.2} m below the surface",
        w.model().tank.depth() - com.z
    );
    // Connected: the mouth stayed near the hook throughout.
    assert!(worst_gap < 0.5 * BL, "the mouth strayed {worst_gap:.3} m from the hook");
    let spring_ok =
        w.species()[0].body.springs.iter().all(|s| {
            w.fish(f).unwrap().body().x[s.a].distance(w.fish(f).unwrap().body().x[s.b]) < 2.0 * s.rest
        });
    assert!(spring_ok, "the fish's body tore");
    // The line's pull is external work, which the energy bound allows for: it takes little of
    // what the struggling fish's muscles put in (measured none, in no clamp, at three
    // local/global iterations a step; 0.003% in 6 clamps at two; with the pull counted as the
    // water's, as it was, 28% in 1,182).
    let e = w.fish(f).unwrap().body().energy;
    let removed = e.removed / e.muscle_work;
    eprintln!("the bound removed {:.3}% of the muscles' work in {} clamps", 100.0 * removed, e.clamps);
    assert!(removed < 1e-3, "the bound removed {:.2}% of the muscles' work", 100.0 * removed);
    let _ = NODES;
}

fn brute_force(points: &[DVec3], p: DVec3, r: f64) -> Vec<u32> {
    (0..points.len() as u32).filter(|&i| points[i as usize].distance(p) <= r).collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    #[test]
    fn spatial_index_matches_brute_force(seed in any::<u64>(), cell in 0.3f64..4.0, r in 0.1f64..5.0) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let size = DVec3::new(30.0, 20.0, 10.0);
        // 1000 fish, a few of them outside the box (the index must still find them).
        let pts: Vec<DVec3> = (0..1000)
            .map(|_| DVec3::new(rng.random_range(-1.0..31.0), rng.random_range(-1.0..21.0), rng.random_range(-0.5..10.5)))
            .collect();
        let g = SpatialGrid::build(&pts, DVec3::ZERO, size, cell);
        for q in pts.iter().step_by(37) {
            let mut got = Vec::new();
            g.query(*q, r, &mut got);
            got.sort_unstable();
            prop_assert_eq!(got, brute_force(&pts, *q, r));
        }
    }
}

#[test]
fn plants_bend_around_rocks_not_into_them() {
    let mut w = tank_world();
    // A blade just upstream of a rock, in a strong current that would lay it across the rock.
    w.model_mut().rocks.push(Rock::Sphere { center: DVec3::new(10.6, 10.0, 0.5), radius: 0.45 });
    let first = w.add_plant(PlantConfig::at(DVec3::new(10.0, 10.0, 0.0), 1.2));
    w.model_mut().current = CurrentField::uniform(DVec3::new(0.5, 0.0, 0.0));
    let mut touched = false;
    for _ in 0..1200 {
        w.step();
        for st in &w.state().plants[first..] {
            for p in &st.x[1..] {
                let d = w.model().rocks[0].distance(*p).0;
                assert!(d >= 0.0, "a plant node is {:.4} m inside the rock", -d);
                touched |= d < 0.02;
            }
        }
    }
    assert!(touched, "the plant never reached the rock");
}

#[test]
fn a_height_field_seabed_holds_fish_above_its_slope() {
    use shoal::world::water::Seabed;
    // A floor rising from 0 m at x = 0 to 3 m at x = 20.
    let heights: Vec<Vec<f64>> = (0..3).map(|_| vec![0.0, 1.5, 3.0]).collect();
    let mut tank = Tank::sized(DVec3::new(20.0, 20.0, 10.0));
    tank.seabed = Seabed { heights };
    let (z, n) = tank.seabed_at(10.0, 7.0);
    assert!((z - 1.5).abs() < 1e-12 && n.x < 0.0 && (n.length() - 1.0).abs() < 1e-12);
    let mut w = World::with_tank(vec![species()], tank, 3).unwrap();
    let f = w.add_fish(0, DVec3::new(6.0, 10.0, 1.6), DVec3::X).unwrap();
    {
        w.command(f, Command::Swim { speed: 1.0 }).unwrap();
        w.command(f, Command::Pitch { amount: -1.0 }).unwrap();
    }
    for _ in 0..(30.0 / w.dt()) as usize {
        w.step();
        for p in &w.fish(f).unwrap().body().x {
            let (floor, _) = w.model().tank.seabed_at(p.x, p.y);
            assert!(p.z >= floor - 1e-9, "a node at {p} is under the sloping seabed ({floor:.3} m)");
        }
    }
}

#[test]
fn fishes_swimming_into_each_other_are_counted_once_as_they_meet() {
    let mut w = tank_world();
    // Two fishes on a collision course, head on, and a third far away.
    let a = w.add_fish(0, DVec3::new(8.0, 10.0, 5.0), DVec3::X).unwrap();
    let b = w.add_fish(0, DVec3::new(10.0, 10.0, 5.0), -DVec3::X).unwrap();
    let _c = w.add_fish(0, DVec3::new(3.0, 3.0, 3.0), DVec3::Y).unwrap();
    for id in [a, b] {
        w.command(id, Command::Swim { speed: 1.0 }).unwrap();
    }
    let mut events = 0;
    let mut touching_steps = 0;
    for _ in 0..(20.0 / w.dt()) as usize {
        w.step();
        events += w
            .events()
            .iter()
            .filter(|e| matches!(e, shoal::world::WorldEvent::FishInterpenetration { .. }))
            .count();
        let (fa, fb) = (w.fish(a).unwrap(), w.fish(b).unwrap());
        let close = fa.body().x.iter().any(|p| fb.body().x.iter().any(|q| p.distance(*q) < 0.1 * BL));
        touching_steps += usize::from(close);
    }
    assert!(touching_steps > 0, "the fishes never met");
    // Counted as they meet (head-on they bump a few times while pushing), not every step they
    // stay in contact.
    assert!(
        events >= 1 && 10 * events <= touching_steps,
        "{events} contact events over {touching_steps} steps in contact"
    );
    assert_eq!(w.health().fish_interpenetrations, events as u64);
}
