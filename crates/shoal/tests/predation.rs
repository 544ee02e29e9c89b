//! Predation, escape and scatter (paper §6.1, §6.2), measured in the real world, headless:
//! the minds drive the fishes only through their motor controllers and mouths, and an open
//! predator mouth's suction is the only thing that draws a prey in.

mod common;

use common::{add_twelve, com, edit_state, heading_of, id, named, place, scene_world};
use glam::DVec3;
use shoal::body::topology::Side;
use shoal::mind::Intention;
use shoal::world::water::Tank;
use shoal::world::{Command, World, WorldEvent};

/// The shipped predator scene (one predator, six schooling prey, five rocks in an 8 × 6 × 4 m
/// tank) with another seed.
fn predator_scene(seed: u64) -> World {
    scene_world("predator.toml", seed)
}

fn predator_of(w: &World) -> usize {
    (0..w.state().fish.len())
        .find(|&i| w.species()[w.state().fish[i].species].name == "predator")
        .expect("a predator")
}

/// What became of a prey by an open predator mouth in [`suck_in`].
#[derive(Debug)]
struct SuckIn {
    /// When the prey was swallowed, within 3 s.
    swallowed: Option<f64>,
    /// How far the predator's snout moved towards the prey's starting place meanwhile,
    /// metres (the suction's reaction draws it there).
    drawn: f64,
}

/// A still predator (0.5 m, gape 6 cm) with its mouth held open, its suction scaled by
/// `suction`, and a prey (0.2 m) broadside, its centre `gap` metres in front of the mouth
/// (negative: behind the predator's tail), still or swimming away at full speed (`swims`);
/// both minds off.
fn suck_in(gap: f64, suction: f64, swims: bool) -> SuckIn {
    let tank = Tank::sized(DVec3::new(20.0, 20.0, 10.0));
    let mut predator = named("predator", 0.5);
    predator.traits.suction_scale = suction;
    let mut w = World::with_tank(vec![named("prey", 0.2), predator], tank, 0).unwrap();
    w.add_fish(1, DVec3::new(10.0, 10.0, 5.0), DVec3::X).unwrap();
    w.add_fish(0, DVec3::new(5.0, 5.0, 5.0), DVec3::Y).unwrap();
    let mouth = w.state().bodies[0].x[0];
    let (at, heading) = if gap >= 0.0 {
        (mouth + DVec3::X * gap, if swims { DVec3::X } else { DVec3::Y })
    } else {
        (com(&w, 0) - DVec3::X * (0.3 - gap), DVec3::Y)
    };
    place(&mut w, 1, at, heading);
    edit_state(&mut w, |_, s| {
        for m in s.minds.iter_mut() {
            m.enabled = false;
        }
        s.fish[0].mouth_open = true;
        if swims {
            s.motors[1].speed = 1.0;
        }
    });
    let drawn = |w: &World| (w.state().bodies[0].x[0] - mouth).dot((at - mouth).normalize_or_zero());
    for _ in 0..3 * 60 {
        w.step();
        if w.events().iter().any(|e| matches!(e, WorldEvent::PreyEaten { .. })) {
            assert!(!w.state().fish[1].alive, "the swallowed prey is removed");
            return SuckIn { swallowed: Some(w.time()), drawn: drawn(&w) };
        }
    }
    SuckIn { swallowed: None, drawn: drawn(&w) }
}

#[test]
fn an_open_predator_mouth_sucks_in_a_prey_within_two_gapes_and_is_drawn_towards_it() {
    // The built-in predator (0.5 m) has a 6 cm gape: its suction reaches 12 cm and a prey
    // node within 6 cm is swallowed. A still prey broadside 9 or 10 cm from the mouth (its
    // nearest nodes about 2 cm nearer, beyond the 6 cm) is drawn in (measured: in 1.1 and
    // 1.8 s; from 11 cm in 2.7 s, from 12 cm not in 3 s); the predator's head is drawn to it.
    for gap in [0.09, 0.1] {
        let r = suck_in(gap, 1.0, false);
        eprintln!("prey {gap} m in front of the mouth: {r:?}");
        assert!(r.swallowed.is_some_and(|t| t < 2.5), "{gap} m: {r:?}");
        assert!(r.drawn > 1e-4, "the predator is drawn towards the prey: {r:?}");
    }
    // Out of reach, or behind: never.
    for gap in [0.2, 0.3, -0.1] {
        let r = suck_in(gap, 1.0, false);
        assert_eq!(r.swallowed, None, "{gap} m: {r:?}");
    }
    // Without suction the mouth takes only what it reaches: the prey at 9 cm stays, and the
    // predator is not drawn (the still water barely stirs it).
    let r = suck_in(0.09, 0.0, false);
    assert_eq!(r.swallowed, None, "{r:?}");
    assert!(r.drawn.abs() < 1e-3, "{r:?}");
}

