//! The locomotion properties the rest of Shoal rests on (paper §2; DESIGN §3–§4). Each
//! test runs the real body in still water and asserts a measured outcome.

use glam::DVec3;
use shoal::body::integrate::{kinetic_energy, momentum, spring_energy};
use shoal::body::topology::{Side, NODES};
use shoal::body::{BodyFrame, BodyModel, BodyParams, IntegratorConfig, Preset};
use shoal::motor::calibrate::{self, Swimmer, SWIM_PARAMS};
use shoal::world::Species;

fn default_species() -> Species {
    Species::default_species()
}

/// The default species with the implicit stage in double precision (`single = false`) or
/// single (the default).
fn species_with(single: bool) -> Species {
    let mut sp = default_species();
    sp.body.integrator.single_precision = single;
    sp
}

/// The default species with the water (and so the fins, which are water forces) removed.
fn species_in_air() -> Species {
    let mut sp = default_species();
    let mut p = BodyParams::shoal();
    p.water = 0.0;
    p.pectoral_area = 0.0;
    sp.body = BodyModel::new(p, 1.0, IntegratorConfig::default());
    sp
}

fn max_displacement(a: &[DVec3; NODES], b: &[DVec3; NODES]) -> f64 {
    (0..NODES).map(|i| a[i].distance(b[i])).fold(0.0, f64::max)
}

#[test]
fn relaxed_body_in_still_water_stays_at_rest() {
    // Double precision: still to round-off. Single: the stage's rounding (positions to about
    // 3e-8 BL a step) jitters the nodes, and the faces' one-sided law turns a little of the
    // jitter into drift: measured 3.5e-5 BL in the 1000 steps (16.7 s), threshold twice that.
    for (single, most) in [(false, 1e-6), (true, 7e-5)] {
        let mut s = Swimmer::new(species_with(single));
        let start = s.body.x;
        s.run_for(1000.0 * s.dt(), |_| {});
        let moved = max_displacement(&start, &s.body.x) / s.species.body.length;
        eprintln!("single precision {single}: moved {moved:.3e} BL");
        assert!(
            moved < most,
            "single precision {single}: a relaxed body drifted {moved:e} body lengths in 1000 steps"
        );
    }
}

/// Deterministic perturbations (seed, amplitude) of every node by 1–3% of a body length (the
/// peduncle is only 7% wide: much more can invert a ring into another equilibrium of the
/// springs).
const PERTURBATIONS: [(f64, f64); 4] = [(0.0, 0.01), (1.0, 0.03), (2.5, 0.02), (4.0, 0.03)];

/// A fish of `sp` at rest with its nodes perturbed, muscles and balance off.
fn perturbed(sp: Species, seed: f64, amp: f64) -> Swimmer {
    let mut s = Swimmer::new(sp);
    s.motor.balance = false;
    for i in 0..NODES {
        let k = i as f64 + 7.3 * seed;
        s.body.x[i] += DVec3::new((1.3 * k).sin(), (2.1 * k).cos(), (0.7 * k).sin()) * amp;
    }
    s
}

/// Lets the body coast 200 s: its starting and final kinetic + spring energy, the steps that
/// gained energy and the largest gain.
fn coast(s: &mut Swimmer) -> (f64, f64, u32, f64) {
    coast_above(s, 0.0)
}

/// [`coast`], counting only the steps that gained more than `floor` of the starting energy.
fn coast_above(s: &mut Swimmer, floor: f64) -> (f64, f64, u32, f64) {
    let energy =
        |s: &Swimmer| kinetic_energy(&s.species.body, &s.body) + spring_energy(&s.species.body, &s.body);
    let e0 = energy(s);
    let (mut prev, mut rises, mut worst_rise) = (e0, 0, 0.0f64);
    for _ in 0..12_000 {
        s.step();
        let e = energy(s);
        if e > prev + floor * e0 {
            rises += 1;
        }
        if e > prev {
            worst_rise = worst_rise.max(e - prev);
        }
        prev = e;
    }
    (e0, prev, rises, worst_rise)
}

