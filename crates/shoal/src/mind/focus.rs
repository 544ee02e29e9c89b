//! The perception focuser (§5): passes the behavior routines only what the intention needs —
//! the most dangerous obstacle with qualitative constraints ("obstacle to the left ⇒ no left
//! turn"), the chosen food or prey, the chosen mate, the most threatening predator, the
//! school around the fish.

use glam::DVec3;
use serde::{Deserialize, Serialize};

use super::courtship::{Courtship, Stage};
use super::{FishHabits, SelfView, Surroundings, Target, BETA1, BETA2};
use crate::senses::{Percept, PerceptKind, Senses, SensesView};
use crate::species::Kind;
use crate::world::water::Tank;

/// Seconds of travel at the current speed added in front of the sensitivity box for static
/// obstacles (rocks, walls, seabed, surface): a 90° turn takes about 4 s, so a box that
/// reached only half a body length past the snout would see a rock too late to turn.
pub const LOOKAHEAD_S: f64 = 3.0;

/// Qualitative constraints on the avoiding routines: which ways are blocked.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Constraints {
    /// An obstacle on the left: no left turn.
    pub no_left: bool,
    /// An obstacle on the right: no right turn.
    pub no_right: bool,
    /// An obstacle above: no ascent.
    pub no_up: bool,
    /// An obstacle below: no descent.
    pub no_down: bool,
}

/// What the focuser passes to the behavior routines.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub enum Focus {
    /// Nothing passed (no intention needs anything, or none has been chosen).
    #[default]
    None,
    /// The most dangerous obstacle: a point of a rock, wall, seabed or surface (`fish` false)
    /// or another fish's centre (`fish` true), with its velocity.
    Avoid {
        /// The obstacle point or fish centre, metres.
        point: DVec3,
        /// Its velocity, metres per second (zero for static obstacles).
        velocity: DVec3,
        /// True for a fish, false for a static obstacle.
        fish: bool,
        /// Which ways are blocked.
        constraints: Constraints,
    },
    /// The most threatening predator.
    Escape {
        /// The predator's centre (or where it was last seen), metres.
        predator: DVec3,
        /// Its velocity, metres per second (zero when only remembered).
        velocity: DVec3,
        /// The nearest schoolmate in sight, if any: a fleeing fish darts away from it too.
        #[serde(default)]
        neighbour: Option<DVec3>,
    },
    /// Schoolmates in sight: their mean position and mean unit heading, and the nearest.
    School {
        /// Mean centre of the schoolmates in sight, metres.
        centre: DVec3,
        /// Mean of their unit velocity directions, normalized (zero if they cancel).
        heading: DVec3,
        /// Centre of the nearest schoolmate, metres.
        nearest: DVec3,
        /// Number of schoolmates in sight.
        count: u32,
    },
    /// The food particle, bait or prey to eat.
    Food {
        /// Its position (a prey's centre), metres.
        position: DVec3,
        /// Its velocity, metres per second.
        velocity: DVec3,
        /// True for prey (a fish), false for a particle or the bait.
        fish: bool,
    },
    /// The chosen mate: its centre, velocity and body length.
    Mate {
        /// The mate's centre of mass, metres.
        position: DVec3,
        /// Its velocity, metres per second.
        velocity: DVec3,
        /// Its body length, metres.
        #[serde(default)]
        size: f64,
    },
}

/// The body-frame coordinates (forward, left, up) of `p` relative to the centre of mass.
fn local(me: &SelfView, p: DVec3) -> DVec3 {
    let r = p - me.frame.com;
    DVec3::new(r.dot(me.frame.forward), r.dot(me.frame.left), r.dot(me.frame.up))
}

/// Scale of the collision sensitivity box towards other fishes for a fish in a school's
/// formation (§6.2: "to create more compact schools, the collision sensitivity region of a
/// schooling fish is decreased, once it gets into formation"); rocks and walls keep the
/// full box. This is the loose formation's, kept near a rock or with a predator in sight.
pub const FORMATION_BOX_SCALE: f64 = 0.8;
/// The same in the close formation, kept in open water
/// ([`crate::mind::MindState::close_formation`]).
pub const CLOSE_FORMATION_BOX_SCALE: f64 = 0.55;

