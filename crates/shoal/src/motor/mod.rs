//! Motor controllers (paper §2.3, §2.4): parameterized procedures that turn "swim at this
//! speed", "turn 45° left", "pitch up", "brake" into muscle contractions and fin angles.
//!
//! - **swim-MC(speed) → {r1, s1, r2, s2}**: contraction amplitude and frequency of the
//!   anterior (gap 2) and posterior (gap 3) swimming segments; the posterior segment lags
//!   180° behind, opposite sides are exactly out of phase.
//! - **left/right turn-MC(angle) → {r0, s0, r1, s1}**: quick contraction of one side of the
//!   turning segments (gaps 1 and 2) at rates s0, s1 up to amplitudes r0, r1, then a slower
//!   release; four calibrated parameter sets for 30°, 45°, 60°, 90° are interpolated (the
//!   steering map) and turns over 90° are composed of equal turns of at most 90°.
//! - **C-start (fast-start escape)**: one strong contraction of a whole side of the body
//!   (all three muscle gaps) that bends it into a C and swings the head round, then a
//!   counter-stroke of the other side that straightens the body and throws the tail, after
//!   which the swim-MC resumes. Muscle contractions only, no fin force.
//! - **pectoral fins**: ascend, descend, brake (γ = π), and a balance controller that keeps
//!   the fish upright.

pub mod calibrate;

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use serde::{Deserialize, Serialize};

use crate::body::topology::{Side, MUSCLES};
use crate::body::{BodyFrame, BodyModel, BodyState, Preset};
use crate::hydro::{FinCommand, FIN_GAMMA_MAX, FIN_GAMMA_MIN};

/// Swim-MC gait parameters: contraction amplitude (fraction of the muscle's range) and
/// frequency (Hz) of the anterior and posterior swimming segments.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Gait {
    /// Anterior (gap 2) contraction amplitude, fraction of the muscle's range in [0, 1].
    pub r1: f64,
    /// Anterior (gap 2) frequency, Hz.
    pub s1: f64,
    /// Posterior (gap 3) contraction amplitude, fraction of the muscle's range in [0, 1].
    pub r2: f64,
    /// Posterior (gap 3) frequency, Hz.
    pub s2: f64,
}

/// One turn-MC parameter set: contraction amplitudes r0 (gap 1) and r1 (gap 2) reached at
/// rates s0, s1 (amplitude per second), plus the pectoral yaw assist used for large turns.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TurnParams {
    /// Gap 1 contraction amplitude, fraction of the muscle's range in [0, 1].
    pub r0: f64,
    /// Gap 1 contraction rate, amplitude per second.
    pub s0: f64,
    /// Gap 2 contraction amplitude, fraction of the muscle's range in [0, 1].
    pub r1: f64,
    /// Gap 2 contraction rate, amplitude per second.
    pub s1: f64,
    /// Pectoral yaw deflection in [0, 1] held while the muscles are contracted (§2.4: "when
    /// the fin angles differ the fish yaws").
    pub fin_yaw: f64,
    /// Seconds the contraction is held at its peak before release.
    pub hold: f64,
}

/// The C-start motor controller's parameters (a fast-start escape, Domenici & Blake 1997):
/// stage 1 contracts one side of every muscle gap towards `bend` (gap 1, 2, 3) at once,
/// reaching it in `rise` seconds, the other side relaxed, for `stage1` seconds; stage 2 (the
/// counter-stroke) relaxes that side and contracts the other towards `counter`, reaching it in
/// `rise`, for `stage2` seconds. The swim gait is suspended throughout.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CStartParams {
    /// Stage 1 contraction of gaps 1, 2, 3 on the turning side, fractions of the muscles' range.
    pub bend: [f64; 3],
    /// Stage 2 contraction of gaps 1, 2, 3 on the other side, fractions of the muscles' range.
    pub counter: [f64; 3],
    /// Stage 2 contraction of gaps 1, 2, 3 kept on the turning side (at most its stage 1
    /// level), fractions of the muscles' range.
    pub keep: [f64; 3],
    /// Seconds from relaxed to the full contraction of a stage.
    pub rise: f64,
    /// Stage 1 duration, seconds.
    pub stage1: f64,
    /// Stage 2 duration, seconds.
    pub stage2: f64,
    /// Seconds from the start of one C-start before another may begin.
    pub refractory: f64,
    /// Longest stage 1, seconds: a longer stage 1 turns the fish further (Foreman & Eaton
    /// 1993, J Neurosci 13:4101: the escape's angle grows with stage 1's duration); 0 or at
    /// most `stage1`: every C-start has `stage1`.
    #[serde(default)]
    pub stage1_max: f64,
    /// The C-start's measured angles with `stage1` and with `stage1_max`, degrees (its steering
    /// map, linear between them).
    #[serde(default)]
    pub angles_deg: [f64; 2],
}