/// The largest rise of a step the single-precision stage's rounding may give a coasting body,
/// as a share of its starting energy: the energy of its positions' jitter (about 3e-8 BL a
/// step) in the springs near rest. Measured at most 7.2e-11 (seed 0, the body almost at rest);
/// twice that.
const SINGLE_FLOOR: f64 = 1.5e-10;

#[test]
fn energy_decays_monotonically_without_muscles() {
    for ((seed, amp), single) in PERTURBATIONS.into_iter().flat_map(|p| [(p, false), (p, true)]) {
        let mut s = perturbed(species_with(single), seed, amp);
        let (e0, end, _, worst_rise) = coast(&mut s);
        eprintln!(
            "seed {seed}, single precision {single}: the largest rise {:.3e} of the start",
            worst_rise / e0
        );
        // Round-off alone: 1e-12 of the starting energy in double precision, the single
        // stage's floor in single.
        let floor = if single { SINGLE_FLOOR } else { 1e-12 };
        assert!(worst_rise <= floor * e0, "seed {seed}: energy rose by {worst_rise:e} (start {e0:e})");
        // And the decay is the water's doing, not the bound's: over the 200 s it clamped
        // 430–1027 steps but removed at most 3.5e-6 of the starting energy (measured at three
        // local/global iterations a step; at two, 216–1256 steps and 1.9e-4; the threshold is
        // twice that).
        let e = s.body.energy;
        eprintln!(
            "seed {seed}: the bound clamped {} steps, removing {:.3e} of the start",
            e.clamps,
            e.removed / e0
        );
        assert!(e.removed <= 7e-6 * e0, "seed {seed}: the bound removed {:.3e} of the start", e.removed / e0);
        // The last of it is the body coasting, which the water slows by e every ~8 s.
        assert!(end < 1e-9 * e0, "seed {seed}: energy after 200 s is {end:e}, start {e0:e}: not at rest");
    }
}

#[test]
fn energy_decays_without_muscles_with_the_bound_off() {
    // The same perturbed bodies with the energy bound off: what the integrator does alone.
    for ((seed, amp), single) in PERTURBATIONS.into_iter().flat_map(|p| [(p, false), (p, true)]) {
        let mut sp = species_with(single);
        sp.body.integrator.energy_bound = false;
        let mut s = perturbed(sp, seed, amp);
        // In single precision, rises within the rounding's floor are not counted: with the
        // bound off nothing holds the jitter down, and a body almost at rest gains up to
        // 1.0e-9 of its starting energy in a step from it (seed 0), keeping 4.4e-9 after the
        // 200 s; floor and end twice that.
        let (floor, rest) = if single { (2e-9, 9e-9) } else { (0.0, 1e-9) };
        let (e0, end, rises, worst) = coast_above(&mut s, floor);
        let worst_rise = worst / e0;
        eprintln!(
            "seed {seed}, single precision {single}: {rises} steps gained more than the floor, the most {worst_rise:.3e} of the start; end {:.3e}",
            end / e0
        );
        assert_eq!(s.body.energy.clamps, 0);
        // Measured: at most 10 of the 12,000 steps gain anything, at most 7.8e-6 of the
        // start; thresholds twice that.
        assert!(rises <= 20 && worst_rise <= 1.6e-5, "seed {seed}: {rises} rises, the most {worst_rise:.3e}");
        assert!(end < rest * e0, "seed {seed}: energy after 200 s is {:.3e} of the start", end / e0);
    }
}

/// True if no segment of the body has folded back on the one before it and the caudal fin
/// still trails the peduncle: every joint between consecutive segments (snout, ring centres,
/// tail tip) bends less than 135°. A full-power stroke bends the peduncle by up to ~100°; a
/// fold lays a segment back along the one before it.
fn body_unfolded(s: &Swimmer) -> bool {
    let x = &s.body.x;
    let centre = |r: usize| {
        let o = shoal::body::topology::ring(r);
        (x[o] + x[o + 1] + x[o + 2] + x[o + 3]) * 0.25
    };
    let mut pts = vec![x[shoal::body::topology::SNOUT]];
    pts.extend((0..5).map(centre));
    pts.push(s.tail_tip());
    pts.windows(3).all(|w| (w[0] - w[1]).angle_between(w[1] - w[2]) < 135f64.to_radians())
}

