//! Time integration of one body (paper §2.1, DESIGN §3 "Integration").
//!
//! The hot path is a one-stage θ-method whose implicit stage is solved by local/global
//! iterations with one prefactored matrix (Liu et al. 2013, "Fast Simulation of Mass-Spring
//! Systems"). Each spring's energy ½c(‖r‖ − l)² is written as ½c‖r − d‖² with d = l·r̂: the
//! global step solves the constant system `(M + τ²L_c) x = M y + τ² J d` with τ = θ·dt, the
//! local step re-projects d. The paper's implicit Euler is θ = 1; θ slightly above ½ removes
//! most of implicit Euler's artificial damping of the soft bending mode (which costs the
//! tail beat its amplitude, DESIGN §3) while keeping some damping of the stiffest modes.
//!
//! Water and fin forces and spring damping are evaluated once at the start of the step.
//! [`step_reference`] is the test oracle: symplectic Euler at a much smaller step with every
//! force re-evaluated each sub-step.

use glam::{DMat3, DVec3, Mat3, Vec3};

use super::model::{BodyModel, BodyState, Spring, TIPS};
use super::topology::NODES;

/// External forces on one body for one step, with what the integrator needs to treat the
/// water's drag on the caudal-fin tips implicitly. Written by the forces stage.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct External {
    /// Water (and later contact) force on each node, held over the step.
    pub force: [DVec3; NODES],
    /// The forces whose work the energy bound allows for, on each node, held over the step:
    /// the pectoral fins, the white muscles' tension, suction and the hook's pull (kept apart
    /// from the water so that the energy bound can treat the water as purely dissipative).
    pub fins: [DVec3; NODES],
    /// For each fin tip, minus the derivative of its water force with respect to its own
    /// velocity (a positive semi-definite 3 × 3 drag matrix).
    pub tip_drag: [DMat3; 2],
    /// The water's velocity at the body (the current the face forces were found in), world
    /// units per second: the energy bound's allowance is reckoned in the water's frame, where
    /// the water only takes energy.
    pub current: DVec3,
}

impl Default for External {
    fn default() -> Self {
        Self {
            force: [DVec3::ZERO; NODES],
            fins: [DVec3::ZERO; NODES],
            tip_drag: [DMat3::ZERO; 2],
            current: DVec3::ZERO,
        }
    }
}

/// Adds the elastic spring forces at positions `x` to `f`.
pub fn add_spring_forces(model: &BodyModel, st: &BodyState, x: &[DVec3; NODES], f: &mut [DVec3; NODES]) {
    for s in &model.springs {
        let r = x[s.b] - x[s.a];
        let len = r.length();
        if len <= 0.0 {
            continue;
        }
        let l = model.rest_length(s, &st.contraction);
        let fs = r * (s.c * (len - l) / len);
        f[s.a] += fs;
        f[s.b] -= fs;
    }
}

/// Adds damping forces: on each spring's elongation rate (Shoal) and on node velocity (the
/// paper's ϱ, eq. 1).
pub fn add_damping_forces(model: &BodyModel, x: &[DVec3; NODES], v: &[DVec3; NODES], f: &mut [DVec3; NODES]) {
    if model.spring_damping > 0.0 {
        for s in &model.springs {
            let r = x[s.b] - x[s.a];
            let len2 = r.length_squared();
            if len2 <= 0.0 {
                continue;
            }
            let rate = (v[s.b] - v[s.a]).dot(r);
            let fd = r * (model.spring_damping * rate / len2);
            f[s.a] += fd;
            f[s.b] -= fd;
        }
    }
    if model.node_damping > 0.0 {
        for i in 0..NODES {
            f[i] -= v[i] * model.node_damping;
        }
    }
}

/// Elastic energy stored in the springs.
pub fn spring_energy(model: &BodyModel, st: &BodyState) -> f64 {
    model
        .springs
        .iter()
        .map(|s| {
            let e = st.x[s.a].distance(st.x[s.b]) - model.rest_length(s, &st.contraction);
            0.5 * s.c * e * e
        })
        .sum()
}

/// Kinetic energy of the nodes.
pub fn kinetic_energy(model: &BodyModel, st: &BodyState) -> f64 {
    (0..NODES).map(|i| 0.5 * model.mass[i] * st.v[i].length_squared()).sum()
}

