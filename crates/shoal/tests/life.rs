//! Life (`docs/life.md`): spawning after courtship, eggs fertilized, hatched and grown, the
//! larva's body scaled honestly, starvation, determinism across thread counts, and the
//! `[life]` table's validation, measured in scene worlds stepped headless.

use std::path::Path;

use shoal::body::BodyFrame;
use shoal::genome::Lineage;
use shoal::scene;
use shoal::world::life::Death;
use shoal::world::{World, WorldEvent};

fn pair(seed: u64) -> (scene::Scene, World) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/life_scenes/pair.toml");
    let mut s = scene::load(&path).expect("the test scene is valid");
    s.seed = seed;
    let w = scene::build_world(&s);
    (s, w)
}

/// Length along the body's axis through `x`'s nodes: snout, the five ring centres, the tail
/// fin's midpoint (an arc, so a flexing body measures as long as a straight one).
fn axis_length(x: &[glam::DVec3]) -> f64 {
    let mut pts = vec![x[0]];
    for r in 0..5 {
        let o = 1 + 4 * r;
        pts.push((x[o] + x[o + 1] + x[o + 2] + x[o + 3]) * 0.25);
    }
    pts.push((x[21] + x[22]) * 0.5);
    pts.windows(2).map(|p| p[0].distance(p[1])).sum()
}

/// The axis length of the fish in slot `i` measured from its nodes, metres.
fn measured_length(w: &World, i: usize) -> f64 {
    axis_length(&w.state().bodies[i].x)
}

/// The axis length of a fish of species `sp` at rest, metres.
fn rest_length(w: &World, sp: usize) -> f64 {
    axis_length(&w.species()[sp].body.rest)
}

#[derive(Debug, Default)]
struct Cycle {
    spawned: Vec<(u32, u32)>,
    /// Serials of the hatched fishes.
    hatched: Vec<u64>,
    /// Per hatched slot: measured length at hatching over its adult length (genome × species).
    hatch_ratio: Vec<f64>,
    /// Per grown fish: measured length once grown over its adult length.
    grown_ratio: Vec<f64>,
    grown_at: Vec<f64>,
}

fn run_pair(seed: u64, limit_s: f64) -> (World, Cycle) {
    let (scene, mut w) = pair(seed);
    let cfg = scene.life.expect("the scene has life");
    let mut c = Cycle::default();
    let mut stage = std::collections::BTreeMap::new();
    while w.time() < limit_s {
        w.step();
        let events: Vec<WorldEvent> = w.events().to_vec();
        for e in events {
            match e {
                WorldEvent::Spawned { eggs, fertilized, .. } => c.spawned.push((eggs, fertilized)),
                WorldEvent::Hatched { fish } => {
                    let i = fish.slot();
                    let l = w.state().fish[i].life.as_deref().copied().expect("a larva has a lineage");
                    let base = w.species()[w.state().fish[i].species].kin(w.state().fish[i].species);
                    let adult = rest_length(&w, base) * l.genome.length_scale;
                    c.hatched.push(l.serial);
                    c.hatch_ratio.push(measured_length(&w, i) / adult);
                    stage.insert(i, 0u8);
                }
                WorldEvent::Grew { fish, stage: s } => {
                    let i = fish.slot();
                    assert!(s > stage[&i], "stages only go up");
                    stage.insert(i, s);
                    if s == Lineage::ADULT {
                        let l = w.state().fish[i].life.as_deref().copied().expect("lineage");
                        let base = w.species()[w.state().fish[i].species].kin(w.state().fish[i].species);
                        c.grown_ratio
                            .push(measured_length(&w, i) / (rest_length(&w, base) * l.genome.length_scale));
                        c.grown_at.push(w.time() - l.born);
                        assert!(!w.state().minds[i].larva, "a grown fish's mind is an adult's");
                    }
                }
                _ => {}
            }
        }
    }
    assert!(cfg.eggs > 0);
    (w, c)
}

