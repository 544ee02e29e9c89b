//! Calibration: runs the motor controllers on one fish in still water and measures what
//! they do (DESIGN §4: "calibration is code, not folklore").
//!
//! All figures are measured, never assumed: speeds from the centre of mass, tail amplitude
//! and frequency from the tail tip in a frame that follows the beat-averaged heading, turn
//! angles from the beat-averaged heading before and after.

use std::f64::consts::PI;

use glam::DVec3;
use serde::{Deserialize, Serialize};

pub use super::motor_params;
use super::{MotorState, TurnParams, TURN_KEYS_DEG};
use crate::body::integrate::External;
use crate::body::topology::{Side, NODES, TAIL_BOTTOM, TAIL_TOP};
use crate::body::{self, BodyFrame, BodyState, EnergyBound, Preset, StepScratch};
use crate::hydro::fish_forces;
use crate::species::Species;

/// One fish alone in still water, stepped exactly as the world steps it.
#[derive(Debug, Clone)]
pub struct Swimmer {
    /// The fish's species: its body model, motor parameters and traits.
    pub species: Species,
    /// The fish's body state.
    pub body: BodyState,
    /// The motor controllers' commands and clocks; set `speed`, `pitch`, `brake` or request a
    /// turn to drive it.
    pub motor: MotorState,
    /// Simulated time since [`Swimmer::new`], seconds.
    pub time: f64,
    /// Steps taken since [`Swimmer::new`].
    pub steps: u64,
    forces: External,
    scratch: StepScratch,
    /// When set, steps with the reference integrator at this many sub-steps per step.
    pub reference_substeps: Option<usize>,
    /// When set, the pectoral fins are held flat (neutral, no yaw, no brake) whatever the
    /// motor controllers command: what the muscles do alone.
    pub fins_flat: bool,
    /// A uniform current the fish swims in, world units per second (zero: still water, as
    /// every calibration figure is measured).
    pub current: DVec3,
}

impl Swimmer {
    /// A fish at rest at the origin heading along +x.
    pub fn new(species: Species) -> Self {
        let body = species.body.spawn(DVec3::ZERO, DVec3::X);
        Self {
            species,
            body,
            motor: MotorState::default(),
            time: 0.0,
            steps: 0,
            forces: External::default(),
            scratch: StepScratch::default(),
            reference_substeps: None,
            fins_flat: false,
            current: DVec3::ZERO,
        }
    }

    /// The time step of the species' integrator, seconds.
    pub fn dt(&self) -> f64 {
        self.species.body.integrator.dt
    }

    /// One step: motor, forces, integrate.
    pub fn step(&mut self) {
        let sp = &self.species;
        let frame = BodyFrame::of(&sp.body, &self.body);
        let dt = self.dt();
        let fins = super::motor_step(
            &sp.motor,
            &sp.body,
            &mut self.motor,
            &frame,
            dt,
            &mut self.body.contraction,
            &mut self.body.white,
        );
        let fins = if self.fins_flat { crate::hydro::FinCommand::default() } else { fins };
        match self.reference_substeps {
            None => {
                fish_forces(&sp.body, &self.body, &fins, self.current, Some(dt), &mut self.forces);
                body::step(&sp.body, &mut self.body, &self.forces, &mut self.scratch);
            }
            Some(n) => {
                let (contraction, white, current) = (self.body.contraction, self.body.white, self.current);
                let mut ext = External::default();
                body::step_reference(&sp.body, &mut self.body, n, |x, v, f| {
                    let st = BodyState { x: *x, v: *v, contraction, white, energy: Default::default() };
                    fish_forces(&sp.body, &st, &fins, current, None, &mut ext);
                    for i in 0..NODES {
                        f[i] = ext.force[i] + ext.fins[i];
                    }
                });
            }
        }
        self.steps += 1;
        self.time += dt;
    }

    /// The body's own frame now.
    pub fn frame(&self) -> BodyFrame {
        BodyFrame::of(&self.species.body, &self.body)
    }

