use glam::{DVec3, Vec3};

use super::*;
use crate::scene::species::builtin_mind;
use crate::senses::{ObstaclePercept, Percept, Sensed, Senses};

const PREY: usize = 0;
const PREDATOR: usize = 1;
const PACIFIST: usize = 2;

fn minds() -> Vec<Species> {
    ["prey", "predator", "default"]
        .map(|n| Species { mind: builtin_mind(n), ..Species::default_species() })
        .into()
}

fn frame() -> BodyFrame {
    BodyFrame { com: DVec3::new(10.0, 10.0, 5.0), forward: DVec3::X, left: DVec3::Y, up: DVec3::Z }
}

fn me(frame: &BodyFrame, species: usize, length: f64) -> SelfView<'_> {
    SelfView {
        index: 0,
        frame,
        snout: frame.com + frame.forward * 0.5 * length,
        velocity: DVec3::ZERO,
        length,
        male: true,
        species,
    }
}

fn percept(kind: PerceptKind, index: u32, species: usize, at: DVec3, eye: DVec3, size: f32) -> Percept {
    Percept {
        kind,
        sensed: Sensed::Sight,
        species: species as u16,
        index,
        generation: 0,
        distance: at.distance(eye) as f32,
        size,
        color: [0; 3],
        velocity: Vec3::X,
        position: at,
    }
}

fn fish_at(index: u32, species: usize, at: DVec3, eye: DVec3) -> Percept {
    let size = [0.2, 0.5, 0.3][species];
    percept(PerceptKind::Fish, index, species, at, eye, size)
}

fn food_at(index: u32, at: DVec3, eye: DVec3) -> Percept {
    percept(PerceptKind::Food, index, 0, at, eye, 0.01)
}

fn run(st: &mut MindState, me: &SelfView, senses: &Senses, sm: &[Species]) {
    let tank = Tank::default();
    let males = vec![true, false, false, false, false, false, false, false];
    let w = Surroundings { senses: senses.view(), species: sm, tank: &tank, males: &males };
    think(st, me, &sm[me.species].mind, &w, 1.0 / 60.0);
}

fn fresh(sm: &Species) -> MindState {
    MindState::new(FishHabits::of(&sm.mind), 1)
}

#[test]
fn hunger_follows_the_formula_in_paper_steps() {
    let c = builtin_mind("default").constants;
    assert_eq!(c.alpha, 4.0);
    // Satiated (nₑ = α) at the meal: H = p₀Δt with Δt in 0.055 s steps.
    for t in [0.0, 10.0, 40.0, 80.0] {
        let h = hunger(&c, 4.0, t);
        let want = 0.00067 * t / 0.055;
        assert!((h - want).abs() < 1e-12, "t = {t}: {h} vs {want}");
    }
    assert_eq!(hunger(&c, 4.0, 100.0), 1.0, "digested after 0.055/p₀ = 82 s");
    assert_eq!(hunger(&c, 0.0, 0.0), 1.0, "an empty stomach");
    // Meals accumulate what is still undigested.
    let mut st = MindState::new(FishHabits::of(&builtin_mind("default")), 1);
    st.eat(&c, 1.0);
    assert!((st.hunger - 0.75).abs() < 1e-12);
    st.since_meal = 20.0;
    st.eat(&c, 1.0);
    let left = 1.0 - 0.00067 * 20.0 / 0.055;
    assert!((st.stomach - (left + 1.0)).abs() < 1e-12);
    assert!((st.hunger - (1.0 - (left + 1.0) / 4.0)).abs() < 1e-12);
}

#[test]
fn libido_and_fear_follow_the_formulas() {
    let c = builtin_mind("default").constants;
    let l = libido(&c, 11.0, 0.2);
    assert!((l - 0.0025 * 200.0 * 0.8).abs() < 1e-12, "{l}");
    assert_eq!(libido(&c, 1000.0, 0.0), 1.0);
    assert_eq!(libido(&c, 1000.0, 1.0), 0.0, "a starving fish has no libido");
    // D₀ = 100 cm = 1 m.
    assert_eq!(fear_of(&c, 0.5), 1.0);
    assert!((fear_of(&c, 2.0) - 0.5).abs() < 1e-12);
    let (f, most) = fear(&c, [4.0, 2.5, 5.0]);
    assert!((f - (0.25 + 0.4 + 0.2)).abs() < 1e-12);
    assert_eq!(most.map(|m| m.0), Some(1));
    let (f, _) = fear(&c, [1.5, 1.2]);
    assert_eq!(f, 1.0, "capped");
}

