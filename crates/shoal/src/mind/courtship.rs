//! The state of a courtship (paper §6.3) in a fish's mind: the stage, the partner, the
//! counted loops and touches, the signal heard from the partner ([`exchange`]), and the
//! mind's own observations of the ritual ([`Courtship::observe`], [`Courtship::recall`]).
//! The ritual's routines, which act on this state through the motor controllers, are
//! [`crate::behavior::courtship`]; the constants below are shared by both.

use std::f64::consts::TAU;

use glam::{DVec2, DVec3};
use serde::{Deserialize, Serialize};

use super::{Focus, Intention, MindState, SelfView, Target};
use crate::senses::{PerceptKind, Senses, SensesView};

/// What the courtship signal needs to know of each fish slot: whether it lives, its handle's
/// generation and its sex.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Peer {
    /// The slot holds a live fish.
    pub alive: bool,
    /// The generation of the slot's handle.
    pub generation: u32,
    /// The fish is male.
    pub male: bool,
}

/// Counted loops after which the male turns from looping to circling (§6.3: 6).
pub const LOOPS_TO_CIRCLE: u32 = 6;
/// Full turns of the female's heading that end circling (§6.3 gives no number).
pub const CIRCLING_TURNS: f64 = 1.0;
/// Touches of the female's abdomen that end nuzzling in mating (§6.3: 3).
pub const TOUCHES_TO_MATE: u32 = 3;
/// Radius of the looping circle, the female's body lengths.
pub const LOOP_RADIUS_BL: f64 = 2.0;
/// How far ahead of the male's bearing around the female the looping point runs, degrees.
pub const LOOP_LEAD_DEG: f64 = 90.0;
/// Swim-MC parameter while looping ("swims vigorously").
pub const LOOP_SPEED: f64 = 0.9;
/// Height of the looping point above the female's centre, her body lengths.
pub const LOOP_ABOVE_BL: f64 = 0.1;
/// Amplitude of the looping point's bobbing up and down, her body lengths.
pub const BOB_BL: f64 = 0.2;
/// Period of the looping point's bobbing, seconds.
pub const BOB_PERIOD_S: f64 = 4.0;
/// In a current, the looping point lies this many of her body lengths upstream of her centre
/// (§6.3 puts it "in front of the female's head"; a female holding station faces into the
/// current).
pub const LOOP_FRONT_BL: f64 = 2.0;
/// In a current, the amplitude of the looping point's moving up and down, her body lengths
/// (with the period of [`BOB_PERIOD_S`]): a point that moves this much makes the male turn
/// back for it, a loop, where one that bobs as little as in still water lets him hold
/// station at it.
pub const FRONT_BOB_BL: f64 = 1.0;
/// In a current, his mouth within this many of her body lengths of the looping point counts
/// a loop ...
pub const LOOP_REACH_BL: f64 = 0.75;
/// ... and the next counts only after his mouth has been this many of her body lengths from it.
pub const LOOP_REARM_BL: f64 = 1.0;
/// A loop's winding counts only within this many looping radii of the female.
pub const LOOP_FAR_RADII: f64 = 2.5;
/// How long a male displays to a female who chose another (case 2), seconds.
pub const DISPLAY_S: f64 = 45.0;
/// How long a fish leaves alone a partner it gave up on, seconds.
pub const SHUN_S: f64 = 60.0;
/// How long a courtship survives its partner being lost, seconds.
pub const ABANDON_S: f64 = 20.0;
/// How long a courting fish keeps its partner as target while not seeing it (the partner may
/// be in the blind cone behind), seconds.
pub const UNSEEN_S: f64 = 6.0;
/// A current slower than this, body lengths a second, is still water to a courting fish.
pub const STILL_WATER_BL: f64 = 0.07;
/// How much harder than the current a fish holding station swims per body length a second at
/// which it is still carried downstream (a choice).
pub const STATION_GAIN: f64 = 2.0;
/// How much harder it swims per body length it has been carried downstream of its station,
/// body lengths a second (a choice: a slow pull back, against the up to a tenth of a body
/// length a second by which a low swim-MC parameter gives more speed than it reads).
pub const STATION_PULL: f64 = 0.1;
/// How hard a fish holding station brakes per body length a second at which it coasts
/// upstream over the ground while it does not swim (a choice): the turns that keep it facing
/// the current push it on, and with no skin friction it would coast on to the upstream wall.
pub const STATION_BRAKE: f64 = 3.0;
/// Coasting upstream slower than this, body lengths a second, a fish holding station does not
/// brake.
pub const STATION_BRAKE_MIN_BL: f64 = 0.05;
/// A hovering courting fish keeps this many of its body lengths clear of the side walls
/// (Shoal's: a female held against a wall leaves the male no room to loop round her).
pub const WALL_CLEAR_BL: f64 = 4.5;
/// Swim-MC parameter of a hovering courting fish swimming clear of a side wall.
pub const CLEAR_SPEED: f64 = 0.5;
/// Closer than this to the clear point, body lengths, a hovering fish hovers.
pub const CLEAR_SLACK_BL: f64 = 0.3;
/// Swim-MC parameter while circling.
pub const CIRCLE_SPEED: f64 = 0.6;
/// The spawning ascent's rise, body lengths; it also ends [`ASCENT_HEADROOM_BL`] body
/// lengths below the surface.
pub const ASCENT_RISE_BL: f64 = 2.0;
/// The spawning ascent's longest duration, seconds.
pub const ASCENT_MAX_S: f64 = 8.0;
/// Headroom below the surface at which the spawning ascent ends, body lengths.
pub const ASCENT_HEADROOM_BL: f64 = 1.5;
/// The abdomen point below the female's centre, her body lengths (her widest ring's half
/// height is 0.11).
pub const BELLY_BL: f64 = 0.11;
/// Depth of nuzzling's approach point below the abdomen, his body lengths.
pub const BELOW_BL: f64 = 0.3;
/// Horizontal distance from the abdomen within which the nuzzling male rises to the abdomen
/// itself, his body lengths.
pub const UNDER_BL: f64 = 1.0;
/// Nuzzling: the swim-MC parameter of the male's last approach, under her abdomen (about
/// body lengths a second, over the ground in a current).
pub const CREEP_SPEED: f64 = 0.2;
/// A touch: the male's mouth within this many of his body lengths of her abdomen point.
pub const TOUCH_BL: f64 = 0.2;
/// Seconds the male backs off after a touch.
pub const BACKOFF_S: f64 = 2.0;
/// Collision sensitivity box half extents towards fishes while nuzzling `[forward,
/// sideways, vertical]`, body lengths: about the body itself (its widest ring is 0.07 wide
/// and 0.11 high).
pub const TIGHT_BOX: [f64; 3] = [0.45, 0.07, 0.07];