    /// Midpoint of the two caudal-fin tips.
    pub fn tail_tip(&self) -> DVec3 {
        (self.body.x[TAIL_TOP] + self.body.x[TAIL_BOTTOM]) * 0.5
    }

    /// Angle between the caudal fin and the peduncle, radians.
    pub fn fin_bend(&self) -> f64 {
        let x = &self.body.x;
        let ring_c = |r: usize| {
            let o = crate::body::topology::ring(r);
            (x[o] + x[o + 1] + x[o + 2] + x[o + 3]) * 0.25
        };
        let (r4, r5) = (ring_c(3), ring_c(4));
        (r5 - r4).angle_between(self.tail_tip() - r5)
    }

    /// The energy bound's clamps since the fish was made.
    pub fn energy_bound(&self) -> EnergyBound {
        EnergyBound::of(&self.body.energy, self.time)
    }

    /// True if every node position and velocity is finite.
    pub fn finite(&self) -> bool {
        self.body.x.iter().chain(self.body.v.iter()).all(|p| p.is_finite())
    }

    /// Runs for `seconds`, calling `each` after every step.
    pub fn run_for(&mut self, seconds: f64, mut each: impl FnMut(&Swimmer)) {
        let n = (seconds / self.dt()).round() as usize;
        for _ in 0..n {
            self.step();
            each(self);
        }
    }
}

/// Swim figures at one swim-MC parameter (field names are part of the CLI's JSON).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SwimFigures {
    /// The swim-MC speed parameter measured, in [0, 1].
    pub param: f64,
    /// Forward speed along the beat-averaged heading, body lengths per second.
    pub speed_bl_per_s: f64,
    /// Sideways drift of the centre of mass, body lengths per second.
    pub drift_bl_per_s: f64,
    /// Tail tip's peak-to-peak lateral excursion at the beat frequency, body lengths.
    pub tail_amp_bl: f64,
    /// Measured tail-beat frequency, Hz.
    pub tail_freq_hz: f64,
    /// Strouhal number f·A/U.
    pub strouhal: f64,
    /// Largest angle between the caudal fin (R5 to the fin tips' midpoint) and the
    /// peduncle (R4 to R5), degrees: how far the fin bends back under the water's load.
    pub fin_bend_max_deg: f64,
    /// The energy bound's clamps over the trial (from rest to the end of the measurement).
    pub energy_bound: EnergyBound,
}

/// Turn figures (field names are part of the CLI's JSON).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TurnFigures {
    /// `"left"` or `"right"`.
    pub side: String,
    /// The turn angle asked of the turn-MC, degrees.
    pub requested_deg: f64,
    /// Change of the beat-averaged heading from before the turn to just after it, degrees
    /// (towards the turn positive).
    pub achieved_deg: f64,
    /// The same turn with the pectoral fins held flat from the request on (the muscles
    /// alone), degrees; filled in by [`calibrate`].
    pub fins_flat_deg: Option<f64>,
    /// Largest roll in the turn with the fins held flat (no balance controller), degrees.
    pub fins_flat_max_roll_deg: Option<f64>,
    /// Steps from the request until the turn-MC finished.
    pub steps: u64,
    /// Change of heading in the 3 s after the turn finished, degrees (towards the turn positive).
    pub springback_deg: f64,
    /// Largest roll during the turn, degrees.
    pub max_roll_deg: f64,
    /// Path of the centre of mass in the horizontal plane during and after the turn, body lengths.
    #[serde(skip)]
    pub path: Vec<(f64, f64)>,
    /// The energy bound's clamps over the trial (the cruise before it included).
    pub energy_bound: EnergyBound,
}