#[test]
fn a_prey_swimming_away_outswims_the_suction_from_its_reach() {
    // The flow falls to 5 % of its 1.5 m/s one gape out; a prey of 0.2 m swimming away
    // from rest, its centre 20 cm from the mouth and its tail within the suction's
    // reach (about 10 cm from the mouth), leaves it. The earlier law (1.5 m/s falling linearly to 0
    // over a predator length) drew water past that tail at 1.2 m/s, six times the prey's top
    // speed.
    let r = suck_in(0.2, 1.0, true);
    eprintln!("a prey swimming away from 0.2 m: {r:?}");
    assert_eq!(r.swallowed, None, "{r:?}");
}

#[test]
fn a_predator_among_six_prey_and_rocks_eats_three_in_180_s_and_rests_while_satiated() {
    // The truth issue's criterion for this scene: at least 3 prey in 180 s in at least 7 of 8
    // seeds (a schooling prey is harder to catch: C_k's β₁, §6.1), here over seeds 1–32 (28
    // of 32): each run is chaotic, and at a rate of 7 in 8 two or more of eight seeds fall
    // short in about a quarter of samples. (Over seeds 1–16, 14 of 16 until the bodies'
    // implicit stage went to single precision: its rounding leaves the predator fed in 60 of
    // seeds 1–64 against 61 in double, but 13 of seeds 1–16 against 16; `docs/physics.md`.)
    let mut fed = 0;
    for seed in 1..=32u64 {
        let mut w = predator_scene(seed);
        let p = predator_of(&w);
        let pid = id(&w, p);
        let r = w.species()[w.state().fish[p].species].mind.constants.r;
        let mut eaten = Vec::new();
        let (mut satiated, mut satiated_since, mut rests) = (false, 0.0, Vec::new());
        // Steps since the last meal: the predator chooses afresh only when it next thinks,
        // within `world.think_every` steps of it.
        let think_every = u64::from(w.model().think_every);
        let mut since_meal = u64::MAX;
        for _ in 0..180 * 60 {
            w.step();
            since_meal = since_meal.saturating_add(1);
            if w.events().iter().any(|e| matches!(e, WorldEvent::PreyEaten { .. })) {
                since_meal = 0;
            }
            let meal = since_meal < think_every;
            for e in w.events() {
                if let WorldEvent::PreyEaten { predator, prey } = *e {
                    assert_eq!(predator, pid, "seed {seed}: only the predator eats");
                    assert!(!w.state().fish[prey.index as usize].alive, "seed {seed}: the prey is removed");
                    assert!(!satiated, "seed {seed}: a prey eaten at {:.1} s while satiated", w.time());
                    eaten.push(w.time());
                }
            }
            let m = &w.state().minds[p];
            if m.hunger < r {
                if !satiated {
                    satiated_since = w.time();
                }
                satiated = true;
                // Satiated: the predator no longer hunts (the steps from the meal until it
                // next thinks keep the intention chosen before the meal).
                if !meal {
                    assert!(
                        matches!(m.intention, Intention::Wander | Intention::Avoid),
                        "seed {seed}: {:?} at {:.1} s with H = {:.2}",
                        m.intention,
                        w.time(),
                        m.hunger
                    );
                    assert!(!w.state().fish[p].mouth_open, "seed {seed}");
                }
            } else if satiated {
                satiated = false;
                rests.push(w.time() - satiated_since);
            }
        }
        let alive = w.state().fish.iter().filter(|f| f.alive).count();
        assert_eq!(alive, 7 - eaten.len(), "seed {seed}");
        let times: Vec<String> = eaten.iter().map(|t| format!("{t:.1}")).collect();
        let rests: Vec<String> = rests.iter().map(|t| format!("{t:.1}")).collect();
        eprintln!(
            "seed {seed}: prey eaten at {} s; satiated (H < r) for {} s",
            times.join(", "),
            rests.join(", ")
        );
        fed += usize::from(eaten.len() >= 3);
        // Two prey (1.5 each of the appetite α = 3) within 20 s satiate it (H < r); three spread
        // over minutes need not, as they are digested in between.
        let quick = eaten.windows(2).any(|w| w[1] - w[0] < 20.0);
        assert!(!quick || !rests.is_empty() || satiated, "seed {seed}: two prey within 20 s, never satiated");
    }
    assert!(fed >= 28, "only {fed} of 32 seeds ate 3 prey in 180 s");
}