crate::code_enum! {
    /// A courtship stage, with the recording codes of [`crate::record::courtship`].
    #[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Default, Serialize, Deserialize)]
    #[non_exhaustive]
    pub enum Stage {
        /// Not courting (or the courtship was abandoned).
        #[default]
        None = 0 => "none",
        /// The male loops in front of the female.
        Looping = 1 => "looping",
        /// Both chase each other's tail.
        Circling = 2 => "circling",
        /// The female rises, the male follows.
        Ascending = 3 => "ascending",
        /// The male nuzzles her abdomen.
        Nuzzling = 4 => "nuzzling",
    }
}

/// What a fish hears from its chosen partner this step (§6.3's signal).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Heard {
    /// The partner intends to mate (or is avoiding something with *mate* in its memory).
    pub mating: bool,
    /// ... and its intended partner is this fish.
    pub to_me: bool,
    /// The partner's courtship stage.
    pub stage: Stage,
}

/// One fish's courtship (§6.3), kept in its [`MindState`].
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Courtship {
    /// The courtship's stage (§6.3).
    pub stage: Stage,
    /// The fish courted.
    pub partner: Option<Target>,
    /// This fish's sex (set by [`exchange`]).
    pub male: bool,
    /// Loops counted around the female (the male's).
    pub loops: u32,
    /// Touches of the female's abdomen (the male's).
    pub touches: u32,
    /// The male's bearing around the female wound since the last counted loop, radians.
    pub winding: f64,
    /// The male's last bearing around the female, radians.
    pub last_bearing: Option<f64>,
    /// Looping direction: +1 counter-clockwise seen from above, −1 clockwise, 0 not chosen.
    pub sense: f64,
    /// The female's heading wound while circling, radians.
    pub circled: f64,
    /// The female's last heading seen while circling, radians.
    pub last_heading: Option<f64>,
    /// Seconds in the current stage.
    pub timer: f64,
    /// Seconds the partner has been lost (see the module's abandonment).
    pub lost: f64,
    /// Seconds of display to a female who chose another (case 2).
    pub display: f64,
    /// Seconds left of backing off after a touch.
    pub backoff: f64,
    /// Height where the spawning ascent began, metres.
    pub rise_from: Option<f64>,
    /// A fish given up on and the seconds it is still shunned.
    pub shun: Option<(Target, f64)>,
    /// The partner's signal of this step.
    pub heard: Option<Heard>,
    /// The last focus on the partner, with the partner it was on.
    pub seen: Option<(Target, Focus)>,
    /// Seconds since the partner was last seen (see [`UNSEEN_S`]).
    pub unseen: f64,
    /// Metres from the centre of mass up to the surface (set by the mind).
    pub headroom: f64,
    /// Where a fish holding station in a current began to hold it this stage, metres.
    #[serde(default)]
    pub station: Option<DVec3>,
    /// The horizontal way, metres, from the fish's centre to the nearest point at least
    /// [`WALL_CLEAR_BL`] body lengths from every side wall (zero where it is that clear; set
    /// by the mind each step).
    #[serde(default)]
    pub room: DVec3,
    /// Looping in a current, the paper's way (a point in front of her head, his mouth
    /// reaching it counted): whether his mouth is within reach of the point now; `None`
    /// while looping round her (still water), where the mind counts circuits instead.
    #[serde(default)]
    pub at_point: Option<bool>,
}