/// C-start figures (field names are part of the CLI's JSON).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CStartFigures {
    /// `"left"` or `"right"`.
    pub side: String,
    /// The swim-MC parameter the fish cruised at before (0: at rest).
    pub from_speed: f64,
    /// The turn asked of it, degrees, which sets its stage 1 (`None`: the shortest stage 1).
    #[serde(default)]
    pub requested_deg: Option<f64>,
    /// Its stage 1's duration, seconds.
    #[serde(default)]
    pub stage1_s: f64,
    /// Change of the head's heading from the beat-averaged heading before to the end of the
    /// C-start, degrees (towards the turn positive).
    pub angle_deg: f64,
    /// Seconds from the request to the end of the counter-stroke.
    pub duration_s: f64,
    /// Seconds from the request until the head had first turned 90°, if it did.
    pub time_to_90_s: Option<f64>,
    /// Largest heading change during the C-start, degrees.
    pub max_angle_deg: f64,
    /// Direction of the centre of mass's travel over the 0.5 s after the C-start, against the
    /// heading before, degrees (towards the turn positive).
    pub travel_deg: f64,
    /// Speed of the centre of mass over those 0.5 s, body lengths per second.
    pub speed_after_bl_per_s: f64,
    /// Largest roll during the C-start, degrees.
    pub max_roll_deg: f64,
    /// Change of the body's axis (ring R1's centre against ring R5's, so not the head alone)
    /// from before the C-start to its end, degrees (towards the turn positive): how far the
    /// fish itself turned, where `angle_deg` is the head's.
    #[serde(default)]
    pub axis_deg: f64,
    /// The same 1.5 s after the C-start's end (the swim-MC at full speed meanwhile), degrees.
    #[serde(default)]
    pub axis_after_deg: f64,
    /// Seconds of those 1.5 s in which the body was folded onto itself: its head (the snout
    /// against ring R2) pointing more than 90° away from its tail (ring R3 against ring R5).
    #[serde(default)]
    pub folded_s: f64,
}

/// The body's axis in the horizontal plane (ring R1's centre against ring R5's) and whether
/// the body is folded ([`crate::body::frame::folded`]).
fn axis_and_fold(s: &Swimmer) -> (f64, bool) {
    use crate::body::frame::{folded, ring_mean};
    let x = &s.body.x;
    let axis = ring_mean(x, 0) - ring_mean(x, 4);
    (axis.y.atan2(axis.x), folded(x))
}

/// Measures one C-start to `side` from a cruise at swim-MC(`from_speed`) (from rest at 0);
/// the swim-MC is set to full speed when the C-start begins, as the escaping routine does.
pub fn measure_c_start(species: &Species, side: Side, from_speed: f64) -> CStartFigures {
    measure_c_start_by(species, side, from_speed, None)
}