impl CStartParams {
    /// The same C-start with every duration `k` times as long (for a body whose springs are
    /// k² times softer).
    const fn slowed(self, k: f64) -> Self {
        Self {
            rise: self.rise * k,
            stage1: self.stage1 * k,
            stage1_max: self.stage1_max * k,
            stage2: self.stage2 * k,
            refractory: self.refractory * k,
            ..self
        }
    }
}

/// The C-start of the Shoal and plate presets (their bodies are the same; only the fins differ).
const SHOAL_C_START: CStartParams = CStartParams {
    bend: [1.0, 1.0, 1.0],
    counter: [0.0, 0.0, 1.0],
    keep: [1.0, 1.0, 0.0],
    rise: 0.05,
    stage1: 0.1,
    stage2: 0.1,
    refractory: 2.0,
    // Measured (`shoal calibrate`'s C-starts, left, from rest and from half speed): stage 1
    // of 0.1 s turns 107–113°, 0.15 s 141–146°, 0.2 s 172–176°.
    stage1_max: 0.2,
    angles_deg: [110.0, 174.0],
};

impl CStartParams {
    /// Duration of the whole C-start with stage 1 of `stage1` seconds.
    pub fn duration(&self, stage1: f64) -> f64 {
        stage1 + self.stage2
    }

    /// Stage 1's duration for a turn of `angle_deg`: the steering map between `stage1` and
    /// `stage1_max`, clamped to them.
    pub fn stage1_for(&self, angle_deg: f64) -> f64 {
        let [lo, hi] = self.angles_deg;
        if self.stage1_max <= self.stage1 || hi <= lo {
            return self.stage1;
        }
        let t = ((angle_deg.abs() - lo) / (hi - lo)).clamp(0.0, 1.0);
        self.stage1 + (self.stage1_max - self.stage1) * t
    }

    /// Contraction levels `[gap][side]` (side 0 the turning side) at `t` seconds into a
    /// C-start whose stage 1 lasts `stage1` seconds.
    fn levels(&self, stage1: f64, t: f64) -> [[f64; 2]; 3] {
        let mut level = [[0.0; 2]; 3];
        let ramp = |t: f64| (t / self.rise.max(1e-9)).clamp(0.0, 1.0);
        for g in 0..3 {
            if t < stage1 {
                level[g][0] = self.bend[g] * ramp(t);
            } else if t < self.duration(stage1) {
                level[g][0] = self.keep[g].min(self.bend[g]);
                level[g][1] = self.counter[g] * ramp(t - stage1);
            }
        }
        level
    }
}

/// A C-start in progress.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ActiveCStart {
    /// The side contracted in stage 1, towards which the fish turns.
    pub side: Side,
    /// Seconds since it began.
    pub t: f64,
    /// Its stage 1's duration, seconds (0: [`CStartParams::stage1`]).
    #[serde(default)]
    pub stage1: f64,
}

/// The calibrated motor parameters of a species.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[non_exhaustive]
pub struct MotorParams {
    /// Maximal gait {r̂1, ŝ1, r̂2, ŝ2}: the fastest swimming found by experiment.
    pub max_gait: Gait,
    /// Frequency at speed parameter 0 as a fraction of the maximal frequency; speed parameter p
    /// scales amplitudes by p and frequency from this fraction up to 1.
    pub min_freq_fraction: f64,
    /// Turn-MC parameter sets for 30°, 45°, 60° and 90° (the steering map's keys).
    pub turns: [TurnParams; 4],
    /// Release rate as a fraction of the contraction rate ("restored at a slower rate").
    pub release_ratio: f64,
    /// Fin angle offset from neutral for full ascend/descend, radians.
    pub pitch_angle: f64,
    /// Balance controller gain: fin angle per radian of roll.
    pub balance_roll_gain: f64,
    /// Balance controller gain: fin angle per radian of pitch (when not pitching on purpose).
    pub balance_pitch_gain: f64,
    /// The C-start (fast-start escape).
    pub c_start: CStartParams,
}