impl Courtship {
    /// A female's courtship before it begins: stage 0, nothing counted (equal to the
    /// `Default`).
    pub const IDLE: Courtship = Courtship {
        stage: Stage::None,
        partner: None,
        male: false,
        loops: 0,
        touches: 0,
        winding: 0.0,
        last_bearing: None,
        sense: 0.0,
        circled: 0.0,
        last_heading: None,
        timer: 0.0,
        lost: 0.0,
        display: 0.0,
        backoff: 0.0,
        rise_from: None,
        shun: None,
        heard: None,
        seen: None,
        unseen: 0.0,
        headroom: 0.0,
        station: None,
        room: DVec3::ZERO,
        at_point: None,
    };
    /// A male's, the same.
    pub const IDLE_MALE: Courtship = Courtship { male: true, ..Courtship::IDLE };

    /// Whether this is an idle courtship ([`Courtship::IDLE`] or [`Courtship::IDLE_MALE`]),
    /// whatever its headroom (which the mind writes afresh each step before it is read).
    fn idle(&self) -> bool {
        let idle = if self.male { Courtship::IDLE_MALE } else { Courtship::IDLE };
        Courtship { headroom: 0.0, room: DVec3::ZERO, ..*self } == idle
    }
}

/// A fish's [`Courtship`], held on the heap only while the fish courts (or wants to, or
/// shuns someone): most fishes of a crowd never court, and the idle courtship they would
/// each carry is 272 bytes. Reads see an idle courtship of the fish's sex; the first write
/// through `DerefMut` allocates it; [`CourtshipBox::reset`] gives it back. Serialized as the
/// plain [`Courtship`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CourtshipBox {
    male: bool,
    courting: Option<Box<Courtship>>,
}

impl std::ops::Deref for CourtshipBox {
    type Target = Courtship;
    fn deref(&self) -> &Courtship {
        match &self.courting {
            Some(c) => c,
            None if self.male => &Courtship::IDLE_MALE,
            None => &Courtship::IDLE,
        }
    }
}

impl std::ops::DerefMut for CourtshipBox {
    fn deref_mut(&mut self) -> &mut Courtship {
        let male = self.male;
        self.courting.get_or_insert_with(|| Box::new(Courtship { male, ..Courtship::IDLE }))
    }
}

impl From<Courtship> for CourtshipBox {
    fn from(c: Courtship) -> Self {
        Self { male: c.male, courting: (!c.idle()).then(|| Box::new(c)) }
    }
}

impl Serialize for CourtshipBox {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        (**self).serialize(s)
    }
}

impl<'de> Deserialize<'de> for CourtshipBox {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        Courtship::deserialize(d).map(Self::from)
    }
}

impl CourtshipBox {
    /// Whether the courtship is held (the fish courts, wants to, or shuns someone).
    pub fn is_held(&self) -> bool {
        self.courting.is_some()
    }