/// [`measure_c_start`] of the C-start asked to turn `requested_deg`
/// ([`crate::motor::MotorState::request_c_start_by`]; `None`: the shortest stage 1).
pub fn measure_c_start_by(
    species: &Species,
    side: Side,
    from_speed: f64,
    requested_deg: Option<f64>,
) -> CStartFigures {
    let mut s = if from_speed > 0.0 { cruising(species, from_speed) } else { Swimmer::new(species.clone()) };
    let (before, axis_before) = if from_speed > 0.0 {
        // The axis swings with the beat as the head does: averaged over the same beat.
        let period = beat_period(species, from_speed);
        // (A copy of the swimmer steps through the same beat: the stepping is deterministic.)
        let (mut sx, mut sy) = (0.0, 0.0);
        s.clone().run_for(period, |p| {
            let a = axis_and_fold(p).0;
            sx += a.cos();
            sy += a.sin();
        });
        (beat_heading(&mut s, period, 0.0), sy.atan2(sx))
    } else {
        s.run_for(1.0, |_| {});
        (s.frame().yaw(), axis_and_fold(&s).0)
    };
    s.motor.speed = 1.0;
    let motor = s.species.motor.clone();
    s.motor.request_c_start_by(&motor, side, requested_deg.unwrap_or(0.0));
    let stage1 = s.motor.c_start.map_or(0.0, |c| c.stage1);
    let t0 = s.time;
    let mut heading = before;
    // The body's axis, followed step by step (unwrapped) through the C-start and after.
    let mut axis_end = axis_before;
    let (mut max_angle, mut max_roll, mut t90): (f64, f64, Option<f64>) = (0.0, 0.0, None);
    let limit = (10.0 / s.dt()) as u64;
    let mut steps = 0;
    while s.motor.c_start.is_some() && steps < limit {
        s.step();
        steps += 1;
        let f = s.frame();
        heading = unwrap_near(f.yaw(), heading);
        axis_end = unwrap_near(axis_and_fold(&s).0, axis_end);
        let a = (heading - before).to_degrees() * side.sign();
        max_angle = max_angle.max(a);
        max_roll = max_roll.max(f.roll().abs());
        if t90.is_none() && a >= 90.0 {
            t90 = Some(s.time - t0);
        }
    }
    let angle = (heading - before).to_degrees() * side.sign();
    let duration = s.time - t0;
    let c0 = s.frame().com;
    let (mut axis, mut folded) = (axis_end, 0.0);
    let mut follow = |p: &Swimmer| {
        let (a, f) = axis_and_fold(p);
        axis = unwrap_near(a, axis);
        folded += if f { p.dt() } else { 0.0 };
    };
    s.run_for(0.5, &mut follow);
    let d = s.frame().com - c0;
    s.run_for(1.0, &mut follow);
    let travel = unwrap_near(d.y.atan2(d.x), before + angle.to_radians() * side.sign());
    CStartFigures {
        side: match side {
            Side::Left => "left".into(),
            Side::Right => "right".into(),
        },
        from_speed,
        requested_deg,
        stage1_s: stage1,
        angle_deg: angle,
        duration_s: duration,
        time_to_90_s: t90,
        max_angle_deg: max_angle,
        travel_deg: (travel - before).to_degrees() * side.sign(),
        speed_after_bl_per_s: DVec3::new(d.x, d.y, 0.0).length() / 0.5 / species.body.length,
        max_roll_deg: max_roll.to_degrees(),
        axis_deg: (axis_end - axis_before).to_degrees() * side.sign(),
        axis_after_deg: (axis - axis_before).to_degrees() * side.sign(),
        folded_s: folded,
    }
}

/// Pitch figures: the depth rate under a full ascend or descend command (field names are part
/// of the CLI's JSON).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PitchFigures {
    /// `"up"` or `"down"`.
    pub dir: String,
    /// Rate of change of depth of the centre of mass (up positive), body lengths per second.
    pub depth_rate_bl_per_s: f64,
}

/// Stopping distances from full-speed cruise, coasting and braking (field names are part of
/// the CLI's JSON).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct BrakeFigures {
    /// Distance travelled after the muscles stop, fins folded, body lengths.
    pub coast_distance_bl: f64,
    /// The same with the brake (fins at γ = π), body lengths.
    pub brake_distance_bl: f64,
}

/// How well the balance controller keeps the fish upright (field names are part of the CLI's
/// JSON).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct BalanceFigures {
    /// Largest roll during the 90° turns, left or right, degrees.
    pub max_roll_deg_during_90_turn: f64,
}

/// Everything `shoal calibrate` reports.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CalibrationReport {
    /// The body preset calibrated.
    pub preset: Preset,
    /// The species' body length, metres.
    pub body_length: f64,
    /// The integrator's time step, seconds.
    pub dt: f64,
    /// Straight swimming at each of [`SWIM_PARAMS`].
    pub swim: Vec<SwimFigures>,
    /// Turns left, then right, at each of [`TURN_ANGLES`].
    pub turns: Vec<TurnFigures>,
    /// C-starts left and right from a cruise at half speed, and left from rest.
    pub c_start: Vec<CStartFigures>,
    /// Full pitch up, then down.
    pub pitch: Vec<PitchFigures>,
    /// Stopping distances without and with the brake.
    pub brake: BrakeFigures,
    /// Roll under the balance controller.
    pub balance: BalanceFigures,
    /// The energy bound over every swim and turn trial together.
    pub energy_bound: EnergyBound,
}