/// Total linear momentum.
pub fn momentum(model: &BodyModel, st: &BodyState) -> DVec3 {
    (0..NODES).map(|i| st.v[i] * model.mass[i]).sum()
}

/// Scratch space of the prefactored step (kept per worker to avoid allocation).
#[derive(Debug, Clone)]
pub struct StepScratch {
    y: [DVec3; NODES],
    rhs: [DVec3; NODES],
    xk: [DVec3; NODES],
    single: SingleScratch,
}

impl Default for StepScratch {
    fn default() -> Self {
        Self {
            y: [DVec3::ZERO; NODES],
            rhs: [DVec3::ZERO; NODES],
            xk: [DVec3::ZERO; NODES],
            single: SingleScratch::default(),
        }
    }
}

/// The single-precision stage's arrays (positions relative to the body's origin).
#[derive(Debug, Clone)]
struct SingleScratch {
    y: [Vec3; NODES],
    rhs: [Vec3; NODES],
    xk: [Vec3; NODES],
}

impl Default for SingleScratch {
    fn default() -> Self {
        Self { y: [Vec3::ZERO; NODES], rhs: [Vec3::ZERO; NODES], xk: [Vec3::ZERO; NODES] }
    }
}

/// The origin of a body's single-precision stage: the mean of its node positions at the
/// step's start, summed in node order (the lanes' `origin`, bit for bit).
fn stage_origin(x: &[DVec3; NODES]) -> DVec3 {
    let mut o = DVec3::ZERO;
    for p in x {
        o += *p;
    }
    o * (1.0 / NODES as f64)
}

/// The implicit stage in single precision: the prediction `y`, the start state and the rest
/// lengths rounded to `f32` relative to [`stage_origin`] (where a 126 m reef's `f32` spacing
/// of 8 µm would be 0.04% of a 0.02 m spring, a body's own span keeps it near 10⁻⁸ of its
/// length), the local/global iterations and the tips' Newton steps there, and the result
/// back in double, `xk = o + x*`.
fn implicit_single(
    model: &BodyModel,
    st: &BodyState,
    ext: &External,
    rest: &[f64; super::topology::SPRINGS],
    y: &[DVec3; NODES],
    xk: &mut [DVec3; NODES],
    s: &mut SingleScratch,
) {
    let cfg = model.integrator;
    let tau = cfg.theta * cfg.dt;
    let o = stage_origin(&st.x);
    let x: [Vec3; NODES] = std::array::from_fn(|i| (st.x[i] - o).as_vec3());
    let v: [Vec3; NODES] = std::array::from_fn(|i| st.v[i].as_vec3());
    let rest: [f32; super::topology::SPRINGS] = rest.map(|l| l as f32);
    let drag = ext.tip_drag.map(|d| d.as_mat3());
    for i in 0..NODES {
        s.y[i] = (y[i] - o).as_vec3();
    }
    s.xk = s.y;
    for _ in 0..cfg.iterations.max(1) {
        local_global_f32(
            &model.mass32,
            &model.springs,
            &rest,
            &model.system_inv32,
            &s.y,
            &mut s.xk,
            &mut s.rhs,
            tau * tau,
        );
        if cfg.local_newton {
            local_newton_f32(model, &rest, &drag, &x, &v, &s.y, &mut s.xk, tau);
        }
    }
    for i in 0..NODES {
        xk[i] = o + s.xk[i].as_dvec3();
    }
}

