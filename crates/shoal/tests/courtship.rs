//! Courtship (paper §6.3), measured in scene worlds built from `scenes/courtship*.toml`: a
//! male and a female pacifist go through looping, circling, the spawning ascent and nuzzling
//! to mating, driven only through their motor controllers; a larger rival can win the female
//! during looping; a female whose male courts another chooses again; a courtship whose
//! partner is lost is abandoned.

mod common;

use std::f64::consts::TAU;
use std::path::Path;

use common::{com, id};

use glam::DVec3;
use shoal::behavior::courtship::{self, Notice, Peer, Stage};
use shoal::body::BodyFrame;
use shoal::mind::{Intention, Target};
use shoal::scene;
use shoal::world::{World, WorldEvent};

/// Simulated time allowed for the whole ritual, seconds.
const LIMIT_S: f64 = 360.0;

fn world(name: &str, seed: u64) -> World {
    common::scene_world(name, seed)
}

fn bearing(w: &World, from: usize, about: usize) -> f64 {
    let r = com(w, from) - com(w, about);
    r.y.atan2(r.x)
}

fn wrap(d: f64) -> f64 {
    (d + std::f64::consts::PI).rem_euclid(TAU) - std::f64::consts::PI
}

/// What one courtship run showed.
#[derive(Debug, Default)]
struct Run {
    /// (time, fish, stage code) of every courtship event.
    stages: Vec<(f64, usize, u8)>,
    /// Time of the first mating, and how many courtship events came before it.
    mated: Option<f64>,
    before_mating: usize,
    /// The male's counted loops when he turned to circling.
    loops: u32,
    /// The male's bearing around the female over his last looping stage, measured here from
    /// the bodies' centres of mass, full turns.
    wound: f64,
    /// The male's mouth's distance from her abdomen point (below her centre) at each touch,
    /// measured here from the bodies, metres.
    touches: Vec<f64>,
    /// Rise of the centre of mass in the spawning ascent, metres: the female's from her
    /// entry into ascending to her entry into nuzzling (the peak, where she hovers), the
    /// male's from his entry into ascending to his first touch of her, below her.
    rise: [f64; 2],
    /// Height of each (female, male) where the ascent began, metres.
    ascent_z: [f64; 2],
    /// Δt_L of both just after mating, seconds.
    since_mating: [f64; 2],
    /// Times the pair's bodies came to overlap: in all, and while nuzzling.
    contacts: [u32; 2],
    /// Times the male, nuzzling, turned to avoiding her (§6.3: "an inappropriate approach
    /// angle which triggers the avoiding-fish response").
    avoided: u32,
}

