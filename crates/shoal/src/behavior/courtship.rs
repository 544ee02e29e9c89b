//! The *mating* routine (paper §5.1, §6.3): mate choice's signal, courtship competition and
//! the ritual of looping, circling, the spawning ascent and nuzzling, ending in mating.
//!
//! Like every routine it acts only through the motor controllers (swim-MC speed, turn-MCs
//! via chasing-target, the pectoral fins' pitch and brake): nothing pulls a fish towards its
//! partner, and every stage ends on a measured outcome of the fishes' own swimming.
//!
//! **The signal (§6.3).** A fish that chose a partner j learns, each step, whether j's
//! intention is *mate* (or j is avoiding something with *mate* in its memory), whether j's
//! intended partner is itself, and j's courtship stage: [`exchange`], run by the world between
//! the mind and behavior stages, delivers this into [`Courtship::heard`]. The three cases:
//! 1. j does not intend to mate: follow j with chasing-target at its centre;
//! 2. j intends to mate with another: a male loops in front of j for at most [`DISPLAY_S`]
//!    and, unless j selects him meanwhile, leaves her (he shuns her for [`SHUN_S`] and
//!    chooses anew); a female chooses another male (she shuns this one);
//! 3. j intends to mate with i: the courtship proper.
//!
//! **The ritual (case 3).** The male leads the first transition, the female the next two,
//! the male the last; each follows the other's stage through the signal.
//! - *Looping*: the male chases a point on a circle of [`LOOP_RADIUS_BL`] of the female's
//!   body lengths about her, [`LOOP_LEAD_DEG`] ahead of his own bearing around her, slightly
//!   above her and bobbing up and down (the paper's "point in front of the female's head which
//!   moves up and down"), while she hovers and bobs her head with her pectoral fins. The paper
//!   counts the times his mouth reaches the moving point; Shoal counts a **loop only when his
//!   bearing around her has wound a full 360°** in his looping direction since the last
//!   counted one, while within [`LOOP_FAR_RADII`] circle radii of her: a real circuit around
//!   her, which dithering near the point cannot fake. The mind counts it every step
//!   ([`Courtship::observe`]), so that the part of a loop swum while avoiding something is
//!   neither lost nor the other way's part dropped. In a current (she holds station, facing
//!   into it) circuits round her cost him most of his speed on their upstream side, and he
//!   loops the paper's way instead: the point lies [`LOOP_FRONT_BL`] of her body lengths
//!   upstream of her, moving up and down by [`FRONT_BOB_BL`], and each time his mouth comes
//!   within [`LOOP_REACH_BL`] of it, having been [`LOOP_REARM_BL`] away since the last, counts
//!   a loop. At [`LOOPS_TO_CIRCLE`] (the paper's 6) he turns to circling.
//! - *Circling*: both chase the other's tail (a point half a body length behind the partner's
//!   centre along its direction of travel). It ends when the female's own heading has wound
//!   [`CIRCLING_TURNS`] full turns (the paper's "fixed number of turns"; it gives no number).
//! - *Spawning ascent*: the female swims at full speed with her fins pitched up until she has
//!   risen [`ASCENT_RISE_BL`] body lengths (or for at most [`ASCENT_MAX_S`], or until she is
//!   [`ASCENT_HEADROOM_BL`] below the surface), then hovers; the male chases a point under
//!   her abdomen, his fins pitching him up after her.
//! - *Nuzzling*: she hovers (brake); he approaches her abdomen from below — a point
//!   [`BELOW_BL`] under it until he is within [`UNDER_BL`] of it horizontally, then the
//!   abdomen itself, slowly, so that his fins can raise him before he overshoots; when it is
//!   inside his turning circle he swims on out of it and comes back round, as eating-food
//!   does — and a **touch** is his mouth (the snout node) within [`TOUCH_BL`] of his
//!   body lengths of her abdomen point ([`BELLY_BL`] of her length below her centre, her
//!   underside at the widest ring), coming from below her centre. After a touch he backs off
//!   (slow, fins pitched down) for [`BACKOFF_S`] and tries again; at [`TOUCHES_TO_MATE`] (the
//!   paper's 3) they mate ([`settle`]: a `Mated` event, Δt_L ← 0 for both). While nuzzling
//!   both fishes' collision sensitivity boxes shrink to [`TIGHT_BOX`] (§6.3: "the regions of
//!   sensitivity are set very tightly to their bodies") towards fishes, so an approach from
//!   below comes close while one at her flank still triggers avoiding-fish.
//!
//! **Competition (§6.3).** Until circling begins a female keeps choosing by size and distance
//! ([`crate::mind::focus::mate`]), but while being looped she turns only to a larger male
//! ("a new larger male fish if the latter joins in the looping display"), as soon as he is
//! the cheaper, size weighed, with no persistence holding her: a larger male who comes close
//! enough wins her, and the first male, now in case 2, gives up after his
//! display time. From circling on both are committed to each other.
//!
//! **In a current** (Shoal's: the paper's water is still). A fish that hovers by braking is
//! carried off with the water, and the pair ends on the downstream wall, where no loop closes
//! (`docs/generalization.md`). Where the water at the fish flows faster than
//! [`STILL_WATER_BL`] body lengths a second, a hovering fish holds station instead
//! (`hold_station`: it faces into the current and swims as fast as the ground drifts past
//! its eyes); the male's approaches go over the ground (chasing-target with a crab angle and
//! the speed it takes against the current); circling chases, over the ground too, the tail
//! behind the partner's travel through the water, so that the pair's circle does not drift
//! off with the water; nuzzling judges whether her abdomen is inside his turning circle
//! against the heading through the water of his last, slowest approach ([`CREEP_SPEED`]),
//! which faces mostly into the current as she does. Every velocity they use is one a fish reads from its eyes: its
//! own and its partner's over the ground, and the water's from the ground drifting past while
//! it holds still in the water ([`super::BodyView::water`]). A fish holding station that
//! coasts upstream past its station while it does not swim brakes ([`STATION_BRAKE`]): the
//! turns that keep it facing the current push it on, and it would coast on to the upstream
//! wall. In still water all of it is the paper's ritual unchanged.
//!
//! **Room to loop** (Shoal's: the paper's tank is open water to its pair). A hovering fish
//! (the female looped or nuzzled, or waiting) within [`WALL_CLEAR_BL`] of its body lengths
//! of a side wall first swims clear of it, over the ground at [`CLEAR_SPEED`], and hovers or
//! holds station once clear: held against a wall, she leaves the male no room to loop round
//! her, and in a current the food and the pair drift into the downstream corner.
//!
//! **Abandonment.** A courtship whose partner is lost — not intending to mate with this fish,
//! out of sight beyond the mind's grace, or out of step (this fish circling or later while
//! the partner has reset) — for [`ABANDON_S`] resets to stage 0.