/// One prefactored step of `model.integrator.dt` under external forces `ext` (water, fins,
/// contacts), held constant over the step except for the fin tips' drag.
pub fn step(model: &BodyModel, st: &mut BodyState, ext: &External, scratch: &mut StepScratch) {
    let cfg = model.integrator;
    let h = cfg.dt;
    let theta = cfg.theta;
    let tau = theta * h;
    let tau2 = tau * tau;
    st.energy.muscle_work += muscle_work(model, st);
    st.energy.last_contraction = st.contraction;
    let vcm0 = start_velocity(model, st, ext);
    let mut f = ext.force;
    add_damping_forces(model, &st.x, &st.v, &mut f);
    // Energy at the start of the step with this step's muscle rest lengths: what the body
    // may have at its end, plus the work of the fins, minus what the water takes.
    let e_start = if cfg.energy_bound { kinetic_energy(model, st) + spring_energy(model, st) } else { 0.0 };
    for i in 0..NODES {
        f[i] += ext.fins[i];
    }
    let y = &mut scratch.y;
    for i in 0..NODES {
        y[i] = st.x[i] + st.v[i] * tau + f[i] * (tau2 * model.inv_mass[i]);
    }
    let xk = &mut scratch.xk;
    *xk = *y;
    let rhs = &mut scratch.rhs;
    let mut rest = [0.0; super::topology::SPRINGS];
    for (r, s) in rest.iter_mut().zip(&model.springs) {
        *r = model.rest_length(s, &st.contraction);
    }
    if cfg.single_precision {
        implicit_single(model, st, ext, &rest, y, xk, &mut scratch.single);
    } else {
        for _ in 0..cfg.iterations.max(1) {
            local_global_iteration(&model.mass, &model.springs, &rest, &model.system_inv, y, xk, rhs, tau2);
            if cfg.local_newton {
                local_newton(model, &rest, &ext.tip_drag, &st.x, &st.v, y, xk, tau);
            }
        }
    }
    if cfg.local_newton || cfg.single_precision {
        // The tips' local steps leave their springs' reactions on the body unconverged, and
        // the single-precision stage rounds, so the stage no longer balances momentum
        // exactly. A converged stage satisfies Σ m(x* − y) = τ²·(implicit water force);
        // restore that, in double precision, with a rigid shift, which changes no spring.
        let mut r = DVec3::ZERO;
        for i in 0..NODES {
            r += (xk[i] - y[i]) * model.mass[i];
        }
        if cfg.local_newton {
            for (t, &i) in TIPS.iter().enumerate() {
                r += ext.tip_drag[t] * ((xk[i] - st.x[i]) * (1.0 / tau) - st.v[i]) * tau2;
            }
        }
        let shift = r / model.total_mass;
        for p in xk.iter_mut() {
            *p -= shift;
        }
    }
    // x* solves the implicit stage; extrapolate to the end of the step.
    let inv_theta = 1.0 / theta;
    let inv_tau2 = 1.0 / tau2;
    let x0 = st.x;
    let tips_v0 = TIPS.map(|i| st.v[i]);
    for i in 0..NODES {
        let a = (xk[i] - st.x[i] - st.v[i] * tau) * inv_tau2;
        st.x[i] += (xk[i] - st.x[i]) * inv_theta;
        st.v[i] += a * h;
    }
    if cfg.energy_bound {
        bound_energy(model, st, ext, (&x0, tips_v0), e_start, vcm0);
    }
}

/// The fin tips' implicit water drag over a step, `−D(v* − v₀)` with `v* = (x* − x₀)/τ =
/// Δx/h` the stage velocity (the part of the tips' water force the local Newton steps add
/// to the explicit one in `External::force`).
pub(crate) fn tip_drag_force(model: &BodyModel, drag: &DMat3, dx: DVec3, v0: DVec3) -> DVec3 {
    -(*drag * (dx / model.integrator.dt - v0))
}

/// The centre of mass's velocity at the start of a step, which the energy bound's allowance
/// needs in a current (zero, and not measured, in still water).
fn start_velocity(model: &BodyModel, st: &BodyState, ext: &External) -> DVec3 {
    if model.integrator.energy_bound && ext.current != DVec3::ZERO {
        super::frame::com_velocity(model, st)
    } else {
        DVec3::ZERO
    }
}

/// What the energy bound's allowance needs of a step in a current: the centre of mass's
/// velocity at the step's start and end, and the forces of `ext.fins` and `ext.force`
/// summed over the nodes (each sum from zero, node by node, so that the four-lane kernel's
/// is bit for bit the scalar one's).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Momenta {
    pub vcm0: DVec3,
    pub vcm1: DVec3,
    pub fins: DVec3,
    pub water: DVec3,
}

/// The energy bound's allowance for a step, given the energy at its start (`e_start`, ground
/// frame), the work of the fins' bucket (`w_fins`) and of the water (`w_water`) over the
/// nodes' displacements and, in a current `u`, the step's [`Momenta`]. Reckoned in the
/// water's frame, where the water's work is never positive: the body's energy there is its ground-frame energy less
/// `M·v_cm·u` (plus a constant), each force's work less `h·u·ΣF`, so the allowance in
/// ground-frame terms is `e_start + M(v_cm,end − v_cm,start)·u + (w_fins − h·u·ΣF_fins) +
/// min(0, w_water − h·u·ΣF_water)`; in still water, `e_start + w_fins + min(0, w_water)`.
pub(crate) fn allowance(
    model: &BodyModel,
    u: DVec3,
    e_start: f64,
    (w_fins, w_water): (f64, f64),
    m: impl FnOnce() -> Momenta,
) -> f64 {
    if u == DVec3::ZERO {
        return e_start + w_fins + w_water.min(0.0);
    }
    let h = model.integrator.dt;
    let m = m();
    e_start
        + model.total_mass * (m.vcm1 - m.vcm0).dot(u)
        + (w_fins - h * u.dot(m.fins))
        + (w_water - h * u.dot(m.water)).min(0.0)
}