/// Runs the two-fish courtship scene until the first mating or [`LIMIT_S`].
fn court(seed: u64) -> Run {
    let mut w = world("courtship.toml", seed);
    let m = (0..2).find(|&i| w.state().fish[i].male).expect("a male");
    let f = 1 - m;
    let mut run = Run::default();
    let mut wound = 0.0;
    let mut last: Option<f64> = None;
    let mut z_at_ascent = [0.0; 2];
    while w.time() < LIMIT_S && run.mated.is_none() {
        let touches = w.state().minds[m].courtship.touches;
        w.step();
        let t = w.time();
        let mating = w.events().iter().any(|e| matches!(e, WorldEvent::Mated { .. }));
        if w.state().minds[m].courtship.touches > touches || mating {
            // A touch this step (the third is the mating, after which the count resets).
            let bl = w.species()[w.state().fish[f].species].body.length;
            let belly = com(&w, f) - DVec3::Z * courtship::BELLY_BL * bl;
            run.touches.push(w.state().bodies[m].x[0].distance(belly));
            if run.touches.len() == 1 {
                run.rise[1] = com(&w, m).z - z_at_ascent[1];
            }
        }
        // The male's winding around her while he is looping, from the bodies themselves.
        if w.state().minds[m].courtship.stage == Stage::Looping {
            let b = bearing(&w, m, f);
            if let Some(l) = last {
                wound += wrap(b - l);
            }
            last = Some(b);
        }
        for e in w.events() {
            match *e {
                WorldEvent::CourtshipStage { fish, stage } => {
                    let i = fish.index as usize;
                    run.stages.push((t, i, stage));
                    if i == m && stage == Stage::Looping.code() {
                        wound = 0.0;
                        last = Some(bearing(&w, m, f));
                    }
                    if i == m && stage == Stage::Circling.code() {
                        run.loops = w.state().minds[m].courtship.loops;
                        run.wound = wound.abs() / TAU;
                    }
                    let k = if i == f { 0 } else { 1 };
                    if stage == Stage::Ascending.code() {
                        z_at_ascent[k] = com(&w, i).z;
                        run.ascent_z[k] = z_at_ascent[k];
                    }
                    if i == f && stage == Stage::Nuzzling.code() {
                        run.rise[k] = com(&w, i).z - z_at_ascent[k];
                    }
                }
                WorldEvent::IntentionChanged { fish, to, .. }
                    if fish.index as usize == m
                        && to == Intention::Avoid.code()
                        && w.state().minds[m].courtship.stage == Stage::Nuzzling
                        && matches!(
                            w.state().minds[m].focus,
                            shoal::mind::Focus::Avoid { fish: true, .. }
                        ) =>
                {
                    run.avoided += 1;
                }
                WorldEvent::FishInterpenetration { .. } => {
                    run.contacts[0] += 1;
                    if w.state().minds[m].courtship.stage == Stage::Nuzzling {
                        run.contacts[1] += 1;
                    }
                }
                WorldEvent::Mated { male, female } => {
                    assert_eq!((male.index as usize, female.index as usize), (m, f));
                    run.mated = Some(t);
                    run.before_mating = run.stages.len();
                    run.since_mating = [w.state().minds[f].since_mating, w.state().minds[m].since_mating];
                }
                _ => {}
            }
        }
    }
    run
}

/// The (time, stage code) of `fish` in its last courtship before the mating (after its last
/// reset).
fn last_courtship(run: &Run, fish: usize) -> Vec<(f64, u8)> {
    let mine: Vec<(f64, u8)> = run.stages[..run.before_mating]
        .iter()
        .filter(|&&(_, i, _)| i == fish)
        .map(|&(t, _, s)| (t, s))
        .collect();
    let from = mine.iter().rposition(|&(_, s)| s == Stage::None.code()).map_or(0, |k| k + 1);
    mine[from..].to_vec()
}