#[test]
fn predation_steps_identically_on_any_thread_count() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        let mut w = predator_scene(2);
        let mut eaten = 0;
        // The first prey is eaten at 32.5 s with the single-precision stage (within 22 s with
        // the double-precision stage before it).
        for _ in 0..40 * 60 {
            pool.install(|| w.step());
            eaten += w.events().iter().filter(|e| matches!(e, WorldEvent::PreyEaten { .. })).count();
        }
        (w, eaten)
    };
    let ((a, ea), (b, eb)) = (run(1), run(2));
    assert!(ea >= 1, "a prey is eaten in the run");
    assert_eq!(ea, eb);
    let (sa, sb) = (a.state(), b.state());
    for (x, y) in sa.fish.iter().zip(&sb.fish) {
        assert_eq!(x.alive, y.alive);
    }
    for (x, y) in sa.bodies.iter().zip(&sb.bodies) {
        assert_eq!(x, y);
    }
    assert_eq!(sa.minds, sb.minds);
}

/// One escape trial: a prey cruising (wandering) for 6 s, then a predator (held still, its
/// mind off) placed 1.2 m away at `bearing_deg` from the prey's heading (0 dead ahead,
/// positive to the left). None if the prey does not see it (the blind cone behind); else the
/// distances between their centres when it does and 5 s later.
fn escape_trial(seed: u64, bearing_deg: f64) -> Option<(f64, f64)> {
    let tank = Tank::sized(DVec3::new(20.0, 20.0, 10.0));
    let mut w = World::with_tank(vec![named("prey", 0.2), named("predator", 0.5)], tank, seed).unwrap();
    let a = seed as f64 * 0.63;
    let prey = w.add_fish(0, DVec3::new(10.0, 10.0, 5.0), DVec3::new(a.cos(), a.sin(), 0.0)).unwrap();
    let predator = w.add_fish(1, DVec3::new(2.0, 2.0, 5.0), DVec3::X).unwrap();
    w.mind_mut(predator).unwrap().enabled = false;
    w.mind_mut(prey).unwrap().stomach = 10.0;
    for _ in 0..6 * 60 {
        w.step();
    }
    let h = heading_of(&w, 0);
    let h = DVec3::new(h.x, h.y, 0.0).normalize();
    let b = bearing_deg.to_radians();
    let dir = h * b.cos() + DVec3::Z.cross(h) * b.sin();
    let at = com(&w, 0) + dir * 1.2;
    place(&mut w, 1, at, -dir);
    w.step();
    w.step();
    let m = &w.state().minds[0];
    if m.fear == 0.0 {
        return None;
    }
    assert_eq!(m.intention, Intention::Escape, "seed {seed}, bearing {bearing_deg}");
    // F ≥ f₁ = 0.5: escape, not school (less than 1/1.2 when only the far end of the predator's
    // body is in view).
    assert!(m.fear >= 0.5, "F = {}", m.fear);
    let d0 = com(&w, 0).distance(com(&w, 1));
    for _ in 0..5 * 60 {
        w.step();
    }
    Some((d0, com(&w, 0).distance(com(&w, 1))))
}