/// The energy bound (after Dinev, Liu & Kavan 2018, "Stabilizing Integrators for Real-Time
/// Physics"): a step may not end with more kinetic + spring energy than it began with, plus
/// the work of the forces in `ext.fins` (the fins, the white muscles' tension, suction and
/// the hook's pull), plus the work of the water if negative, in the water's frame (see
/// [`allowance`]). The local/global iterations leave the implicit stage a little unconverged, and an
/// unconverged stage can gain a little energy; where it did, the velocities relative to the
/// centre of mass are scaled down to the bound, which keeps the momentum and every position. Each clamp and the
/// energy it removes are counted in the body's [`super::EnergyLedger`].
///
/// The water's work counts the fin tips' implicit drag (`tip_drag_force`) with the explicit
/// face forces; `(x0, tips_v0)` are the positions and the tips' velocities at the step's start.
fn bound_energy(
    model: &BodyModel,
    st: &mut BodyState,
    ext: &External,
    (x0, tips_v0): (&[DVec3; NODES], [DVec3; 2]),
    e_start: f64,
    vcm0: DVec3,
) {
    let mut w_water = 0.0;
    let mut w_fins = 0.0;
    for i in 0..NODES {
        let dx = st.x[i] - x0[i];
        w_water += ext.force[i].dot(dx);
        w_fins += ext.fins[i].dot(dx);
    }
    let mut tips = DVec3::ZERO;
    if model.integrator.local_newton {
        for (t, &i) in TIPS.iter().enumerate() {
            let dx = st.x[i] - x0[i];
            let f = tip_drag_force(model, &ext.tip_drag[t], dx, tips_v0[t]);
            w_water += f.dot(dx);
            tips += f;
        }
    }
    let allowed = allowance(model, ext.current, e_start, (w_fins, w_water), || Momenta {
        vcm0,
        vcm1: super::frame::com_velocity(model, st),
        fins: ext.fins.iter().sum(),
        water: ext.force.iter().sum::<DVec3>() + tips,
    });
    finish_energy_bound(model, st, allowed, spring_energy(model, st), kinetic_energy(model, st));
}

/// The energy bound's decision and rescaling, given the step's allowance and the body's
/// spring and kinetic energies at the step's end (shared with the batched step).
pub(crate) fn finish_energy_bound(
    model: &BodyModel,
    st: &mut BodyState,
    allowed: f64,
    potential: f64,
    kinetic: f64,
) {
    if potential + kinetic <= allowed {
        return;
    }
    let vcm = super::frame::com_velocity(model, st);
    let ke_cm = 0.5 * model.total_mass * vcm.length_squared();
    let ke_int = kinetic - ke_cm;
    if ke_int <= 0.0 {
        return;
    }
    let s = ((allowed - potential - ke_cm).max(0.0) / ke_int).sqrt().min(1.0);
    for v in st.v.iter_mut() {
        *v = vcm + (*v - vcm) * s;
    }
    st.energy.clamps += 1;
    st.energy.removed += ke_int * (1.0 - s * s);
}

/// The muscles' positive work as this step's contractions replace the last step's: the rise
/// of the muscle springs' elastic energy at the current positions.
pub(crate) fn muscle_work(model: &BodyModel, st: &BodyState) -> f64 {
    if st.contraction == st.energy.last_contraction {
        return 0.0;
    }
    let mut rise = 0.0;
    for m in &model.muscles {
        let s = &model.springs[m.spring];
        let len = st.x[s.a].distance(st.x[s.b]);
        let now = len - model.rest_length(s, &st.contraction);
        let before = len - model.rest_length(s, &st.energy.last_contraction);
        rise += (0.5 * s.c * (now * now - before * before)).max(0.0);
    }
    rise
}