#[test]
fn a_pair_loops_circles_ascends_nuzzles_and_mates() {
    let mut mated = Vec::new();
    for seed in 1..=5u64 {
        let run = court(seed);
        let Some(t) = run.mated else {
            eprintln!("seed {seed}: not mated in {LIMIT_S} s; stages {:?}", run.stages);
            continue;
        };
        // The order, from the events: each fish's last courtship is looping, circling,
        // ascending, nuzzling, then the mating; the male leads into circling, the female into
        // the ascent and nuzzling.
        let w = world("courtship.toml", seed);
        let m = (0..2).find(|&i| w.state().fish[i].male).unwrap();
        let f = 1 - m;
        let sm = last_courtship(&run, m);
        let sf = last_courtship(&run, f);
        let codes = |s: &[(f64, u8)]| s.iter().map(|&(_, c)| c).collect::<Vec<_>>();
        assert_eq!(codes(&sm), [1, 2, 3, 4], "seed {seed}: the male's stages {sm:?}");
        assert_eq!(codes(&sf), [1, 2, 3, 4], "seed {seed}: the female's stages {sf:?}");
        assert!(sm[1].0 <= sf[1].0 && sf[2].0 <= sm[2].0 && sf[3].0 <= sm[3].0, "seed {seed}: leads");
        // Six real loops around her, three touches, Δt_L reset for both.
        assert!(run.loops >= courtship::LOOPS_TO_CIRCLE, "seed {seed}: {} loops", run.loops);
        assert!(run.wound >= 6.0 - 0.125, "seed {seed}: his bearing wound {:.2} turns", run.wound);
        assert_eq!(run.touches.len(), courtship::TOUCHES_TO_MATE as usize, "seed {seed}");
        // Each touch within reach of her abdomen (the criterion's radius, 6 cm for these 0.3 m
        // fishes, and what one step's swimming can add).
        let reach = (courtship::TOUCH_BL + 0.05) * 0.3;
        assert!(run.touches.iter().all(|&d| d < reach), "seed {seed}: touches at {:.3?} m", run.touches);
        assert!(run.since_mating.iter().all(|&s| s < 1e-9), "seed {seed}: Δt_L {:?}", run.since_mating);
        // The spawning ascent: she rises (her fins pitched up), and he after her; unless the
        // ascent began within the headroom she keeps under the surface, where she hovers at
        // once (§6.3 leaves the height to us: docs/minds.md).
        let depth = w.model().tank.depth();
        let near_surface = |z: f64| z >= depth - (courtship::ASCENT_HEADROOM_BL + 0.3) * 0.3;
        for (k, who) in [(0, "she"), (1, "he")] {
            assert!(
                run.rise[k] > 0.3 * 0.3 || near_surface(run.ascent_z[k]),
                "seed {seed}: {who} rose {:.2} m from {:.2} m (surface at {depth} m)",
                run.rise[k],
                run.ascent_z[k]
            );
        }
        eprintln!(
            "seed {seed}: looping {:.1} s, circling {:.1} s, ascending {:.1} s, nuzzling {:.1} s, \
             mated {t:.1} s; {} loops (bearing wound {:.2} turns), touches at {:.3?} m; rise F {:.2} m, M {:.2} m; \
             bodies met {}x ({} while nuzzling); {} approaches turned to avoiding her",
            sm[0].0, sm[1].0, sf[2].0, sf[3].0, run.loops, run.wound, run.touches, run.rise[0], run.rise[1], run.contacts[0], run.contacts[1], run.avoided
        );
        mated.push(seed);
    }
    assert!(mated.len() >= 3, "mated within {LIMIT_S} s in seeds {mated:?} only");
}

#[test]
fn a_larger_rival_can_win_the_female_during_looping() {
    let (mut won, mut rival_mated) = (Vec::new(), Vec::new());
    for seed in 1..=8u64 {
        let mut w = world("courtship-rival.toml", seed);
        let f = (0..3).find(|&i| !w.state().fish[i].male).unwrap();
        let size = |w: &World, i: usize| w.species()[w.state().fish[i].species].body.length;
        let mut partners: Vec<(f64, usize, u8)> = Vec::new();
        let mut switches = Vec::new();
        let mut mated = None;
        while w.time() < LIMIT_S && mated.is_none() {
            w.step();
            let st = &w.state().minds[f];
            if st.intention == Intention::Mate {
                if let Some(Target::Fish { index, .. }) = st.courtship.partner {
                    let i = index as usize;
                    if partners.last().is_none_or(|&(_, p, _)| p != i) {
                        if let Some(&(_, p, _)) = partners.last() {
                            switches.push((w.time(), p, i, st.courtship.stage));
                        }
                        partners.push((w.time(), i, st.courtship.stage.code()));
                    }
                }
            }
            for e in w.events() {
                if let WorldEvent::Mated { male, .. } = *e {
                    mated = Some((w.time(), male.index));
                }
            }
        }
        // A switch to a larger male while looping: §6.3's courtship competition.
        let to_larger: Vec<_> = switches
            .iter()
            .filter(|&&(_, from, to, stage)| size(&w, to) > size(&w, from) && stage == Stage::Looping)
            .collect();
        eprintln!(
            "seed {seed}: female's partners (time, fish, stage) {partners:.1?}; switches to a larger \
             male while looping {}; mated {mated:?}",
            to_larger.len()
        );
        if !to_larger.is_empty() {
            won.push(seed);
        }
        // The rival is the larger of the two males.
        let rival =
            (0..3).filter(|&i| w.state().fish[i].male).max_by(|&a, &b| size(&w, a).total_cmp(&size(&w, b)));
        if mated.is_some_and(|(_, m)| Some(m as usize) == rival) {
            rival_mated.push(seed);
        }
    }
    // Measured: she left the first male for the rival while being looped in seeds 4, 6 and 7
    // (in the others she chose the rival from the start, the larger male being preferred from
    // 2.2 times as far), and mated with the rival in all eight.
    assert!(!won.is_empty(), "the rival never won the female");
    assert!(rival_mated.len() >= 6, "the rival mated only in seeds {rival_mated:?}");
}