/// The *avoid* focus if anything is inside the collision sensitivity box: the nearest such
/// thing, and constraints from all of them (one off to the left forbids a left turn, below
/// forbids diving, and so on). `in_formation`: the fish is schooling, and its box towards
/// fishes shrinks by [`FORMATION_BOX_SCALE`], or by [`CLOSE_FORMATION_BOX_SCALE`] if `close`.
pub fn collision(
    me: &SelfView,
    h: &FishHabits,
    world: &Surroundings,
    in_formation: bool,
    close: bool,
) -> Option<Focus> {
    let bl = me.length;
    let [bx, by, bz] = h.sensitivity_box.map(|b| b * bl);
    let fish_scale = match (in_formation, close) {
        (true, true) => CLOSE_FORMATION_BOX_SCALE,
        (true, false) => FORMATION_BOX_SCALE,
        _ => 1.0,
    };
    let ahead = bx + me.velocity.dot(me.frame.forward).max(0.0) * LOOKAHEAD_S;
    let com = me.frame.com;
    let tank = world.tank;
    let (floor, _) = tank.seabed_at(com.x, com.y);
    let size = tank.size;
    let walls = [
        DVec3::new(0.0, com.y, com.z),
        DVec3::new(size.x, com.y, com.z),
        DVec3::new(com.x, 0.0, com.z),
        DVec3::new(com.x, size.y, com.z),
        DVec3::new(com.x, com.y, floor),
        DVec3::new(com.x, com.y, size.z),
    ];
    let rocks = world.senses.obstacles.iter().map(|o| me.snout + o.direction * o.distance);
    let mut best: Option<(f64, Focus)> = None;
    let mut cons = Constraints::default();
    let mut consider = |p: DVec3, v: DVec3, fish: bool, front: f64| {
        let l = local(me, p);
        let k = if fish { fish_scale } else { 1.0 };
        if l.x < -bx * k || l.x > front || l.y.abs() > by * k || l.z.abs() > bz * k {
            return;
        }
        if l.y > 0.25 * by {
            cons.no_left = true;
        }
        if l.y < -0.25 * by {
            cons.no_right = true;
        }
        if l.z > 0.25 * bz {
            cons.no_up = true;
        }
        if l.z < -0.25 * bz {
            cons.no_down = true;
        }
        let d = l.length();
        if best.as_ref().is_none_or(|(b, _)| d < *b) {
            let f = Focus::Avoid { point: p, velocity: v, fish, constraints: Constraints::default() };
            best = Some((d, f));
        }
    };
    for p in walls.into_iter().chain(rocks) {
        consider(p, DVec3::ZERO, false, ahead);
    }
    for p in world.senses.percepts.iter().filter(|p| p.kind == PerceptKind::Fish) {
        consider(p.position, p.velocity.as_dvec3(), true, bx * fish_scale);
    }
    best.map(|(_, f)| match f {
        Focus::Avoid { point, velocity, fish, .. } => {
            Focus::Avoid { point, velocity, fish, constraints: cons }
        }
        other => other,
    })
}

fn is_fish(p: &Percept) -> bool {
    p.kind == PerceptKind::Fish
}

fn is_food(p: &Percept) -> bool {
    matches!(p.kind, PerceptKind::Food | PerceptKind::Bait)
}

fn target_of(p: &Percept) -> Target {
    if is_fish(p) {
        Target::Fish { index: p.index, generation: p.generation }
    } else {
        Target::Food { index: p.index, generation: p.generation }
    }
}

fn matches(p: &Percept, t: Target) -> bool {
    match t {
        Target::Fish { index, generation } => is_fish(p) && p.index == index && p.generation == generation,
        Target::Food { index, generation } => is_food(p) && p.index == index && p.generation == generation,
    }
}

fn food_focus(p: &Percept) -> Focus {
    Focus::Food { position: p.position, velocity: p.velocity.as_dvec3(), fish: is_fish(p) }
}

/// The focus on `target` if it is still perceived (for resuming a remembered intention):
/// food for a food particle or bait, food (prey) or a mate for a fish, by `mate`.
pub fn locate(world: &Surroundings, target: Target, mate: bool) -> Option<Focus> {
    let p = world.senses.percepts.iter().find(|p| matches(p, target))?;
    Some(if mate { mate_focus(p) } else { food_focus(p) })
}