#[test]
fn prey_that_sees_a_predator_at_any_bearing_gains_distance_from_it_in_5_s() {
    // Twelve bearings, 30° apart, ten seeds each; the bearings within 30° of dead astern fall
    // in the prey's blind cone.
    let (mut gained, mut seen) = (0, 0);
    for k in 0..12 {
        let bearing = k as f64 * 30.0;
        let off_bow = bearing.min(360.0 - bearing);
        let mut line = format!("bearing {bearing:>3.0}°:");
        let mut won = 0;
        for seed in 0..10 {
            match escape_trial(seed, bearing) {
                None => line += " unseen",
                Some((d0, d1)) => {
                    seen += 1;
                    won += usize::from(d1 > d0);
                    line += &format!(" {d0:.2}→{d1:.2}");
                    if off_bow >= 90.0 {
                        assert!(d1 > d0 + 0.05, "bearing {bearing}, seed {seed}: {d0:.2} → {d1:.2} m");
                    }
                }
            }
        }
        gained += won;
        eprintln!("{line} m: gained in {won}");
    }
    let rate = gained as f64 / seen as f64;
    eprintln!("distance gained in 5 s in {gained} of {seen} trials that saw the predator ({rate:.2})");
    assert!(seen >= 90, "{seen} trials saw the predator");
    assert!(rate >= 0.8, "{rate:.2}");
}

/// Polarization of the live fishes of species 0: the recorder's own definition
/// ([`shoal::record::school_sample`]).
fn polarization(w: &World) -> f64 {
    shoal::record::world_school(w, Some(0)).map_or(0.0, |s| s.polarization)
}

/// Centre of the live fishes of species 0.
fn school_centre(w: &World) -> DVec3 {
    let st = w.state();
    let live: Vec<usize> = st.live().filter(|&i| st.fish[i].species == 0).collect();
    live.iter().map(|&i| com(w, i)).sum::<DVec3>() / live.len() as f64
}

/// Twelve schooling prey school for 40 s; then a hungry predator appears 5 m to the side of
/// the school, heading for it. Polarization over the 10 s before it appears, and while it is
/// within 2 m of the school's centre (sampled every half second over the next 30 s), with
/// the number of such samples.
fn scatter_run(seed: u64) -> (f64, f64, usize) {
    let tank = Tank::sized(DVec3::new(30.0, 30.0, 10.0));
    let mut w = World::with_tank(vec![named("prey", 0.2), named("predator", 0.5)], tank, seed).unwrap();
    add_twelve(&mut w, DVec3::new(14.0, 14.0, 5.0), seed);
    let (mut before, mut n_before) = (0.0, 0);
    for k in 0..40 * 60 {
        w.step();
        if k >= 30 * 60 && k % 30 == 0 {
            before += polarization(&w);
            n_before += 1;
        }
    }
    let c = school_centre(&w);
    let h: DVec3 = (0..12).map(|i| heading_of(&w, i)).sum::<DVec3>();
    let h = DVec3::new(h.x, h.y, 0.0).normalize_or_zero();
    let h = if h == DVec3::ZERO { DVec3::X } else { h };
    let at = (c + DVec3::Z.cross(h) * 5.0).clamp(DVec3::splat(1.0), w.model().tank.size - DVec3::splat(1.0));
    let predator = w.add_fish(1, at, (c - at).normalize()).unwrap();
    let p = predator.index as usize;
    let (mut during, mut n_during) = (0.0, 0);
    for k in 0..30 * 60 {
        w.step();
        if k % 30 == 0 && com(&w, p).distance(school_centre(&w)) < 2.0 {
            during += polarization(&w);
            n_during += 1;
        }
    }
    let (before, during) = (before / n_before as f64, during / n_during.max(1) as f64);
    eprintln!(
        "seed {seed}: polarization {before:.2} schooling, {during:.2} with the predator within 2 m \
         ({n_during} samples)"
    );
    (before, during, n_during)
}

#[test]
fn a_school_scatters_as_a_predator_closes_in() {
    // Measured on seeds 0–15 (`measure_scatter_over_seeds`, with the C-start's steering map):
    // polarization 0.90–0.97 schooling, falling by 0.18–0.55 (mean 0.37) with the predator
    // within 2 m (0.14–0.55, mean 0.36, before the map; 0.13–0.56, mean 0.35, at two
    // iterations); on seeds 0–3 by 0.18, 0.38, 0.19 and 0.32. The mean of four seeds is held
    // to 0.2 (about two standard errors below the mean of sixteen), each seed to 0.1.
    let mut drops = Vec::new();
    for seed in 0..4 {
        let (before, during, n) = scatter_run(seed);
        assert!(before > 0.8, "seed {seed}: the school was not formed ({before:.2})");
        assert!(n >= 10, "seed {seed}: the predator was within 2 m only {n} times");
        assert!(during < before - 0.1, "seed {seed}: polarization {before:.2} → {during:.2}");
        drops.push(before - during);
    }
    let mean = drops.iter().sum::<f64>() / drops.len() as f64;
    assert!(mean > 0.2, "polarization fell by {mean:.2} on average ({drops:.2?})");
}

