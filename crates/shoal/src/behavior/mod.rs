//! Behavior routines (paper §5.1, §6; DESIGN §7): each step, the routine of the fish's
//! intention moves it one step closer to fulfilling it, and acts **only** through the motor
//! controllers — the swim-MC speed, turn-MC requests, the pectoral fins' pitch and brake —
//! and the mouth. Nothing here moves or turns a body, or pushes it towards a goal.
//!
//! `chasing-target` steers by the heading error to the target: a turn-MC when the error in
//! the horizontal plane exceeds [`TURN_THRESHOLD_DEG`], else the swim-MC alone; the fins pitch
//! up or down towards the target's elevation, and the brake slows a fast approach.

use glam::{DVec2, DVec3};

pub mod courtship;
pub mod predation;
pub use predation::escaping;

use crate::body::topology::Side;
use crate::body::BodyFrame;
use crate::mind::{Constraints, Focus, Intention, MindState};
use crate::motor::{MotorParams, MotorState};
use crate::species::SpeciesTraits;

crate::code_enum! {
    /// The routines of §5.1, with their recording codes.
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    #[non_exhaustive]
    pub enum Behavior {
        /// No routine (a fish whose mind does not drive it).
        None = 0 => "none",
        /// Turning away from a rock, a wall, the seabed or the surface.
        AvoidingStaticObstacle = 1 => "avoiding-static-obstacle",
        /// Turning away from a fish.
        AvoidingFish = 2 => "avoiding-fish",
        /// Approaching and sucking in food (or prey).
        EatingFood = 3 => "eating-food",
        /// The mating routine (§6.3).
        Mating = 4 => "mating",
        /// Leaving for better light or temperature.
        Leaving = 5 => "leaving",
        /// Wandering.
        Wandering = 6 => "wandering",
        /// Escaping a predator (§6.2).
        Escaping = 7 => "escaping",
        /// Schooling (§6.2).
        Schooling = 8 => "schooling",
    }
}

/// Behavior routine codes, in code order (for recordings).
pub const BEHAVIOR_CODES: [&str; 9] = Behavior::NAMES;

/// Heading error above which chasing-target calls a turn-MC, degrees.
pub const TURN_THRESHOLD_DEG: f64 = 15.0;
/// Heading error above which a schooling fish turns, degrees: larger than chasing's, since
/// every turn-MC costs a schooling fish speed and formation.
pub const SCHOOL_TURN_THRESHOLD_DEG: f64 = 20.0;
/// Distance across the heading from the school's centre within which a schooling fish feels
/// no pull towards it, body lengths.
pub const SCHOOL_RADIUS_BL: f64 = 1.0;
/// Strength of a schooling fish's pull towards the school's centre, per body length beyond
/// [`SCHOOL_RADIUS_BL`] (across the heading, at most two body lengths' worth).
/// This is the loose formation's, kept near a rock or with a predator in sight
/// ([`crate::mind::MindState::close_formation`]).
pub const SCHOOL_COHESION: f64 = 0.3;
/// The pull of the close formation, kept in open water: at 0.3 a fish at a large school's
/// edge steered up to 31° off the school's heading (`docs/generalization.md`).
pub const CLOSE_SCHOOL_COHESION: f64 = 0.2;
/// Turn of a fish with the schooling habit away from a neighbour in its collision box,
/// degrees (30° for other fishes, too), in the loose formation.
pub const SCHOOL_AVOID_FISH_DEG: f64 = 30.0;
/// The same in the close formation: in a school of fifty, turns of 30° from neighbours kept
/// a quarter of the fishes off the school's heading (`docs/generalization.md`).
pub const CLOSE_SCHOOL_AVOID_FISH_DEG: f64 = 10.0;
/// Cruising swim-MC parameter of wandering.
pub const WANDER_SPEED: f64 = 0.5;
/// Swim-MC parameter of leaving.
pub const LEAVE_SPEED: f64 = 0.9;
/// Swim-MC parameter of a hungry predator's search for prey it cannot see
/// ([`crate::mind::MindState::searching`]): as fast as leaving, with turns of at most
/// [`SEARCH_MAX_TURN_DEG`] every [`SEARCH_PERIOD_S`] to twice that, so that it covers the
/// water rather than meanders through it, as wandering does (0.5, 80° every 3–6 s; a
/// choice: a predator that had caught none in sight wandered 100 s before it found the
/// school in a generator's draw, `docs/generalization.md`).
pub const SEARCH_SPEED: f64 = LEAVE_SPEED;
/// Seconds between a search's random turns, at least.
pub const SEARCH_PERIOD_S: f64 = 6.0;
/// Largest random turn of a search, degrees.
pub const SEARCH_MAX_TURN_DEG: f64 = 30.0;