#[test]
fn a_courtship_whose_partner_is_lost_is_abandoned() {
    let mut w = world("courtship.toml", 1);
    let m = (0..2).find(|&i| w.state().fish[i].male).unwrap();
    while w.state().minds[m].courtship.stage != Stage::Looping {
        w.step();
        assert!(w.time() < LIMIT_S, "never began looping");
    }
    // She is gone (as if eaten): nothing more to court.
    w.remove_fish(id(&w, 1 - m)).unwrap();
    let gone = w.time();
    let limit = courtship::UNSEEN_S + courtship::ABANDON_S + 5.0;
    let ended = loop {
        w.step();
        let reset = w.events().iter().any(|e| {
            matches!(*e, WorldEvent::CourtshipStage { fish, stage } if fish.index as usize == m && stage == 0)
        });
        if reset {
            break w.time() - gone;
        }
        assert!(w.time() - gone < limit, "not abandoned in {limit} s");
    };
    assert_eq!(w.state().minds[m].courtship.stage, Stage::None);
    assert!(ended > courtship::ABANDON_S - 1.0, "abandoned after {ended:.1} s: too soon");
    eprintln!("abandoned {ended:.1} s after the partner was lost");
}

#[test]
fn courtship_is_identical_for_any_thread_count() {
    // The signal and the events are serial in fish order; the routines run in parallel.
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let mut w = world("courtship-rival.toml", 2);
            let mut events = Vec::new();
            while w.time() < 90.0 {
                w.step();
                events.extend(w.events().iter().copied());
            }
            (w.snapshot(), events)
        })
    };
    let (a, ea) = run(1);
    let (b, eb) = run(3);
    assert!(ea.iter().any(|e| matches!(e, WorldEvent::CourtshipStage { .. })), "courting began");
    assert_eq!(ea, eb);
    assert_eq!(a.minds, b.minds);
    for (x, y) in a.bodies.iter().zip(&b.bodies) {
        assert_eq!(x, y);
    }
}

#[test]
fn a_female_whose_male_courts_another_chooses_again() {
    // Case 2 for a female (§6.3): courtship.toml with a second female.
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/courtship.toml");
    let text = std::fs::read_to_string(&path).unwrap()
        + "\n[[population]]\nspecies = \"wrasse\"\ncount = 1\nsex_ratio = 0.0\n\
           region = { min = [1.5, 0.5, 1.0], max = [2.5, 1.2, 1.8] }\n";
    let mut good = 0;
    for seed in 1..=3u64 {
        let mut s = scene::parse(&text, "courtship-two-females.toml").unwrap();
        s.seed = seed;
        let mut w = scene::build_world(&s);
        let m = (0..3).find(|&i| w.state().fish[i].male).unwrap();
        let male = Target::Fish { index: m as u32, generation: 0 };
        let mut shunned = [false; 3];
        let mut mated = None;
        while w.time() < LIMIT_S && mated.is_none() {
            w.step();
            for (i, st) in w.state().minds.iter().enumerate() {
                if i != m && st.courtship.shuns(male) {
                    shunned[i] = true;
                }
            }
            for e in w.events() {
                if let WorldEvent::Mated { female, .. } = *e {
                    mated = Some((w.time(), female.index as usize));
                }
            }
        }
        eprintln!("seed {seed}: females who gave up on the male {shunned:?}; mated {mated:?}");
        // He mated with one; the other, whose male courted another, gave up on him.
        if let Some((_, f)) = mated {
            let other = 3 - m - f;
            if shunned[other] && !shunned[f] {
                good += 1;
            }
        }
    }
    assert!(good >= 2, "in {good} of 3 seeds only");
}