#[test]
fn a_fish_cannot_swim_in_air() {
    // Reference momentum: the fish at top speed in water.
    let water = default_species();
    let top = calibrate::measure_swim(&water, 1.0).speed_bl_per_s * water.body.length;
    let p_top = water.body.total_mass * top;

    let mut s = Swimmer::new(species_in_air());
    s.motor.speed = 1.0;
    let com0 = s.frame().com;
    let mut worst_p: f64 = 0.0;
    for _ in 0..1000 {
        s.step();
        worst_p = worst_p.max(momentum(&s.species.body, &s.body).length());
    }
    let drift = (s.frame().com - com0).length() / s.species.body.length;
    assert!(worst_p < 1e-6 * p_top, "momentum reached {worst_p:e} (top-speed momentum {p_top:.3})");
    assert!(drift < 0.01, "centre of mass drifted {drift:.4} body lengths in air");
    // And the muscles were really working: the tail moved.
    let tail_motion = s.body.v[shoal::body::topology::TAIL_TOP].length();
    assert!(tail_motion > 0.01, "the tail did not move ({tail_motion})");
}

/// The body and its integrator at the muscles' whole range (2.5 times the swim gait's
/// largest contraction), beat at the gait's highest frequency, with the fins held flat: what
/// is tested is the springs, the muscles and the water. (With the balance controller holding
/// this overdriven fish level its posterior joints bend past 135° at times, the tail tip
/// folding on the peduncle by up to 171° within 1,400 steps; before the fins' roll correction
/// was kept within their stops the fish tumbled instead and never folded.)
#[test]
fn full_contraction_at_maximal_frequency_stays_bounded() {
    let mut sp = default_species();
    sp.motor.max_gait.r1 = 1.0;
    sp.motor.max_gait.r2 = 1.0;
    let mut s = Swimmer::new(sp);
    s.motor.speed = 1.0;
    s.fins_flat = true;
    let mut worst_stretch: f64 = 0.0;
    for k in 0..20_000 {
        s.step();
        assert!(s.finite(), "non-finite state at step {k}");
        assert!(body_unfolded(&s), "the body folded at step {k}");
        for sp in &s.species.body.springs {
            let l = s.body.x[sp.a].distance(s.body.x[sp.b]);
            worst_stretch = worst_stretch.max(l / sp.rest);
        }
    }
    assert!(worst_stretch < 2.0, "a spring reached {worst_stretch:.2}× its rest length");
}

/// Tolerances of the prefactored integrator against the reference (symplectic Euler at 1/40
/// of the step, every force re-evaluated each sub-step). The hot path holds the water force
/// over a step and takes two local/global iterations; DESIGN §3 found even a converged
/// first-order scheme 8–14% off at 120 steps per beat, and ours runs at 35. We require the
/// tail-beat amplitude within 20% (the bound) and the speed within 20%.
#[test]
fn prefactored_solver_agrees_with_reference() {
    let sp = default_species();
    let hot = calibrate::measure_swim(&sp, 1.0);
    let reference = calibrate::measure_swim_with(&sp, 1.0, Some(40));
    let amp_err = (hot.tail_amp_bl / reference.tail_amp_bl - 1.0).abs();
    let speed_err = (hot.speed_bl_per_s / reference.speed_bl_per_s - 1.0).abs();
    assert!(
        amp_err < 0.20,
        "tail amplitude {:.3} vs reference {:.3}",
        hot.tail_amp_bl,
        reference.tail_amp_bl
    );
    assert!(speed_err < 0.20, "speed {:.3} vs reference {:.3}", hot.speed_bl_per_s, reference.speed_bl_per_s);
    assert!((hot.tail_freq_hz - reference.tail_freq_hz).abs() < 0.05);

    // 100 steps from the same cruising state: the body's shape (nodes relative to the centre
    // of mass) and the distance covered stay close.
    let start = calibrate::cruising_with(&sp, 1.0, Some(40));
    let mut a = start.clone();
    a.reference_substeps = None;
    let mut b = start.clone();
    let mut worst_shape: f64 = 0.0;
    for _ in 0..100 {
        a.step();
        b.step();
        let (ca, cb) = (a.frame().com, b.frame().com);
        for i in 0..NODES {
            worst_shape = worst_shape.max(((a.body.x[i] - ca) - (b.body.x[i] - cb)).length());
        }
    }
    let travelled_a = (a.frame().com - start.frame().com).length();
    let travelled_b = (b.frame().com - start.frame().com).length();
    // A third of the tail's peak-to-peak sweep: the two bodies stay within about a tenth of
    // a beat of each other in phase (a full phase slip would differ by the whole sweep).
    let bound = reference.tail_amp_bl * sp.body.length / 3.0;
    assert!(
        worst_shape < bound,
        "body shapes differed by {worst_shape:.3} BL over 100 steps (bound {bound:.3})"
    );
    assert!(
        (travelled_a / travelled_b - 1.0).abs() < 0.2,
        "travelled {travelled_a:.3} vs {travelled_b:.3} BL"
    );
}

