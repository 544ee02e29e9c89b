//! The minds (paper §4–§6; DESIGN §6, §7), measured in the real world, headless: the mind
//! and behavior stages drive the fishes only through their motor controllers and mouths.

mod common;

use common::{add_twelve, com, heading_of, named, scene_world, spawn_food};
use glam::DVec3;
use shoal::mind::{Intention, Target};
use shoal::world::food::FoodConfig;
use shoal::world::obstacles::Rock;
use shoal::world::water::Tank;
use shoal::world::{Command, Species, World, WorldEvent};

const BL: f64 = 0.3;

/// A world of one pacifist species (the built-in `default` mind), autonomous, no food.
fn world(seed: u64) -> World {
    let sp = Species::default_species().with_length(BL);
    let mut w = World::with_tank(vec![sp], Tank::sized(DVec3::new(20.0, 20.0, 10.0)), seed).unwrap();
    w.set_food(FoodConfig::fixed(0));
    w
}

/// Steps until a particle is eaten or `seconds` pass; the time of the meal.
fn until_eaten(w: &mut World, seconds: f64) -> Option<f64> {
    let end = w.time() + seconds;
    while w.time() < end {
        w.step();
        if w.events().iter().any(|e| matches!(e, WorldEvent::FoodEaten { .. })) {
            return Some(w.time());
        }
    }
    None
}

#[test]
fn a_hungry_fish_finds_and_eats_food_and_hunger_follows_the_formula() {
    for seed in 0..3u64 {
        let mut w = world(seed);
        // Heading away from the food by 0°, 52° and 103°.
        let a = seed as f64 * 0.9;
        w.add_fish(0, DVec3::new(10.0, 10.0, 5.0), DVec3::new(a.cos(), a.sin(), 0.0)).unwrap();
        spawn_food(&mut w, DVec3::new(12.0, 11.0, 5.3));
        assert_eq!(w.state().minds[0].hunger, 1.0, "an empty stomach");
        let t = until_eaten(&mut w, 40.0).unwrap_or_else(|| panic!("seed {seed}: not eaten in 40 s"));
        assert!(w.state().food.particles.iter().all(|p| !p.alive));
        // H falls by 1/α at the meal (α = 4)...
        let c = w.species()[0].mind.constants;
        let h0 = w.state().minds[0].hunger;
        assert!((h0 - (1.0 - 1.0 / c.alpha)).abs() < 1e-9, "seed {seed}: H after the meal {h0}");
        // ...and rises with time as H = 1 − nₑR(Δt)/α, R(x) = 1 − p₀x, x in 0.055 s steps.
        for _ in 0..20 * 60 {
            w.step();
        }
        let dt = w.time() - t;
        let want = 1.0 - (1.0 - c.p0 * dt / 0.055) / c.alpha;
        let h = w.state().minds[0].hunger;
        assert!((h - want).abs() < 1e-9, "seed {seed}: H {h} after {dt:.2} s, formula {want}");
        assert!(h > h0 + 0.05);
        eprintln!("seed {seed}: eaten at {t:.1} s; H {h0:.3} then {h:.3} after {dt:.1} s");
    }
}

/// A hungry fish at (7, 10, 5) and food at (13, 10, 5) with a rock of radius 1 m between.
fn rock_between(seed: u64) -> (World, DVec3) {
    let mut w = world(seed);
    let centre = DVec3::new(10.0, 10.0 + 0.15 * seed as f64 - 0.2, 5.0);
    w.model_mut().rocks.push(Rock::Sphere { center: centre, radius: 1.0 });
    w.add_fish(0, DVec3::new(7.0, 10.0, 5.0), DVec3::X).unwrap();
    spawn_food(&mut w, DVec3::new(13.0, 10.0, 5.0));
    (w, centre)
}

#[test]
fn a_fish_heading_at_a_rock_turns_away_never_touches_it_and_reaches_the_food() {
    for seed in 0..4u64 {
        let (mut w, centre) = rock_between(seed);
        let mut closest = f64::MAX;
        let mut avoided = false;
        let mut eaten = None;
        // Measured over seeds 0–11 in either precision of the implicit stage: eaten at 40–77 s,
        // but for seed 2 (the rock nearly dead ahead): 86.6 s in double precision, 102.1 s in
        // single. The limit is 120 s.
        for _ in 0..120 * 60 {
            w.step();
            for x in &w.state().bodies[0].x {
                closest = closest.min(x.distance(centre) - 1.0);
            }
            avoided |= w.state().minds[0].intention == Intention::Avoid;
            if w.events().iter().any(|e| matches!(e, WorldEvent::FoodEaten { .. })) {
                eaten = Some(w.time());
                break;
            }
        }
        eprintln!("seed {seed}: closest node {closest:.3} m from the rock, eaten at {eaten:?}");
        assert!(avoided, "seed {seed}: never avoided");
        // Never touched: every node stayed at least a sixth of a body length off the rock,
        // and contact resolution never had to push one out.
        assert!(closest > BL / 6.0, "seed {seed}: a node came within {closest:.3} m");
        assert_eq!(w.health().rock_contacts, 0, "seed {seed}");
        assert_eq!(w.health().obstacle_penetrations, 0, "seed {seed}");
        assert!(eaten.is_some(), "seed {seed}: the food behind the rock was not reached in 120 s");
    }
}