/// What a routine knows of the fish's own body.
#[derive(Debug, Clone, Copy)]
pub struct BodyView<'a> {
    /// The body's own frame this step.
    pub frame: &'a BodyFrame,
    /// The snout (mouth), metres.
    pub snout: DVec3,
    /// Centre-of-mass velocity, m/s.
    pub velocity: DVec3,
    /// Body length, metres.
    pub length: f64,
    /// The water's velocity at the centre of mass, m/s: what a fish reads from the ground
    /// drifting past its eyes while it holds still in the water (the optomotor response).
    /// The paper's water is still; a current is Shoal's.
    pub water: DVec3,
}

/// The motor controllers and the mouth: everything a routine may command.
#[derive(Debug)]
pub struct Actuators<'a> {
    /// The species' calibrated motor controller parameters (read only).
    pub params: &'a MotorParams,
    /// The motor controllers' commands and state, which the routine sets.
    pub motor: &'a mut MotorState,
    /// Whether the mouth is open (an open predator mouth sucks in prey, §6.1).
    pub mouth_open: &'a mut bool,
}

/// The direction of travel, or the head's heading when hardly moving (under 0.3 body
/// lengths a second).
pub(crate) fn facing(b: &BodyView) -> DVec3 {
    let v = b.velocity;
    if v.length() > 0.3 * b.length {
        v.normalize()
    } else {
        b.frame.forward
    }
}

/// Signed heading error to `d` in the horizontal plane, degrees, positive to the left.
pub fn heading_error_deg(forward: DVec3, d: DVec3) -> f64 {
    let f = DVec2::new(forward.x, forward.y).normalize_or_zero();
    let t = DVec2::new(d.x, d.y);
    if t.length_squared() < 1e-18 || f.length_squared() < 1e-18 {
        return 0.0;
    }
    f.perp_dot(t).atan2(f.dot(t)).to_degrees()
}

/// Pitch command towards a target `d` away for a body pitched `pitch` radians (nose up):
/// the fins tilt by the difference between the target's elevation (at most 0.4 rad) and the
/// body's pitch, full at 0.2 rad, so that a body already nose-up is not pitched further;
/// nothing when the target is within 0.05 rad of level (the balance controller then holds
/// the fish level).
pub fn pitch_towards(d: DVec3, pitch: f64) -> f64 {
    let elev = d.z.atan2(DVec2::new(d.x, d.y).length()).clamp(-0.4, 0.4);
    if elev.abs() < 0.05 {
        0.0
    } else {
        ((elev - pitch) / 0.2).clamp(-1.0, 1.0)
    }
}

/// Requests a turn of `angle` degrees (at most 90°) unless one at least as large is already
/// under way to the same side; a turn to the other side, or a smaller one, is replaced.
fn turn(a: &mut Actuators, angle: f64) {
    let side = if angle >= 0.0 { Side::Left } else { Side::Right };
    let want = a.params.turn_mc(angle.abs().min(90.0));
    if a.motor.turn.is_some_and(|t| t.side == side && (t.queued > 0 || t.params.hold >= want.hold - 1e-9)) {
        return;
    }
    a.motor.request_turn(a.params, angle.clamp(-90.0, 90.0));
}

/// chasing-target: swim at `speed` towards `target`, turning when the heading error exceeds
/// the threshold; returns the distance from the snout to the target.
pub fn chasing_target(b: &BodyView, a: &mut Actuators, target: DVec3, speed: f64) -> f64 {
    chase_with(b, a, target, speed, TURN_THRESHOLD_DEG)
}

/// chasing-target with another turn threshold, degrees.
fn chase_with(b: &BodyView, a: &mut Actuators, target: DVec3, speed: f64, threshold: f64) -> f64 {
    let d = target - b.snout;
    let err = heading_error_deg(b.frame.forward, d);
    if err.abs() > threshold && !a.motor.turning() {
        a.motor.request_turn(a.params, err);
    }
    a.motor.speed = speed;
    a.motor.pitch = pitch_towards(d, b.frame.pitch());
    d.length()
}

