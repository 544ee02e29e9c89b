//! The routines of predator and prey (paper §6.1, §6.2): *escaping* for prey and the
//! predator's *eating-food* on a prey (chasing-target, then suck-in). Like every routine they
//! act only through the motor controllers and the mouth.

use glam::DVec3;

use super::{heading_error_deg, pitch_towards, Actuators, BodyView, TURN_THRESHOLD_DEG};
use crate::body::topology::Side;

/// escaping (§6.2: "a prey fish flees from a predator"): swim at full speed away from the
/// predator, turning at once and on until heading away. Turns of more than 90° are composed
/// of queued turn-MCs, and a turn already under way to the side wanted is let run rather
/// than restarted. While the predator is within 30° of dead ahead the side of a turn under
/// way is kept, so that a predator whose bearing flips from side to side with every tail
/// beat is fled round one way, not by a turn that reverses each step. A predator in front
/// is fled in depth too: the fish pitches away from it (up if it is below, down if above).
pub fn escaping(b: &BodyView, a: &mut Actuators, predator: DVec3) {
    let com = b.frame.com;
    let away = (com - predator).normalize_or_zero();
    let away = if away == DVec3::ZERO { b.frame.forward } else { away };
    let err = heading_error_deg(b.frame.forward, away);
    a.motor.speed = 1.0;
    let ahead = (predator - com).dot(b.frame.forward) > 0.0;
    let climb = if ahead { if com.z >= predator.z { 0.5 } else { -0.5 } } else { 0.0 };
    a.motor.pitch = pitch_towards(away + DVec3::Z * climb, b.frame.pitch());
    if err.abs() <= TURN_THRESHOLD_DEG {
        return;
    }
    let under_way = a.motor.turn.map(|t| t.side);
    let side = match under_way {
        Some(s) if err.abs() > 150.0 => s,
        _ if err >= 0.0 => Side::Left,
        _ => Side::Right,
    };
    if under_way == Some(side) {
        return;
    }
    // The turn still needed, to that side.
    let angle = match side {
        Side::Left => err.rem_euclid(360.0),
        Side::Right => -(-err).rem_euclid(360.0),
    };
    a.motor.request_turn(a.params, angle);
}