    /// Sets the fish's sex (allocating nothing).
    pub fn set_male(&mut self, male: bool) {
        self.male = male;
        if let Some(c) = self.courting.as_mut() {
            c.male = male;
        }
    }

    /// [`Courtship::reset`], giving the courtship back once nothing of it is left.
    pub fn reset(&mut self) {
        if let Some(c) = self.courting.as_mut() {
            c.reset();
        }
        self.give_back_if_idle();
    }

    /// Gives the courtship back if it is idle.
    fn give_back_if_idle(&mut self) {
        if self.courting.as_ref().is_some_and(|c| c.idle()) {
            self.courting = None;
        }
    }

    /// [`Courtship::observe`], for a held courtship (an idle one counts nothing); the sex
    /// is set in any case.
    pub fn observe(&mut self, me: &SelfView, senses: SensesView) {
        self.set_male(me.male);
        if let Some(c) = self.courting.as_mut() {
            c.observe(me, senses);
        }
    }

    /// [`Courtship::recall`], writing nothing when nothing is chosen outside a courtship
    /// (what it would write, the seconds unseen, is read only once a courtship has begun,
    /// and a courtship begins on a partner chosen): a fish that wants to mate and sees no one
    /// holds no courtship.
    pub fn recall(&mut self, chosen: Option<(Target, Focus)>, dt: f64) -> Option<(Target, Focus)> {
        if chosen.is_none() && self.stage == Stage::None {
            if let Some(c) = self.courting.as_mut() {
                c.unseen += dt;
            }
            return None;
        }
        Courtship::recall(self, chosen, dt)
    }

    /// Sets [`Courtship::room`] of a held courtship (an idle one reads it only after a step
    /// of the mind has set it) from the tank's extent `size`, the fish's centre `com` and its
    /// body length, metres.
    pub fn set_room(&mut self, size: DVec3, com: DVec3, length: f64) {
        if let Some(c) = self.courting.as_mut() {
            let clear = WALL_CLEAR_BL * length;
            let mut room = DVec3::ZERO;
            for k in 0..2 {
                // In a tank narrower than twice the clearance, its middle.
                let (lo, hi) = (clear.min(size[k] / 2.0), (size[k] - clear).max(size[k] / 2.0));
                room[k] = com[k].clamp(lo, hi) - com[k];
            }
            c.room = room;
        }
    }

    /// Sets the height to the surface of a held courtship (an idle one reads it only after a
    /// step of the mind has set it).
    pub fn set_headroom(&mut self, headroom: f64) {
        if let Some(c) = self.courting.as_mut() {
            c.headroom = headroom;
        }
    }
}

impl Courtship {
    /// Back to stage 0, partner forgotten (the shun and sex are kept).
    pub fn reset(&mut self) {
        *self = Courtship { shun: self.shun, male: self.male, ..Courtship::default() };
    }

    /// Whether `t` is shunned now.
    pub fn shuns(&self, t: Target) -> bool {
        self.shun.is_some_and(|(s, left)| s == t && left > 0.0)
    }

    /// Whether this fish is committed to its partner: from circling on (§6.3 lets a female
    /// change partner only during looping), and a male from the moment the female he loops
    /// for has chosen him (the paper's males choose by proximity; one that left a female who
    /// answered him for a nearer one would leave every courtship among several females).
    pub fn committed(&self) -> bool {
        self.stage >= Stage::Circling
            || (self.male && self.stage == Stage::Looping && self.heard.is_some_and(|h| h.to_me))
    }

    /// The mind's count of the ritual's circuits, every step whatever the intention (a loop
    /// interrupted by avoiding something goes on counting): a looping male's bearing around
    /// the female he perceives (in still water: in a current the looping routine counts his
    /// reaches of the point in front of her, [`Courtship::at_point`]), a circling female's own
    /// heading. While she is out of sight the last bearing is kept, and the turn made
    /// meanwhile is counted on sight again (as the smallest angle between the two bearings).
    pub fn observe(&mut self, me: &SelfView, senses: SensesView) {
        self.male = me.male;
        if self.male && self.stage == Stage::Looping && self.at_point.is_none() {
            let Some(t) = self.partner else { return };
            let Some(p) = senses.percepts.iter().find(|p| {
                p.kind == PerceptKind::Fish && Target::Fish { index: p.index, generation: p.generation } == t
            }) else {
                return;
            };
            let rel = horizontal(me.frame.com - p.position);
            if self.sense == 0.0 {
                self.sense = sense_of(rel, me.velocity, me.frame.forward);
            }
            if rel.length() > LOOP_FAR_RADII * LOOP_RADIUS_BL * p.size as f64 {
                // Too far to be looping around her: the partial circuit does not count.
                self.winding = 0.0;
                self.last_bearing = None;
                return;
            }
            let bearing = rel.y.atan2(rel.x);
            if let Some(last) = self.last_bearing {
                self.winding += wrap(bearing - last);
            }
            self.last_bearing = Some(bearing);
            if self.winding * self.sense >= TAU {
                self.loops += 1;
                self.winding -= self.sense * TAU;
            }
        } else {
            self.last_bearing = None;
        }
        if !self.male && self.stage == Stage::Circling {
            let h = me.frame.forward.y.atan2(me.frame.forward.x);
            if let Some(last) = self.last_heading {
                self.circled += wrap(h - last);
            }
            self.last_heading = Some(h);
        } else {
            self.last_heading = None;
        }
    }