use std::f64::consts::TAU;

use glam::DVec3;

use super::{chasing_target, heading_error_deg, pitch_towards, Actuators, BodyView};
pub use crate::mind::courtship::*;
use crate::mind::{MindState, Target};

/// The *mating* routine for one step: the focus on the partner (`her` is the partner's
/// centre, `velocity` and `size` its velocity and body length).
pub fn mating(
    st: &mut MindState,
    b: &BodyView,
    a: &mut Actuators,
    her: DVec3,
    velocity: DVec3,
    size: f64,
    dt: f64,
) {
    let Some(target) = st.target else { return };
    let c = &mut st.courtship;
    if c.partner != Some(target) {
        // A new partner: a female who switched during looping keeps looping; anything later
        // starts over.
        let stage = if c.stage == Stage::Looping { Stage::Looping } else { Stage::None };
        c.reset();
        c.stage = stage;
        c.partner = Some(target);
    }
    let heard = c.heard.unwrap_or_default();
    c.timer += dt;
    let size = if size > 0.0 { size } else { b.length };
    if c.male {
        male(c, b, a, target, heard, her, velocity, size, dt);
    } else {
        female(c, b, a, target, heard, her, velocity, size, dt);
    }
    if c.lost > ABANDON_S {
        c.reset();
    }
}

fn enter(c: &mut Courtship, stage: Stage) {
    if c.stage != stage {
        c.stage = stage;
        c.timer = 0.0;
        c.station = None;
        c.at_point = None;
    }
}

