//! Hydrodynamics: the water's response to the body's own motion (paper §2.2, §2.4).
//!
//! Face forces: for each surface triangle of area A, outward normal n and velocity v
//! relative to the water, `f = min[0, −A(n·v)] n` times the water coefficient, f/3 to each of
//! its nodes. Only faces pushing into the water feel it: a face moving away leaves a wake.
//! Thrust is not added anywhere; it emerges from the tail's faces sweeping sideways.
//!
//! Pectoral fins (§2.4) are not geometry. Under [`FinLaw::Lateral`] (the `shoal` preset)
//! each fin applies `F = −A‖v‖cos(γ) n` to the midsection nodes (1–12) on its side where the
//! fin sits (its lift on ring R1, its braking drag on all six), so that the fins pitch the
//! fish and unequal angles roll it, and a lateral force on R1 yaws it. Under
//! [`FinLaw::Plate`] (the `plate` preset) each is a flat plate at an angle of attack, with a
//! flat plate's lift and drag on the same nodes.

pub mod lanes;
pub mod suction;

use glam::DVec3;
use rayon::prelude::*;

use crate::body::integrate::External;
use crate::body::lanes::splat as lanes_splat;
use crate::body::params::FinLaw;
use crate::body::topology::{midsection, Side, NODES, SNOUT};
use crate::body::{BodyFrame, BodyModel, BodyState};

/// Adds the face forces of the body moving through water whose velocity at a point is
/// `current(p)` to `f`.
///
/// With `step = Some(h)` the forces are prepared for the prefactored integrator: faces on a
/// caudal-fin tip also record the drag's derivative for the tip, which the integrator then
/// treats implicitly; every other face's force is the one that, held over a step of h
/// seconds, gives the face's normal velocity the exact exponential decay that the linear law
/// `−kA(n·v)` gives it: coefficient `k·(1 − e^{−λh})/(λh)` with `λ = kA·Σ(1/mᵢ)/9`. This is
/// the paper's law when λh is small (it is, for every face but the fin's) and never lets
/// the water reverse a face in one step. `None` gives the plain law, for the reference
/// integrator's tiny sub-steps.
pub fn add_face_forces(
    model: &BodyModel,
    st: &BodyState,
    current: impl Fn(DVec3) -> DVec3,
    step: Option<f64>,
    ext: &mut External,
) {
    let f = &mut ext.force;
    let x = &st.x;
    let v = &st.v;
    for face in &model.faces {
        let [a, b, c] = face.nodes;
        let n2 = (x[b] - x[a]).cross(x[c] - x[a]);
        let centroid = (x[a] + x[b] + x[c]) * (1.0 / 3.0);
        let vrel = (v[a] + v[b] + v[c]) * (1.0 / 3.0) - current(centroid);
        // Only faces pushing into the water feel it; decide before normalizing.
        let d = n2.dot(vrel);
        if d <= 0.0 {
            continue;
        }
        let len2 = n2.length();
        // One division a face (the four-lane kernel's order, bit for bit).
        let inv = 1.0 / len2;
        let n = n2 * inv;
        let vn = d * inv;
        let mut k = face.coef * 0.5 * len2;
        if let (Some(t), Some(_)) = (face.tip, step) {
            // The integrator takes this face's drag on the fin tip implicitly.
            ext.tip_drag[t] += glam::DMat3::from_cols(n * n.x, n * n.y, n * n.z) * (k * (1.0 / 9.0));
        } else if let Some(h) = step {
            k *= lanes::decay_factor(lanes_splat(k * (face.inv_mass_sum * (h / 9.0)))).as_array_ref()[0];
        }
        let fi = n * (k * vn * (-1.0 / 3.0));
        f[a] += fi;
        f[b] += fi;
        f[c] += fi;
    }
}

/// Pectoral fin command (§2.4): each fin's angle γ ∈ [π/4, π] about the body's left axis,
/// π/2 being neutral (no force), and the braking extension in [0, 1].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FinCommand {
    /// Left fin angle γ, radians.
    pub left: f64,
    /// Right fin angle γ, radians.
    pub right: f64,
    /// Yaw in [−1, 1], positive to the left: under [`FinLaw::Lateral`] both fins deflected
    /// sideways; under [`FinLaw::Plate`] the fin on that side spread towards broadside by this
    /// fraction.
    pub yaw: f64,
    /// Brake: fins spread across the flow (γ = π), in [0, 1].
    pub brake: f64,
}