/// Keys of the steering map, degrees.
pub const TURN_KEYS_DEG: [f64; 4] = [30.0, 45.0, 60.0, 90.0];

impl MotorParams {
    /// Gait of swim-MC(speed), speed in [0, 1]: amplitudes scale with √speed (thrust grows
    /// with the square of the tail's sweep, so this keeps speed roughly proportional to the
    /// parameter) and frequencies from `min_freq_fraction` of the maximum up to it.
    pub fn swim_mc(&self, speed: f64) -> Gait {
        let p = speed.clamp(0.0, 1.0);
        let g = self.max_gait;
        let a = p.sqrt();
        let ff = if p > 0.0 { self.min_freq_fraction + (1.0 - self.min_freq_fraction) * p } else { 0.0 };
        Gait { r1: g.r1 * a, s1: g.s1 * ff, r2: g.r2 * a, s2: g.s2 * ff }
    }

    /// Turn-MC(angle) for one turn of at most 90°: the steering map, linear between keys and
    /// from zero below 30°.
    pub fn turn_mc(&self, angle_deg: f64) -> TurnParams {
        let a = angle_deg.abs().min(90.0);
        let lerp = |p: &TurnParams, q: &TurnParams, t: f64| TurnParams {
            r0: p.r0 + (q.r0 - p.r0) * t,
            s0: p.s0 + (q.s0 - p.s0) * t,
            r1: p.r1 + (q.r1 - p.r1) * t,
            s1: p.s1 + (q.s1 - p.s1) * t,
            fin_yaw: p.fin_yaw + (q.fin_yaw - p.fin_yaw) * t,
            hold: p.hold + (q.hold - p.hold) * t,
        };
        if a <= TURN_KEYS_DEG[0] {
            let k = self.turns[0];
            // Smaller turns: smaller amplitudes and yaw at the same rates and hold.
            let t = a / TURN_KEYS_DEG[0];
            return TurnParams { r0: k.r0 * t, r1: k.r1 * t, fin_yaw: k.fin_yaw * t, ..k };
        }
        for i in 0..3 {
            if a <= TURN_KEYS_DEG[i + 1] {
                let t = (a - TURN_KEYS_DEG[i]) / (TURN_KEYS_DEG[i + 1] - TURN_KEYS_DEG[i]);
                return lerp(&self.turns[i], &self.turns[i + 1], t);
            }
        }
        self.turns[3]
    }
}

/// A turn in progress.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ActiveTurn {
    /// The side contracted: [`Side::Left`] turns left.
    pub side: Side,
    /// The turn-MC parameters of this turn (from the steering map).
    pub params: TurnParams,
    /// Seconds since the contraction began (negative while waiting for the gait phase).
    pub t: f64,
    /// Further equal turns queued after this one (turns over 90° are composed).
    pub queued: u32,
}

crate::code_enum! {
    /// Which motor controller is driving the body, for display and records.
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
    #[non_exhaustive]
    pub enum ActiveMc {
        /// None: the body coasts.
        Idle = 0 => "idle",
        /// The swim-MC.
        Swim = 1 => "swim",
        /// A turn-MC turning left.
        TurnLeft = 2 => "turn-left",
        /// A turn-MC turning right.
        TurnRight = 3 => "turn-right",
        /// The C-start (fast-start escape).
        CStart = 4 => "c-start",
    }
}