#[test]
fn an_obstacle_in_the_box_means_avoid_with_constraints_and_memory() {
    let sm = minds();
    let fr = frame();
    let m = me(&fr, PACIFIST, 0.3);
    let mut st = fresh(&sm[PACIFIST]);
    // Hungry, sees food: eat it.
    let food = fr.com + DVec3::new(2.0, 0.0, 0.0);
    let mut senses = Senses { light: 0.8, temperature: 20.0, ..Senses::default() };
    senses.percepts.push(food_at(7, food, m.snout));
    run(&mut st, &m, &senses, &sm);
    assert_eq!(st.intention, Intention::Eat);
    assert_eq!(st.target, Some(Target::Food { index: 7, generation: 0 }));
    // A rock 0.1 m ahead and to the left of the snout: avoid, no left turn; eat remembered.
    let rock_point = m.snout + DVec3::new(0.1, 0.1, 0.0);
    senses.obstacles.push(ObstaclePercept {
        rock: 0,
        distance: rock_point.distance(m.snout),
        direction: (rock_point - m.snout).normalize(),
        outline_center: rock_point,
        outline_radius: 0.0,
    });
    run(&mut st, &m, &senses, &sm);
    assert_eq!(st.intention, Intention::Avoid);
    match st.focus {
        Focus::Avoid { fish, constraints, point, .. } => {
            assert!(!fish);
            assert!(constraints.no_left && !constraints.no_right, "{constraints:?}");
            assert!(point.distance(rock_point) < 1e-9);
        }
        f => panic!("{f:?}"),
    }
    assert_eq!(
        st.memory,
        Some(Memory { intention: Intention::Eat, target: Target::Food { index: 7, generation: 0 } })
    );
    // The rock cleared, a closer particle appeared: the avoidance goes on for
    // AVOID_MEMORY_S, then the remembered particle is resumed.
    senses.obstacles.clear();
    senses.percepts.push(food_at(8, fr.com + DVec3::new(0.6, 0.0, 0.0), m.snout));
    let mut avoiding = 0;
    run(&mut st, &m, &senses, &sm);
    while st.intention == Intention::Avoid && avoiding < 1000 {
        avoiding += 1;
        run(&mut st, &m, &senses, &sm);
    }
    let went_on = avoiding as f64 / 60.0;
    assert!((went_on - super::AVOID_MEMORY_S).abs() <= 1.0 / 60.0 + 1e-9, "avoided {went_on} s more");
    assert_eq!(st.intention, Intention::Eat);
    assert_eq!(st.target, Some(Target::Food { index: 7, generation: 0 }));
    assert_eq!(st.memory, None);
    // A rock far to the side is outside the box: no avoid.
    senses.obstacles.push(ObstaclePercept {
        rock: 0,
        distance: 1.0,
        direction: DVec3::Y,
        outline_center: m.snout + DVec3::Y,
        outline_radius: 0.0,
    });
    run(&mut st, &m, &senses, &sm);
    assert_eq!(st.intention, Intention::Eat);
}

#[test]
fn persistence_decides_when_to_switch_targets() {
    let sm = minds();
    let fr = frame();
    let m = me(&fr, PACIFIST, 0.3);
    // Persistence 1 body length = 0.3 m.
    assert_eq!(sm[PACIFIST].mind.constants.persistence, 1.0);
    let mut st = fresh(&sm[PACIFIST]);
    let mut senses = Senses { light: 0.8, temperature: 20.0, ..Senses::default() };
    senses.percepts.push(food_at(1, m.snout + DVec3::new(2.0, 0.0, 0.0), m.snout));
    run(&mut st, &m, &senses, &sm);
    assert_eq!(st.target, Some(Target::Food { index: 1, generation: 0 }));
    senses.percepts.push(food_at(2, m.snout + DVec3::new(1.8, 0.0, 0.0), m.snout));
    run(&mut st, &m, &senses, &sm);
    assert_eq!(st.target, Some(Target::Food { index: 1, generation: 0 }), "0.2 m closer: devoted");
    senses.percepts.push(food_at(3, m.snout + DVec3::new(1.5, 0.0, 0.0), m.snout));
    run(&mut st, &m, &senses, &sm);
    assert_eq!(st.target, Some(Target::Food { index: 3, generation: 0 }), "0.5 m closer: switch");
    // A fickle fish switches at once.
    st.habits.persistence = 0.0;
    senses.percepts.push(food_at(4, m.snout + DVec3::new(1.45, 0.0, 0.0), m.snout));
    run(&mut st, &m, &senses, &sm);
    assert_eq!(st.target, Some(Target::Food { index: 4, generation: 0 }));
}