#[test]
fn the_signal_tells_the_three_cases_and_mating_ends_the_courtship() {
    let w = world("courtship-rival.toml", 1);
    let (m, f, r) = (0usize, 1usize, 2usize);
    let st = w.state();
    assert!(st.fish[m].male && !st.fish[f].male && st.fish[r].male);
    let peers: Vec<Peer> =
        st.fish.iter().map(|x| Peer { alive: x.alive, generation: x.generation, male: x.male }).collect();
    let t = |i: usize| Target::Fish { index: i as u32, generation: 0 };
    let mut minds = st.minds.clone();
    // The male means to mate with her; she is eating: case 1.
    minds[m].intention = Intention::Mate;
    minds[m].target = Some(t(f));
    minds[f].intention = Intention::Eat;
    courtship::exchange(&mut minds, &peers);
    let heard = minds[m].courtship.heard.unwrap();
    assert!(!heard.mating && !heard.to_me);
    // She means to mate with the rival: case 2 for him, case 3 for the rival.
    minds[f].intention = Intention::Mate;
    minds[f].target = Some(t(r));
    minds[r].intention = Intention::Mate;
    minds[r].target = Some(t(f));
    minds[f].courtship.stage = Stage::Looping;
    courtship::exchange(&mut minds, &peers);
    let heard = minds[m].courtship.heard.unwrap();
    assert!(heard.mating && !heard.to_me && heard.stage == Stage::Looping);
    assert!(minds[r].courtship.heard.unwrap().to_me);
    // Avoiding something with *mate* in memory still says *mate*.
    minds[r].intention = Intention::Avoid;
    minds[r].memory = Some(shoal::mind::Memory { intention: Intention::Mate, target: t(f) });
    courtship::exchange(&mut minds, &peers);
    assert!(minds[f].courtship.heard.unwrap().to_me);
    // The third touch: after the step's stage changes a Mated event, then both courtships
    // end (in fish order) and Δt_L ← 0.
    let before = vec![Stage::None, Stage::Ascending, Stage::None];
    for i in [f, r] {
        minds[i].courtship.stage = Stage::Nuzzling;
        minds[i].since_mating = 100.0;
    }
    minds[r].courtship.partner = Some(t(f));
    minds[r].courtship.touches = courtship::TOUCHES_TO_MATE;
    minds[f].courtship.partner = Some(t(r));
    let mut events = Vec::new();
    courtship::settle(&mut minds, &before, &peers, &mut events);
    assert_eq!(
        events,
        [
            Notice::Stage { fish: f, stage: Stage::Nuzzling },
            Notice::Stage { fish: r, stage: Stage::Nuzzling },
            Notice::Mated { male: r, female: f },
            Notice::Stage { fish: f, stage: Stage::None },
            Notice::Stage { fish: r, stage: Stage::None },
        ]
    );
    for i in [f, r] {
        assert_eq!(minds[i].courtship.stage, Stage::None);
        assert_eq!(minds[i].since_mating, 0.0);
    }
}