/// The senses less the fishes a hunting predator may eat (§6.1: it does not steer clear of
/// prey, it means to suck them in): those of any other kind.
pub fn without_prey(senses: SensesView, world: &Surroundings) -> Senses {
    let mut s = senses.to_owned();
    let predator =
        |p: &Percept| world.species.get(p.species as usize).is_some_and(|s| s.mind.kind == Kind::Predator);
    s.percepts.retain(|p| !is_fish(p) || predator(p));
    s
}

/// Body lengths within which a hunting predator strikes at its prey rather than turn from a
/// rock or wall beyond it (a choice; the paper is silent).
pub const STRIKE_BL: f64 = 5.0;

/// Bearing from the heading within which a hunting predator strikes at its prey rather than
/// turn from a rock or wall beyond it, degrees: anywhere in front of its mouth (a choice; the
/// paper is silent). A prey pressed against a wall dodges beside the predator's head, and a
/// predator that turned from the wall whenever its prey was more than 45° off (the earlier
/// choice) gave up most such chases: on the generator's predation draws (`docs/generalization.md`)
/// 90° passes 102 of 120 against 87 with 45° (70°–180° all gave 99–106).
pub const STRIKE_BEARING_DEG: f64 = 90.0;

/// Whether a hunting predator keeps on at its prey `target` (or a fish eating, at its food
/// particle) despite the static obstacle of `avoid`: the prey is within [`STRIKE_BL`] of the
/// mouth and within [`STRIKE_BEARING_DEG`] of the heading, and the obstacle is a wall, the
/// surface or the seabed (the prey is inside the tank, so the way to it never crosses them)
/// or a rock farther than the prey by a body length.
pub fn strike(me: &SelfView, avoid: &Focus, world: &Surroundings, target: Option<Target>) -> bool {
    let Focus::Avoid { point, fish: false, .. } = *avoid else { return false };
    let Some(p) = target.and_then(|t| world.senses.percepts.iter().find(|p| matches(p, t))) else {
        return false;
    };
    let to = p.position - me.snout;
    let d = to.length();
    let size = world.tank.size;
    let (floor, _) = world.tank.seabed_at(point.x, point.y);
    let e = 1e-9;
    let boundary = point.x <= e
        || point.y <= e
        || point.x >= size.x - e
        || point.y >= size.y - e
        || point.z >= size.z - e
        || point.z <= floor + e;
    d < STRIKE_BL * me.length
        && me.frame.forward.angle_between(to.normalize_or_zero()) < STRIKE_BEARING_DEG.to_radians()
        && (boundary || point.distance(me.snout) > d + me.length)
}

/// Picks the candidate of least cost, keeping `current` unless another is cheaper by more
/// than `threshold` (§5's persistence: l_c − l_n > threshold switches target).
fn choose<'a>(
    candidates: impl Iterator<Item = (&'a Percept, f64)>,
    current: Option<Target>,
    threshold: f64,
) -> Option<&'a Percept> {
    let mut best: Option<(&Percept, f64)> = None;
    let mut cur: Option<(&Percept, f64)> = None;
    for (p, c) in candidates {
        if current.is_some_and(|t| matches(p, t)) {
            cur = Some((p, c));
        }
        if best.is_none_or(|(_, b)| c < b) {
            best = Some((p, c));
        }
    }
    match (cur, best) {
        (Some((cp, cc)), Some((_, bc))) if cc - bc <= threshold => Some(cp),
        (_, b) => b.map(|(p, _)| p),
    }
}

/// Predator's cost of prey k (§6.1): C_k = d_k(1 + β₁S_k + β₂E_k/π), d_k from the mouth to
/// the prey's centre, S_k = 1 if another fish of its species is within two of its body
/// lengths (it is in a school), E_k the angle between the predator's heading and the prey.
pub fn prey_cost(me: &SelfView, p: &Percept, all: &[Percept]) -> f64 {
    let to = p.position - me.snout;
    let d = to.length();
    let school = all.iter().any(|q| {
        is_fish(q)
            && q.species == p.species
            && (q.index, q.generation) != (p.index, p.generation)
            && q.position.distance(p.position) < 2.0 * p.size as f64
    });
    let e = me.frame.forward.angle_between(to.normalize_or_zero()).clamp(0.0, std::f64::consts::PI);
    d * (1.0 + BETA1 * f64::from(u8::from(school)) + BETA2 * e / std::f64::consts::PI)
}