/// A fish's motor state: the commands the behavior stage last gave and the controllers'
/// own clocks. Written by the behavior stage (commands) and the motor stage (clocks).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MotorState {
    /// swim-MC speed parameter in [0, 1].
    pub speed: f64,
    /// Gait phase of the anterior (gap 2) swim segment, radians.
    pub phase1: f64,
    /// Gait phase of the posterior (gap 3) swim segment, radians (starts π behind).
    pub phase2: f64,
    /// The turn in progress, if any.
    pub turn: Option<ActiveTurn>,
    /// Pitch command in [−1, 1]: +1 ascend, −1 descend.
    pub pitch: f64,
    /// Brake command in [0, 1].
    pub brake: f64,
    /// Balance controller on.
    pub balance: bool,
    /// The C-start in progress, if any: it overrides the swim gait and any turn.
    #[serde(default)]
    pub c_start: Option<ActiveCStart>,
    /// Seconds until another C-start may begin (the reflex's refractory time,
    /// [`CStartParams::refractory`], counted from the start of the last).
    #[serde(default)]
    pub c_start_rest: f64,
    /// This fish's own gain on the swim-MC's contraction amplitudes (1: the species'
    /// calibration); a gene in a world with life (`docs/life.md`). Contractions stay in [0, 1].
    #[serde(default = "one")]
    pub swim_gain: f64,
    /// Steering while swimming, in [−1, 1], positive to the left: the idle anterior gap's
    /// muscles on that side contract by `|steer| ×` [`STEER_LEVEL`], the anterior swim
    /// segment's on that side gain `|steer| ×` [`STEER_BIAS`] and the fins yaw by `steer ×`
    /// [`STEER_YAW`], so the head bends and the gait, still beating, swims the body round an
    /// arc. Ignored while a turn-MC or a
    /// C-start runs. The behavior routines set it each step (0 unless one steers).
    #[serde(default)]
    pub steer: f64,
}

impl Default for MotorState {
    fn default() -> Self {
        Self {
            speed: 0.0,
            phase1: 0.0,
            phase2: PI,
            turn: None,
            pitch: 0.0,
            brake: 0.0,
            balance: true,
            c_start: None,
            c_start_rest: 0.0,
            swim_gain: 1.0,
            steer: 0.0,
        }
    }
}

fn one() -> f64 {
    1.0
}

impl MotorState {
    /// Requests a turn of `angle_deg` (positive left, negative right). Over 90° the turn is
    /// composed of ⌈angle/90⌉ equal turns. The contraction starts at the next gait phase 0
    /// (left) or π (right), so that left and right turns are mirror images.
    pub fn request_turn(&mut self, params: &MotorParams, angle_deg: f64) {
        let side = if angle_deg >= 0.0 { Side::Left } else { Side::Right };
        let a = angle_deg.abs();
        let n = (a / 90.0).ceil().max(1.0);
        self.turn = Some(ActiveTurn { side, params: params.turn_mc(a / n), t: -1.0, queued: n as u32 - 1 });
    }

    /// True while a turn (or its composed parts) or a C-start is in progress.
    pub fn turning(&self) -> bool {
        self.turn.is_some() || self.c_start.is_some()
    }

    /// Starts a C-start towards `side` at once, cancelling any turn. The swim gait resumes
    /// after it with a beat of the side that bent first.
    pub fn request_c_start(&mut self, params: &MotorParams, side: Side) {
        self.request_c_start_by(params, side, 0.0);
    }

    /// [`MotorState::request_c_start`] for a turn of about `angle_deg`: its stage 1 from the
    /// C-start's steering map ([`CStartParams::stage1_for`]).
    pub fn request_c_start_by(&mut self, params: &MotorParams, side: Side, angle_deg: f64) {
        self.turn = None;
        self.c_start = Some(ActiveCStart { side, t: 0.0, stage1: params.c_start.stage1_for(angle_deg) });
        self.c_start_rest = params.c_start.refractory;
    }

    /// Whether a C-start may begin now: none is under way and the last one's refractory time
    /// is over.
    pub fn c_start_ready(&self) -> bool {
        self.c_start.is_none() && self.c_start_rest <= 0.0
    }

    /// The controller now driving the muscles.
    pub fn active(&self) -> ActiveMc {
        if self.c_start.is_some() {
            return ActiveMc::CStart;
        }
        match self.turn {
            Some(t) if t.t >= 0.0 => match t.side {
                Side::Left => ActiveMc::TurnLeft,
                Side::Right => ActiveMc::TurnRight,
            },
            _ if self.speed > 0.0 => ActiveMc::Swim,
            _ => ActiveMc::Idle,
        }
    }
}