/// Swim parameters reported by calibration.
pub const SWIM_PARAMS: [f64; 5] = [0.2, 0.4, 0.6, 0.8, 1.0];
/// Turn angles reported by calibration, degrees.
pub const TURN_ANGLES: [f64; 6] = [30.0, 45.0, 60.0, 90.0, 135.0, 180.0];

/// Beat period of the gait at `param`, seconds.
fn beat_period(sp: &Species, param: f64) -> f64 {
    1.0 / sp.motor.swim_mc(param).s1.max(1e-6)
}

/// Brings a fresh fish to a steady cruise at `param`: at least 8 s or 12 beats.
pub fn cruising(species: &Species, param: f64) -> Swimmer {
    cruising_with(species, param, None)
}

/// [`cruising`], optionally with the reference integrator.
pub fn cruising_with(species: &Species, param: f64, reference_substeps: Option<usize>) -> Swimmer {
    let mut s = Swimmer::new(species.clone());
    s.reference_substeps = reference_substeps;
    s.motor.speed = param;
    let settle = (12.0 * beat_period(species, param)).max(8.0);
    s.run_for(settle, |_| {});
    s
}

/// Measures straight swimming at swim-MC(`param`).
pub fn measure_swim(species: &Species, param: f64) -> SwimFigures {
    measure_swim_with(species, param, None)
}

/// [`measure_swim`], optionally with the reference integrator.
pub fn measure_swim_with(species: &Species, param: f64, reference_substeps: Option<usize>) -> SwimFigures {
    let mut s = cruising_with(species, param, reference_substeps);
    let period = beat_period(species, param);
    let beats = (6.0 / period).ceil().max(4.0);
    let window = beats * period;
    let bl = species.body.length;
    let start = s.frame();
    let mut heading = DVec3::ZERO;
    let mut samples: Vec<(DVec3, DVec3)> = Vec::new(); // (tail − com, com)
    let mut fin_bend: f64 = 0.0;
    s.run_for(window, |s| {
        let f = s.frame();
        heading += f.forward;
        samples.push((s.tail_tip() - f.com, f.com));
        fin_bend = fin_bend.max(s.fin_bend());
    });
    let end = s.frame();
    let h = DVec3::new(heading.x, heading.y, 0.0).normalize_or_zero();
    let lat = DVec3::Z.cross(h);
    let disp = end.com - start.com;
    let speed = disp.dot(h) / window / bl;
    let drift = disp.dot(lat).abs() / window / bl;
    let lateral: Vec<f64> = samples.iter().map(|(r, _)| r.dot(lat)).collect();
    let freq = zero_crossing_frequency(&lateral, s.dt());
    let amp = fundamental_peak_to_peak(&lateral, s.dt(), freq) / bl;
    SwimFigures {
        param,
        speed_bl_per_s: speed,
        drift_bl_per_s: drift,
        tail_amp_bl: amp,
        tail_freq_hz: freq,
        strouhal: if speed > 0.0 { freq * amp / speed } else { f64::INFINITY },
        fin_bend_max_deg: fin_bend.to_degrees(),
        energy_bound: s.energy_bound(),
    }
}

/// Frequency of a signal from its mean crossings.
pub fn zero_crossing_frequency(x: &[f64], dt: f64) -> f64 {
    if x.len() < 3 {
        return 0.0;
    }
    let mean = x.iter().sum::<f64>() / x.len() as f64;
    let mut first = None;
    let mut last = 0;
    let mut count = 0;
    for i in 1..x.len() {
        if (x[i - 1] - mean) < 0.0 && (x[i] - mean) >= 0.0 {
            if first.is_none() {
                first = Some(i);
            } else {
                count += 1;
            }
            last = i;
        }
    }
    match first {
        Some(f) if count > 0 => count as f64 / ((last - f) as f64 * dt),
        _ => 0.0,
    }
}