#[test]
fn tail_beat_makes_forward_thrust() {
    let sp = default_species();
    let figs: Vec<_> = SWIM_PARAMS.iter().map(|&p| calibrate::measure_swim(&sp, p)).collect();
    for w in figs.windows(2) {
        assert!(
            w[1].speed_bl_per_s > w[0].speed_bl_per_s,
            "speed fell from {:.3} at {} to {:.3} at {}",
            w[0].speed_bl_per_s,
            w[0].param,
            w[1].speed_bl_per_s,
            w[1].param
        );
    }
    // Thresholds at about twice the spread of what is measured (docs/physics.md): top speed
    // 1.074 BL/s, Strouhal 0.35–0.36 at every speed, the tail at the gait's own frequency.
    let top = figs.last().unwrap();
    assert!((0.95..=1.15).contains(&top.speed_bl_per_s), "top speed {:.3} BL/s", top.speed_bl_per_s);
    for f in &figs {
        let gait = sp.motor.swim_mc(f.param).s2;
        assert!(
            (f.tail_freq_hz - gait).abs() <= 0.05,
            "tail beats at {:.2} Hz at {}, the gait at {gait:.2} Hz",
            f.tail_freq_hz,
            f.param
        );
        assert!((0.33..=0.39).contains(&f.strouhal), "Strouhal {:.3} at {}", f.strouhal, f.param);
        assert!(f.drift_bl_per_s < 0.01 * f.speed_bl_per_s, "drift {:.4} at {}", f.drift_bl_per_s, f.param);
    }
}

#[test]
fn paper_preset_runs_stably() {
    let sp = Species::preset_species(Preset::Paper);
    let mut s = calibrate::cruising(&sp, 1.0);
    let motor = s.species.motor.clone();
    s.motor.request_turn(&motor, 90.0);
    s.run_for(200.0, |_| {});
    assert!(s.finite());
    let worst = s
        .species
        .body
        .springs
        .iter()
        .map(|q| s.body.x[q.a].distance(s.body.x[q.b]) / q.rest)
        .fold(0.0, f64::max);
    assert!(worst < 2.0, "paper preset stretched a spring to {worst:.2}×");
    // It swims forward, if slowly (docs/physics.md reports its figures).
    assert!(calibrate::measure_swim(&sp, 1.0).speed_bl_per_s > 0.0);
}

#[test]
fn turns_reach_the_requested_angle_and_hold() {
    let sp = default_species();
    for angle in calibrate::TURN_ANGLES {
        let l = calibrate::measure_turn(&sp, Side::Left, angle);
        let r = calibrate::measure_turn(&sp, Side::Right, angle);
        // Measured (docs/physics.md): within 1.0° up to 90°, 1.3° short at 135° and 9.5° at
        // 180° (composed of two turns); the thresholds are about twice that.
        let tol = match angle as u32 {
            0..=90 => 2.0,
            91..=135 => 3.0,
            _ => 16.0,
        };
        for t in [&l, &r] {
            assert!(
                (t.achieved_deg - angle).abs() <= tol,
                "{} turn of {angle}° achieved {:.1}°",
                t.side,
                t.achieved_deg
            );
            assert!(
                t.springback_deg.abs() <= 7.5,
                "{} {angle}° turn drifted {:.1}° after",
                t.side,
                t.springback_deg
            );
        }
        assert!(
            (l.achieved_deg - r.achieved_deg).abs() <= 2.0,
            "{angle}°: left {:.1} right {:.1}",
            l.achieved_deg,
            r.achieved_deg
        );
    }
}