/// The routine for the fish's intention and focus, for one step. The mouth closes, the brake
/// is released and the fins level unless the routine says otherwise.
pub fn behave(st: &mut MindState, b: &BodyView, traits: &SpeciesTraits, a: &mut Actuators, dt: f64) {
    *a.mouth_open = false;
    a.motor.brake = 0.0;
    a.motor.pitch = 0.0;
    a.motor.steer = 0.0;
    let focus = st.focus;
    let routine = match (st.intention, focus) {
        (Intention::Avoid, Focus::Avoid { point, velocity, fish, constraints }) => {
            // A turn away from a rock under way is kept to its side: choosing afresh each
            // step, a fish facing a rock squarely flips between sides and never turns.
            let committed =
                !fish && st.behavior == Behavior::AvoidingStaticObstacle as u8 && a.motor.turning();
            if !committed {
                avoiding(
                    b,
                    a,
                    point,
                    velocity,
                    fish,
                    st.habits.innate.schools,
                    st.close_formation,
                    constraints,
                );
            } else {
                a.motor.speed = 0.5;
                if constraints.no_left && constraints.no_right {
                    a.motor.brake = 1.0;
                }
            }
            if fish {
                Behavior::AvoidingFish
            } else {
                Behavior::AvoidingStaticObstacle
            }
        }
        (Intention::Eat, Focus::Food { position, velocity, fish: true }) => {
            predation::hunting(b, a, traits, position, velocity);
            Behavior::EatingFood
        }
        (Intention::Eat, Focus::Food { position, velocity, .. }) => {
            eating_food(b, a, traits, position, velocity);
            Behavior::EatingFood
        }
        (Intention::Mate, Focus::Mate { position, velocity, size }) => {
            // §6.3: the signal's three cases and the courtship ritual.
            courtship::mating(st, b, a, position, velocity, size, dt);
            Behavior::Mating
        }
        (Intention::Escape, Focus::Escape { predator, velocity, neighbour }) => {
            escaping(b, a, predator, velocity, neighbour);
            Behavior::Escaping
        }
        (Intention::School, Focus::School { centre, heading, nearest, .. }) => {
            schooling(b, a, centre, heading, nearest, st.close_formation);
            Behavior::Schooling
        }
        (Intention::Leave, _) => {
            // Back to where the light and temperature suited the fish, if it knows such a
            // place; else roam fast and straight until it finds one.
            match st.comfort {
                Some(p) => {
                    chasing_target(b, a, p, LEAVE_SPEED);
                }
                None => roaming(st, a, LEAVE_SPEED, 6.0, 30.0, dt),
            }
            Behavior::Leaving
        }
        (Intention::Wander, _) if st.searching => {
            roaming(st, a, SEARCH_SPEED, SEARCH_PERIOD_S, SEARCH_MAX_TURN_DEG, dt);
            Behavior::Wandering
        }
        (Intention::Wander, _) => {
            roaming(st, a, WANDER_SPEED, 3.0, 80.0, dt);
            Behavior::Wandering
        }
        _ => Behavior::None,
    };
    st.behavior = routine as u8;
    courtship::tick(st, dt);
}