/// Adds the white muscles' tension at the body's positions to `out` (`BodyParams::white_muscle`):
/// along each contracted muscle, pulling its two nodes together with `white · W · c(l − l_min)
/// · contraction`, where `white` is the body's recruitment and `W` the species' white muscle.
/// A relaxed muscle pulls with none, so the white fibres stiffen only the contracted side.
/// The tension is held over the step with the fins' forces, and its work is allowed for with
/// theirs by the energy bound. A tension of its own rather than a stiffer spring: the
/// implicit stage's matrix is factored once per species, for the red muscle springs.
pub fn add_white_tension(model: &BodyModel, st: &BodyState, out: &mut [DVec3; NODES]) {
    let w = st.white * model.params.white_muscle;
    if w <= 0.0 {
        return;
    }
    for m in &model.muscles {
        let s = &model.springs[m.spring];
        let a = st.contraction[s.muscle].clamp(0.0, 1.0);
        let r = st.x[s.b] - st.x[s.a];
        let len = r.length();
        if a <= 0.0 || len <= 0.0 {
            continue;
        }
        let f = r * (w * a * s.c * (s.rest - s.min) / len);
        out[s.a] += f;
        out[s.b] -= f;
    }
}

/// The scalar implicit stage's two sweeps in one precision (made for `f64` with glam's
/// `DVec3`, and `f32` with `Vec3` for the single-precision stage).
macro_rules! scalar_stage {
    ($lg:ident, $ln:ident, $v3:ty, $m3:ty, $e:ty) => {
        /// One local/global iteration of a spring system of `N` nodes (Liu et al. 2013):
        /// project each spring onto its rest length (local), then solve the prefactored system
        /// `(M + τ²L_c) x = My + τ²Jd` by multiplying with its stored inverse `inv` (global).
        /// Shared by the fish bodies and the plants.
        #[allow(clippy::too_many_arguments, clippy::unnecessary_cast, dead_code)]
        pub(crate) fn $lg<const N: usize>(
            mass: &[$e; N],
            springs: &[Spring],
            rest: &[$e],
            inv: &[$e],
            y: &[$v3; N],
            xk: &mut [$v3; N],
            rhs: &mut [$v3; N],
            tau2: f64,
        ) {
            for i in 0..N {
                rhs[i] = y[i] * mass[i];
            }
            for (s, &l) in springs.iter().zip(rest) {
                let r = xk[s.b] - xk[s.a];
                let len = r.length();
                let d = if len > 0.0 { r * ((tau2 * s.c) as $e * l / len) } else { <$v3>::ZERO };
                rhs[s.a] -= d;
                rhs[s.b] += d;
            }
            for i in 0..N {
                let row = &inv[i * N..(i + 1) * N];
                let mut acc = <$v3>::ZERO;
                for j in 0..N {
                    acc += rhs[j] * row[j];
                }
                xk[i] = acc;
            }
        }

        /// One nonlinear Gauss–Seidel sweep over the two caudal-fin tips: a Newton step on
        /// each tip's own implicit equation `m(x − y)/τ² = Σ f_spring(x) + f_water(v(x))`
        /// with its neighbours held fixed, the water force linearized about the start of the
        /// step (`x`, `v`: the step's start; `rest`: the springs' rest lengths). The fin tips
        /// are the lightest nodes by far: the constant matrix, which treats every spring as
        /// zero-rest-length, converges slowest for them, and explicit water drag is unstable
        /// there.
        #[allow(clippy::too_many_arguments, clippy::unnecessary_cast)]
        fn $ln(
            model: &BodyModel,
            rest: &[$e],
            drag: &[$m3; 2],
            x: &[$v3; NODES],
            v: &[$v3; NODES],
            y: &[$v3; NODES],
            xk: &mut [$v3; NODES],
            tau: f64,
        ) {
            let tau2 = tau * tau;
            let inv_tau = (1.0 / tau) as $e;
            for (t, &i) in TIPS.iter().enumerate() {
                let springs = &model.tip_springs[t];
                let m = (model.mass[i] / tau2) as $e;
                // Drag at the stage velocity v* = (x − x₀)/τ: explicit part is in y already.
                let d = drag[t];
                let mut g = (xk[i] - y[i]) * m + d * ((xk[i] - x[i]) * inv_tau - v[i]);
                let mut jac = <$m3>::from_diagonal(<$v3>::splat(m)) + d * inv_tau;
                for &k in springs {
                    let s = &model.springs[k];
                    let j = if s.a == i { s.b } else { s.a };
                    let r = xk[i] - xk[j];
                    let len = r.length();
                    if len <= 0.0 {
                        continue;
                    }
                    // One division a spring (the lanes' order, bit for bit).
                    let inv_len = 1.0 / len;
                    let u = r * inv_len;
                    let l = rest[k];
                    let c = s.c as $e;
                    g += u * (c * (len - l));
                    let uu = <$m3>::from_cols(u * u.x, u * u.y, u * u.z);
                    let geo = (1.0 - l * inv_len).max(0.0);
                    jac += (uu + (<$m3>::IDENTITY - uu) * geo) * c;
                }
                xk[i] -= jac.inverse() * g;
            }
        }
    };
}