#[test]
fn pitch_brake_and_balance_controllers_work() {
    let sp = default_species();
    let up = calibrate::measure_pitch(&sp, true);
    let down = calibrate::measure_pitch(&sp, false);
    assert!(up.depth_rate_bl_per_s > 0.02, "pitch up rose at {:.3} BL/s", up.depth_rate_bl_per_s);
    assert!(down.depth_rate_bl_per_s < -0.02, "pitch down sank at {:.3} BL/s", down.depth_rate_bl_per_s);

    let coast = calibrate::stopping_distance(&sp, false);
    let brake = calibrate::stopping_distance(&sp, true);
    assert!(brake < 0.5 * coast, "brake {brake:.2} BL vs coast {coast:.2} BL");

    let mut balanced: f64 = 0.0;
    for side in [Side::Left, Side::Right] {
        let t = calibrate::measure_turn(&sp, side, 90.0);
        // Measured 0.1° (0.4° at two iterations a step): the bound is the docs' 1°.
        assert!(t.max_roll_deg <= 1.0, "roll reached {:.1}° in a 90° turn", t.max_roll_deg);
        balanced = balanced.max(t.max_roll_deg);
    }
    // Without the balance controller the same turn rolls more: the controller does the work.
    let mut s = calibrate::cruising(&sp, 0.5);
    s.motor.balance = false;
    let motor = s.species.motor.clone();
    s.motor.request_turn(&motor, 90.0);
    let mut unbalanced: f64 = 0.0;
    while s.motor.turning() {
        s.step();
        unbalanced = unbalanced.max(BodyFrame::of(&s.species.body, &s.body).roll().abs().to_degrees());
    }
    assert!(unbalanced > 1.5 * balanced, "roll without balance {unbalanced:.1}°, with {balanced:.1}°");
}

/// A fish pitched nose up and turning answers a full pitch-down command: its pitch falls
/// back through level. (While turning the balance controller rolls the fins hard one way and
/// the other; if that correction drove one fin onto its stop, the fully raised fin's lift won
/// and the fish kept pitching up under a full pitch-down command.)
#[test]
fn a_fish_pitched_up_while_turning_pitches_down_when_told() {
    let sp = default_species();
    let mut s = calibrate::cruising(&sp, 0.5);
    let motor = s.species.motor.clone();
    let pitch = |s: &Swimmer| BodyFrame::of(&s.species.body, &s.body).pitch();
    let turn = |s: &mut Swimmer| {
        if !s.motor.turning() {
            s.motor.request_turn(&motor, 45.0);
        }
    };
    // Turning left all the while: 5 s nose up, then nose down.
    s.motor.pitch = 1.0;
    for _ in 0..(5.0 / s.dt()).round() as usize {
        turn(&mut s);
        s.step();
    }
    let (start, mut roll) = (pitch(&s), 0.0f64);
    s.motor.pitch = -1.0;
    let mut level_at = None;
    for k in 0..(10.0 / s.dt()).round() as usize {
        turn(&mut s);
        s.step();
        roll = roll.max(BodyFrame::of(&s.species.body, &s.body).roll().abs());
        if pitch(&s) < 0.0 {
            level_at = Some(k as f64 * s.dt());
            break;
        }
    }
    eprintln!("pitched up to {start:.2} rad; level after {level_at:?} s; largest roll {roll:.2} rad");
    assert!(start > 0.3, "5 s of pitching up reached only {start:.2} rad");
    // Measured: level 2.1 s after the command, from 0.82 rad (8.6 s, from 0.90 rad, when the
    // roll correction could put both fins on their stops).
    assert!(level_at.is_some_and(|t| t < 4.0), "still pitched up 10 s later (from {start:.2} rad)");
}