/// avoiding-static-obstacle and avoiding-fish: turn away from the obstacle's side (from a rock
/// or wall 90° if it is ahead, 45° if beside; from a fish 30°), subject to the focuser's constraints; pitch away from
/// one above or below; slow down for a fish ahead, brake if boxed in.
#[allow(clippy::too_many_arguments)]
pub fn avoiding(
    b: &BodyView,
    a: &mut Actuators,
    point: DVec3,
    _velocity: DVec3,
    fish: bool,
    schools: bool,
    close: bool,
    c: Constraints,
) {
    let f = b.frame;
    let r = point - f.com;
    let l = DVec3::new(r.dot(f.forward), r.dot(f.left), r.dot(f.up));
    a.motor.speed = if fish && l.x > 0.0 { 0.2 } else { 0.5 };
    if !fish && l.x < -0.2 * b.length {
        // A rock or wall falling behind: swim on, clear of it, without turning further.
        return;
    }
    let vertical = l.z.abs() > l.y.abs().max(l.x);
    if vertical {
        a.motor.pitch = if l.z < 0.0 && !c.no_up {
            1.0
        } else if l.z > 0.0 && !c.no_down {
            -1.0
        } else {
            0.0
        };
        return;
    }
    // Turn away: right (negative) from an obstacle on the left.
    let mut left = l.y < 0.0;
    if l.y.abs() < 0.1 * b.length {
        // Dead ahead: whichever side is open, left if both are.
        left = !c.no_left || c.no_right;
    }
    if left && c.no_left && !c.no_right {
        left = false;
    } else if !left && c.no_right && !c.no_left {
        left = true;
    }
    if c.no_left && c.no_right {
        a.motor.brake = 1.0;
    }
    // A rock or wall: 90° if ahead, 45° if beside. A fish moves on, and a large turn away from
    // a neighbour would break a school's formation: 30°.
    let angle = if fish && schools && close {
        CLOSE_SCHOOL_AVOID_FISH_DEG
    } else if fish && schools {
        SCHOOL_AVOID_FISH_DEG
    } else if fish {
        30.0
    } else if l.x > 0.0 {
        90.0
    } else {
        45.0
    };
    turn(a, if left { angle } else { -angle });
}

/// eating-food: chasing-target while the food is beyond the suction's reach, then suck-in: the
/// mouth opens (the world's suction draws the food in and swallows it) and the fish slows,
/// braking a fast approach.
pub fn eating_food(b: &BodyView, a: &mut Actuators, traits: &SpeciesTraits, food: DVec3, _velocity: DVec3) {
    let bl = b.length;
    let reach = traits.suction_radius_bl * bl;
    let d = food.distance(b.snout);
    let err = heading_error_deg(b.frame.forward, food - b.snout);
    // Suck-in: the mouth is open whenever the food is within the suction's reach.
    *a.mouth_open = d < reach;
    if d < 2.0 * bl && err.abs() > 50.0 {
        // Food inside the turning circle: a turn now would only circle it. Swim on straight,
        // out of the circle, and come back round at it (the routine turns again once it is
        // two body lengths away, or once the food is within 50° of the heading).
        a.motor.speed = 0.5;
        a.motor.pitch = pitch_towards(food - b.snout, b.frame.pitch());
        return;
    }
    let speed = if d > 3.0 * bl { 0.8 } else { 0.4 };
    chasing_target(b, a, food, speed);
    if d < reach {
        a.motor.speed = 0.3;
    }
    let forward_speed = b.velocity.dot(b.frame.forward);
    if d < 1.5 * bl && forward_speed > 0.6 * bl {
        a.motor.brake = 0.5;
    }
}

/// schooling (Fig. 8, §6.2): match the schoolmates' mean heading; keep station in the school
/// by speed — faster when the school's centre is ahead, slower when it is behind or a
/// neighbour is close ahead — and by a gentle sideways pull towards the centre when over
/// [`SCHOOL_RADIUS_BL`] from it, and a push off the nearest neighbour when under 0.7 body
/// lengths. The pulls act only across the heading (a pull along it would be a turn towards
/// a centre behind), and are small, so that the fishes at the edges stay parallel to the rest
/// rather than converging on the centre: polarization is what a school is (§6.2: "all the
/// fishes swim in generally the same direction").
pub fn schooling(
    b: &BodyView,
    a: &mut Actuators,
    centre: DVec3,
    heading: DVec3,
    nearest: DVec3,
    close: bool,
) {
    let bl = b.length;
    let com = b.frame.com;
    let fwd = b.frame.forward;
    // The school's heading, mostly level: the pitch of its members' travel is followed at
    // half strength, so that a school does not drift down to the seabed or up to the surface.
    let heading = DVec3::new(heading.x, heading.y, 0.5 * heading.z);
    let heading = if heading.length_squared() < 1e-12 { fwd } else { heading.normalize() };
    let across = |v: DVec3| v - heading * v.dot(heading);
    let to_c = centre - com;
    let to_n = nearest - com;
    let mut dir = heading;
    let off = across(to_c);
    let spread = (off.length() / bl - SCHOOL_RADIUS_BL).clamp(0.0, 2.0);
    let cohesion = if close { CLOSE_SCHOOL_COHESION } else { SCHOOL_COHESION };
    dir += off.normalize_or_zero() * cohesion * spread;
    if to_n.length() < 0.7 * bl {
        dir -= across(to_n).normalize_or_zero() * 0.3;
    }
    let dir = dir.normalize_or_zero();
    let along = to_c.dot(heading);
    let speed = if to_n.dot(fwd) > 0.0 && to_n.length() < 0.7 * bl {
        0.35
    } else if along > bl {
        0.8
    } else if along < -bl {
        0.45
    } else {
        0.6
    };
    // Steer by the direction of travel rather than the head's: the head swings with every
    // tail beat, and a threshold on its heading would send turns at the swing's peaks.
    let err = heading_error_deg(facing(b), dir);
    if err.abs() > SCHOOL_TURN_THRESHOLD_DEG && !a.motor.turning() {
        a.motor.request_turn(a.params, err);
    }
    a.motor.speed = speed;
    a.motor.pitch = pitch_towards(dir, b.frame.pitch());
}