#[test]
fn a_mating_releases_eggs_that_are_fertilized_hatch_and_grow_to_adult_length() {
    for seed in 1..=4 {
        let (w, c) = run_pair(seed, 480.0);
        let life = w.state().life.as_ref().unwrap();
        let n = life.counts;
        assert!(!c.spawned.is_empty(), "seed {seed}: no spawning in 480 s");
        // Every mating of the pair released the scene's six eggs, and the male, nuzzling her,
        // fertilized those near him.
        for &(eggs, fertilized) in &c.spawned {
            assert_eq!(eggs, 6, "seed {seed}");
            assert!(fertilized >= 1 && fertilized <= eggs, "seed {seed}: {fertilized}");
        }
        assert_eq!(n.eggs_laid, 6 * n.spawnings);
        // Every fertilized egg is hatched, eaten or still waiting (none decays: only
        // unfertilized eggs do; none is crowded out under max_fish).
        let waiting = life.eggs.len() as u64;
        assert_eq!(n.hatched + n.eggs_eaten + n.eggs_decayed + waiting, n.eggs_laid, "seed {seed}: {n:?}");
        assert!(n.hatched >= 1, "seed {seed}: nothing hatched: {n:?}");
        // Hatching 20 s after laying, grown 60 s after hatching.
        for &serial in &c.hatched {
            let l = life.ledger[serial as usize].lineage;
            assert_eq!(l.generation, 1, "seed {seed}: a child of founders is generation 1");
            let [m, f] = l.parents.expect("a hatched fish has parents");
            assert!(
                life.ledger[m as usize].lineage.generation == 0
                    && life.ledger[f as usize].lineage.generation == 0
            );
        }
        for &g in &c.grown_at {
            assert!((g - 60.0).abs() < 0.1, "seed {seed}: grown after {g} s");
        }
        assert!(n.grown >= 1, "seed {seed}: none grown: {n:?}");
        // A larva hatches at half its adult length and grows to it, within the ladder's
        // half-rung (2^(1/16) − 1 = 4.4%) plus the body's flexing (a few per cent).
        for r in &c.hatch_ratio {
            assert!((r - 0.5).abs() < 0.5 * 0.08, "seed {seed}: hatched at {r} of adult length");
        }
        for r in &c.grown_ratio {
            assert!((r - 1.0).abs() < 0.08, "seed {seed}: grown to {r} of adult length");
        }
    }
}

#[test]
fn a_forms_masses_and_springs_scale_with_its_length_as_the_species_body_does() {
    let (_, w) = pair(1);
    let sp = w.species();
    let base = sp.iter().position(|s| s.name == "wrasse").unwrap();
    let forms: Vec<_> = sp.iter().filter(|s| s.form_of == Some(base)).collect();
    assert_eq!(forms.len(), 18, "a rung each from 0.30 to 1.41 but its own");
    let b = &sp[base].body;
    for f in forms {
        let k = f.body.length / b.length;
        let mass = f.body.total_mass / b.total_mass;
        let spring = f.body.springs[0].c / b.springs[0].c;
        assert!(
            (mass / k.powi(3) - 1.0).abs() < 1e-9 && (spring / k.powi(3) - 1.0).abs() < 1e-9,
            "{}",
            f.name
        );
        // The same motor calibration (its gait is in body lengths).
        assert_eq!(f.motor.max_gait.r1, sp[base].motor.max_gait.r1);
    }
}