/// Duration of one turn's contraction, hold and release, seconds.
fn turn_duration(p: &TurnParams, release_ratio: f64) -> f64 {
    let rise0 = p.r0 / p.s0.max(1e-9);
    let rise1 = p.r1 / p.s1.max(1e-9);
    let rise = rise0.max(rise1);
    let fall = rise / release_ratio.max(1e-9);
    rise + p.hold + fall
}

/// Level of a turn contraction at time t: linear rise at rate s to r, hold, slower release.
fn turn_level(r: f64, s: f64, t: f64, hold: f64, rise_all: f64, release_ratio: f64) -> f64 {
    if t < 0.0 || r <= 0.0 {
        return 0.0;
    }
    let rise = r / s.max(1e-9);
    if t < rise {
        return s * t;
    }
    let release_start = rise_all + hold;
    if t < release_start {
        return r;
    }
    (r - s * release_ratio * (t - release_start)).max(0.0)
}

/// The anterior gap's contraction at full steering ([`MotorState::steer`]): the turn-MC's
/// own level there.
pub const STEER_LEVEL: f64 = 0.3;
/// Added to the anterior swim segment's contraction on the steering side at full steering.
pub const STEER_BIAS: f64 = 0.3;
/// The pectoral fins' yaw at full steering.
pub const STEER_YAW: f64 = 1.0;