#[test]
fn prey_schools_while_a_predator_is_far_and_escapes_when_it_closes_in() {
    let sm = minds();
    let fr = frame();
    let m = me(&fr, PREY, 0.2);
    let c = sm[PREY].mind.constants;
    assert!(c.f0 < c.f1);
    let mut st = fresh(&sm[PREY]);
    st.stomach = 10.0; // sated
    let mut senses = Senses { light: 0.8, temperature: 20.0, ..Senses::default() };
    senses.percepts.push(fish_at(1, PREY, fr.com + DVec3::new(0.0, 0.5, 0.0), m.snout));
    // No predator, a schoolmate in sight: school.
    run(&mut st, &m, &senses, &sm);
    assert_eq!(st.intention, Intention::School);
    assert_eq!(st.fear, 0.0);
    // A predator 2.3 m away: F = 1/2.3 = 0.43 in (f₀, f₁): school.
    senses.percepts.push(fish_at(2, PREDATOR, m.snout + DVec3::new(-2.3, 0.0, 0.0), m.snout));
    run(&mut st, &m, &senses, &sm);
    assert!((st.fear - 1.0 / 2.3).abs() < 1e-6, "{}", st.fear);
    assert_eq!(st.intention, Intention::School);
    // It closes to 1.5 m: F = 0.67 > f₁: escape from it.
    senses.percepts[1] = fish_at(2, PREDATOR, m.snout + DVec3::new(-1.5, 0.0, 0.0), m.snout);
    run(&mut st, &m, &senses, &sm);
    assert_eq!(st.intention, Intention::Escape);
    match st.focus {
        Focus::Escape { predator, .. } => {
            assert!(predator.distance(m.snout + DVec3::new(-1.5, 0.0, 0.0)) < 1e-9)
        }
        f => panic!("{f:?}"),
    }
    // A non-schooling prey escapes even from the far predator.
    st.habits.innate.schools = false;
    senses.percepts[1] = fish_at(2, PREDATOR, m.snout + DVec3::new(-2.3, 0.0, 0.0), m.snout);
    run(&mut st, &m, &senses, &sm);
    assert_eq!(st.intention, Intention::Escape);
}

/// A rock's outline seen from `eye`: a pillar of radius `r` with its axis at `c`.
fn pillar(c: DVec3, r: f64, eye: DVec3) -> ObstaclePercept {
    let centre = DVec3::new(c.x, c.y, eye.z);
    let to = centre - eye;
    let d = to.length() - r;
    ObstaclePercept {
        rock: 0,
        distance: d,
        direction: to.normalize(),
        outline_center: centre,
        outline_radius: r,
    }
}

/// The school's heading a schooling fish follows, degrees from +x (counter-clockwise).
fn school_heading(st: &MindState) -> f64 {
    match st.focus {
        Focus::School { heading, .. } => heading.y.atan2(heading.x).to_degrees(),
        f => panic!("{f:?}"),
    }
}