/// The scatter over more seeds (a measurement): seeds 0–15, or 0–(N−1) with
/// SHOAL_MEASURE_SEEDS=N.
#[test]
#[ignore]
fn measure_scatter_over_seeds() {
    let seeds = std::env::var("SHOAL_MEASURE_SEEDS").ok().and_then(|v| v.parse().ok()).unwrap_or(16u64);
    let mut drops = Vec::new();
    for seed in 0..seeds {
        let (before, during, _) = scatter_run(seed);
        drops.push(before - during);
    }
    let mean = drops.iter().sum::<f64>() / drops.len() as f64;
    let (lo, hi) = drops.iter().fold((f64::MAX, f64::MIN), |(a, b), &d| (a.min(d), b.max(d)));
    eprintln!("polarization fell by {lo:.2}–{hi:.2}, mean {mean:.2}, over {seeds} seeds");
}

/// The predator scene over more seeds: the times prey are eaten (a measurement).
#[test]
#[ignore]
fn measure_predation_over_seeds() {
    let mut third = Vec::new();
    // Seeds 1–8, or 1–N with SHOAL_MEASURE_SEEDS=N.
    let seeds = std::env::var("SHOAL_MEASURE_SEEDS").ok().and_then(|v| v.parse().ok()).unwrap_or(8u64);
    // The bodies' implicit stage in double precision with SHOAL_MEASURE_PRECISION=double.
    let double = std::env::var("SHOAL_MEASURE_PRECISION").is_ok_and(|v| v == "double");
    for seed in 1..=seeds {
        let mut w = predator_scene(seed);
        w.model_mut().set_single_precision(!double);
        let mut eaten = Vec::new();
        for _ in 0..180 * 60 {
            w.step();
            eaten.extend(
                w.events().iter().filter(|e| matches!(e, WorldEvent::PreyEaten { .. })).map(|_| w.time()),
            );
        }
        let times: Vec<String> = eaten.iter().map(|t| format!("{t:.1}")).collect();
        eprintln!("seed {seed}: {} prey, at {} s; {:?}", eaten.len(), times.join(", "), w.health());
        third.push(eaten.get(2).copied());
    }
    eprintln!("third prey by 180 s in {} of {seeds} seeds", third.iter().flatten().count());
}

/// What became of a prey charged head-on by a hunting predator.
#[derive(Debug, Clone, Copy)]
struct HeadOn {
    /// Distance between their centres when the prey first chose to escape, metres.
    d0: f64,
    /// The same 5 s later (0 if eaten).
    d1: f64,
    /// Eaten within those 5 s.
    eaten: bool,
    /// The prey's C-starts in those 5 s.
    c_starts: usize,
    /// The prey's mean speed from its choice to escape to the trial's end, m/s.
    prey_speed: f64,
}