#[test]
fn mate_choice_by_species_proximity_and_for_females_size() {
    use shoal::mind::{focus, FishHabits, SelfView, Surroundings};
    use shoal::senses::{Percept, PerceptKind, Sensed, Senses};
    use shoal::world::water::Tank;
    use shoal::world::Species;

    let pacifist = || Species { mind: scene::species::builtin_mind("default"), ..Species::default_species() };
    let species = [pacifist(), pacifist()];
    let habits = FishHabits::of(&species[0].mind);
    let frame = BodyFrame { com: DVec3::new(3.0, 2.5, 2.0), forward: DVec3::X, left: DVec3::Y, up: DVec3::Z };
    let me = |male: bool| SelfView {
        index: 0,
        frame: &frame,
        snout: frame.com + DVec3::X * 0.15,
        velocity: DVec3::ZERO,
        length: 0.3,
        male,
        species: 0,
    };
    // A fish `index` of `species`, `size` long, `d` metres ahead and to the side by `side`.
    let fish = |index: u32, species: u16, size: f32, d: f64, side: f64| {
        let at = frame.com + DVec3::new(d, side, 0.0);
        Percept {
            kind: PerceptKind::Fish,
            sensed: Sensed::Sight,
            species,
            index,
            generation: 0,
            distance: at.distance(frame.com) as f32,
            size,
            color: [0; 3],
            velocity: glam::Vec3::ZERO,
            position: at,
        }
    };
    let tank = Tank::default();
    // Fish 0 is "me"; 1-3 females, 4-6 males.
    let males = [true, false, false, false, true, true, true];
    let choose =
        |me: &SelfView, percepts: Vec<Percept>, current: Option<Target>, court: &courtship::Courtship| {
            let senses = Senses { percepts, ..Senses::default() };
            let world = Surroundings { senses: senses.view(), species: &species, tank: &tank, males: &males };
            focus::mate(me, &habits, &world, &males, current, court).map(|(t, _)| t)
        };
    let t = |i: u32| Some(Target::Fish { index: i, generation: 0 });
    let none = courtship::Courtship::default();
    // A male: his own species at 2 m over another at 1.5 m (which costs double), a nearer one
    // of his own over both.
    let (m, f) = (me(true), me(false));
    assert_eq!(choose(&m, vec![fish(1, 0, 0.3, 2.0, 0.0), fish(2, 1, 0.3, 1.5, 0.0)], None, &none), t(1));
    let three = vec![fish(1, 0, 0.3, 2.0, 0.0), fish(2, 1, 0.3, 1.5, 0.0), fish(3, 0, 0.3, 1.0, 0.5)];
    assert_eq!(choose(&m, three, None, &none), t(3));
    // A female: a male 1.3 times as large at 2 m over one of her size at 1 m.
    let two = || vec![fish(4, 0, 0.3, 1.0, 0.0), fish(5, 0, 0.39, 2.0, 0.0)];
    assert_eq!(choose(&f, two(), None, &none), t(5));
    // Being looped by the small one, she turns to the larger at 2 m as soon as he is cheaper,
    // size weighed (joining the display is enough: no persistence holds her), but never to a
    // smaller one, however near (a small male at 0.3 m would otherwise win over her partner
    // at 1.5 m). Not being looped, persistence holds her to the one she has.
    let looping = courtship::Courtship { stage: Stage::Looping, partner: t(4), ..Default::default() };
    assert_eq!(choose(&f, two(), t(4), &looping), t(5));
    assert_eq!(choose(&f, two(), t(4), &none), t(4));
    let near_small = vec![fish(4, 0, 0.3, 1.5, 0.0), fish(6, 0, 0.25, 0.3, 0.1)];
    assert_eq!(choose(&f, near_small.clone(), t(4), &looping), t(4));
    assert_eq!(choose(&f, near_small, t(4), &none), t(6));
    // A shunned male is not chosen; a committed fish keeps its partner, or none in sight.
    let shun = courtship::Courtship { shun: Some((t(5).unwrap(), 30.0)), ..Default::default() };
    assert_eq!(choose(&f, two(), None, &shun), t(4));
    let circling = courtship::Courtship { stage: Stage::Circling, partner: t(4), ..Default::default() };
    assert_eq!(choose(&f, two(), t(4), &circling), t(4));
    assert_eq!(choose(&f, vec![fish(5, 0, 0.39, 2.0, 0.0)], t(4), &circling), None);
}

#[test]
fn a_courtship_resumed_from_a_snapshot_goes_on_as_the_original() {
    // Mid-looping, through JSON (as `shoal run --snapshot` writes it) and back.
    let mut a = world("courtship.toml", 1);
    while !(a.state().minds.iter().any(|m| m.courtship.stage == Stage::Looping && m.courtship.loops >= 1)) {
        a.step();
        assert!(a.time() < LIMIT_S, "never looped");
    }
    let json = serde_json::to_string(a.state()).unwrap();
    let mut b = world("courtship.toml", 1);
    b.restore(serde_json::from_str(&json).unwrap()).unwrap();
    for _ in 0..30 * 60 {
        a.step();
        b.step();
        assert_eq!(a.events(), b.events(), "at {:.2} s", a.time());
    }
    assert_eq!(a.state(), b.state());
}