#[test]
fn the_c_start_swings_the_head_round_by_muscles_alone() {
    // Measured: 107.5° (left) and 112.7° (right) from a cruise at half speed, 112.8° from
    // rest, 90° reached at 0.18–0.20 s, the C-start over at 0.22 s; roll ≤ 0.1°. The bounds
    // are about twice the spread of the three.
    let sp = default_species();
    let runs = [
        calibrate::measure_c_start(&sp, Side::Left, 0.5),
        calibrate::measure_c_start(&sp, Side::Right, 0.5),
        calibrate::measure_c_start(&sp, Side::Left, 0.0),
    ];
    for c in &runs {
        eprintln!("{c:?}");
        assert!(c.angle_deg > 95.0 && c.angle_deg < 125.0, "{c:?}");
        assert!(c.time_to_90_s.is_some_and(|t| t < 0.25), "{c:?}");
        assert!(c.duration_s < 0.25, "{c:?}");
        assert!(c.max_roll_deg < 2.0, "{c:?}");
    }
    assert!((runs[0].angle_deg - runs[1].angle_deg).abs() < 11.0, "left and right differ");
    // Asked to turn 180°, stage 1 lasts 0.2 s and turns it right round. Measured: 171.8°
    // (left) and 171.3° (right) from half speed, 175.7° from rest, 90° at the same 0.18–0.20 s;
    // the bounds are about twice the spread.
    for (side, v) in [(Side::Left, 0.5), (Side::Right, 0.5), (Side::Left, 0.0)] {
        let c = calibrate::measure_c_start_by(&sp, side, v, Some(180.0));
        eprintln!("asked 180°: {c:?}");
        assert!((c.stage1_s - 0.2).abs() < 1e-9, "{c:?}");
        assert!(c.angle_deg > 164.0 && c.angle_deg < 184.0, "{c:?}");
        assert!(c.time_to_90_s.is_some_and(|t| t < 0.25), "{c:?}");
        assert!(c.max_roll_deg < 2.0, "{c:?}");
    }
    // The white muscle does it: the same contractions with the red muscle springs alone
    // turn the head about half as far (measured 52°) and never reach 90°.
    let mut p = sp.body.params.clone();
    p.white_muscle = 0.0;
    let red = Species { body: BodyModel::new(p, sp.body.length, sp.body.integrator), ..sp.clone() };
    let c = calibrate::measure_c_start(&red, Side::Left, 0.5);
    eprintln!("red muscle alone: {c:?}");
    assert!(c.angle_deg < 70.0 && c.time_to_90_s.is_none(), "{c:?}");
}

#[test]
fn flat_plate_fins_lift_pay_drag_and_steer_the_plate_preset() {
    use shoal::hydro::fin_coefficients;
    // The plate's coefficients: no normal force edge-on, the body's own law broadside, friction
    // drag at any angle.
    let (c0, f0) = fin_coefficients(0.0);
    let (c90, _) = fin_coefficients(std::f64::consts::FRAC_PI_2);
    assert_eq!(c0, 0.0);
    assert!((c90 - 1.0).abs() < 1e-12, "{c90}");
    assert!(f0 > 0.0);
    let plate = Species::preset_species(Preset::Plate);
    let lateral = default_species();
    // Drag is always paid: fins held level cost the plate fish top speed (measured 1.028
    // against 1.074 BL/s), by no more than 10%.
    let vp = calibrate::measure_swim(&plate, 1.0).speed_bl_per_s;
    let vl = calibrate::measure_swim(&lateral, 1.0).speed_bl_per_s;
    eprintln!("top speed: plate fins {vp:.3}, lateral law {vl:.3} BL/s");
    assert!(vp < vl && vp > 0.9 * vl, "{vp} vs {vl}");
    // Its own calibration: 90° turns within ±7° (measured 90.0° and 89.1°), pitch up and down
    // (+0.185 and −0.195 BL/s), braking in under half the coasting distance (1.64 against
    // 10.65 BL), roll in a 90° turn ≤ 2° (0.1°).
    for side in [Side::Left, Side::Right] {
        let t = calibrate::measure_turn(&plate, side, 90.0);
        assert!((t.achieved_deg - 90.0).abs() < 7.0, "{side:?}: {:.1}°", t.achieved_deg);
        assert!(t.max_roll_deg < 2.0, "{side:?}: roll {:.1}°", t.max_roll_deg);
    }
    let up = calibrate::measure_pitch(&plate, true).depth_rate_bl_per_s;
    let down = calibrate::measure_pitch(&plate, false).depth_rate_bl_per_s;
    assert!(up > 0.1 && down < -0.1, "{up} {down}");
    let coast = calibrate::stopping_distance(&plate, false);
    let brake = calibrate::stopping_distance(&plate, true);
    assert!(brake < 0.5 * coast, "{brake} vs {coast}");
}