#[test]
fn an_eat_intention_interrupted_by_avoid_resumes_the_same_target() {
    for seed in 0..3u64 {
        let (mut w, _) = rock_between(seed);
        let first = Some(Target::Food { index: 0, generation: 0 });
        // Chase until the rock interrupts.
        let mut steps = 0;
        while w.state().minds[0].intention != Intention::Avoid {
            assert_eq!(w.state().minds[0].target.filter(|_| steps > 0), first.filter(|_| steps > 0));
            w.step();
            steps += 1;
            assert!(steps < 30 * 60, "seed {seed}: the rock never interrupted");
        }
        // A decoy much closer than the remembered food (by more than the persistence of one
        // body length): a fish without memory would take it.
        let snout = w.state().bodies[0].x[0];
        let decoy_at = snout + (snout - com(&w, 0)).normalize() * -2.0 * BL + DVec3::Z * 0.1;
        let decoy = spawn_food(&mut w, decoy_at);
        while w.state().minds[0].intention == Intention::Avoid {
            w.step();
        }
        assert_eq!(w.state().minds[0].intention, Intention::Eat, "seed {seed}");
        let target = w.state().minds[0].target;
        assert_eq!(target, first, "seed {seed}: resumed {target:?}, decoy {decoy:?}");
    }
}

#[test]
fn autonomous_fishes_step_identically_on_any_thread_count() {
    let build = || {
        let mut w = world(11);
        w.model_mut().rocks.push(Rock::Sphere { center: DVec3::new(10.0, 10.0, 5.0), radius: 1.0 });
        w.set_food(FoodConfig::count(10));
        for i in 0..12 {
            let a = i as f64 * 0.5;
            w.add_fish(
                0,
                DVec3::new(5.0 + i as f64, 6.0 + (i % 3) as f64 * 3.0, 5.0),
                DVec3::new(a.cos(), a.sin(), 0.0),
            )
            .unwrap();
        }
        w
    };
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        let mut w = build();
        for _ in 0..600 {
            pool.install(|| w.step());
        }
        w
    };
    let (a, b) = (run(1), run(2));
    let (sa, sb) = (a.state(), b.state());
    assert_eq!(sa.bodies, sb.bodies);
    assert_eq!(sa.motors, sb.motors);
    assert_eq!(sa.minds, sb.minds);
    let intentions: std::collections::BTreeSet<u8> = sa.minds.iter().map(|m| m.intention.code()).collect();
    assert!(intentions.iter().all(|&c| c > 0), "every fish has an intention: {intentions:?}");
    assert!(a.stage_times().mind > 0.0 && a.stage_times().behave > 0.0);
}

#[test]
fn a_commanded_fish_is_left_to_the_caller_and_the_others_to_their_minds() {
    let sp = Species::default_species().with_length(BL);
    let mut w = World::with_tank(vec![sp], Tank::default(), 0).unwrap();
    let f = w.add_fish(0, DVec3::new(10.0, 10.0, 5.0), DVec3::X).unwrap();
    let free = w.add_fish(0, DVec3::new(4.0, 4.0, 5.0), DVec3::Y).unwrap();
    w.command(f, Command::Swim { speed: 0.7 }).unwrap();
    for _ in 0..60 {
        w.step();
    }
    assert_eq!(w.fish(f).unwrap().motor().speed, 0.7, "the caller's command stands");
    assert_eq!(w.fish(f).unwrap().intention(), Intention::None, "its mind did not run");
    assert_ne!(w.fish(free).unwrap().intention(), Intention::None, "a hand-built world's fish has a mind");
    w.release(f).unwrap();
    w.step();
    assert_ne!(w.fish(f).unwrap().intention(), Intention::None, "released, its mind drives it again");
}

/// Polarization and mean nearest-neighbour distance in body lengths of the live fishes of
/// `w`: the recorder's own definition ([`shoal::record::school_sample`]).
fn school_metrics(w: &World) -> (f64, f64) {
    let s = shoal::record::world_school(w, None).expect("at least two fishes");
    (s.polarization, s.nn_bl)
}

/// Twelve schooling prey started 3 body lengths apart with scattered headings, over 60 s.
fn school_of_twelve(seed: u64) -> World {
    let tank = Tank::sized(DVec3::new(20.0, 20.0, 10.0));
    let mut w = World::with_tank(vec![named("prey", 0.2)], tank, seed).unwrap();
    add_twelve(&mut w, DVec3::new(9.0, 9.0, 5.0), seed);
    w
}