/// The motor stage for one fish: advances the controllers by `dt`, writes the muscle
/// contractions and the white muscle's recruitment (1 during a C-start, 0 otherwise), and
/// returns the fin command.
pub fn motor_step(
    params: &MotorParams,
    model: &BodyModel,
    ms: &mut MotorState,
    frame: &BodyFrame,
    dt: f64,
    contraction: &mut [f64; MUSCLES],
    white: &mut f64,
) -> FinCommand {
    let gait = params.swim_mc(ms.speed);
    let gait = Gait { r1: gait.r1 * ms.swim_gain, r2: gait.r2 * ms.swim_gain, ..gait };
    let prev1 = ms.phase1;
    ms.phase1 = (ms.phase1 + TAU * gait.s1 * dt).rem_euclid(TAU);
    ms.phase2 = (ms.phase2 + TAU * gait.s2 * dt).rem_euclid(TAU);

    // Gait contraction per (gap, side): gap 1 idle, gap 2 anterior, gap 3 posterior.
    let mut level = [[0.0f64; 2]; 3];
    let s1 = ms.phase1.sin();
    let s2 = ms.phase2.sin();
    level[1] = [gait.r1 * s1.max(0.0), gait.r1 * (-s1).max(0.0)];
    level[2] = [gait.r2 * s2.max(0.0), gait.r2 * (-s2).max(0.0)];

    let mut yaw = 0.0;
    let c_active = ms.c_start.is_some();
    if ms.turn.is_none() && !c_active && ms.steer != 0.0 {
        let side = if ms.steer > 0.0 { 0 } else { 1 };
        let k = ms.steer.abs().min(1.0);
        level[0][side] = k * STEER_LEVEL;
        level[1][side] = (level[1][side] + k * STEER_BIAS).min(1.0);
        yaw = ms.steer.clamp(-1.0, 1.0) * STEER_YAW;
    }
    // The fast-start is driven by the white muscle (Jayne & Lauder 1993, J Comp Physiol A
    // 173:495: white-muscle EMG in both stages of the C-start); steady swimming and turns by
    // the red.
    *white = if c_active { 1.0 } else { 0.0 };
    ms.c_start_rest = (ms.c_start_rest - dt).max(0.0);
    if let Some(turn) = ms.turn.as_mut().filter(|_| !c_active) {
        if turn.t < 0.0 {
            // Wait for the gait phase that makes left and right turns mirror images.
            let target = if turn.side == Side::Left { 0.0 } else { PI };
            let crossed = phase_crossed(prev1, ms.phase1, target) || gait.s1 <= 0.0;
            if crossed {
                turn.t = 0.0;
            }
        }
        if turn.t >= 0.0 {
            let p = turn.params;
            let rise_all = (p.r0 / p.s0.max(1e-9)).max(p.r1 / p.s1.max(1e-9));
            let rr = params.release_ratio;
            let l0 = turn_level(p.r0, p.s0, turn.t, p.hold, rise_all, rr);
            let l1 = turn_level(p.r1, p.s1, turn.t, p.hold, rise_all, rr);
            let (si, oi) = match turn.side {
                Side::Left => (0, 1),
                Side::Right => (1, 0),
            };
            // Contract the turning side; relax the other side of the turning segments.
            let act0 = if p.r0 > 0.0 { l0 / p.r0 } else { 0.0 };
            let act1 = if p.r1 > 0.0 { l1 / p.r1 } else { 0.0 };
            level[0][si] = (level[0][si] + l0).min(1.0);
            level[0][oi] *= 1.0 - act0;
            level[1][si] = (level[1][si] + l1).min(1.0);
            level[1][oi] *= 1.0 - act1;
            let act = act0.max(act1);
            yaw = p.fin_yaw * act * turn.side.sign();
            turn.t += dt;
            if turn.t >= turn_duration(&p, rr) {
                if turn.queued > 0 {
                    turn.queued -= 1;
                    turn.t = -1.0;
                } else {
                    ms.turn = None;
                }
            }
        }
    }

    if let Some(cs) = ms.c_start.as_mut() {
        // The C-start overrides the gait and any turn: muscles only, no fin yaw.
        let stage1 = if cs.stage1 > 0.0 { cs.stage1 } else { params.c_start.stage1 };
        let l = params.c_start.levels(stage1, cs.t);
        let turning = if cs.side == Side::Left { 0 } else { 1 };
        for (g, lv) in level.iter_mut().enumerate() {
            lv[turning] = l[g][0];
            lv[1 - turning] = l[g][1];
        }
        yaw = 0.0;
        cs.t += dt;
        if cs.t >= params.c_start.duration(stage1) {
            // The gait resumes with a beat of the side that bent first, which follows the
            // counter-stroke as the next beat of a swimming fish would.
            ms.phase1 = if cs.side == Side::Left { 0.0 } else { PI };
            ms.phase2 = (ms.phase1 + PI).rem_euclid(TAU);
            ms.c_start = None;
        }
    }

    for (mi, m) in model.muscles.iter().enumerate() {
        let si = if m.side == Side::Left { 0 } else { 1 };
        contraction[mi] = level[m.gap - 1][si].clamp(0.0, 1.0);
    }

    // Pectoral fins: pitch command, balance, brake.
    let mut common = ms.pitch.clamp(-1.0, 1.0) * params.pitch_angle;
    let mut differ = 0.0;
    if ms.balance {
        differ = params.balance_roll_gain * frame.roll();
        if ms.pitch == 0.0 {
            common -= params.balance_pitch_gain * frame.pitch();
        }
    }
    // A fin turns from its neutral π/2 down to π/4 and up to π (its stops, `hydro`'s
    // `FIN_GAMMA_MIN` and `FIN_GAMMA_MAX`): a range not symmetric about neutral. A roll correction
    // that drives one fin onto its stop while the other still has room no longer leaves their mean
    // where the pitch put it: with both on their stops (one at π/4, the other at π) the lift of
    // the fully raised fin wins, and the fish pitches nose up whatever was commanded (measured: a
    // fish pitched up 0.7 rad and turning, rolling ±0.7 rad, kept rising for 6 s under a full
    // pitch-down command). So the common angle (pitch) comes first and the difference (roll) takes
    // the room the common angle leaves before either fin's stop.
    let (lo, hi) = (FIN_GAMMA_MIN - FRAC_PI_2, FIN_GAMMA_MAX - FRAC_PI_2);
    common = common.clamp(lo, hi);
    let room = (hi - common).min(common - lo);
    differ = differ.clamp(-room, room);
    let left = FRAC_PI_2 + common - differ;
    let right = FRAC_PI_2 + common + differ;
    FinCommand { left, right, yaw, brake: ms.brake.clamp(0.0, 1.0) }
}

/// True if the phase went across `target` while advancing from `prev` to `now` (mod 2π).
fn phase_crossed(prev: f64, now: f64, target: f64) -> bool {
    let d_prev = (prev - target).rem_euclid(TAU);
    let d_now = (now - target).rem_euclid(TAU);
    d_now < d_prev
}

/// What drives one fish slot's muscles in the motor stage.
#[derive(Debug, Clone, Copy)]
pub enum Drive<'m> {
    /// An empty slot: nothing.
    Off,
    /// The motor controllers of these parameters on this body model.
    Controllers(&'m MotorParams, &'m BodyModel),
    /// Contractions and fins set by the caller.
    Direct([f64; MUSCLES], FinCommand),
}

