//! The routines of predator and prey (paper §6.1, §6.2): *escaping* for prey and the
//! predator's *eating-food* on a prey (chasing-target, then suck-in). Like every routine they
//! act only through the motor controllers and the mouth.

use glam::DVec3;

use super::{facing, heading_error_deg, pitch_towards, Actuators, BodyView, TURN_THRESHOLD_DEG};
use crate::body::topology::Side;
use crate::species::SpeciesTraits;

/// Seconds ahead, at most, that a hunting predator leads its prey.
pub const LEAD_MAX_S: f64 = 2.0;
/// Body lengths from the mouth within which a hunting predator aims at the prey itself.
pub const LEAD_NEAR_BL: f64 = 2.0;
/// Seconds an escaping fish holds a turn's bend before the next turn-MC takes over (a choice,
/// measured: with 0.5 s prey gain distance from a predator at any bearing in 82% of trials,
/// with the full hold of a 90° turn, 2.8 s, in 78%).
pub const ESCAPE_HOLD_S: f64 = 0.5;
/// A predator within this many of the prey's body lengths is close enough for a C-start
/// (a choice: a fifth of the distance at which fear saturates for a 0.2 m prey).
pub const C_START_NEAR_BL: f64 = 2.5;
/// A predator within this angle of the prey's heading is ahead, degrees: a C-start then
/// whatever its distance (the startle answers a threat looming head-on; one farther off the
/// bow is turned from by the turn-MCs). Of 20° and 45° with the white-muscle C-start, 20°
/// gave escapes in 77 of the 91 sighted trials at twelve bearings against 66 (45° had given
/// 74 with the red-only C-start).
pub const C_START_AHEAD_DEG: f64 = 20.0;
/// Heading error to the escape direction above which a C-start is worth its cost, degrees:
/// below it a turn-MC turns the fish round as well.
pub const C_START_MIN_TURN_DEG: f64 = 90.0;
/// Body lengths within which a fleeing fish's nearest schoolmate makes it dart away from that
/// schoolmate too: the flash expansion of a school under attack (Pitcher & Parrish 1993,
/// "Functions of shoaling behaviour in teleosts": each fish darts away from the predator and
/// from its neighbours at once, and the school expands), which §1's "the fishes scatter in
/// terror" asks for. A choice: two body lengths, a little beyond a school's spacing.
pub const FLASH_NEAR_BL: f64 = 2.0;
/// Weight of the dart away from that schoolmate against the unit direction away from the
/// predator (a choice, measured: with 1 a school of twelve attacked from the side kept its
/// polarization within 0.2 of its schooling figure, at 0.77–0.84, in 3 of 10 attacks; with 2
/// it fell by 0.2 or more in all ten, `docs/minds.md`).
pub const FLASH_WEIGHT: f64 = 2.0;
/// Largest turn a hunting predator asks of one turn-MC, degrees.
pub const TURN_STEP_DEG: f64 = 45.0;
/// Heading errors up to this are steered while swimming ([`crate::motor::MotorState::steer`]);
/// beyond it, a turn-MC.
pub const STEER_MAX_DEG: f64 = 45.0;
/// The heading error steered at full steering.
pub const STEER_FULL_DEG: f64 = 30.0;

/// eating-food on a prey (§6.1): chasing-target at full speed towards where the prey will be
/// when reached (its position led by its velocity over the time the predator takes to swim
/// there, at most [`LEAD_MAX_S`]; the prey itself once within [`LEAD_NEAR_BL`]), steering while
/// swimming for heading errors up to [`STEER_MAX_DEG`] and in turns of at most
/// [`TURN_STEP_DEG`] beyond (a turn-MC replaces the gait on the segments it bends: turning for
/// every error, the predator was under one for 62–86% of its hunt and swam half its speed,
/// `docs/minds.md`); then suck-in: the mouth opens once the prey's centre is within twice
/// the reach of the suction on prey (the prey's body reaches nearer), and the world's suction
/// draws the prey in and swallows it ([`crate::hydro::suction`], [`crate::world::contacts`]).
pub fn hunting(b: &BodyView, a: &mut Actuators, traits: &SpeciesTraits, prey: DVec3, velocity: DVec3) {
    let reach = crate::hydro::suction::REACH_GAPES * traits.gape_bl * b.length;
    let d = prey.distance(b.snout);
    // Within LEAD_NEAR_BL the prey itself is aimed at: leading a prey that close only swings
    // the aim about as it dodges.
    let own = b.velocity.length().max(0.1 * b.length);
    let lead = if d < LEAD_NEAR_BL * b.length { 0.0 } else { (d / own).min(LEAD_MAX_S) };
    let aim = prey + velocity * lead;
    // Steer while swimming, or in turns of at most TURN_STEP_DEG, so as to re-aim often at a
    // prey that dodges, by the direction of travel: the head swings with every tail beat, and
    // a threshold on its heading would send turns at the swing's peaks.
    let err = heading_error_deg(facing(b), aim - b.snout);
    if !a.motor.turning() {
        if err.abs() > STEER_MAX_DEG {
            a.motor.request_turn(a.params, err.clamp(-TURN_STEP_DEG, TURN_STEP_DEG));
        } else {
            a.motor.steer = (err / STEER_FULL_DEG).clamp(-1.0, 1.0);
        }
    }
    a.motor.speed = 1.0;
    a.motor.pitch = pitch_towards(aim - b.snout, b.frame.pitch());
    *a.mouth_open = d < 2.0 * reach;
}