/// Peak-to-peak amplitude of the component of `x` at frequency `f` (a one-bin DFT over the
/// whole cycles in the signal), so slow wander does not count as tail beat.
pub fn fundamental_peak_to_peak(x: &[f64], dt: f64, f: f64) -> f64 {
    if f <= 0.0 || x.is_empty() {
        return 0.0;
    }
    let per = 1.0 / (f * dt);
    let cycles = (x.len() as f64 / per).floor().max(1.0);
    let n = ((cycles * per).round() as usize).min(x.len());
    let (mut c, mut s) = (0.0, 0.0);
    for (i, xi) in x[..n].iter().enumerate() {
        let ph = 2.0 * PI * f * i as f64 * dt;
        c += xi * ph.cos();
        s += xi * ph.sin();
    }
    let amp = 2.0 * (c * c + s * s).sqrt() / n as f64;
    2.0 * amp
}

/// Heading averaged over one beat, unwrapped near `near`, radians.
fn beat_heading(s: &mut Swimmer, period: f64, near: f64) -> f64 {
    let mut sum = DVec3::ZERO;
    s.run_for(period, |s| sum += s.frame().forward);
    let y = sum.y.atan2(sum.x);
    unwrap_near(y, near)
}

fn unwrap_near(a: f64, near: f64) -> f64 {
    let mut a = a;
    while a - near > PI {
        a -= 2.0 * PI;
    }
    while a - near < -PI {
        a += 2.0 * PI;
    }
    a
}

/// Measures one turn of `requested_deg` to `side`, from a cruise at half the top speed.
pub fn measure_turn(species: &Species, side: Side, requested_deg: f64) -> TurnFigures {
    measure_turn_with(species, side, requested_deg, false)
}

/// [`measure_turn`], with the pectoral fins held flat from the request on if `fins_flat`.
pub fn measure_turn_with(species: &Species, side: Side, requested_deg: f64, fins_flat: bool) -> TurnFigures {
    let mut s = cruising(species, 0.5);
    let period = beat_period(species, 0.5);
    let before = beat_heading(&mut s, period, 0.0);
    s.fins_flat = fins_flat;
    let signed = requested_deg * side.sign();
    let motor = s.species.motor.clone();
    s.motor.request_turn(&motor, signed);
    let bl = species.body.length;
    let mut steps = 0;
    let mut max_roll: f64 = 0.0;
    let mut path = Vec::new();
    let mut heading = before;
    let limit = (60.0 / s.dt()) as u64;
    while s.motor.turning() && steps < limit {
        s.step();
        steps += 1;
        let f = s.frame();
        max_roll = max_roll.max(f.roll().abs());
        heading = unwrap_near(f.yaw(), heading);
        path.push((f.com.x / bl, f.com.y / bl));
    }
    let after = beat_heading(&mut s, period, heading);
    let mut h = after;
    s.run_for(3.0 - period, |s| {
        let f = s.frame();
        h = unwrap_near(f.yaw(), h);
        path.push((f.com.x / bl, f.com.y / bl));
    });
    let later = beat_heading(&mut s, period, h);
    let achieved = (after - before).to_degrees() * side.sign();
    let springback = (later - after).to_degrees() * side.sign();
    TurnFigures {
        side: match side {
            Side::Left => "left".into(),
            Side::Right => "right".into(),
        },
        requested_deg,
        achieved_deg: achieved,
        fins_flat_deg: None,
        fins_flat_max_roll_deg: None,
        steps,
        springback_deg: springback,
        max_roll_deg: max_roll.to_degrees(),
        path,
        energy_bound: s.energy_bound(),
    }
}