/// The *eat* focus: for a predator the prey of least cost C_k; for others the nearest food
/// particle or bait, by mouth distance. Persistence applies (`current`).
pub fn food(
    me: &SelfView,
    h: &FishHabits,
    kind: Kind,
    world: &Surroundings,
    current: Option<Target>,
) -> Option<(Target, Focus)> {
    let all = &world.senses.percepts;
    let threshold = h.persistence * me.length;
    let chosen = if kind == Kind::Predator {
        let prey = all.iter().filter(|p| {
            is_fish(p) && world.species.get(p.species as usize).is_some_and(|s| s.mind.kind != Kind::Predator)
        });
        choose(prey.map(|p| (p, prey_cost(me, p, all))), current, threshold)
    } else {
        let food = all.iter().filter(|p| is_food(p));
        choose(food.map(|p| (p, p.position.distance(me.snout))), current, threshold)
    }?;
    Some((target_of(chosen), food_focus(chosen)))
}

fn mate_focus(p: &Percept) -> Focus {
    Focus::Mate { position: p.position, velocity: p.velocity.as_dvec3(), size: p.size as f64 }
}

/// The *mate* focus (§6.3): a male prefers females of his own species (others cost double)
/// and closer ones; a female prefers larger males, then closer ones. `males` gives each
/// fish slot's sex. Persistence applies. A fish the courtship gave up on is not chosen while
/// shunned, and one committed to its partner (circling or later) chooses no other.
pub fn mate(
    me: &SelfView,
    h: &FishHabits,
    world: &Surroundings,
    males: &[bool],
    current: Option<Target>,
    court: &Courtship,
) -> Option<(Target, Focus)> {
    let all = &world.senses.percepts;
    if court.committed() {
        // Out of sight, the courtship remembers where the partner was (Courtship::recall).
        let p = court.partner.and_then(|t| all.iter().find(|p| matches(p, t)))?;
        return Some((target_of(p), mate_focus(p)));
    }
    // A female being looped for turns only to a larger male (§6.3: "the female fish may
    // reject her initial partner and turn to a new larger male fish if the latter joins in the
    // looping display").
    // Out of sight, her partner is as large as when last seen.
    let courted = current.and_then(|t| all.iter().find(|p| matches(p, t))).map(|p| p.size as f64).or(
        match court.seen {
            Some((t, Focus::Mate { size, .. })) if Some(t) == court.partner => Some(size),
            _ => None,
        },
    );
    let larger_than = courted.filter(|_| !me.male && court.stage == Stage::Looping);
    let candidates = all.iter().filter(|p| {
        is_fish(p)
            && males.get(p.index as usize).is_some_and(|&m| m != me.male)
            && world.species.get(p.species as usize).is_some_and(|s| s.mind.kind != Kind::Predator)
            && !court.shuns(target_of(p))
            && larger_than.is_none_or(|size| p.size as f64 > size || current.is_some_and(|t| matches(p, t)))
    });
    let cost = |p: &Percept| {
        let d = p.position.distance(me.frame.com);
        let species = if p.species as usize == me.species { 1.0 } else { 2.0 };
        if me.male {
            d * species
        } else {
            // Size dominates: a male twice as large is preferred from eight times as far.
            d * species * (me.length / p.size.max(1e-3) as f64).powi(3)
        }
    };
    // Joining the display is enough for a larger male: no persistence holds her to the smaller.
    let threshold = if larger_than.is_some() { 0.0 } else { h.persistence * me.length };
    let chosen = choose(candidates.map(|p| (p, cost(p))), current, threshold)?;
    Some((target_of(chosen), mate_focus(chosen)))
}