#[test]
fn a_schooling_fish_keeps_its_course_round_a_rock_on_its_own_side() {
    let sm = minds();
    let mut fr = frame();
    let mut st = fresh(&sm[PREY]);
    st.stomach = 10.0;
    let bl = 0.2;
    let mut senses = Senses { light: 0.8, temperature: 20.0, ..Senses::default() };
    // A schoolmate beside it, swimming along +x (the percept's velocity).
    let mate = |fr: &BodyFrame| fish_at(1, PREY, fr.com + DVec3::new(0.0, 0.5, 0.0), fr.com);
    senses.percepts.push(mate(&fr));
    let m = me(&fr, PREY, bl);
    run(&mut st, &m, &senses, &sm);
    assert!(school_heading(&st).abs() < 1e-9, "no rock: the school's heading");
    assert_eq!(st.course, None);
    // A pillar of radius 2 BL, 8 BL ahead, its axis 0.5 BL to the left of the fish's line: pass
    // it on the right, along the tangent clearing it by 1 BL (asin(3/8.02) + the centre's
    // bearing: 21.96° + 3.58°).
    let rock = fr.com + DVec3::new(8.0 * bl, 0.5 * bl, 0.0);
    senses.obstacles.push(pillar(rock, 2.0 * bl, m.snout));
    run(&mut st, &m, &senses, &sm);
    let want = -((3.0f64 / 8.0156).asin().to_degrees() - (0.5f64 / 8.0).atan().to_degrees());
    assert!((school_heading(&st) - want).abs() < 0.1, "{} vs {want}", school_heading(&st));
    assert_eq!(st.course, Some(DVec3::X), "the course when the rock came in sight");
    // The schoolmates turn with it (their heading now 40° to the left): the fish keeps to the
    // remembered course, and to its side of the rock.
    senses.percepts[0].velocity = Vec3::new(0.766, 0.643, 0.0);
    run(&mut st, &m, &senses, &sm);
    assert!((school_heading(&st) - want).abs() < 0.1, "{}", school_heading(&st));
    // Beside the rock, its course clear of the outline: the course, unturned.
    fr.com += DVec3::new(8.0 * bl, -3.5 * bl, 0.0);
    let m = me(&fr, PREY, bl);
    senses.percepts[0] = Percept { velocity: Vec3::new(0.766, 0.643, 0.0), ..mate(&fr) };
    senses.obstacles[0] = pillar(rock, 2.0 * bl, m.snout);
    run(&mut st, &m, &senses, &sm);
    assert!(school_heading(&st).abs() < 1e-9, "{}", school_heading(&st));
    // Past it by more than the outline and the clearance: the course is forgotten and the
    // school's heading followed.
    fr.com += DVec3::new(3.5 * bl, 0.0, 0.0);
    let m = me(&fr, PREY, bl);
    senses.percepts[0] = Percept { velocity: Vec3::new(0.766, 0.643, 0.0), ..mate(&fr) };
    senses.obstacles[0] = pillar(rock, 2.0 * bl, m.snout);
    run(&mut st, &m, &senses, &sm);
    assert_eq!(st.course, None);
    assert!((school_heading(&st) - 40.0).abs() < 0.1, "{}", school_heading(&st));
}

#[test]
fn pacifists_neither_flee_nor_school_and_predators_neither_fear_nor_mate() {
    let sm = minds();
    let fr = frame();
    // A hungry pacifist next to a predator eats.
    let m = me(&fr, PACIFIST, 0.3);
    let mut st = fresh(&sm[PACIFIST]);
    let mut senses = Senses { light: 0.8, temperature: 20.0, ..Senses::default() };
    senses.percepts.push(fish_at(1, PREDATOR, m.snout + DVec3::new(-1.0, 1.0, 0.0), m.snout));
    senses.percepts.push(food_at(2, m.snout + DVec3::new(1.0, 0.0, 0.0), m.snout));
    run(&mut st, &m, &senses, &sm);
    assert!(st.fear > 0.5);
    assert_eq!(st.intention, Intention::Eat);
    // A sated pacifist with libido mates with a female in sight.
    st.stomach = 4.0;
    st.since_meal = 5.0;
    st.since_mating = 30.0;
    senses.percepts.push(fish_at(3, PACIFIST, m.snout + DVec3::new(2.0, 0.0, 0.0), m.snout));
    run(&mut st, &m, &senses, &sm);
    assert!(st.libido > st.hunger && st.libido > 0.3, "L {} H {}", st.libido, st.hunger);
    assert_eq!(st.intention, Intention::Mate);
    assert_eq!(st.target, Some(Target::Fish { index: 3, generation: 0 }));
    // A predator: no fear, no libido, eats the prey of least cost C_k.
    let m = me(&fr, PREDATOR, 0.5);
    let mut st = fresh(&sm[PREDATOR]);
    st.since_mating = 1000.0;
    let mut senses = Senses { light: 0.8, temperature: 20.0, ..Senses::default() };
    senses.percepts.push(fish_at(4, PREDATOR, m.snout + DVec3::new(1.0, 0.0, 0.0), m.snout));
    // Prey 5 ahead at 2 m (schooling with 6), prey 7 behind at 1.8 m alone.
    senses.percepts.push(fish_at(5, PREY, m.snout + DVec3::new(2.0, 0.0, 0.0), m.snout));
    senses.percepts.push(fish_at(6, PREY, m.snout + DVec3::new(2.0, 0.2, 0.0), m.snout));
    senses.percepts.push(fish_at(7, PREY, m.snout + DVec3::new(-1.8, 0.0, 0.0), m.snout));
    let w_tank = Tank::default();
    let males = [false; 8];
    let w = Surroundings { senses: senses.view(), species: &sm, tank: &w_tank, males: &males };
    let c5 = focus::prey_cost(&m, &senses.percepts[1], &senses.percepts);
    let c7 = focus::prey_cost(&m, &senses.percepts[3], &senses.percepts);
    assert!((c5 - 2.0 * 1.5).abs() < 1e-6, "in a school, ahead: {c5}");
    assert!((c7 - 1.8 * 1.2).abs() < 1e-6, "alone, behind: {c7}");
    think(&mut st, &m, &sm[PREDATOR].mind, &w, 1.0 / 60.0);
    assert_eq!((st.fear, st.libido), (0.0, 0.0));
    assert_eq!(st.intention, Intention::Eat);
    assert_eq!(st.target, Some(Target::Fish { index: 7, generation: 0 }));
}