#[test]
fn schooling_prey_align_and_keep_about_a_body_length_apart() {
    for seed in 0..3u64 {
        let mut w = school_of_twelve(seed);
        let (p0, _) = school_metrics(&w);
        let (mut pol, mut nn, mut samples, mut schooling) = (0.0, 0.0, 0, 0usize);
        for k in 0..60 * 60 {
            w.step();
            if k >= 30 * 60 && k % 30 == 0 {
                let (p, d) = school_metrics(&w);
                pol += p;
                nn += d;
                samples += 1;
                schooling += w.state().minds.iter().filter(|m| m.intention == Intention::School).count();
            }
        }
        let (pol, nn) = (pol / samples as f64, nn / samples as f64);
        let share = schooling as f64 / (samples * 12) as f64;
        eprintln!("seed {seed}: polarization {p0:.2} at the start, {pol:.3} over 30–60 s; nearest neighbour {nn:.2} BL; schooling {share:.2} of the time");
        // The targets: polarization ≥ 0.8, neighbours 0.7–1.5 body lengths apart.
        assert!(pol >= 0.8, "seed {seed}: polarization {pol:.3}");
        assert!((0.7..=1.5).contains(&nn), "seed {seed}: nearest neighbour {nn:.2} BL");
        assert!(share > 0.9, "seed {seed}: schooling only {share:.2} of the time");
    }
}

/// Whether two fishes' bodies interpenetrate: some node of one within a tenth of a body
/// length of a node of the other (the bodies are about a fifth of a body length thick, so
/// nodes that close mean the surfaces cross).
fn touching(w: &World, i: usize, j: usize) -> bool {
    let (a, b) = (&w.state().bodies[i].x, &w.state().bodies[j].x);
    a.iter().any(|p| b.iter().any(|q| p.distance(*q) < 0.1 * BL))
}

/// What [`thirty_among_rocks`] measured of one seed.
struct Crowd {
    fish_seconds: f64,
    rock_contacts: u64,
    penetrations: u64,
    /// Node-steps near a wall, less those at the surface (where eating touches it).
    wall: u64,
    /// Fish-fish contact episodes per 60 fish-seconds.
    per60: f64,
    meals: u64,
}

/// Thirty fishes among five rocks for 300 s, from `seed`.
fn thirty_among_rocks(seed: u64) -> Crowd {
    let mut w = world(seed);
    for (k, c) in [(6.0, 6.0), (14.0, 6.0), (10.0, 10.0), (6.0, 14.0), (14.0, 14.0)].iter().enumerate() {
        w.model_mut().rocks.push(Rock::Sphere { center: DVec3::new(c.0, c.1, 3.0 + k as f64), radius: 1.2 });
    }
    // Plankton that floats (no settling), so that no meal lies on a rock or the seabed.
    let mut food = FoodConfig::count(20);
    food.sink_speed = 0.0;
    w.set_food(food);
    let n = 30;
    for i in 0..n {
        let a = i as f64 * 1.3;
        let p =
            DVec3::new(2.0 + (i % 6) as f64 * 3.2, 2.0 + (i / 6) as f64 * 3.5, 2.0 + (i % 4) as f64 * 1.8);
        w.add_fish(0, p, DVec3::new(a.cos(), a.sin(), 0.0)).unwrap();
    }
    let seconds = 300.0;
    let mut touching_now = std::collections::BTreeSet::new();
    let (mut episodes, mut meals, mut intentions) = (0u64, 0u64, [0u64; 8]);
    let (mut wall, mut surface) = (0u64, 0u64);
    let s = w.model().tank.size;
    let near_wall =
        |x: &DVec3| x.x.min(x.y).min(x.z).min(s.x - x.x).min(s.y - x.y).min(s.z - x.z) < 0.02 * BL;
    for _ in 0..(seconds * 60.0) as usize {
        w.step();
        meals += w.events().iter().filter(|e| matches!(e, WorldEvent::FoodEaten { .. })).count() as u64;
        for m in &w.state().minds {
            intentions[m.intention.code() as usize] += 1;
        }
        let coms: Vec<DVec3> = (0..n).map(|i| com(&w, i)).collect();
        for i in 0..n {
            if w.state().bodies[i].x.iter().any(|x| x.z > s.z - 0.02 * BL) {
                surface += 1;
            }
            wall += u64::from(w.state().bodies[i].x.iter().any(near_wall));
            for j in i + 1..n {
                let t = coms[i].distance(coms[j]) < 1.5 * BL && touching(&w, i, j);
                if t && touching_now.insert((i, j)) {
                    episodes += 1;
                } else if !t {
                    touching_now.remove(&(i, j));
                }
            }
        }
    }
    let fish_seconds = n as f64 * seconds;
    let per60 = episodes as f64 / fish_seconds * 60.0;
    eprintln!(
        "seed {seed}: {n} fishes, 5 rocks, {seconds} s: rock contacts {}, penetrations {}, wall touches {wall} ({surface} at the surface), \
         fish-fish contacts {episodes} ({per60:.3} per 60 fish-seconds), meals {meals}, intentions {intentions:?}",
        w.health().rock_contacts,
        w.health().obstacle_penetrations
    );
    Crowd {
        fish_seconds,
        rock_contacts: w.health().rock_contacts,
        penetrations: w.health().obstacle_penetrations,
        wall: wall - surface,
        per60,
        meals,
    }
}