/// One head-on trial, drawn from `seed`: a sated prey (0.2 m) wanders for 4 s; then a
/// hungry predator (0.5 m, its mind on: it hunts) is placed 1.5–3 m dead ahead of it (up to
/// 0.15 m off its line), facing it, with the cruising speed of its hunt (it does not start
/// from rest). `c_start`: whether the prey may use its C-start.
fn head_on_trial(seed: u64, c_start: bool) -> Option<HeadOn> {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let tank = Tank::sized(DVec3::new(20.0, 20.0, 10.0));
    let mut w = World::with_tank(vec![named("prey", 0.2), named("predator", 0.5)], tank, seed).unwrap();
    let a: f64 = rng.random_range(0.0..std::f64::consts::TAU);
    let prey = w.add_fish(0, DVec3::new(10.0, 10.0, 5.0), DVec3::new(a.cos(), a.sin(), 0.0)).unwrap();
    let predator = w.add_fish(1, DVec3::new(2.0, 2.0, 5.0), DVec3::X).unwrap();
    w.mind_mut(prey).unwrap().stomach = 10.0;
    w.mind_mut(predator).unwrap().enabled = false;
    for _ in 0..4 * 60 {
        w.step();
    }
    let h = heading_of(&w, 0);
    let h = DVec3::new(h.x, h.y, 0.0).normalize();
    let d: f64 = rng.random_range(1.5..3.0);
    let off: f64 = rng.random_range(-0.15..0.15);
    let at = com(&w, 0) + h * d + DVec3::Z.cross(h) * off;
    let to_prey = (com(&w, 0) - at).normalize();
    place(&mut w, 1, at, to_prey);
    // The predator arrives at its hunting speed: its body set moving along its heading at the
    // full-power cruise (1.05 body lengths a second), its mind on.
    let v = to_prey * 1.05 * 0.5;
    edit_state(&mut w, |_, s| {
        for x in s.bodies[1].v.iter_mut() {
            *x = v;
        }
        s.minds[1].enabled = true;
        if !c_start {
            s.motors[0].c_start_rest = f64::INFINITY;
        }
    });
    let mut seen: Option<(usize, f64)> = None;
    let (mut path, mut last) = (0.0, com(&w, 0));
    let (mut c_starts, mut was) = (0, false);
    for k in 0..12 * 60 {
        w.step();
        let now = w.state().motors[0].c_start.is_some();
        c_starts += usize::from(now && !was);
        was = now;
        if !w.state().fish[0].alive {
            let prey_speed = seen.map_or(0.0, |(k0, _)| path / ((k + 1 - k0) as f64 / 60.0));
            return seen.map(|(_, d0)| HeadOn { d0, d1: 0.0, eaten: true, c_starts, prey_speed });
        }
        let now_at = com(&w, 0);
        if seen.is_some() {
            path += now_at.distance(last);
        }
        last = now_at;
        match seen {
            None if w.state().minds[0].intention == Intention::Escape => {
                seen = Some((k, com(&w, 0).distance(com(&w, 1))));
            }
            Some((k0, d0)) if k >= k0 + 5 * 60 => {
                let prey_speed = path / ((k + 1 - k0) as f64 / 60.0);
                return Some(HeadOn {
                    d0,
                    d1: com(&w, 0).distance(com(&w, 1)),
                    eaten: false,
                    c_starts,
                    prey_speed,
                });
            }
            _ => {}
        }
    }
    None
}

/// Head-on trials `seeds`, with or without the C-start: (gained distance, trials, eaten).
fn head_on_rate(seeds: std::ops::Range<u64>, c_start: bool) -> (usize, usize, usize) {
    let (mut gained, mut n, mut eaten) = (0, 0, 0);
    let mut speeds = Vec::new();
    for seed in seeds {
        let Some(t) = head_on_trial(seed, c_start) else {
            eprintln!("seed {seed}: the prey never escaped");
            n += 1;
            continue;
        };
        n += 1;
        gained += usize::from(!t.eaten && t.d1 > t.d0);
        eaten += usize::from(t.eaten);
        eprintln!(
            "seed {seed}: {:.2} → {:.2} m{}, {} C-start(s), prey {:.3} m/s",
            t.d0,
            t.d1,
            if t.eaten { " (eaten)" } else { "" },
            t.c_starts,
            t.prey_speed
        );
        speeds.push(t.prey_speed);
    }
    speeds.sort_by(f64::total_cmp);
    if let (Some(lo), Some(hi)) = (speeds.first(), speeds.last()) {
        eprintln!(
            "prey's mean speed while escaping: {lo:.3}–{hi:.3} m/s, median {:.3}",
            speeds[speeds.len() / 2]
        );
    }
    (gained, n, eaten)
}

/// The head-on trials, with and without the C-start (a measurement; docs/physics.md gives
/// its figures: no prey gains distance, with the C-start or without it).
#[test]
#[ignore]
fn measure_head_on_escapes() {
    for c_start in [false, true] {
        let (gained, n, eaten) = head_on_rate(100..160, c_start);
        eprintln!("C-start {c_start}: distance gained in {gained} of {n}, eaten in {eaten}");
    }
}