impl Default for FinCommand {
    fn default() -> Self {
        Self { left: std::f64::consts::FRAC_PI_2, right: std::f64::consts::FRAC_PI_2, yaw: 0.0, brake: 0.0 }
    }
}

/// The pectoral fin's stops: its angle γ (π/2 neutral) turns down to this (π/4)…
pub const FIN_GAMMA_MIN: f64 = std::f64::consts::FRAC_PI_4;
/// …and up to this (π, across the flow); a command beyond them holds the fin on its stop.
pub const FIN_GAMMA_MAX: f64 = std::f64::consts::PI;

/// Lift slope of a pectoral fin, per radian: a thin plate's 2π reduced for a fin of aspect
/// ratio 2 by the lifting-line factor AR/(AR + 2) (Helmbold's low-aspect-ratio form; Hoerner
/// & Borst 1985, *Fluid-Dynamic Lift*, ch. 3).
pub const FIN_LIFT_SLOPE: f64 = std::f64::consts::PI;
/// Largest attached-flow lift coefficient of the fin (the cap of the thin-plate term; a
/// flat plate stalls near C_L ≈ 1, Hoerner & Borst 1985).
pub const FIN_LIFT_MAX: f64 = 1.0;
/// Normal-force coefficient of a flat plate broadside to the flow (Hoerner 1965,
/// *Fluid-Dynamic Drag*, ch. 3: 1.17–1.28 for plates of aspect ratio 1–5).
pub const FIN_CD_BROADSIDE: f64 = 1.28;
/// Skin-friction drag coefficient of a fin held flat in the flow, both faces (Blasius's
/// laminar 1.328/√Re per face at Re ≈ 8,000, a 2 cm chord at 0.4 m/s).
pub const FIN_CD_FRICTION: f64 = 0.03;

/// Normal-force coefficient of a flat plate at angle of attack `alpha` in [0, π/2] (the
/// cross-flow model: a capped thin-plate lift term plus the broadside term,
/// `C_N = min(C_Lα sin α cos α, C_L,max) + C_D90 sin² α`), and the plate's friction drag,
/// both relative to [`FIN_CD_BROADSIDE`]: a fin broadside to the flow feels what a body face
/// of its area does under the paper's law, `A‖v‖`.
pub fn fin_coefficients(alpha: f64) -> (f64, f64) {
    let (s, c) = alpha.sin_cos();
    let cn = (FIN_LIFT_SLOPE * s * c).min(FIN_LIFT_MAX) + FIN_CD_BROADSIDE * s * s;
    (cn / FIN_CD_BROADSIDE, FIN_CD_FRICTION / FIN_CD_BROADSIDE)
}

/// One fin's plate angle about the body's left axis, radians in [−π/4, π/2] (0 flat, π/2
/// broadside, positive leading edge up), for its command γ, the brake and, on the side the
/// fish yaws to, the yaw's spread.
fn fin_plate_angle(gamma: f64, brake: f64, spread: f64) -> f64 {
    let g = gamma.clamp(FIN_GAMMA_MIN, FIN_GAMMA_MAX);
    let mut th = g - std::f64::consts::FRAC_PI_2;
    for e in [brake, spread] {
        th += e.clamp(0.0, 1.0) * (std::f64::consts::FRAC_PI_2 - th);
    }
    th
}

/// Adds the pectoral fin forces of `cmd` to `f` by the body's [`FinLaw`], for a fish whose
/// centre moves at `vrel` relative to the water.
pub fn add_fin_forces(
    model: &BodyModel,
    frame: &BodyFrame,
    vrel: DVec3,
    cmd: &FinCommand,
    f: &mut [DVec3; NODES],
) {
    match model.fin_law {
        FinLaw::Lateral => add_fin_forces_lateral(model, frame, vrel, cmd, f),
        FinLaw::Plate => add_fin_forces_plate(model, frame, vrel, cmd, f),
    }
}