/// The *school* focus: the fishes of the same species in sight, or none.
pub fn school(me: &SelfView, world: &Surroundings) -> Option<Focus> {
    let mut n = 0u32;
    let mut centre = DVec3::ZERO;
    let mut heading = DVec3::ZERO;
    let mut nearest: Option<(f64, DVec3)> = None;
    for p in world.senses.percepts.iter().filter(|p| is_fish(p) && p.species as usize == me.species) {
        n += 1;
        centre += p.position;
        heading += p.velocity.as_dvec3().normalize_or_zero();
        let d = p.position.distance(me.frame.com);
        if nearest.is_none_or(|(b, _)| d < b) {
            nearest = Some((d, p.position));
        }
    }
    let (_, nearest) = nearest?;
    let heading = heading.normalize_or_zero();
    let heading = turn_from_walls(me, world.tank, heading);
    Some(Focus::School { centre: centre / n as f64, heading, nearest, count: n })
}

/// The nearest fish of its own species in sight (by distance from the eye), for a fleeing
/// fish's flash expansion.
pub fn nearest_schoolmate(me: &SelfView, world: &Surroundings) -> Option<DVec3> {
    world
        .senses
        .percepts
        .iter()
        .filter(|p| is_fish(p) && p.species as usize == me.species)
        .min_by(|a, b| a.distance.total_cmp(&b.distance))
        .map(|p| p.position)
}

/// Body lengths from a rock's outline within which a schooling fish steers its course round
/// the rock (the default vision radius: a rock in sight; a choice, measured with
/// [`SCHOOL_ROCK_CLEAR_BL`] on the generator of schools meeting rocks, `docs/minds.md`).
pub const SCHOOL_ROCK_AHEAD_BL: f64 = 12.0;
/// Body lengths by which a schooling fish clears a rock's outline when it steers round it.
pub const SCHOOL_ROCK_CLEAR_BL: f64 = 1.0;

/// The heading a schooling fish follows past the rocks it sees (§6.2: "the autonomous obstacle
/// avoidance behavior of individual fishes may cause the school to split into two groups and
/// rejoin once the obstacle is cleared"). While the fish is calm (no predator in sight) and a
/// rock's outline ([`crate::senses::ObstaclePercept`]) is ahead of it within
/// [`SCHOOL_ROCK_AHEAD_BL`], or abeam, it keeps to the school's course as it was when the
/// rock came in sight (`course`, remembered), turned round the rock (`round_rocks`); once
/// every rock is behind it, or a predator is in sight, `course` is forgotten and the school's
/// heading `heading` followed (a school in fear keeps to its mates, as it does in the loose
/// formation: measured, keeping the course before a predator among rocks fed the predator
/// of `scenes/predator.toml` three prey in 13 of seeds 1–16, against 16).
///
/// A choice; the paper leaves it to each fish's collision box, whose 90° turns, measured,
/// turned most schools away from a pillar whole: the first fishes to turn carried the
/// school's heading (the mean of its members') round with them, and the school went back the
/// way it came. Keeping to the remembered course, each fish turns only as far as it must to
/// pass the rock on its own side, so the school parts along the line of the rock's centre;
/// and as both parts come back to the same course once past it, they meet again.
pub fn past_rocks(
    me: &SelfView,
    world: &Surroundings,
    heading: DVec3,
    course: &mut Option<DVec3>,
    calm: bool,
) -> DVec3 {
    let bl = me.length;
    let com = me.frame.com;
    let base = course.unwrap_or(heading);
    let h = glam::DVec2::new(base.x, base.y).normalize_or_zero();
    // A rock in sight ahead, or abeam: not yet behind the fish by its outline and the clearance.
    let near = world.senses.obstacles.iter().any(|o| {
        let c = glam::DVec2::new(o.outline_center.x - com.x, o.outline_center.y - com.y);
        let r = o.outline_radius + SCHOOL_ROCK_CLEAR_BL * bl;
        o.outline_radius > 0.0 && c.length() - o.outline_radius <= SCHOOL_ROCK_AHEAD_BL * bl && c.dot(h) > -r
    });
    if !(near && calm) {
        *course = None;
        return heading;
    }
    round_rocks(me, world, *course.get_or_insert(heading))
}