/// Case 1: follow the partner around with chasing-target at its centre, holding back (no
/// swimming, braking a fast approach) within one and a half body lengths so as not to run
/// into it.
fn follow(b: &BodyView, a: &mut Actuators, her: DVec3) {
    let d = chase_ground(b, a, her, 0.6);
    if d < 1.5 * b.length {
        if let Some(w) = current(b) {
            hold_station(b, a, w, None);
            return;
        }
        a.motor.speed = 0.0;
        if b.velocity.length() > 0.3 * b.length {
            a.motor.brake = 0.5;
        }
    }
}

/// Gives up on `target`: shuns it and resets.
fn give_up(c: &mut Courtship, target: Target) {
    c.reset();
    c.shun = Some((target, SHUN_S));
}

#[allow(clippy::too_many_arguments)]
fn male(
    c: &mut Courtship,
    b: &BodyView,
    a: &mut Actuators,
    target: Target,
    heard: Heard,
    her: DVec3,
    velocity: DVec3,
    size: f64,
    dt: f64,
) {
    if !heard.mating {
        // Case 1.
        follow(b, a, her);
        c.display = 0.0;
        if c.stage != Stage::None {
            c.lost += dt;
        }
        return;
    }
    if !heard.to_me {
        // Case 2: display, for a while.
        c.display += dt;
        c.lost = 0.0;
        if c.display > DISPLAY_S {
            give_up(c, target);
            return;
        }
        if c.stage != Stage::Looping {
            // Whatever the pair had is over; looping again, to her.
            let shun = c.shun;
            let display = c.display;
            c.reset();
            c.shun = shun;
            c.display = display;
            c.partner = Some(target);
            enter(c, Stage::Looping);
        }
        looping(c, b, a, her, size);
        return;
    }
    // Case 3.
    c.display = 0.0;
    c.lost = if c.committed() && heard.stage == Stage::None { c.lost + dt } else { 0.0 };
    match c.stage {
        Stage::None | Stage::Looping => {
            enter(c, Stage::Looping);
            looping(c, b, a, her, size);
            if c.loops >= LOOPS_TO_CIRCLE {
                enter(c, Stage::Circling);
            }
        }
        Stage::Circling => {
            if heard.stage >= Stage::Ascending {
                enter(c, Stage::Ascending);
                pursue_abdomen(b, a, her, size);
            } else {
                chase_tail(b, a, her, velocity, size);
            }
        }
        Stage::Ascending => {
            if heard.stage == Stage::Nuzzling {
                enter(c, Stage::Nuzzling);
            }
            pursue_abdomen(b, a, her, size);
        }
        Stage::Nuzzling => nuzzle(c, b, a, her, size, dt),
    }
}

#[allow(clippy::too_many_arguments)]
fn female(
    c: &mut Courtship,
    b: &BodyView,
    a: &mut Actuators,
    target: Target,
    heard: Heard,
    him: DVec3,
    velocity: DVec3,
    size: f64,
    dt: f64,
) {
    if !heard.mating {
        // Case 1.
        follow(b, a, him);
        if c.stage != Stage::None {
            c.lost += dt;
        }
        return;
    }
    if !heard.to_me {
        // Case 2: he courts another; choose another male.
        give_up(c, target);
        follow(b, a, him);
        return;
    }
    // Case 3: she follows his lead into looping and circling.
    c.lost = if c.committed() && heard.stage == Stage::None { c.lost + dt } else { 0.0 };
    if c.stage == Stage::None && heard.stage >= Stage::Looping {
        enter(c, Stage::Looping);
    }
    if c.stage == Stage::Looping && heard.stage == Stage::Circling {
        enter(c, Stage::Circling);
    }
    match c.stage {
        Stage::None => {
            // He has not begun: come closer, or wait for him.
            if him.distance(b.frame.com) > 3.0 * b.length {
                chasing_target(b, a, him, 0.4);
            } else {
                hover(c, b, a);
            }
        }
        Stage::Looping => {
            // Hover and bob the head with the pectoral fins (§6.3: parameter γ).
            hover(c, b, a);
            if a.motor.brake == 0.0 && current(b).is_none() {
                a.motor.pitch = (TAU * c.timer / BOB_PERIOD_S).sin();
            }
        }
        Stage::Circling => {
            chase_tail(b, a, him, velocity, size);
            // Her turns are counted by `Courtship::observe`.
            if c.circled.abs() >= CIRCLING_TURNS * TAU {
                enter(c, Stage::Ascending);
            }
        }
        Stage::Ascending => {
            let z = b.frame.com.z;
            let from = *c.rise_from.get_or_insert(z);
            a.motor.speed = 1.0;
            a.motor.pitch = 1.0;
            let bl = b.length;
            if z - from >= ASCENT_RISE_BL * bl
                || c.timer > ASCENT_MAX_S
                || c.headroom < ASCENT_HEADROOM_BL * bl
            {
                enter(c, Stage::Nuzzling);
            }
        }
        Stage::Nuzzling => hover(c, b, a),
    }
}