/// Thirty fishes among five rocks, four seeds: never inside a rock; few contacts.
#[test]
fn thirty_fishes_among_five_rocks_stay_out_of_them_and_rarely_touch_each_other() {
    let crowds: Vec<Crowd> = (1..=4).map(thirty_among_rocks).collect();
    for (seed, c) in (1..).zip(&crowds) {
        assert_eq!(c.penetrations, 0, "seed {seed}");
        assert!((c.wall as f64) < 0.5 * c.fish_seconds, "seed {seed}: {} wall touches", c.wall);
        assert!(c.per60 < 1.0, "seed {seed}: {} fish-fish contacts per 60 fish-seconds", c.per60);
        assert!(c.meals > 20, "seed {seed}: they also fed: {}", c.meals);
    }
    // Node-steps that contact resolution had to push out of a rock: a few brief grazes in a
    // crowd. A single seed's count is heavy-tailed (a fish grazing one rock for a while
    // counts every step): seeds 1–7 measured 0–591 in 9,000 fish-seconds each, and a change
    // of rounding alone (2026-12-25) moved seed 5 from 278 to 591. So the bound is on the
    // mean of four seeds (measured 257; 205 before that change; 331 for seed 5 alone
    // thinking every step): 0.05 a fish-second, to catch a regression, not zero (see the
    // single-fish rock test for "never touches").
    let mean = crowds.iter().map(|c| c.rock_contacts as f64).sum::<f64>() / crowds.len() as f64;
    assert!(mean < 0.05 * crowds[0].fish_seconds, "{mean} rock contacts a seed on average");
}

#[test]
fn a_fish_that_likes_darkness_spends_more_than_the_chance_share_of_time_in_shade() {
    use shoal::scene::model::LightHabit;
    let mut shares = Vec::new();
    // The water under the rock, as a share of the water volume: the chance share.
    let chance = 16.0 * 3.15 / (100.0 * 4.0 - 16.0 * 0.5);
    for seed in 0..3u64 {
        let tank = Tank::sized(DVec3::new(10.0, 10.0, 4.0));
        let mut w = World::with_tank(vec![Species::default_species().with_length(BL)], tank, seed).unwrap();
        // A flat 4 × 4 m rock near the surface: the only dark water (light 0.3 × open water;
        // the open water is brighter than 0.73 everywhere in a 4 m tank).
        w.model_mut().rocks.push(Rock::Box {
            center: DVec3::new(5.0, 5.0, 3.4),
            half_extents: DVec3::new(2.0, 2.0, 0.25),
            yaw_deg: 0.0,
        });
        let mut m = w.species()[0].mind.clone();
        m.habits.likes_light = LightHabit::Dark;
        w.set_species_mind(0, m).unwrap();
        for i in 0..6 {
            let a = i as f64 * 1.1 + seed as f64;
            let p = DVec3::new(1.5 + i as f64 * 1.4, 1.5 + (i % 2) as f64 * 7.0, 1.5);
            let f = w.add_fish(0, p, DVec3::new(a.cos(), a.sin(), 0.0)).unwrap();
            w.mind_mut(f).unwrap().stomach = 1000.0; // sated for the whole run: only habits matter
        }
        let (mut shade, mut total) = (0u64, 0u64);
        let mut first = [f64::NAN; 6];
        for _ in 0..120 * 60 {
            w.step();
            for i in 0..6 {
                let c = com(&w, i);
                total += 1;
                let inside = (c.x - 5.0).abs() < 2.0 && (c.y - 5.0).abs() < 2.0 && c.z < 3.15;
                if inside && first[i].is_nan() {
                    first[i] = w.time();
                }
                shade += u64::from(inside);
                // (No intention yet only before the fish first thinks: `world.think_every`.)
                let first = w.state().steps <= u64::from(w.model().think_every);
                assert!(
                    matches!(
                        w.state().minds[i].intention,
                        Intention::Wander | Intention::Leave | Intention::Avoid
                    ) || (first && w.state().minds[i].intention == Intention::None)
                );
            }
        }
        let share = shade as f64 / total as f64;
        eprintln!("seed {seed}: {share:.3} of the time in shade, chance {chance:.3}; first in shade at {first:.0?} s");
        shares.push(share);
    }
    // The target: at least twice the chance share, in every run (measured 3.3–4.3
    // times, the fishes finding the shade by chance in 9–96 s and heading back whenever they
    // stray out of it; 4.0–4.6 times at two local/global iterations a step).
    for (seed, share) in shares.iter().enumerate() {
        assert!(*share >= 2.0 * chance, "seed {seed}: share in shade {share:.3} against chance {chance:.3}");
    }
}

#[test]
fn recordings_carry_each_fishs_intention_behavior_and_mental_state() {
    let scene = shoal::scene::default_scene();
    let mut w = shoal::scene::build_world(&scene);
    let header = shoal::record::capture::header(&scene, &w);
    assert_eq!(header.codes.intentions, shoal::mind::INTENTION_CODES.map(String::from).to_vec());
    assert_eq!(header.codes.behaviors, shoal::behavior::BEHAVIOR_CODES.map(String::from).to_vec());
    // A scene's world is autonomous from the start.
    assert!(w.autonomous());
    for _ in 0..30 {
        w.step();
    }
    let f = shoal::record::capture::frame(&w, &[]);
    assert!(!f.fishes.is_empty());
    for x in &f.fishes {
        let m = &w.state().minds[x.id as usize];
        assert_eq!(x.intention, m.intention.code());
        assert_eq!(x.behavior, m.behavior);
        assert!(x.intention > 0 && x.behavior > 0, "{x:?}");
        assert_eq!((x.hunger, x.libido, x.fear), (m.hunger as f32, m.libido as f32, m.fear as f32));
    }
}