/// The [`FinLaw::Lateral`] fin forces of `cmd`, for a fish whose centre moves at `vrel`
/// relative to the water.
///
/// Lift: `F = −A‖v‖cos(γ) u` with u the body's up axis, per fin, on that side's nodes of R1
/// (γ > π/2 raises the leading edge and lifts the front: the fish pitches up and ascends).
/// Yaw: the same magnitude law along the body's left axis, on R1. Brake: `γ = π` turns the
/// fins across the flow; the force opposes the motion, `−A‖v‖ v̂`, scaled by the brake
/// extension, on the six midsection nodes of each side.
pub fn add_fin_forces_lateral(
    model: &BodyModel,
    frame: &BodyFrame,
    vrel: DVec3,
    cmd: &FinCommand,
    f: &mut [DVec3; NODES],
) {
    let speed = vrel.length();
    if speed <= 0.0 {
        return;
    }
    let a = model.pectoral_area;
    let r1 = crate::body::topology::ring(0);
    for (side, gamma) in [(Side::Left, cmd.left), (Side::Right, cmd.right)] {
        let g = gamma.clamp(FIN_GAMMA_MIN, FIN_GAMMA_MAX);
        // Lift acts where the fin sits: on this side's two nodes of R1, ahead of the centre
        // of mass, so that it pitches (and, unequal on the two sides, rolls) the body.
        let lift = frame.up * (-a * speed * g.cos());
        let (n0, n1) = if side == Side::Left { (r1, r1 + 3) } else { (r1 + 1, r1 + 2) };
        f[n0] += lift * 0.5;
        f[n1] += lift * 0.5;
        // Braking drag is spread over the six midsection nodes of this side.
        let per = vrel * (-a * cmd.brake.clamp(0.0, 1.0) / 6.0);
        for n in midsection(side) {
            f[n] += per;
        }
    }
    // Yaw: both fins deflected sideways give a lateral lift where the fins sit, just behind
    // the head (ring R1, the front of the midsection), so it turns the body about its centre.
    if cmd.yaw != 0.0 {
        let lift = frame.left * (a * speed * cmd.yaw.clamp(-1.0, 1.0));
        let o = crate::body::topology::ring(0);
        for n in o..o + 4 {
            f[n] += lift / 4.0;
        }
    }
}

/// The [`FinLaw::Plate`] fin forces of `cmd`, for a fish whose centre moves at `vrel`
/// relative to the water.
///
/// Each fin is a flat plate of coefficient A (`pectoral_area`: the water coefficient times
/// the fin's area) turned about the body's left axis by its plate angle (γ − π/2, spread
/// towards broadside by the brake, and on the side the fish yaws to by the yaw: "when the fin
/// angles differ the fish yaws and rolls", §2.4). The water flowing past at angle of attack α
/// gives it a normal force `A‖v‖·C_N(α)` and a friction drag `A‖v‖·C_f` along the flow
/// ([`fin_coefficients`]): drag is always paid. The force's lift (across the flow) acts on
/// that side's two nodes of R1, where the fin sits, ahead of the centre of mass, so that it
/// pitches (and, unequal on the two sides, rolls) the body; its drag (along the flow) is
/// spread over that side's six midsection nodes.
pub fn add_fin_forces_plate(
    model: &BodyModel,
    frame: &BodyFrame,
    vrel: DVec3,
    cmd: &FinCommand,
    f: &mut [DVec3; NODES],
) {
    let speed = vrel.length();
    if speed <= 0.0 {
        return;
    }
    let a = model.pectoral_area;
    let u = -vrel / speed; // the water's direction past the fish
    let r1 = crate::body::topology::ring(0);
    let yaw = cmd.yaw.clamp(-1.0, 1.0);
    for (side, gamma) in [(Side::Left, cmd.left), (Side::Right, cmd.right)] {
        // The fin on the side the fish yaws to is spread: its drag slows that side.
        let spread = if (side == Side::Left) == (yaw > 0.0) { yaw.abs() } else { 0.0 };
        let th = fin_plate_angle(gamma, cmd.brake, spread);
        let n = frame.up * th.cos() - frame.forward * th.sin();
        let un = u.dot(n);
        let alpha = un.abs().min(1.0).asin();
        let (cn, cf) = fin_coefficients(alpha);
        let force = n * (a * speed * cn * un.signum()) + u * (a * speed * cf);
        let drag = u * force.dot(u);
        let lift = force - drag;
        let (n0, n1) = if side == Side::Left { (r1, r1 + 3) } else { (r1 + 1, r1 + 2) };
        f[n0] += lift * 0.5;
        f[n1] += lift * 0.5;
        for n in midsection(side) {
            f[n] += drag / 6.0;
        }
    }
}