/// escaping (§1, §6.2: prey "take evasive action"; §5.1: it "chooses a suitable MC according to
/// the relative position, orientation of the predator"): a predator within
/// [`C_START_NEAR_BL`] or within [`C_START_AHEAD_DEG`] of the heading, with more than
/// [`C_START_MIN_TURN_DEG`] to turn, gets a C-start away from it (the fast-start reflex, at
/// most once per the C-start's refractory time, and not while a turn-MC bends the body to
/// that side); then, or otherwise, swim at full speed away
/// from the predator, off its line of travel and, in a school, from the nearest schoolmate
/// within [`FLASH_NEAR_BL`] (weighed [`FLASH_WEIGHT`]), turning at once and on until heading so: turn-MCs of up to 90° one after another, each held at most
/// [`ESCAPE_HOLD_S`] before the next takes over. While the predator is within 30° of dead
/// ahead the side of a turn under way is kept, so that a predator whose bearing flips from
/// side to side with every tail beat is fled round one way, not by a turn that reverses each
/// step.
pub fn escaping(b: &BodyView, a: &mut Actuators, predator: DVec3, velocity: DVec3, neighbour: Option<DVec3>) {
    let com = b.frame.com;
    let from = com - predator;
    // Off the predator's line of travel as well as away from it: the fishes on either side of
    // its path flee to their own side, and a school before a charging predator parts.
    let path = velocity.normalize_or_zero();
    let off = from - path * from.dot(path);
    let off = if velocity.length() > 0.5 * b.length { off.normalize_or_zero() } else { DVec3::ZERO };
    // The flash expansion: away from the nearest schoolmate within FLASH_NEAR_BL as well.
    let spread = neighbour
        .map(|n| com - n)
        .filter(|d| d.length() < FLASH_NEAR_BL * b.length)
        .map_or(DVec3::ZERO, |d| d.normalize_or_zero() * FLASH_WEIGHT);
    let away = (from.normalize_or_zero() + off + spread).normalize_or_zero();
    let away = if away == DVec3::ZERO { b.frame.forward } else { away };
    let err = heading_error_deg(b.frame.forward, away);
    // Full speed once heading away; while the fish still travels towards the predator its
    // tail stops beating (the turn-MC bends the body round as fast without it, measured), so
    // as not to swim at it. The direction of travel, not the head's, which swings ahead of
    // it in a turn.
    let towards = heading_error_deg(facing(b), away).abs() > 90.0;
    a.motor.speed = if towards { 0.0 } else { 1.0 };
    a.motor.pitch = pitch_towards(away, b.frame.pitch());
    if a.motor.c_start.is_some() {
        // The C-start under way bends the body by itself; the gait resumes at full speed.
        a.motor.speed = 1.0;
        return;
    }
    // The fast-start reflex (§6.1's escaping "chooses a suitable MC according to the relative
    // position" of the predator): a predator close by or ahead, and much to turn, gets a
    // C-start away from it, once per refractory time.
    let bearing = heading_error_deg(b.frame.forward, predator - com).abs();
    let close = from.length() < C_START_NEAR_BL * b.length;
    let side = if err >= 0.0 { Side::Left } else { Side::Right };
    // Not on a body a turn-MC already bends to that side: the white fibres' pull on top of a
    // held bend folds the body onto itself.
    let bent = a.motor.turn.is_some_and(|t| t.side == side);
    if err.abs() > C_START_MIN_TURN_DEG
        && (close || bearing < C_START_AHEAD_DEG)
        && a.motor.c_start_ready()
        && !bent
    {
        // As far round as there is to turn: stage 1 lasts longer for a larger angle.
        a.motor.request_c_start_by(a.params, side, err.abs());
        a.motor.speed = 1.0;
        return;
    }
    if err.abs() <= TURN_THRESHOLD_DEG {
        return;
    }
    let under_way = a.motor.turn.map(|t| t.side);
    let side = match under_way {
        Some(s) if err.abs() > 150.0 => s,
        _ if err >= 0.0 => Side::Left,
        _ => Side::Right,
    };
    // The turn still needed, to that side, of which one turn-MC of at most 90° is asked for
    // at a time; a turn under way to that side is let run unless it is a smaller one (a
    // wandering turn, say).
    let angle = match side {
        Side::Left => err.rem_euclid(360.0),
        Side::Right => -(-err).rem_euclid(360.0),
    };
    let angle = angle.clamp(-90.0, 90.0);
    if let Some(t) = a.motor.turn {
        let want = a.params.turn_mc(angle.abs());
        let p = t.params;
        // Once the bend has been held ESCAPE_HOLD_S, a new turn-MC takes over while much is
        // left to turn: quick bends one after another turn the body round faster than one
        // long hold, whose release springs the body back by a good part of what it turned.
        let rise = (p.r0 / p.s0.max(1e-9)).max(p.r1 / p.s1.max(1e-9));
        let renew = t.t > rise + p.hold.min(ESCAPE_HOLD_S) && angle.abs() > 45.0;
        if t.side == side && (t.queued > 0 || t.params.hold >= want.hold - 1e-9) && !renew {
            return;
        }
    }
    a.motor.request_turn(a.params, angle);
}