/// Measures the depth rate under a full pitch command from a cruise at half speed.
pub fn measure_pitch(species: &Species, up: bool) -> PitchFigures {
    let mut s = cruising(species, 0.5);
    s.motor.pitch = if up { 1.0 } else { -1.0 };
    s.run_for(1.0, |_| {});
    let z0 = s.frame().com.z;
    let t = 3.0;
    s.run_for(t, |_| {});
    let z1 = s.frame().com.z;
    PitchFigures {
        dir: if up { "up".into() } else { "down".into() },
        depth_rate_bl_per_s: (z1 - z0) / t / species.body.length,
    }
}

/// Distance a fish cruising at full speed travels after its muscles stop, with fins folded
/// or braking, until it moves slower than 1% of its cruise speed (at most 30 s).
pub fn stopping_distance(species: &Species, brake: bool) -> f64 {
    let mut s = cruising(species, 1.0);
    let v0 = body::frame::com_velocity(&s.species.body, &s.body).length();
    s.motor.speed = 0.0;
    s.motor.brake = if brake { 1.0 } else { 0.0 };
    let start = s.frame().com;
    let limit = (30.0 / s.dt()) as usize;
    for _ in 0..limit {
        s.step();
        let v = body::frame::com_velocity(&s.species.body, &s.body).length();
        if v < 0.01 * v0 {
            break;
        }
    }
    (s.frame().com - start).length() / species.body.length
}