#[test]
fn a_hungry_fish_takes_the_bait_like_food_and_is_hooked() {
    use shoal::world::hook::{Hook, HookAction};
    for seed in 0..3u64 {
        let mut w = world(seed);
        let script = vec![
            HookAction::Descend { depth: 5.0, speed: 0.5 },
            HookAction::Wait { seconds: 60.0 },
            HookAction::Rise { speed: 0.2 },
        ];
        w.set_hook(Hook::new(12.0, 10.0, script));
        let a = 0.8 * seed as f64;
        w.add_fish(0, DVec3::new(10.0, 10.0, 5.0), DVec3::new(a.cos(), a.sin(), 0.0)).unwrap();
        let mut hooked = None;
        let mut bait_target = false;
        for _ in 0..60 * 60 {
            w.step();
            bait_target |= w.state().minds[0].intention == Intention::Eat;
            if w.events().iter().any(|e| matches!(e, WorldEvent::Hooked { .. })) {
                hooked = Some(w.time());
                break;
            }
        }
        eprintln!("seed {seed}: hooked at {hooked:?}");
        assert!(bait_target, "seed {seed}: never went for the bait");
        assert!(hooked.is_some(), "seed {seed}: not hooked within 60 s");
    }
}

#[test]
#[ignore]
fn measure_stage_costs() {
    let sp = Species::default_species().with_length(BL);
    let mut w = World::with_tank(vec![sp], Tank::sized(DVec3::new(30.0, 30.0, 8.0)), 3).unwrap();
    w.set_food(FoodConfig::count(300));
    for i in 0..2000 {
        let a = i as f64 * 0.77;
        let p =
            DVec3::new(1.0 + (i % 40) as f64 * 0.7, 1.0 + (i / 40) as f64 * 0.55, 1.0 + (i % 7) as f64 * 0.9);
        w.add_fish(0, p, DVec3::new(a.cos(), a.sin(), 0.0)).unwrap();
    }
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
    for _ in 0..60 {
        pool.install(|| w.step());
    }
    w.reset_stage_times();
    let t = std::time::Instant::now();
    for _ in 0..300 {
        pool.install(|| w.step());
    }
    let fs = 2000.0 * 300.0;
    let s = w.stage_times();
    eprintln!(
        "µs/fish-step: total {:.2} env {:.2} perceive {:.2} mind {:.2} behave {:.2} motor {:.2} forces {:.2} integrate {:.2} resolve {:.2}",
        t.elapsed().as_secs_f64() / fs * 1e6,
        s.environment / fs * 1e6,
        s.perceive / fs * 1e6,
        s.mind / fs * 1e6,
        s.behave / fs * 1e6,
        s.motor / fs * 1e6,
        s.forces / fs * 1e6,
        s.integrate / fs * 1e6,
        s.resolve / fs * 1e6
    );
}

/// Clusters of the live fishes of `w`: single linkage, fishes whose centres are within
/// `link` metres in one cluster; each cluster's centres, largest first.
fn clusters(w: &World, link: f64) -> Vec<Vec<DVec3>> {
    let coms: Vec<DVec3> = w.state().live().map(|i| com(w, i)).collect();
    let mut label: Vec<usize> = (0..coms.len()).collect();
    fn root(l: &mut [usize], mut i: usize) -> usize {
        while l[i] != i {
            l[i] = l[l[i]];
            i = l[i];
        }
        i
    }
    for i in 0..coms.len() {
        for j in i + 1..coms.len() {
            if coms[i].distance(coms[j]) < link {
                let (a, b) = (root(&mut label, i), root(&mut label, j));
                label[a] = b;
            }
        }
    }
    let mut members = std::collections::BTreeMap::<usize, Vec<DVec3>>::new();
    for (i, &c) in coms.iter().enumerate() {
        members.entry(root(&mut label, i)).or_default().push(c);
    }
    let mut v: Vec<Vec<DVec3>> = members.into_values().collect();
    v.sort_by_key(|c| std::cmp::Reverse(c.len()));
    v
}

/// One draw of the generator of schools meeting a rock: the school's size, the body length
/// (log-uniform), the rock (a pillar: a capsule, or a box turned at random, a third of the
/// time) and how far ahead of the school it rises, all in body lengths.
#[derive(Debug, Clone, Copy)]
struct RockDraw {
    fishes: u64,
    length: f64,
    /// The pillar's radius (a box's half width), body lengths.
    radius_bl: f64,
    /// From the school's centre to the pillar's axis, body lengths.
    ahead_bl: f64,
    boxed: bool,
    yaw_deg: f64,
}

/// Draw `i` of master seed `master`: 8–64 fishes of 0.05–1.5 m, a pillar of radius 1–4 body
/// lengths rising 8–14 body lengths ahead.
fn rock_draw(master: u64, i: u64) -> RockDraw {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(master.wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ i);
    RockDraw {
        fishes: rng.random_range(8..=64),
        length: rng.random_range(0.05f64.ln()..1.5f64.ln()).exp(),
        radius_bl: rng.random_range(1.0..4.0),
        ahead_bl: rng.random_range(8.0..14.0),
        boxed: rng.random_bool(1.0 / 3.0),
        yaw_deg: rng.random_range(0.0..90.0),
    }
}