#[test]
fn a_fish_whose_hunger_stays_at_one_starves_after_starve_after() {
    // Prey in a tank without food: every stomach is empty from the start (H = 1).
    let text = "dt = 0.016666666666666666\nseed = 9\n[world]\nsize = [6.0, 5.0, 4.0]\n\
                [[population]]\nspecies = \"prey\"\ncount = 5\n\
                [life]\nstarve_after = 15.0\n";
    let s = scene::parse(text, "starve.toml").unwrap();
    let mut w = scene::build_world(&s);
    let mut starved = Vec::new();
    while w.time() < 20.0 {
        w.step();
        for e in w.events() {
            if let WorldEvent::Starved { fish } = e {
                starved.push((w.time(), *fish));
                assert!(w.fish(*fish).is_none(), "a starved fish is removed");
            }
        }
    }
    assert_eq!(starved.len(), 5, "all five starve");
    for (t, _) in &starved {
        assert!((t - 15.0).abs() <= 2.0 * w.dt(), "starved at {t} s");
    }
    let life = w.state().life.as_ref().unwrap();
    assert_eq!(life.counts.starved, 5);
    assert!(life.ledger.iter().all(|r| r.death == Some(Death::Starved) && r.died.is_some()));

    // With food all around and longer to find it, the fishes that eat do not starve: on three
    // seeds (15 founders of varied genomes, none of which eats in the first test's empty tank)
    // some eat and live (6 of 15 measured: a prey starting at H = 1 must find a particle and
    // eat within 40 s), and none still at H = 1 after 45 s is alive (it would have starved at
    // 40 s).
    let (mut ate, mut starved) = (0, 0);
    for seed in [9, 10, 11] {
        let fed = text
            .replace("starve_after = 15.0", "starve_after = 40.0")
            .replace("seed = 9", &format!("seed = {seed}"))
            + "[food]\ncount = 150\nrespawn_per_minute = 60.0\n";
        let s = scene::parse(&fed, "fed.toml").unwrap();
        let mut w = scene::build_world(&s);
        while w.time() < 45.0 {
            w.step();
        }
        let hungry_at_end = w.state().live().filter(|&i| w.state().minds[i].hunger >= 1.0).count();
        assert_eq!(
            hungry_at_end, 0,
            "seed {seed}: a fish still at H = 1 after 45 s would have starved at 40 s"
        );
        let life = w.state().life.as_ref().unwrap();
        let fed_fish = life.ledger.iter().filter(|r| r.death.is_none()).count();
        assert_eq!(life.counts.starved as usize + fed_fish, 5, "seed {seed}: {:?}", life.counts);
        ate += fed_fish;
        starved += life.counts.starved;
    }
    assert!(ate >= 4, "{ate} of 15 ate, {starved} starved");
}

#[test]
fn a_run_with_life_is_the_same_on_one_and_two_threads() {
    let state_on = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        let (_, mut w) = pair(2);
        // Past the first spawning (257 s) and hatching (277 s), into growth.
        while w.time() < 300.0 {
            pool.install(|| w.step());
        }
        serde_json::to_string(&(w.state().bodies.clone(), w.state().life.clone())).unwrap()
    };
    let one = state_on(1);
    assert!(one.contains("\"parents\":["), "the run reached a hatching");
    assert_eq!(one, state_on(2));
}

#[test]
fn bad_life_values_are_errors_that_name_the_field_and_line() {
    let base = "[[population]]\nspecies = \"prey\"\ncount = 2\n\n[life]\n";
    for (line, field) in [
        ("eggs = 0", "life.eggs"),
        ("mutation_rate = 1.5", "life.mutation_rate"),
        ("larva_scale = 0.1", "life.larva_scale"),
        ("hatch_after = -3.0", "life.hatch_after"),
        ("growth_stages = 0", "life.growth_stages"),
        ("egs = 4", "egs"),
    ] {
        let text = format!("{base}{line}\n");
        let err = scene::parse(&text, "bad.toml").expect_err(line).to_string();
        assert!(err.contains(field) && err.contains("bad.toml:6"), "{line}: {err}");
    }
}

#[test]
fn founders_vary_and_express_their_genomes() {
    let (_, w) = pair(3);
    let st = w.state();
    let l: Vec<_> = st
        .live()
        .map(|i| (i, st.fish[i].life.as_deref().copied().expect("a founder has a lineage")))
        .collect();
    assert_eq!(l.len(), 2);
    for (i, lin) in &l {
        assert_eq!((lin.generation, lin.parents), (0, None));
        let h = &st.minds[*i].habits;
        assert_eq!(h.p0, lin.genome.p0);
        assert_eq!(h.thresholds.map(|t| t.f0), Some(lin.genome.f0));
        // Its swim-MC runs at its own gain.
        assert_eq!(st.motors[*i].swim_gain, lin.genome.swim_gain);
        // Its body is the form of its genome's length (a rung within 4.4%).
        let sp = &w.species()[st.fish[*i].species];
        let base = &w.species()[sp.kin(st.fish[*i].species)];
        let ratio = sp.body.length / (base.body.length * lin.genome.length_scale);
        assert!((ratio - 1.0).abs() < 0.045, "{ratio}");
        let _ = BodyFrame::of(&sp.body, &st.bodies[*i]);
    }
    // The two founders' genomes were mutated independently (rate 0.2 over 14 genes).
    assert_ne!(l[0].1.genome, l[1].1.genome);
}