/// The motor stage (§2.3, §2.4): each slot's drive turns its [`MotorState`] commands into
/// muscle contractions and a fin command ([`motor_step`]), or applies the caller's own.
/// `poses`: each slot's pose as its body is now, where the caller has measured them (the
/// perceive index's), or `None` to measure each body's frame here. Parallel over fishes.
pub fn motor_stage<'m>(
    bodies: &mut [BodyState],
    motors: &mut [MotorState],
    fins: &mut [FinCommand],
    poses: Option<&[crate::body::frame::Pose]>,
    dt: f64,
    drive: impl Fn(usize) -> Drive<'m> + Sync,
) {
    use rayon::prelude::*;
    bodies.par_iter_mut().zip(motors.par_iter_mut()).zip(fins.par_iter_mut()).enumerate().for_each(
        |(i, ((body, ms), fin))| match drive(i) {
            Drive::Off => {}
            Drive::Controllers(params, model) => {
                let frame = match poses {
                    Some(p) => p[i].frame(),
                    None => BodyFrame::of(model, body),
                };
                *fin = motor_step(params, model, ms, &frame, dt, &mut body.contraction, &mut body.white);
            }
            Drive::Direct(muscles, f) => {
                body.contraction = muscles.map(|c| c.clamp(0.0, 1.0));
                body.white = 0.0;
                *fin = f;
            }
        },
    );
}