/// The forces on one body for a step besides its springs: water face forces, pectoral fins
/// and the white muscles' tension, in a uniform current.
///
/// `step`: the time step the forces will be held over (see [`add_face_forces`]), or
/// `None` for the plain law.
pub fn fish_forces(
    model: &BodyModel,
    st: &BodyState,
    fins: &FinCommand,
    current: DVec3,
    step: Option<f64>,
    out: &mut External,
) {
    *out = External { current, ..External::default() };
    add_face_forces(model, st, |_| current, step, out);
    let frame = BodyFrame::of(model, st);
    let vrel = crate::body::frame::com_velocity(model, st) - current;
    add_fin_forces(model, &frame, vrel, fins, &mut out.fins);
    crate::body::integrate::add_white_tension(model, st, &mut out.fins);
}

/// A fish's mouth tied to a moving anchor (the hook's line, §1 of DESIGN): a spring and
/// damper, per kilogram of the fish, from the snout to the anchor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tie {
    /// The tied fish's slot.
    pub slot: usize,
    /// The anchor's position, metres.
    pub pos: DVec3,
    /// The anchor's velocity, metres per second.
    pub vel: DVec3,
    /// Stiffness, per second squared (per unit of the fish's mass).
    pub stiffness: f64,
    /// Damping, per second (per unit of the fish's mass).
    pub damping: f64,
}

/// Adds a tie's pull to `out`: it holds the mouth, and is shared by the head (the snout and
/// ring R1, in proportion to their masses), whose inertia keeps the tie stable with forces
/// held over the step.
pub fn add_tie_force(model: &BodyModel, st: &BodyState, tie: &Tie, out: &mut External) {
    let m = model.total_mass;
    let d = tie.pos - st.x[SNOUT];
    let dv = tie.vel - st.v[SNOUT];
    let pull = (d * tie.stiffness + dv * tie.damping) * m;
    // External work, which the energy bound allows for (with the fins'), not the water's.
    add_to_head(model, pull, &mut out.fins);
}

/// Adds the force `f` to the head's nodes (the snout and ring R1), shared in proportion to
/// their masses: where the hook's tie and a suction's reaction act on a fish.
pub(crate) fn add_to_head(model: &BodyModel, f: DVec3, nodes: &mut [DVec3; NODES]) {
    let head = SNOUT..crate::body::topology::ring(1);
    let head_mass: f64 = head.clone().map(|n| model.mass[n]).sum();
    for n in head {
        nodes[n] += f * (model.mass[n] / head_mass);
    }
}

/// Seconds of work the [`physics_stage`] did, summed over its workers: the forces' part and
/// the integration's (the world divides the stage's wall time between them by these).
#[derive(Debug, Clone, Copy, Default)]
pub struct PhysicsTimes {
    /// Computing the forces, seconds.
    pub forces: f64,
    /// Integrating, seconds.
    pub integrate: f64,
}