/// The fast-start reflex is not fired on a body that a turn-MC already bends to the C-start's
/// side: the white fibres' pull on top of the held bend folded a 0.24 m prey onto itself for
/// good in one of the 480 generalization scenarios (`docs/physics.md`, "Energy bound"). A
/// turn to the other side does not hold it back, and neither does a straight body.
#[test]
fn the_c_start_waits_while_a_turn_bends_the_body_to_its_side() {
    use shoal::behavior::{escaping, Actuators, BodyView};
    use shoal::body::BodyFrame;
    use shoal::motor::{motor_params, MotorState};
    let sp = named("prey", 0.2);
    let params = motor_params(shoal::body::Preset::Shoal);
    let body = sp.body.spawn(DVec3::new(5.0, 5.0, 5.0), DVec3::X);
    let frame = BodyFrame::of(&sp.body, &body);
    let view =
        BodyView { frame: &frame, snout: body.x[0], velocity: DVec3::ZERO, length: 0.2, water: DVec3::ZERO };
    // A predator 1 m dead ahead, a little to the right, charging: the escape lies to the left.
    let predator = frame.com + DVec3::new(1.0, -0.05, 0.0);
    let charge = DVec3::new(-0.5, 0.0, 0.0);
    let c_start_with = |turn: Option<f64>| {
        let mut motor = MotorState::default();
        if let Some(angle) = turn {
            motor.request_turn(&params, angle);
        }
        let mut mouth = false;
        let mut a = Actuators { params: &params, motor: &mut motor, mouth_open: &mut mouth };
        escaping(&view, &mut a, predator, charge, None);
        motor.c_start.map(|c| c.side)
    };
    assert_eq!(c_start_with(None), Some(Side::Left), "no C-start from a straight body");
    assert_eq!(c_start_with(Some(-45.0)), Some(Side::Left), "a turn to the other side held it back");
    assert_eq!(c_start_with(Some(45.0)), None, "a C-start on top of a turn to its side");
}

/// A 0.5 m predator swimming at full speed, its steering held at `steer` for 4 s after 5 s
/// of straight swimming: its mean turn rate (degrees a second, positive left) and speed (m/s).
fn steered(steer: f64) -> (f64, f64) {
    let tank = Tank::sized(DVec3::new(40.0, 40.0, 10.0));
    let mut w = World::with_tank(vec![named("predator", 0.5)], tank, 1).unwrap();
    let f = w.add_fish(0, DVec3::new(20.0, 20.0, 5.0), DVec3::X).unwrap();
    w.command(f, Command::Swim { speed: 1.0 }).unwrap();
    for _ in 0..5 * 60 {
        w.step();
    }
    w.command(f, Command::Steer { amount: steer }).unwrap();
    let c0 = com(&w, 0);
    let (mut turned, mut h) = (0.0, heading_of(&w, 0));
    for _ in 0..4 * 60 {
        w.step();
        let next = heading_of(&w, 0);
        turned += (h.x * next.y - h.y * next.x).asin();
        h = next;
    }
    (turned.to_degrees() / 4.0, com(&w, 0).distance(c0) / 4.0)
}

/// Steering while swimming (`Command::Steer`, `MotorState::steer`): the body curves and the gait, still
/// beating, swims it round (measured: −1.9, 17 and 33 °/s at 0, 0.5 and 1, at 0.47, 0.41
/// and 0.31 m/s), where a turn-MC replaces the gait on the segments it bends. The bounds
/// leave a third of the measured rates' room; the straight fish's own drift is under 3 °/s.
#[test]
fn steering_while_swimming_turns_the_fish_and_keeps_it_moving() {
    let (straight, v0) = steered(0.0);
    let (half, _) = steered(0.5);
    let (left, v1) = steered(1.0);
    let (right, _) = steered(-1.0);
    eprintln!(
        "steer 0: {straight:.1} °/s at {v0:.2} m/s; 0.5: {half:.1}; 1: {left:.1} at {v1:.2}; -1: {right:.1}"
    );
    assert!(straight.abs() < 3.0, "straight: {straight} °/s");
    assert!(left > 20.0 && right < -20.0, "full steering: {left}, {right} °/s");
    assert!((left + right).abs() < 8.0, "left and right mirror: {left}, {right}");
    assert!(half > 8.0 && half < left, "half steering: {half}");
    assert!(v1 > 0.5 * v0, "it keeps swimming: {v1} m/s against {v0}");
}