/// Hovering: no swimming, braking while still moving faster than a tenth of a body length
/// per second; in a current, [`hold_station`]. A fish within [`WALL_CLEAR_BL`] of a side wall
/// first swims clear of it (at [`CLEAR_SPEED`], over the ground), and holds station where it
/// comes clear.
fn hover(c: &mut Courtship, b: &BodyView, a: &mut Actuators) {
    if c.room.length() > CLEAR_SLACK_BL * b.length {
        chase_ground(b, a, b.frame.com + c.room, CLEAR_SPEED);
        c.station = None;
        return;
    }
    if let Some(w) = current(b) {
        let station = *c.station.get_or_insert(b.frame.com);
        hold_station(b, a, w, Some(station));
        return;
    }
    a.motor.speed = 0.0;
    if b.velocity.length() > 0.1 * b.length {
        a.motor.brake = 1.0;
    }
}

/// The horizontal current at the fish, when it flows faster than [`STILL_WATER_BL`] body
/// lengths a second.
fn current(b: &BodyView) -> Option<DVec3> {
    let w = DVec3::new(b.water.x, b.water.y, 0.0);
    (w.length() > STILL_WATER_BL * b.length).then_some(w)
}

/// Holding station in the current `w` (positive rheotaxis, Shoal's: the paper's water is
/// still, and a fish that only brakes there is carried off with the water, to the downstream
/// wall): face into the current and swim as fast as it flows, faster by [`STATION_GAIN`] times the
/// speed at which the ground still drifts downstream past the eyes, and by [`STATION_PULL`]
/// per body length it has been carried downstream of `station` (where it began to hold it,
/// if it keeps one). The swim-MC parameter is about the speed in body lengths a second
/// (`shoal calibrate`: 0.20 at 0.2, 1.07 at 1).
fn hold_station(b: &BodyView, a: &mut Actuators, w: DVec3, station: Option<DVec3>) {
    let up = -w.normalize();
    let bl = b.length;
    let err = heading_error_deg(b.frame.forward, up);
    if err.abs() > super::TURN_THRESHOLD_DEG && !a.motor.turning() {
        a.motor.request_turn(a.params, err);
    }
    let downstream = -b.velocity.dot(up) / bl;
    let carried = station.map_or(0.0, |s| (s - b.frame.com).dot(up) / bl).clamp(-3.0, 3.0);
    a.motor.speed = (w.length() / bl + STATION_GAIN * downstream + STATION_PULL * carried).clamp(0.0, 1.0);
    if a.motor.speed == 0.0 && -downstream > STATION_BRAKE_MIN_BL {
        // Coasting upstream past where it should be: fins spread, the water slows it.
        a.motor.brake = (-downstream * STATION_BRAKE).min(1.0);
    }
    // Level, and against any rise or fall: swimming, the fins' pitch would climb or dive.
    let level = up - DVec3::Z * (STATION_GAIN * b.velocity.z / bl);
    a.motor.pitch = pitch_towards(level, b.frame.pitch());
}

/// chasing-target over the ground: in a current, the fish heads and swims so that its travel
/// over the ground (the water's velocity plus its own through the water) goes towards
/// `target` at about `speed` body lengths a second, heading across the current as much as it
/// must (a crab angle) and at most at full speed; in still water, chasing-target itself.
/// Returns the distance from the snout to `target`.
fn chase_ground(b: &BodyView, a: &mut Actuators, target: DVec3, speed: f64) -> f64 {
    if current(b).is_none() {
        return chasing_target(b, a, target, speed);
    }
    let d = target - b.snout;
    let through = through_water(b, target, speed);
    let param = (through.length() / b.length).max(speed);
    chasing_target(b, a, b.snout + through.normalize_or_zero() * d.length(), param.min(1.0));
    d.length()
}