    /// While nuzzling, what the collision check is to see: `senses` less the fishes outside
    /// [`TIGHT_BOX`] (rocks, walls, seabed and surface keep the full box); else none.
    pub fn tight_senses(&self, me: &SelfView, senses: SensesView) -> Option<Senses> {
        if self.stage != Stage::Nuzzling {
            return None;
        }
        let f = me.frame;
        let [bx, by, bz] = TIGHT_BOX.map(|b| b * me.length);
        let mut s = senses.to_owned();
        s.percepts.retain(|p| {
            if p.kind != PerceptKind::Fish {
                return true;
            }
            let r = p.position - f.com;
            r.dot(f.forward).abs() <= bx && r.dot(f.left).abs() <= by && r.dot(f.up).abs() <= bz
        });
        Some(s)
    }

    /// The mind's mate focus with memory: the focuser's `chosen`, or, while a courting fish
    /// does not see its partner, the partner where it was last seen for up to [`UNSEEN_S`].
    pub fn recall(&mut self, chosen: Option<(Target, Focus)>, dt: f64) -> Option<(Target, Focus)> {
        match chosen {
            Some(c) => {
                self.seen = Some(c);
                self.unseen = 0.0;
                Some(c)
            }
            None => {
                self.unseen += dt;
                match self.seen {
                    Some((t, f))
                        if self.stage != Stage::None && self.partner == Some(t) && self.unseen < UNSEEN_S =>
                    {
                        Some((t, f))
                    }
                    _ => None,
                }
            }
        }
    }
}

/// The way a fish at `rel` from the female (horizontal) is going round her: +1
/// counter-clockwise seen from above, −1 clockwise.
pub fn sense_of(rel: DVec2, velocity: DVec3, forward: DVec3) -> f64 {
    let v = horizontal(velocity);
    let v = if v.length_squared() > 1e-12 { v } else { horizontal(forward) };
    if rel.perp_dot(v) >= 0.0 {
        1.0
    } else {
        -1.0
    }
}

/// What a fish's mind says to a partner: whether it intends to mate, and with whom.
fn intent(m: &MindState) -> (bool, Option<Target>) {
    match m.intention {
        Intention::Mate => (true, m.target),
        Intention::Avoid => match m.memory {
            Some(mem) if mem.intention == Intention::Mate => (true, Some(mem.target)),
            _ => (false, None),
        },
        _ => (false, None),
    }
}

/// The signal (§6.3), serially between the mind and behavior stages: each fish intending to
/// mate hears its chosen partner's intention, intended partner and stage.
pub fn exchange(minds: &mut [MindState], fish: &[Peer]) {
    exchange_into(minds, fish, &mut Vec::new());
}

/// What each fish says (its intention to mate, its intended partner) and its stage.
pub(crate) type Said = ((bool, Option<Target>), Stage);

/// [`exchange`], with the list of what each fish says kept by the caller across steps.
pub(crate) fn exchange_into(minds: &mut [MindState], fish: &[Peer], said: &mut Vec<Said>) {
    said.clear();
    said.extend(minds.iter().map(|m| (intent(m), m.courtship.stage)));
    for (i, m) in minds.iter_mut().enumerate() {
        let f = &fish[i];
        m.courtship.set_male(f.male);
        if m.courtship.heard.is_some() {
            m.courtship.heard = None;
        }
        if m.intention != Intention::Mate || !f.alive {
            continue;
        }
        let Some(Target::Fish { index, generation }) = m.target else { continue };
        let j = index as usize;
        if fish.get(j).is_none_or(|g| !g.alive || g.generation != generation) {
            continue;
        }
        let me = Target::Fish { index: i as u32, generation: f.generation };
        let ((mating, partner), stage) = said[j];
        m.courtship.heard = Some(Heard { mating, to_me: mating && partner == Some(me), stage });
    }
}