/// What a school did at a rock: the number of groups over time (each change), whether it
/// parted round the rock and came together again past it, and the rock penetrations.
struct RockTrial {
    groups: Vec<usize>,
    /// Two groups at once, one with its centroid on each side of the rock's line (the line
    /// through its centre along the school's course before it rose): parted round the rock.
    parted: bool,
    /// One group again after parting, its centroid past the rock's centre.
    rejoined: bool,
    /// One group at the end.
    one_at_end: bool,
    penetrations: u64,
}

/// Groups of a school: clusters by single linkage at 3 body lengths, of at least 3 fishes;
/// each group's centroid.
fn groups(w: &World, bl: f64) -> Vec<DVec3> {
    clusters(w, 3.0 * bl)
        .into_iter()
        .filter(|c| c.len() >= 3)
        .map(|c| c.iter().sum::<DVec3>() / c.len() as f64)
        .collect()
}

/// Runs draw `d` with world seed `seed`: the sated prey, on a grid 1.1 body lengths apart, form
/// a school for 20 s (up to 40 s more, until they are one group); then the pillar rises
/// `ahead_bl` ahead of the school's centre, across its path, and the groups are counted every
/// half second for 60 s.
fn rock_trial(d: &RockDraw, seed: u64) -> RockTrial {
    let bl = d.length;
    let size = 150.0 * bl;
    let tank = Tank::sized(DVec3::new(size, size, 40.0 * bl));
    let mut w = World::with_tank(vec![named("prey", bl)], tank, seed).unwrap();
    let side = (d.fishes as f64).sqrt().ceil() as u64;
    for i in 0..d.fishes {
        let p = DVec3::new(
            0.43 * size + (i % side) as f64 * 1.1 * bl,
            0.43 * size + (i / side) as f64 * 1.1 * bl,
            20.0 * bl + 0.2 * bl * (i % 3) as f64,
        );
        let f = w.add_fish(0, p, DVec3::X).unwrap();
        w.mind_mut(f).unwrap().stomach = 10.0;
    }
    for k in 0..60 * 60 {
        w.step();
        if k >= 20 * 60 && k % 30 == 0 && groups(&w, bl).len() == 1 {
            break;
        }
    }
    let slots = w.state().fish.len();
    let centre: DVec3 = (0..slots).map(|i| com(&w, i)).sum::<DVec3>() / slots as f64;
    let heading: DVec3 = (0..slots).map(|i| heading_of(&w, i)).sum::<DVec3>();
    let heading = DVec3::new(heading.x, heading.y, 0.0).normalize();
    let at = centre + heading * d.ahead_bl * bl;
    let r = d.radius_bl * bl;
    let rock = if d.boxed {
        Rock::Box {
            center: DVec3::new(at.x, at.y, 20.0 * bl),
            half_extents: DVec3::new(r, r, 20.0 * bl),
            yaw_deg: d.yaw_deg,
        }
    } else {
        Rock::Capsule { a: DVec3::new(at.x, at.y, 0.0), b: DVec3::new(at.x, at.y, 40.0 * bl), radius: r }
    };
    w.model_mut().rocks.push(rock);
    let lat = DVec3::Z.cross(heading);
    let (mut seq, mut parted, mut rejoined, mut n) = (Vec::new(), false, false, 0);
    for k in 0..60 * 60 {
        w.step();
        if k % 30 == 0 {
            let g = groups(&w, bl);
            n = g.len();
            if seq.last() != Some(&n) {
                seq.push(n);
            }
            let sides = |s: f64| g.iter().any(|c| (*c - at).dot(lat) * s > 0.0);
            parted |= n >= 2 && sides(1.0) && sides(-1.0);
            rejoined |= parted && n == 1 && (g[0] - at).dot(heading) > 0.0;
        }
    }
    RockTrial {
        groups: seq,
        parted,
        rejoined,
        one_at_end: n == 1,
        penetrations: w.health().obstacle_penetrations,
    }
}

/// Draws `0..count` of master seed `master`: how many schools parted round the rock and
/// rejoined past it; asserts no rock was entered.
fn rock_study(master: u64, count: u64) -> usize {
    let (mut passed, mut parted, mut at_end) = (0, 0, 0);
    for i in 0..count {
        let d = rock_draw(master, i);
        let t = rock_trial(&d, master ^ i);
        let ok = t.groups.first() == Some(&1) && t.parted && t.rejoined;
        passed += usize::from(ok);
        parted += usize::from(t.parted);
        at_end += usize::from(t.one_at_end);
        eprintln!(
            "draw {i}: {} fishes of {:.2} m, {} of radius {:.1} BL {:.1} BL ahead: groups {:?}{}{}",
            d.fishes,
            d.length,
            if d.boxed { "box" } else { "pillar" },
            d.radius_bl,
            d.ahead_bl,
            t.groups,
            if t.parted { ", parted" } else { "" },
            if ok { ", rejoined" } else { " (failed)" }
        );
        assert_eq!(t.penetrations, 0, "draw {i}: {d:?}");
    }
    eprintln!(
        "master seed {master}: {passed} of {count} schools parted round the rock and rejoined past it \
         ({parted} parted; {at_end} one group at the end)"
    );
    passed
}