scalar_stage!(local_global_iteration, local_newton, DVec3, DMat3, f64);
scalar_stage!(local_global_f32, local_newton_f32, Vec3, Mat3, f32);

/// Factors `M + τ²L_c` (Cholesky, once per model) and returns its inverse, row-major: the
/// constant matrix of every step's global solve. `mass` must be positive.
pub(crate) fn prefactor(mass: &[f64], springs: &[Spring], tau: f64) -> Vec<f64> {
    let n = mass.len();
    let mut a = nalgebra::DMatrix::<f64>::zeros(n, n);
    for i in 0..n {
        a[(i, i)] = mass[i];
    }
    for s in springs {
        let k = tau * tau * s.c;
        a[(s.a, s.a)] += k;
        a[(s.b, s.b)] += k;
        a[(s.a, s.b)] -= k;
        a[(s.b, s.a)] -= k;
    }
    let chol = a.cholesky().expect("M + τ²L is symmetric positive definite");
    let inv = chol.inverse();
    let mut out = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..n {
            out[i * n + j] = inv[(i, j)];
        }
    }
    out
}

/// Batches of at most this many bodies take the scalar [`step`] instead of the lanes: a
/// batch costs about what a full one costs however few it holds, and the scalar step is bit
/// for bit the same. (Chosen for the face forces' four lanes and the double-precision
/// stage, where a batch cost about two scalar steps on the x86-64-v3 build; the body step
/// keeps it with the eight-lane single-precision stage.)
pub const SCALAR_BELOW: usize = 2;

thread_local! {
    /// Each worker thread's integrator scratch, kept across steps.
    static SCRATCH: std::cell::RefCell<(Option<Box<super::lanes::LaneScratch>>, StepScratch)> = Default::default();
}

/// Steps one batch of at most [`BATCH`](super::lanes::BATCH) bodies of `model` under their
/// forces `exts` (one each, in order): [`step`] for a batch of [`SCALAR_BELOW`] or fewer, the
/// batched kernel ([`super::lanes::step_lanes`], bit for bit the same) otherwise, with the
/// calling worker's scratch (made once per worker, where it first meets a batch).
pub fn step_batch(model: &BodyModel, bodies: &mut [&mut BodyState], exts: &[External]) {
    SCRATCH.with_borrow_mut(|(lanes, scalar)| {
        if bodies.len() <= SCALAR_BELOW {
            for (b, e) in bodies.iter_mut().zip(exts) {
                step(model, b, e, scalar);
            }
        } else {
            // The lanes' scratch (16 KB).
            let sc = lanes.get_or_insert_with(Box::<super::lanes::LaneScratch>::default);
            super::lanes::step_lanes(model, bodies, exts, sc);
        }
    })
}

/// The reference integrator: symplectic Euler with `substeps` sub-steps per `dt`, all forces
/// (springs, damping, and `external(x, v, f)`) re-evaluated at each sub-step. Slow; a test
/// oracle for [`step`].
pub fn step_reference(
    model: &BodyModel,
    st: &mut BodyState,
    substeps: usize,
    mut external: impl FnMut(&[DVec3; NODES], &[DVec3; NODES], &mut [DVec3; NODES]),
) {
    let h = model.integrator.dt / substeps as f64;
    for _ in 0..substeps {
        let mut f = [DVec3::ZERO; NODES];
        external(&st.x, &st.v, &mut f);
        add_damping_forces(model, &st.x, &st.v, &mut f);
        let x = st.x;
        add_spring_forces(model, st, &x, &mut f);
        for i in 0..NODES {
            st.v[i] += f[i] * (h * model.inv_mass[i]);
            st.x[i] += st.v[i] * h;
        }
    }
}