/// The calibrated motor parameters of a preset.
pub fn motor_params(preset: Preset) -> MotorParams {
    match preset {
        Preset::Shoal => MotorParams {
            max_gait: Gait { r1: 0.4, s1: 1.7, r2: 0.4, s2: 1.7 },
            min_freq_fraction: 0.8,
            // Tuned by `shoal calibrate --tune`: full bend of the posterior turning segment,
            // a light one of the anterior, pectoral yaw, and a hold that sets the angle.
            turns: [
                TurnParams { r0: 0.3, s0: 4.0, r1: 1.0, s1: 4.0, fin_yaw: 1.0, hold: 0.290 },
                TurnParams { r0: 0.3, s0: 4.0, r1: 1.0, s1: 4.0, fin_yaw: 1.0, hold: 0.826 },
                TurnParams { r0: 0.3, s0: 4.0, r1: 1.0, s1: 4.0, fin_yaw: 1.0, hold: 1.442 },
                TurnParams { r0: 0.3, s0: 4.0, r1: 1.0, s1: 4.0, fin_yaw: 1.0, hold: 3.002 },
            ],
            release_ratio: 0.3,
            pitch_angle: 0.5,
            balance_roll_gain: 6.0,
            balance_pitch_gain: 1.0,
            c_start: SHOAL_C_START,
        },
        // The flat-plate fins (docs/physics.md, "The flat-plate fins"): the balance gains are the
        // Shoal preset's over the plate's lift slope (2.45 times the paper law's per radian),
        // the pitch gain 1 more, since a plate's angle of attack is the body's pitch plus the
        // fin's (a gain of 1 only cancels it); the pitch angle gives the fastest rise of those
        // measured (0.15, 0.2, 0.3, 0.5 rad); a spread fin only slowed the turns (90° → 21°
        // at the Shoal preset's holds, against 53° with the fins flat), so the turns use no fin
        // yaw and their holds are tuned afresh (`shoal calibrate --preset plate --tune`).
        Preset::Plate => MotorParams {
            max_gait: Gait { r1: 0.4, s1: 1.7, r2: 0.4, s2: 1.7 },
            min_freq_fraction: 0.8,
            turns: [
                TurnParams { r0: 0.3, s0: 4.0, r1: 1.0, s1: 4.0, fin_yaw: 0.0, hold: 0.957 },
                TurnParams { r0: 0.3, s0: 4.0, r1: 1.0, s1: 4.0, fin_yaw: 0.0, hold: 2.287 },
                TurnParams { r0: 0.3, s0: 4.0, r1: 1.0, s1: 4.0, fin_yaw: 0.0, hold: 3.692 },
                TurnParams { r0: 0.3, s0: 4.0, r1: 1.0, s1: 4.0, fin_yaw: 0.0, hold: 6.929 },
            ],
            release_ratio: 0.3,
            pitch_angle: 0.3,
            balance_roll_gain: 2.45,
            balance_pitch_gain: 1.41,
            c_start: SHOAL_C_START,
        },
        Preset::Paper => MotorParams {
            max_gait: Gait { r1: 0.35, s1: 0.15, r2: 0.35, s2: 0.15 },
            min_freq_fraction: 0.6,
            turns: [
                TurnParams { r0: 0.3, s0: 0.3, r1: 0.3, s1: 0.3, fin_yaw: 0.0, hold: 1.0 },
                TurnParams { r0: 0.35, s0: 0.3, r1: 0.35, s1: 0.3, fin_yaw: 0.0, hold: 1.0 },
                TurnParams { r0: 0.4, s0: 0.3, r1: 0.4, s1: 0.3, fin_yaw: 0.3, hold: 1.0 },
                TurnParams { r0: 0.4, s0: 0.3, r1: 0.4, s1: 0.3, fin_yaw: 0.6, hold: 2.0 },
            ],
            release_ratio: 0.3,
            pitch_angle: 0.5,
            balance_roll_gain: 2.0,
            balance_pitch_gain: 1.0,
            // The Shoal preset's, slowed by √κ = 10 (the paper's springs are 100× softer).
            c_start: SHOAL_C_START.slowed(10.0),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::body::Preset;

    #[test]
    fn steering_map_interpolates_between_keys() {
        let p = calibrate::motor_params(Preset::Shoal);
        let k45 = p.turns[1];
        let k60 = p.turns[2];
        let mid = p.turn_mc(52.5);
        assert!((mid.hold - 0.5 * (k45.hold + k60.hold)).abs() < 1e-12);
        assert_eq!(p.turn_mc(90.0), p.turns[3]);
        // Below the first key, amplitudes shrink to zero with the angle.
        let small = p.turn_mc(15.0);
        assert!((small.r1 - 0.5 * p.turns[0].r1).abs() < 1e-12);
        assert_eq!(p.turn_mc(0.0).r0, 0.0);
    }

    #[test]
    fn the_c_start_steering_map_sets_stage_one_by_the_angle() {
        let c = calibrate::motor_params(Preset::Shoal).c_start;
        // Linear between the measured angles, clamped to the shortest and longest stage 1.
        assert_eq!(c.stage1_for(0.0), c.stage1);
        assert_eq!(c.stage1_for(c.angles_deg[0]), c.stage1);
        assert!((c.stage1_for(c.angles_deg[1]) - c.stage1_max).abs() < 1e-12);
        assert!((c.stage1_for(270.0) - c.stage1_max).abs() < 1e-12);
        let mid = 0.5 * (c.angles_deg[0] + c.angles_deg[1]);
        assert!((c.stage1_for(-mid) - 0.5 * (c.stage1 + c.stage1_max)).abs() < 1e-12);
        let mut m = MotorState::default();
        m.request_c_start_by(&calibrate::motor_params(Preset::Shoal), Side::Right, 180.0);
        assert_eq!(m.c_start.map(|c| c.stage1), Some(c.stage1_max));
    }

    #[test]
    fn turns_over_ninety_degrees_are_composed() {
        let p = calibrate::motor_params(Preset::Shoal);
        let mut m = MotorState::default();
        m.request_turn(&p, -180.0);
        let t = m.turn.unwrap();
        assert_eq!(t.side, Side::Right);
        assert_eq!(t.queued, 1);
        assert_eq!(t.params, p.turn_mc(90.0));
        m.request_turn(&p, 135.0);
        assert_eq!(m.turn.unwrap().params, p.turn_mc(67.5));
    }

    #[test]
    fn swim_mc_scales_the_maximal_gait() {
        let p = calibrate::motor_params(Preset::Shoal);
        assert_eq!(p.swim_mc(1.0), p.max_gait);
        let g = p.swim_mc(0.25);
        assert!((g.r1 - 0.5 * p.max_gait.r1).abs() < 1e-12);
        assert!(g.s1 < p.max_gait.s1 && g.s1 > 0.0);
        assert_eq!(p.swim_mc(0.0).r1, 0.0);
    }
}