/// Finds, by bisection on the hold time, the turn-MC parameter set whose measured turn from
/// half-speed cruise is `target_deg`, starting from `base` (amplitudes, rates and fin yaw
/// fixed). Returns the parameters and the angle they achieve. Turns grow monotonically with
/// the hold, since the bent body keeps swimming along an arc.
pub fn tune_turn(species: &Species, base: TurnParams, target_deg: f64) -> (TurnParams, f64) {
    let measure = |p: TurnParams| {
        let mut sp = species.clone();
        sp.motor.turns = [p; 4];
        measure_turn(&sp, Side::Left, TURN_KEYS_DEG[0]).achieved_deg
    };
    // Shrink amplitudes if even no hold overshoots.
    let mut p = TurnParams { hold: 0.0, ..base };
    let mut a0 = measure(p);
    let mut scale = 1.0;
    while a0 > target_deg && scale > 0.1 {
        scale *= 0.8;
        p = TurnParams { r0: base.r0 * scale, r1: base.r1 * scale, fin_yaw: base.fin_yaw * scale, ..p };
        a0 = measure(p);
    }
    if a0 >= target_deg {
        return (p, a0);
    }
    let (mut lo, mut hi) = (0.0, 1.0);
    while measure(TurnParams { hold: hi, ..p }) < target_deg && hi < 20.0 {
        lo = hi;
        hi *= 2.0;
    }
    for _ in 0..12 {
        let mid = 0.5 * (lo + hi);
        if measure(TurnParams { hold: mid, ..p }) < target_deg {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let best = TurnParams { hold: 0.5 * (lo + hi), ..p };
    (best, measure(best))
}

/// Runs the whole calibration.
pub fn calibrate(species: &Species, preset: Preset) -> CalibrationReport {
    use rayon::prelude::*;
    let swim: Vec<SwimFigures> = SWIM_PARAMS.par_iter().map(|&p| measure_swim(species, p)).collect();
    let jobs: Vec<(Side, f64)> =
        [Side::Left, Side::Right].iter().flat_map(|&s| TURN_ANGLES.iter().map(move |&a| (s, a))).collect();
    let turns: Vec<TurnFigures> = jobs
        .par_iter()
        .map(|&(s, a)| {
            let flat = measure_turn_with(species, s, a, true);
            TurnFigures {
                fins_flat_deg: Some(flat.achieved_deg),
                fins_flat_max_roll_deg: Some(flat.max_roll_deg),
                ..measure_turn(species, s, a)
            }
        })
        .collect();
    // The shortest C-start, and the one asked to turn the fish right round.
    let round = Some(180.0);
    let c_start: Vec<CStartFigures> = [
        (Side::Left, 0.5, None),
        (Side::Right, 0.5, None),
        (Side::Left, 0.0, None),
        (Side::Left, 0.5, round),
        (Side::Right, 0.5, round),
        (Side::Left, 0.0, round),
    ]
    .par_iter()
    .map(|&(side, v, a)| measure_c_start_by(species, side, v, a))
    .collect();
    let pitch = vec![measure_pitch(species, true), measure_pitch(species, false)];
    let (coast, brake) =
        rayon::join(|| stopping_distance(species, false), || stopping_distance(species, true));
    let max_roll =
        turns.iter().filter(|t| t.requested_deg == 90.0).map(|t| t.max_roll_deg).fold(0.0, f64::max);
    CalibrationReport {
        preset,
        body_length: species.body.length,
        dt: species.body.integrator.dt,
        pitch,
        brake: BrakeFigures { coast_distance_bl: coast, brake_distance_bl: brake },
        balance: BalanceFigures { max_roll_deg_during_90_turn: max_roll },
        energy_bound: EnergyBound::sum(
            swim.iter().map(|f| &f.energy_bound).chain(turns.iter().map(|t| &t.energy_bound)),
        ),
        swim,
        turns,
        c_start,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn signal_measures_recover_a_known_sinusoid() {
        // 1.7 Hz, peak-to-peak 0.3, on a slow drift and an offset: the measures must ignore both.
        let dt = 1.0 / 60.0;
        let x: Vec<f64> = (0..600)
            .map(|i| {
                let t = i as f64 * dt;
                0.15 * (2.0 * PI * 1.7 * t + 0.4).sin() + 0.02 * (2.0 * PI * 0.05 * t).sin() + 0.3
            })
            .collect();
        let f = zero_crossing_frequency(&x, dt);
        assert!((f - 1.7).abs() < 0.02, "frequency {f}");
        let a = fundamental_peak_to_peak(&x, dt, f);
        assert!((a - 0.3).abs() < 0.01, "peak-to-peak {a}");
    }

    /// The C-start figures' instrument: on a fish cruising straight at full speed the body's
    /// axis stays near the beat-averaged heading, nearer than the head that swings with each
    /// beat (measured: within 4.6°, the head within 15.6°; bound 10°), and the body is never
    /// folded.
    #[test]
    fn the_body_axis_follows_the_heading_of_a_straight_swimmer() {
        let sp = Species::default_species();
        let mut s = cruising(&sp, 1.0);
        let before = beat_heading(&mut s, beat_period(&sp, 1.0), 0.0);
        let (mut axis_swing, mut head_swing, mut folded) = (0.0f64, 0.0f64, 0);
        s.run_for(3.0, |p| {
            let (axis, fold) = axis_and_fold(p);
            axis_swing = axis_swing.max((unwrap_near(axis, before) - before).abs().to_degrees());
            head_swing = head_swing.max((unwrap_near(p.frame().yaw(), before) - before).abs().to_degrees());
            folded += usize::from(fold);
        });
        eprintln!("axis within {axis_swing:.1}°, head within {head_swing:.1}° of the beat-averaged heading");
        assert!(axis_swing < 10.0 && axis_swing < head_swing, "axis {axis_swing}°, head {head_swing}°");
        assert_eq!(folded, 0);
    }

    /// A turn-MC bends the body without folding it: over the 6 s from asking a cruise at half
    /// speed for a 90° turn, each way, the head never points more than 90° from the tail
    /// (measured: not once), where a C-start folds it (`CStartFigures::folded_s`).
    #[test]
    fn a_turn_never_folds_the_body() {
        let sp = Species::default_species();
        for side in [Side::Left, Side::Right] {
            let mut s = cruising(&sp, 0.5);
            let motor = s.species.motor.clone();
            s.motor.request_turn(&motor, 90.0 * side.sign());
            let mut folded = 0;
            s.run_for(6.0, |p| folded += usize::from(axis_and_fold(p).1));
            assert_eq!(folded, 0, "{side:?}");
        }
    }
}