/// §6.2: "When a large school encounters an obstacle, the autonomous obstacle avoidance
/// behavior of individual fishes may cause the school to split into two groups and rejoin
/// once the obstacle is cleared", on schools, fishes and rocks of the generator's draws
/// ([`rock_draw`]).
#[test]
fn a_school_meeting_a_rock_splits_around_it_and_rejoins() {
    // Measured on 80 draws (master seeds 1 and 2, `measure_schools_meeting_rocks`): 67 of 80
    // (83.8 %) parted round the rock and rejoined past it, and 10 of these 12. The bound is the
    // issue's 80 % of 12, rounded down: about one standard deviation of a binomial at the
    // measured rate (1.3 of 12) below its mean of 10 (docs/minds.md).
    let passed = rock_study(1, 12);
    assert!(passed >= 9, "only {passed} of 12 schools parted round the rock and rejoined past it");
}

/// The schools meeting rocks over more draws (a measurement): `SHOAL_MEASURE_DRAWS` draws (40)
/// of master seed `SHOAL_MEASURE_MASTER` (1).
#[test]
#[ignore]
fn measure_schools_meeting_rocks() {
    let var = |k: &str, d: u64| std::env::var(k).ok().and_then(|v| v.parse().ok()).unwrap_or(d);
    rock_study(var("SHOAL_MEASURE_MASTER", 1), var("SHOAL_MEASURE_DRAWS", 40));
}

/// Go Fish! (Plate 1): in the shipped scene, a fish takes the bait of the descending hook
/// like food, is hooked, and is dragged up to the surface as the line rises.
#[test]
fn go_fish_a_fish_bites_the_bait_and_is_dragged_to_the_surface() {
    use shoal::body::topology::{SNOUT, TAIL_BOTTOM, TAIL_TOP};
    for seed in [8u64, 9, 10] {
        let mut w = scene_world("go-fish.toml", seed);
        let mut hooked_at = None;
        let mut worst_gap: f64 = 0.0;
        // The tail tip's sideways offset in the fish's own frame while it is on the line.
        let mut tail = Vec::new();
        while w.time() < 150.0 && !w.state().hook.as_ref().unwrap().finished(w.model().hook().unwrap()) {
            w.step();
            if hooked_at.is_none() && w.events().iter().any(|e| matches!(e, WorldEvent::Hooked { .. })) {
                hooked_at = Some(w.time());
            }
            let h = w.state().hook.as_ref().unwrap();
            if let Some(id) = h.hooked {
                let f = w.fish(id).unwrap();
                worst_gap = worst_gap.max(f.nodes()[SNOUT].distance(h.pos));
                let fr = f.frame();
                let tip = (f.nodes()[TAIL_TOP] + f.nodes()[TAIL_BOTTOM]) * 0.5;
                tail.push((tip - fr.com).dot(fr.left) / f.length());
            }
        }
        let h = w.state().hook.as_ref().unwrap();
        let id =
            h.hooked.unwrap_or_else(|| panic!("seed {seed}: no fish took the bait in {:.0} s", w.time()));
        let f = w.fish(id).unwrap();
        let bl = f.length();
        let below = w.model().tank.depth() - com(&w, id.index as usize).z;
        eprintln!(
            "seed {seed}: hooked at {:.1} s; line up at {:.1} s; the catch {below:.2} m below the surface, mouth at most {worst_gap:.3} m from the hook",
            hooked_at.unwrap(),
            w.time()
        );
        assert!(
            h.finished(w.model().hook().unwrap()),
            "seed {seed}: the line has not risen by {:.0} s",
            w.time()
        );
        assert!(below < 1.5 * bl, "seed {seed}: the catch is {below:.2} m below the surface");
        assert!(worst_gap < 0.5 * bl, "seed {seed}: the mouth strayed {worst_gap:.3} m from the hook");
        // It fights the line: the tail keeps beating while it is reeled in (its muscles, not
        // the line, swing it: a towed body would trail straight).
        let seconds = tail.len() as f64 * w.dt();
        let mean = tail.iter().sum::<f64>() / tail.len() as f64;
        let crossings = tail.windows(2).filter(|p| (p[0] - mean) * (p[1] - mean) < 0.0).count();
        let swing =
            tail.iter().fold(f64::MIN, |a, &b| a.max(b)) - tail.iter().fold(f64::MAX, |a, &b| a.min(b));
        let beats_hz = crossings as f64 / 2.0 / seconds;
        eprintln!("seed {seed}: on the line {seconds:.1} s, tail beating at {beats_hz:.2} Hz, swinging {swing:.3} BL");
        // Measured on seeds 8–10: 1.03–1.23 Hz, swinging 0.97–1.06 BL side to side (0.51–0.94
        // Hz and 0.92–0.93 BL at two local/global iterations a step); the thresholds are half
        // the lowest.
        assert!(
            beats_hz > 0.5 && swing > 0.48,
            "seed {seed}: the tail beat at {beats_hz:.2} Hz, swing {swing:.3} BL"
        );
    }
}