/// A fish's own swim gain (a gene in a world with life) scales its swim-MC's contraction
/// amplitudes: at the same speed command a wider sweep of the tail swims faster, a narrower
/// one slower, through the muscles and the water alone.
#[test]
fn a_fish_with_a_higher_swim_gain_swims_faster_at_the_same_command() {
    let sp = default_species();
    let bl = sp.body.length;
    let speed_at = |gain: f64| {
        let mut s = Swimmer::new(sp.clone());
        s.motor.speed = 0.6;
        s.motor.swim_gain = gain;
        s.run_for(8.0, |_| {});
        let start = s.frame().com;
        s.run_for(6.0, |_| {});
        assert!(s.finite(), "gain {gain}: the body went non-finite");
        (s.frame().com - start).length() / 6.0 / bl
    };
    let [slow, unit, fast] = [0.7, 1.0, 1.3].map(speed_at);
    // The calibrated speed at 0.6 (docs/physics.md) is about 0.6 BL/s; each 30% of amplitude
    // is measured to change it by well over a tenth.
    eprintln!("swim gain 0.7: {slow:.3}, 1: {unit:.3}, 1.3: {fast:.3} BL/s at command 0.6");
    assert!(slow < 0.92 * unit && fast > 1.08 * unit, "0.7: {slow:.3}, 1: {unit:.3}, 1.3: {fast:.3} BL/s");
}

/// The energy bound judges a fish in the water's frame: a fish swimming in a uniform current
/// is, to the water, the same fish swimming in still water, so the two must be clamped on
/// the same steps and keep the same shape. (With the allowance reckoned in the ground frame,
/// as it was, the drifting fish was clamped 127 times against 130, and after the 20 s its
/// shape was 0.02 BL from the other's.) At two local/global iterations a step, where the
/// bound clamps about five times a second at full speed: at the default three it clamps
/// too rarely (none in these 20 s) for the comparison to show anything.
#[test]
fn the_energy_bound_clamps_a_fish_in_a_current_as_in_still_water() {
    // In double precision: the single stage rounds the velocities it is given (`v` of a fish
    // drifting in the current is larger), so the two fishes differ by its rounding, not by
    // the allowance's frame, which is what this test is about.
    let mut integrator = IntegratorConfig::default();
    integrator.iterations = 2;
    integrator.single_precision = false;
    let sp = Species::from_preset("shoal", Preset::Shoal, 1.0, integrator);
    let start = calibrate::cruising(&sp, 1.0);
    // 0.3 body lengths a second across and along its course: the generator's strongest.
    let u = DVec3::new(0.2, 0.22, 0.0) * sp.body.length;
    let mut still = start.clone();
    let mut drift = start.clone();
    drift.current = u;
    for v in drift.body.v.iter_mut() {
        *v += u;
    }
    let (c0, n0) = (still.body.energy.clamps, still.body.energy.removed);
    let mut worst: f64 = 0.0;
    for _ in 0..1200 {
        still.step();
        drift.step();
        let (ca, cb) = (still.frame().com, drift.frame().com);
        for i in 0..NODES {
            worst = worst.max(((still.body.x[i] - ca) - (drift.body.x[i] - cb)).length());
        }
    }
    let clamps = (still.body.energy.clamps - c0, drift.body.energy.clamps - c0);
    let removed = (still.body.energy.removed - n0, drift.body.energy.removed - n0);
    eprintln!("20 s at full speed, still water and current: {clamps:?} clamps, {removed:?} J removed; shapes differ by {worst:.2e} BL");
    // Measured: the same clamps, the removed energy and the shape equal to round-off.
    assert!(clamps.0 > 0, "the bound never clamped: the test shows nothing");
    assert_eq!(clamps.0, clamps.1, "clamped on other steps in the current");
    assert!((removed.0 - removed.1).abs() <= 1e-6 * removed.0, "{removed:?}");
    assert!(worst < 1e-9 * sp.body.length, "shapes differ by {worst:e}");
}