/// The forces and integrate stages in one pass over the bodies (§2.1, §2.2, §2.4, §6.1).
/// `poses`: each slot's pose as its body is now, where the caller has measured them (the
/// perceive index's), or `None` to measure each body's frame here. For each body that
/// `model_of(slot)` gives: its water face forces in the current (sampled at
/// the centre of mass: the current varies over metres, a body is a fraction of one), its
/// fins, the suction `pulls` on it (sorted by prey slot) or their reaction on it as the
/// predator, and the `tie`, into its [`External`] for this step; then the prefactored
/// implicit step of the body under them ([`crate::body::integrate::step`] and its four-lane
/// batch, [`crate::body::lanes::step_lanes`]).
///
/// The bodies of each model go [`BATCH`](crate::body::lanes::BATCH) at a time, in parallel
/// over batches; a batch's forces live on its worker's stack from the moment they are
/// computed until its bodies are stepped, so no body's forces are kept between steps (1.2 KB
/// a fish less, and the body is still in cache when it is stepped). Each body's forces and
/// step depend on that body alone, so the result is the same for any thread count, and bit for
/// bit what the two stages gave one after the other.
pub fn physics_stage<'m>(
    bodies: &mut [BodyState],
    fins: &[FinCommand],
    current: impl Fn(DVec3) -> DVec3 + Sync,
    pulls: &[suction::Pull],
    tie: Option<&Tie>,
    poses: Option<&[crate::body::frame::Pose]>,
    model_of: impl Fn(usize) -> Option<&'m BodyModel> + Sync,
) -> PhysicsTimes {
    use crate::body::integrate::{step_batch, SCALAR_BELOW};
    use crate::body::lanes::{take_slots, Groups, BATCH, LANES};
    use std::time::Instant;
    let groups = Groups::of(bodies.len(), &model_of);
    let mut all = take_slots(bodies, &groups.order);
    let mut times = PhysicsTimes::default();
    for (model, r) in &groups.ranges {
        let slots = &groups.order[r.clone()];
        let (tf, ti) = all[r.clone()]
            .par_chunks_mut(BATCH)
            .zip(slots.par_chunks(BATCH))
            .map(|(batch, slots)| {
                let clock = Instant::now();
                let n = slots.len();
                let mut ext = [External::default(); BATCH];
                {
                    let sts: [&BodyState; BATCH] = std::array::from_fn(|k| &*batch[k.min(n - 1)]);
                    // Frames and currents of the batch's own bodies only; the padding lanes of
                    // a short batch copy the first (the kernel drops their results).
                    let frame_of = |k: usize| match poses {
                        Some(p) => p[slots[k]].frame(),
                        None => BodyFrame::of(model, sts[k]),
                    };
                    let mut frames = [frame_of(0); BATCH];
                    let mut currents = [current(frames[0].com); BATCH];
                    for k in 1..n {
                        frames[k] = frame_of(k);
                        currents[k] = current(frames[k].com);
                    }
                    // The face forces four lanes at a time.
                    for q in (0..n).step_by(LANES) {
                        let m = (n - q).min(LANES);
                        let outs = &mut ext[q..q + m];
                        if m <= SCALAR_BELOW {
                            // One or two: the scalar law, bit for bit the lanes', and cheaper.
                            for (k, out) in outs.iter_mut().enumerate() {
                                let c = currents[q + k];
                                add_face_forces(model, sts[q + k], |_| c, Some(model.integrator.dt), out);
                            }
                        } else {
                            let cs: &[DVec3; LANES] = currents[q..q + LANES].try_into().expect("four lanes");
                            lanes::add_face_forces_lanes(
                                model,
                                &sts[q..q + m],
                                cs,
                                model.integrator.dt,
                                outs,
                            );
                        }
                    }
                    let outs = &mut ext[..n];
                    for (k, (out, &i)) in outs.iter_mut().zip(slots).enumerate() {
                        let st = sts[k];
                        out.current = currents[k];
                        let velocity = match poses {
                            Some(p) => p[i].velocity,
                            None => crate::body::frame::com_velocity(model, st),
                        };
                        let vrel = velocity - currents[k];
                        add_fin_forces(model, &frames[k], vrel, &fins[i], &mut out.fins);
                        crate::body::integrate::add_white_tension(model, st, &mut out.fins);
                        let from = pulls.partition_point(|p| (p.prey as usize) < i);
                        for p in pulls[from..].iter().take_while(|p| p.prey as usize == i) {
                            suction::apply(p, model, st, out);
                        }
                        // The reaction of its own suction on a predator (few pulls a step: a
                        // scan).
                        for p in pulls.iter().filter(|p| p.predator as usize == i) {
                            suction::apply_reaction(p, model, out);
                        }
                        if let Some(t) = tie.filter(|t| t.slot == i) {
                            add_tie_force(model, st, t, out);
                        }
                    }
                }
                let forced = clock.elapsed().as_secs_f64();
                step_batch(model, batch, &ext[..n]);
                (forced, clock.elapsed().as_secs_f64() - forced)
            })
            .reduce(|| (0.0, 0.0), |a, b| (a.0 + b.0, a.1 + b.1));
        times.forces += tf;
        times.integrate += ti;
    }
    times
}