/// wandering and leaving: swim at `speed`, sending a random turn of up to `max_turn` degrees
/// to a turn-MC every `period` to twice `period` seconds.
pub fn roaming(st: &mut MindState, a: &mut Actuators, speed: f64, period: f64, max_turn: f64, dt: f64) {
    a.motor.speed = speed;
    st.wander_timer -= dt;
    if st.wander_timer <= 0.0 && !a.motor.turning() {
        let angle = (st.random() * 2.0 - 1.0) * max_turn;
        a.motor.request_turn(a.params, angle);
        st.wander_timer = period * (1.0 + st.random());
    }
}

/// The behave stage (§5.1, §6): the courtship signal between partners (§6.3, serially in
/// slot order), then, in parallel over fishes, each live fish's routine commands its motor
/// controllers and mouth ([`behave`]), then the courtship notices of the step in slot order
/// ([`courtship::settle`]). Fishes whose minds do not drive them are left alone. It runs at
/// every step (`dt`: the step), also for the fishes that did not perceive and think at this
/// one (`world.think_every` > 1): the routine steers from the intention and focus last chosen,
/// measured against the body as it is now, as the paper's routines are incremental, taking
/// the fish "one step closer" each step (§5).
#[allow(clippy::too_many_arguments)]
pub fn behave_stage(
    minds: &mut [MindState],
    fish: &mut [crate::fish::Fish],
    motors: &mut [MotorState],
    poses: &[crate::body::frame::Pose],
    species: &[crate::species::Species],
    dt: f64,
    lists: &mut BehaveLists,
    notices: &mut Vec<courtship::Notice>,
    water: &(dyn Fn(DVec3) -> DVec3 + Sync),
) {
    use rayon::prelude::*;
    let BehaveLists { peers, stages, said } = lists;
    peers.clear();
    peers.extend(fish.iter().map(|f| courtship::Peer {
        alive: f.alive,
        generation: f.generation,
        male: f.male,
    }));
    courtship::exchange_into(minds, peers, said);
    stages.clear();
    stages.extend(minds.iter().map(|m| m.courtship.stage));
    fish.par_iter_mut()
        .zip(motors.par_iter_mut())
        .zip(minds.par_iter_mut())
        .enumerate()
        .filter(|(_, ((f, _), st))| f.alive && st.enabled)
        .for_each(|(i, ((f, motor), st))| {
            let sp = &species[f.species];
            let pose = &poses[i];
            let frame = pose.frame();
            let view = BodyView {
                frame: &frame,
                snout: pose.snout,
                velocity: pose.velocity,
                length: sp.body.length,
                water: water(pose.com),
            };
            let mut act = Actuators { params: &sp.motor, motor, mouth_open: &mut f.mouth_open };
            behave(st, &view, &sp.traits, &mut act, dt);
        });
    courtship::settle(minds, stages, peers, notices);
}

/// The behave stage's lists (each fish as its partner sees it, the courtship stages before
/// the routines, what each fish says), kept across steps by the caller so that the stage
/// allocates nothing once they have grown to the world's size.
#[derive(Debug, Clone, Default)]
pub struct BehaveLists {
    peers: Vec<courtship::Peer>,
    stages: Vec<courtship::Stage>,
    said: Vec<courtship::Said>,
}