#[test]
fn habits_against_the_ambient_light_choose_wander_or_leave() {
    let mut sm = minds();
    sm[PACIFIST].mind.habits.likes_light = LightHabit::Dark;
    let fr = frame();
    let m = me(&fr, PACIFIST, 0.3);
    let mut st = fresh(&sm[PACIFIST]);
    st.stomach = 4.0; // sated, no libido yet
    let mut senses = Senses { light: 0.9, temperature: 20.0, ..Senses::default() };
    run(&mut st, &m, &senses, &sm);
    assert_eq!(st.intention, Intention::Leave);
    senses.light = 0.2;
    run(&mut st, &m, &senses, &sm);
    assert_eq!(st.intention, Intention::Wander);
    // Predators never leave.
    let m = me(&fr, PREDATOR, 0.5);
    assert_eq!(sm[PREDATOR].mind.habits.likes_light, LightHabit::Dark);
    let mut st = fresh(&sm[PREDATOR]);
    st.stomach = 3.0;
    senses.light = 0.9;
    run(&mut st, &m, &senses, &sm);
    assert_eq!(st.intention, Intention::Wander);
    // A hungry fish that perceives no food goes on to wander.
    let m = me(&fr, PACIFIST, 0.3);
    let mut st = fresh(&sm[PACIFIST]);
    senses.light = 0.2;
    run(&mut st, &m, &senses, &sm);
    assert_eq!((st.hunger, st.intention), (1.0, Intention::Wander));
}

#[test]
fn the_walls_and_seabed_are_obstacles() {
    let sm = minds();
    let fr = BodyFrame { com: DVec3::new(10.0, 10.0, 0.1), ..frame() };
    let m = me(&fr, PACIFIST, 0.3);
    let mut st = fresh(&sm[PACIFIST]);
    let senses = Senses { light: 0.2, temperature: 20.0, ..Senses::default() };
    run(&mut st, &m, &senses, &sm);
    assert_eq!(st.intention, Intention::Avoid);
    match st.focus {
        Focus::Avoid { constraints, .. } => assert!(constraints.no_down && !constraints.no_up),
        f => panic!("{f:?}"),
    }
}

#[test]
fn a_predator_stops_hunting_when_satiated_and_hunts_again_once_digested() {
    let sm = minds();
    let fr = frame();
    let m = me(&fr, PREDATOR, 0.5);
    let c = sm[PREDATOR].mind.constants;
    let mut st = fresh(&sm[PREDATOR]);
    let mut senses = Senses { light: 0.2, temperature: 20.0, ..Senses::default() };
    senses.percepts.push(fish_at(5, PREY, m.snout + DVec3::new(1.0, 0.0, 0.0), m.snout));
    run(&mut st, &m, &senses, &sm);
    assert_eq!(st.intention, Intention::Eat);
    // Three prey eaten (α = 3): sated, H = 0 < r, it cruises.
    for _ in 0..3 {
        st.eat(&c, 1.0);
    }
    run(&mut st, &m, &senses, &sm);
    assert!(st.hunger < 0.01, "{}", st.hunger);
    assert_eq!(st.intention, Intention::Wander);
    // H passes r = 0.2 after 0.2·0.055/p₀ = 16.4 s of digestion.
    let t = c.r * PAPER_STEP_S / c.p0;
    st.since_meal = t - 0.1;
    run(&mut st, &m, &senses, &sm);
    assert_eq!(st.intention, Intention::Wander, "H {}", st.hunger);
    st.since_meal = t + 0.1;
    run(&mut st, &m, &senses, &sm);
    assert_eq!(st.intention, Intention::Eat, "H {}", st.hunger);
}

#[test]
fn a_fishs_habits_serialize_flat_and_back() {
    let h = FishHabits::of(&builtin_mind("prey"));
    let v = serde_json::to_value(h).unwrap();
    assert_eq!(v["schools"], true, "the innate habits sit beside the tunings: {v}");
    assert_eq!(v["persistence"], 0.5);
    let back: FishHabits = serde_json::from_value(v).unwrap();
    assert_eq!(back, h);
}