#[test]
fn stage_codes_are_the_recording_format_s() {
    use shoal::record::courtship as codes;
    assert_eq!(Stage::None.code(), codes::NONE);
    assert_eq!(Stage::Looping.code(), codes::LOOPING);
    assert_eq!(Stage::Circling.code(), codes::CIRCLING);
    assert_eq!(Stage::Ascending.code(), codes::ASCENDING);
    assert_eq!(Stage::Nuzzling.code(), codes::NUZZLING);
}

/// The courtship scene's pair in a uniform current of `bl_per_s` of their body lengths a
/// second along +x (Shoal's: the paper's water is still).
fn world_in_current(seed: u64, bl_per_s: f64) -> World {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/courtship.toml");
    let mut s = scene::load(&path).unwrap();
    s.seed = seed;
    let probe = scene::build_world(&s);
    let bl = probe.species()[probe.state().fish[0].species].body.length;
    s.world.current.uniform = DVec3::new(bl_per_s * bl, 0.0, 0.0);
    scene::build_world(&s)
}

#[test]
fn in_a_current_the_looped_female_holds_station_and_the_pair_mates() {
    // A hovering female that brakes, as in still water, is carried off downstream with the
    // water to the wall, where the male's loops cannot close (docs/generalization.md):
    // braking, seeds 1-4 carried her 0.1-5.5 BL downstream over the first 40 s of looping
    // and no pair mated within 8 minutes. Holding station she faces into the current and
    // swims; the turns that keep her facing it carry her up to 5 BL upstream instead
    // (measured -4.7 to +0.1 over seeds 1-12, mean -1.8). Pairs mated in 12 of seeds 1-12 (10
    // before the fins' roll correction was kept within their stops, 9 before the paper's
    // looping in a current, 7 before grazing, 5 before circling went over the ground, 7 before
    // the station brake and the wall clearance; on the generator's 240 courtships those took
    // 129 to 181, 193, 198, 216 and 230 matings: the differences here are within a count of
    // twelve's noise); asserted: a third.
    let mut mated = 0;
    let mut carried = Vec::new();
    for seed in 1..=12 {
        let mut w = world_in_current(seed, 0.2);
        let f = (0..2).find(|&i| !w.state().fish[i].male).expect("a female");
        let bl = w.species()[w.state().fish[f].species].body.length;
        let mut from: Option<(f64, DVec3)> = None;
        let mut downstream = None;
        while w.time() < 480.0 {
            w.step();
            if w.events().iter().any(|e| matches!(e, WorldEvent::Mated { .. })) {
                mated += 1;
                break;
            }
            let looping = w.state().minds[f].courtship.stage == Stage::Looping;
            match from {
                None if looping => from = Some((w.time(), com(&w, f))),
                Some((t0, at)) if downstream.is_none() && (!looping || w.time() - t0 >= 40.0) => {
                    downstream = Some((com(&w, f).x - at.x) / bl);
                }
                _ => {}
            }
        }
        carried.push(downstream.unwrap_or_else(|| panic!("seed {seed}: the pair never looped")));
    }
    let mean = carried.iter().sum::<f64>() / carried.len() as f64;
    eprintln!(
        "in a 0.2 BL/s current: the female carried downstream over the first 40 s of looping, BL: {carried:.1?} (mean {mean:.1}); matings {mated} of 12"
    );
    // The water alone would carry her 8 BL in the 40 s: each female is carried less than half
    // that. A female still coasting on from her approach as looping begins is carried most
    // (measured with three local/global iterations: −4.8 to +3.3 BL, mean −1.3; at two,
    // −4.7 to +0.1, mean −1.8).
    for (seed, c) in (1..).zip(&carried) {
        assert!(*c < 4.0, "seed {seed}: the looped female was carried {c:.1} BL downstream in 40 s");
    }
    assert!(mean < 0.0, "the looped females were carried {mean:.1} BL downstream on average");
    assert!(mated >= 4, "{mated} of 12 pairs mated within 8 minutes in the current");
}