/// The course `course` turned round the rocks ahead: where it would carry the fish's centre
/// of mass within [`SCHOOL_ROCK_CLEAR_BL`] of a rock's outline nearer than
/// [`SCHOOL_ROCK_AHEAD_BL`], it is turned in the horizontal plane to the tangent that clears
/// the outline by that much, on the side of the rock the fish is on (the rock's centre to the
/// left of the course: pass it on the right); the largest such turn over the rocks, at most
/// 90°. The course is the school's remembered one, so the side a fish chose stays chosen as it
/// turns.
fn round_rocks(me: &SelfView, world: &Surroundings, course: DVec3) -> DVec3 {
    use glam::DVec2;
    use std::f64::consts::{FRAC_PI_2, PI, TAU};
    let bl = me.length;
    let com = DVec2::new(me.frame.com.x, me.frame.com.y);
    let h = DVec2::new(course.x, course.y);
    if h.length_squared() < 1e-12 {
        return course;
    }
    let h = h.normalize();
    let phi_h = h.y.atan2(h.x);
    let wrap = |a: f64| (a + PI).rem_euclid(TAU) - PI;
    let mut turn: f64 = 0.0;
    for o in world.senses.obstacles.iter().filter(|o| o.outline_radius > 0.0) {
        let c = DVec2::new(o.outline_center.x, o.outline_center.y) - com;
        let d = c.length();
        let r = o.outline_radius + SCHOOL_ROCK_CLEAR_BL * bl;
        if c.dot(h) <= 0.0 || d - o.outline_radius > SCHOOL_ROCK_AHEAD_BL * bl {
            continue;
        }
        // The half angle of the cleared outline seen from the fish (inside it: abeam).
        let half = if d > r { (r / d).asin() } else { FRAC_PI_2 };
        let phi_c = c.y.atan2(c.x);
        let a = if h.perp_dot(c) < 0.0 {
            // The centre to the right: pass on the left.
            wrap(phi_c + half - phi_h).max(0.0)
        } else {
            wrap(phi_c - half - phi_h).min(0.0)
        }
        .clamp(-FRAC_PI_2, FRAC_PI_2);
        if a.abs() > turn.abs() {
            turn = a;
        }
    }
    if turn == 0.0 {
        return course;
    }
    let (s, c) = turn.sin_cos();
    DVec3::new(course.x * c - course.y * s, course.x * s + course.y * c, course.z)
}

/// Body lengths from a side wall within which a school turns from it (a choice, measured on
/// the generator's school draws: `docs/generalization.md`).
pub const SCHOOL_WALL_TURN_BL: f64 = 16.0;

/// The school's heading `heading`, turned from the tank's side walls as one: a wall that the
/// heading runs into, nearer than [`SCHOOL_WALL_TURN_BL`], turns it towards the side of the
/// tank's centre by up to 90°, the more the nearer the wall and the more squarely the heading
/// meets it (the turn is 90° times the largest `cos θ · (1 − d / SCHOOL_WALL_TURN_BL)` over
/// the walls it runs into, at most 1). The paper leaves walls to each fish's collision box (§6.2), which turns a fish
/// only within a few body lengths of the wall: a large school then swims into a wall or a
/// corner, and its fishes, each turning from the wall to its own side, lose the formation
/// (polarization under 0.3 for 10–15 s in the failing draws). Turning the followed heading
/// instead, every fish turns the same way, and a school rounds a wall as one. A rock each fish
/// passes on its own side ([`past_rocks`]), so that a school meeting one parts round it and
/// rejoins (§6.2); the seabed and surface are left to the collision box, and the school's
/// half-strength pitch keeps clear of them.
fn turn_from_walls(me: &SelfView, tank: &Tank, heading: DVec3) -> DVec3 {
    let r = SCHOOL_WALL_TURN_BL * me.length;
    let (com, size) = (me.frame.com, tank.size);
    let urge = [
        (DVec3::NEG_X, com.x),
        (DVec3::X, size.x - com.x),
        (DVec3::NEG_Y, com.y),
        (DVec3::Y, size.y - com.y),
    ]
    .into_iter()
    .map(|(n, d)| heading.dot(n).max(0.0) * (1.0 - d / r).max(0.0))
    .fold(0.0, f64::max);
    if urge <= 0.0 {
        return heading;
    }
    let to_centre = DVec3::new(0.5 * size.x - com.x, 0.5 * size.y - com.y, 0.0);
    let side = if heading.cross(to_centre).z >= 0.0 { 1.0 } else { -1.0 };
    let (s, c) = (side * urge.min(1.0) * std::f64::consts::FRAC_PI_2).sin_cos();
    DVec3::new(heading.x * c - heading.y * s, heading.x * s + heading.y * c, heading.z)
}