/// Each step, whatever the intention: the shun runs down, and a courting fish that is not
/// mating loses its partner by the second (abandoning after [`ABANDON_S`]).
pub fn tick(st: &mut MindState, dt: f64) {
    let c = &mut st.courtship;
    if let Some((t, left)) = c.shun {
        c.shun = if left > dt { Some((t, left - dt)) } else { None };
    }
    if st.intention != Intention::Mate && c.stage != Stage::None {
        c.lost += dt;
        if c.lost > ABANDON_S {
            c.reset();
        }
    }
    c.give_back_if_idle();
}

/// The angle `d` wrapped into (−π, π], radians.
pub fn wrap(d: f64) -> f64 {
    let d = (d + std::f64::consts::PI).rem_euclid(TAU) - std::f64::consts::PI;
    if d <= -std::f64::consts::PI {
        d + TAU
    } else {
        d
    }
}

/// The horizontal (x, y) part of `v`, the vertical dropped.
pub fn horizontal(v: DVec3) -> DVec2 {
    DVec2::new(v.x, v.y)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_idle_courtship_is_not_held_and_a_reset_one_is_given_back() {
        assert_eq!(Courtship::default(), Courtship::IDLE);
        let mut c = CourtshipBox::default();
        c.set_male(true);
        c.set_headroom(3.0);
        assert!(!c.is_held());
        assert_eq!(*c, Courtship::IDLE_MALE);
        c.stage = Stage::Looping;
        c.loops = 2;
        assert!(c.is_held() && c.male && c.loops == 2);
        c.reset();
        assert!(!c.is_held());
        assert_eq!(*c, Courtship::IDLE_MALE);
        // A shun outlives the reset, and keeps the courtship held.
        c.shun = Some((Target::Fish { index: 1, generation: 0 }, 5.0));
        c.reset();
        assert!(c.is_held() && c.shun.is_some());
    }

    #[test]
    fn room_points_clear_of_the_side_walls() {
        // A 1 m fish in a 20 × 7 m tank: 4.5 m clear of the x walls, the middle in y.
        let mut c = CourtshipBox::default();
        c.set_room(DVec3::new(20.0, 7.0, 5.0), DVec3::new(1.0, 2.0, 4.0), 1.0);
        assert!(!c.is_held(), "an idle courtship is left idle");
        c.stage = Stage::Looping;
        c.set_room(DVec3::new(20.0, 7.0, 5.0), DVec3::new(1.0, 2.0, 4.0), 1.0);
        assert!((c.room - DVec3::new(3.5, 1.5, 0.0)).length() < 1e-12, "{:?}", c.room);
        c.set_room(DVec3::new(20.0, 7.0, 5.0), DVec3::new(17.0, 3.5, 0.5), 1.0);
        assert!((c.room - DVec3::new(-1.5, 0.0, 0.0)).length() < 1e-12, "{:?}", c.room);
        c.set_room(DVec3::new(20.0, 12.0, 5.0), DVec3::new(10.0, 6.0, 2.0), 1.0);
        assert_eq!(c.room, DVec3::ZERO);
        c.reset();
        assert!(!c.is_held(), "the room does not keep a reset courtship held");
    }

    #[test]
    fn a_held_or_idle_courtship_serializes_as_the_plain_one() {
        let mut c = CourtshipBox::default();
        c.set_male(true);
        assert_eq!(serde_json::to_string(&c).unwrap(), serde_json::to_string(&Courtship::IDLE_MALE).unwrap());
        c.stage = Stage::Circling;
        c.timer = 1.5;
        let json = serde_json::to_string(&c).unwrap();
        assert_eq!(json, serde_json::to_string(&*c).unwrap());
        let back: CourtshipBox = serde_json::from_str(&json).unwrap();
        assert_eq!(back, c);
        let idle: CourtshipBox =
            serde_json::from_str(&serde_json::to_string(&Courtship::IDLE).unwrap()).unwrap();
        assert!(!idle.is_held());
    }
}