/// `world.think_every = k`: a fish perceives, thinks and chooses only on every k-th step,
/// the fishes staggered (slot i on the steps s with (s + i) mod k = 0), and the school still
/// forms when its fishes think four times as seldom (15 times a second).
#[test]
fn fishes_think_every_kth_step_staggered_and_a_school_still_forms_at_a_quarter_rate() {
    let mut w = scene_world("school.toml", 1);
    w.model_mut().think_every = 3;
    let n = w.state().fish.len();
    let perceived =
        |w: &World| -> Vec<bool> { w.state().senses.iter().map(|s| !s.percepts.is_empty()).collect() };
    w.step();
    let want: Vec<bool> = (0..n).map(|i| i % 3 == 0).collect();
    assert_eq!(perceived(&w), want, "after step 0 only the slots 0, 3, 6, … have perceived");
    w.step();
    let want: Vec<bool> = (0..n).map(|i| i % 3 == 2).collect();
    assert_eq!(perceived(&w), want, "at step 1 only the slots 2, 5, 8, … perceive");

    // Polarization (length of the mean unit heading) over the second half of a minute.
    let mut means = Vec::new();
    for seed in 1..=3 {
        let mut w = scene_world("school.toml", seed);
        w.model_mut().think_every = 4;
        let (mut sum, mut samples) = (0.0, 0);
        for k in 0..3600 {
            w.step();
            if k >= 1800 && k % 30 == 0 {
                let live: Vec<usize> =
                    (0..w.state().fish.len()).filter(|&i| w.state().fish[i].alive).collect();
                let h: DVec3 = live.iter().map(|&i| heading_of(&w, i)).sum();
                sum += h.length() / live.len() as f64;
                samples += 1;
            }
        }
        means.push(sum / samples as f64);
    }
    let mean = means.iter().sum::<f64>() / means.len() as f64;
    eprintln!("think_every 4: school polarization over the second minute-half, seeds 1–3: {means:.3?}, mean {mean:.3}");
    // Thinking every step the same seeds give 0.70–0.84 over the whole minute; 16 fishes
    // heading at random give about 0.25.
    assert!(mean > 0.65, "the school did not form at a quarter of the thinking rate: {means:.3?}");
}

/// Attention (`world.attend`, docs/minds.md): in a crowd of 90 prey with a predator close by,
/// each prey keeps exactly the 24 nearest of the prey it sees (the same ones as the nearest
/// of what an unlimited eye holds at that step) and every predator it sees; with no limit it
/// sees far more than 24. The soak's memory depends on this bound.
#[test]
fn a_fish_attends_to_its_nearest_schoolmates_and_every_predator() {
    let text = |attend: u32| {
        format!(
            "name = \"crowd\"\nseed = 3\n[world]\nsize = [12.0, 8.0, 5.0]\nattend = {attend}\nthink_every = 1\n\
             [[population]]\nspecies = \"prey\"\ncount = 90\nregion = {{ min = [3.0, 2.5, 1.5], max = [6.0, 5.5, 3.5] }}\n\
             [[population]]\nspecies = \"predator\"\ncount = 1\nregion = {{ min = [7.0, 3.9, 2.4], max = [7.2, 4.1, 2.6] }}\n"
        )
    };
    let world = |attend| {
        let s = shoal::scene::parse(&text(attend), "crowd.toml").unwrap();
        let mut w = shoal::scene::build_world(&s);
        w.step();
        w
    };
    let (limited, unlimited) = (world(24), world(100_000));
    let predator = limited.species().iter().position(|s| s.name == "predator").unwrap();
    let (mut crowded, mut with_predator) = (0, 0);
    for (i, fish) in limited.state().fish.iter().enumerate() {
        if fish.species == predator {
            continue;
        }
        let fishes = |w: &World| -> Vec<(f32, u32, usize)> {
            w.state()
                .senses
                .get(i)
                .percepts
                .iter()
                .filter(|p| p.kind == shoal::senses::PerceptKind::Fish)
                .map(|p| (p.distance, p.index, p.species as usize))
                .collect()
        };
        let (kept, all) = (fishes(&limited), fishes(&unlimited));
        let prey =
            |v: &[(f32, u32, usize)]| v.iter().filter(|p| p.2 != predator).copied().collect::<Vec<_>>();
        let mut nearest = prey(&all);
        nearest.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        nearest.truncate(24);
        let mut kept_prey = prey(&kept);
        kept_prey.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        assert_eq!(kept_prey, nearest, "prey {i} keeps the 24 nearest prey it sees");
        let predators = |v: &[(f32, u32, usize)]| v.iter().filter(|p| p.2 == predator).count();
        assert_eq!(predators(&kept), predators(&all), "prey {i} keeps every predator it sees");
        crowded += usize::from(prey(&all).len() > 40);
        with_predator += usize::from(predators(&all) > 0);
    }
    // The crowd is one: most prey see far more than the limit, and many see the predator.
    assert!(crowded > 45, "{crowded} of 90 prey see more than 40 others");
    assert!(with_predator > 10, "{with_predator} of 90 prey see the predator");
}