/// The velocity through the water that takes the fish (its snout) over the ground towards
/// `target` at `speed` body lengths a second: the wanted travel less the water's velocity;
/// in still water, the way to `target` itself.
fn through_water(b: &BodyView, target: DVec3, speed: f64) -> DVec3 {
    let d = target - b.snout;
    match current(b) {
        None => d,
        Some(w) => d.normalize_or_zero() * speed * b.length - w,
    }
}

/// The swim-MC parameter `speed` with, in a current, what it takes to make headway towards
/// `towards` against it (the current's component against that direction, in body lengths a
/// second), at most 1.
fn headway(b: &BodyView, speed: f64, towards: DVec3) -> f64 {
    match current(b) {
        None => speed,
        Some(w) => {
            let against = (-w.dot(towards.normalize_or_zero())).max(0.0);
            (speed + against / b.length).min(1.0).max(speed)
        }
    }
}

/// Looping: in still water, chase the point ahead on the circle about her (the circuits are
/// counted by [`Courtship::observe`]); in a current, the paper's point in front of her,
/// each reach of it counted here.
fn looping(c: &mut Courtship, b: &BodyView, a: &mut Actuators, her: DVec3, size: f64) {
    if let Some(w) = current(b) {
        // The paper's looping (§6.3): a point in front of her, upstream, moving up and down;
        // his mouth reaching it counts (circuits round a female holding station against
        // the current take the male most of his speed on the upstream side).
        let upstream = -w.normalize();
        let bob = FRONT_BOB_BL * size * (TAU * c.timer / BOB_PERIOD_S).sin();
        let point = her + upstream * (LOOP_FRONT_BL * size) + DVec3::Z * (LOOP_ABOVE_BL * size + bob);
        let d = chase_ground(b, a, point, LOOP_SPEED);
        let was = c.at_point.unwrap_or(false);
        let now = d < if was { LOOP_REARM_BL } else { LOOP_REACH_BL } * size;
        if now && !was {
            c.loops += 1;
        }
        c.at_point = Some(now);
        return;
    }
    c.at_point = None;
    let rel = horizontal(b.frame.com - her);
    let radius = LOOP_RADIUS_BL * size;
    let bearing = rel.y.atan2(rel.x);
    if c.sense == 0.0 {
        c.sense = sense_of(rel, b.velocity, b.frame.forward);
    }
    let phi = bearing + c.sense * LOOP_LEAD_DEG.to_radians();
    let bob = BOB_BL * size * (TAU * c.timer / BOB_PERIOD_S).sin();
    let point = her + DVec3::new(radius * phi.cos(), radius * phi.sin(), LOOP_ABOVE_BL * size + bob);
    chase_ground(b, a, point, LOOP_SPEED);
}

/// The partner's tail: half a body length behind its centre along its travel.
fn tail_of(her: DVec3, velocity: DVec3, size: f64, from: DVec3) -> DVec3 {
    let dir = horizontal(velocity);
    let dir =
        if dir.length() > 0.05 * size { dir.normalize() } else { horizontal(her - from).normalize_or_zero() };
    her - DVec3::new(dir.x, dir.y, 0.0) * 0.5 * size
}

/// Circling: chase the partner's tail, behind her direction of travel through the water (in
/// a current her travel over the ground is mostly the water's), over the ground: the pair's
/// circle stays where it began instead of drifting off with the water to the downstream wall.
fn chase_tail(b: &BodyView, a: &mut Actuators, her: DVec3, velocity: DVec3, size: f64) {
    let through = if current(b).is_some() { velocity - b.water } else { velocity };
    let tail = tail_of(her, through, size, b.frame.com);
    chase_ground(b, a, tail, CIRCLE_SPEED);
}

/// The abdomen point below her centre.
fn abdomen(her: DVec3, size: f64) -> DVec3 {
    her - DVec3::Z * BELLY_BL * size
}

/// The spawning ascent, the male's part: follow (a point under) her abdomen.
fn pursue_abdomen(b: &BodyView, a: &mut Actuators, her: DVec3, size: f64) {
    let p = abdomen(her, size) - DVec3::Z * BELOW_BL * b.length;
    let d = chase_ground(b, a, p, 1.0);
    if d < 1.5 * b.length {
        a.motor.speed = headway(b, 0.3, p - b.snout);
        if b.velocity.dot(b.frame.forward) > 0.5 * b.length {
            a.motor.brake = 0.5;
        }
    }
}

/// Nuzzling: approach her abdomen from below, touch, back off, again.
fn nuzzle(c: &mut Courtship, b: &BodyView, a: &mut Actuators, her: DVec3, size: f64, dt: f64) {
    let bl = b.length;
    let belly = abdomen(her, size);
    if c.backoff > 0.0 {
        c.backoff -= dt;
        a.motor.speed = headway(b, 0.3, b.frame.forward);
        a.motor.pitch = -1.0;
        return;
    }
    if b.snout.distance(belly) < TOUCH_BL * bl && b.snout.z < her.z {
        c.touches += 1;
        c.backoff = BACKOFF_S;
        a.motor.speed = headway(b, 0.3, b.frame.forward);
        a.motor.pitch = -1.0;
        return;
    }
    let h = horizontal(belly - b.snout).length();
    let under = h < UNDER_BL * bl && b.snout.z < belly.z;
    let p = if under { belly } else { belly - DVec3::Z * BELOW_BL * bl };
    // In a current the way to her abdomen is not the heading that takes him there: whether
    // he must circle round is judged against the heading through the water of his slowest
    // approach (the last, under her), mostly into the current, as she faces.
    if h < 2.0 * bl && heading_error_deg(b.frame.forward, through_water(b, p, CREEP_SPEED)).abs() > 60.0 {
        // Her abdomen inside his turning circle: a turn now would only circle her. Swim on
        // out of the circle and come back round (as eating-food does for food).
        a.motor.speed = headway(b, 0.4, b.frame.forward);
        a.motor.pitch = pitch_towards(p - b.snout, b.frame.pitch());
        return;
    }
    let speed = if under {
        CREEP_SPEED
    } else if b.snout.distance(p) > 2.0 * bl {
        0.6
    } else {
        0.3
    };
    let d = chase_ground(b, a, p, speed);
    if d < 1.5 * bl && b.velocity.dot(b.frame.forward) > 0.5 * bl {
        a.motor.brake = 0.5;
    }
}

/// After the behavior stage, serially in fish order: the courtship events of the step — each
/// fish whose stage changed (from `before`), then each mating (a male with
/// [`TOUCHES_TO_MATE`] touches), after which both fishes' Δt_L ← 0 and their courtships end
/// (stage 0 events).
pub fn settle(minds: &mut [MindState], before: &[Stage], fish: &[Peer], events: &mut Vec<Notice>) {
    for (i, (m, &was)) in minds.iter().zip(before).enumerate() {
        if m.courtship.stage != was && fish[i].alive {
            events.push(Notice::Stage { fish: i, stage: m.courtship.stage });
        }
    }
    for i in 0..minds.len() {
        let c = *minds[i].courtship;
        if !(c.male && c.stage == Stage::Nuzzling && c.touches >= TOUCHES_TO_MATE && fish[i].alive) {
            continue;
        }
        let Some(Target::Fish { index, generation }) = c.partner else { continue };
        let j = index as usize;
        if fish.get(j).is_none_or(|g| !g.alive || g.generation != generation) {
            continue;
        }
        events.push(Notice::Mated { male: i, female: j });
        for k in [i.min(j), i.max(j)] {
            minds[k].mated();
            minds[k].courtship.reset();
            events.push(Notice::Stage { fish: k, stage: Stage::None });
        }
    }
}

/// What [`settle`] reports, by fish slot; the world turns these into its events.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Notice {
    /// The fish in slot `fish` entered `stage`.
    Stage {
        /// The fish's slot.
        fish: usize,
        /// The stage it entered.
        stage: Stage,
    },
    /// The male and the female (slots) mated.
    Mated {
        /// The male's slot.
        male: usize,
        /// The female's slot.
        female: usize,
    },
}
