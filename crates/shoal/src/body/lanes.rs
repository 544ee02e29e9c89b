//! The batched body step: [`step`](super::integrate::step) of up to [`LANES`] bodies of one
//! species at once, each body in one lane of a SIMD vector (`wide::f64x4`: one AVX register,
//! or two SSE2 registers where AVX is not enabled at compile time).
//!
//! Batching runs across bodies, never within one: every lane performs exactly the scalar
//! step's operations in exactly its order (the same sums in the same order, the same
//! `sqrt` and divisions, no fused multiply-add), so a body's trajectory is bit for bit the
//! one [`step`](super::integrate::step) gives, whatever the batch it falls in, and the
//! world's result still does not depend on the thread count. The species' prefactored
//! matrix is shared by the lanes: the global solve, a dense 23 × 23 product, is a broadcast
//! of each matrix entry against four bodies' right-hand sides. The work that branches per
//! body (the energy bound's rescaling, the muscles' work) is finished per lane by the scalar
//! code, from lane sums computed here in the scalar order.
//!
//! Written by hand rather than with a linear-algebra crate because the point is the layout:
//! a crate's 3-vectors of `f64x4` would not promise the scalar code's evaluation order,
//! which the bitwise equality (and so the pinned trajectories) rests on.

use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub, SubAssign};

use glam::DVec3;
use wide::{f32x8, f64x4, CmpGt, CmpLe};

use super::integrate::{allowance, finish_energy_bound, muscle_work, External, Momenta};
use super::model::{BodyModel, BodyState, TIPS};
use super::topology::{NODES, SPRINGS};

/// Bodies per batch.
pub const LANES: usize = 4;

pub(crate) type L = f64x4;

/// The single-precision implicit stage's lane type: eight bodies a vector.
pub(crate) type L8 = f32x8;

/// Bodies per batch of the body step: two four-lane halves for its explicit parts, one
/// eight-lane vector for its single-precision implicit stage.
pub const BATCH: usize = 2 * LANES;

#[inline(always)]
pub(crate) fn splat(v: f64) -> L {
    L::splat(v)
}

/// The 3-vector and 3 × 3 matrix types of one lane type `$L` (scalar `$e`): component-wise
/// arithmetic in glam's `DVec3` / `DMat3` order, so that every lane computes what glam's
/// scalar code computes, bit for bit. Made twice: [`V`] / [`M`] over `f64x4` (the step's
/// forces and its explicit parts, four bodies) and [`V8`] / [`M8`] over `f32x8` (the
/// single-precision implicit stage, eight bodies).
macro_rules! vec3_lanes {
    ($V:ident, $M:ident, $L:ty, $e:ty) => {
        /// A 3-vector of lanes.
        #[derive(Debug, Clone, Copy)]
        pub(crate) struct $V {
            pub(crate) x: $L,
            pub(crate) y: $L,
            pub(crate) z: $L,
        }

        impl $V {
            pub(crate) const ZERO: $V = $V { x: <$L>::ZERO, y: <$L>::ZERO, z: <$L>::ZERO };

            #[inline(always)]
            pub(crate) fn dot(self, o: $V) -> $L {
                (self.x * o.x) + (self.y * o.y) + (self.z * o.z)
            }
            #[inline(always)]
            pub(crate) fn length(self) -> $L {
                self.dot(self).sqrt()
            }
            #[inline(always)]
            pub(crate) fn blend_zero(self, keep: $L) -> $V {
                let z = <$L>::ZERO;
                $V { x: keep.blend(self.x, z), y: keep.blend(self.y, z), z: keep.blend(self.z, z) }
            }
            #[inline(always)]
            pub(crate) fn cross(self, o: $V) -> $V {
                $V {
                    x: self.y * o.z - o.y * self.z,
                    y: self.z * o.x - o.z * self.x,
                    z: self.x * o.y - o.x * self.y,
                }
            }
        }

        impl Add for $V {
            type Output = $V;
            #[inline(always)]
            fn add(self, o: $V) -> $V {
                $V { x: self.x + o.x, y: self.y + o.y, z: self.z + o.z }
            }
        }
        impl Sub for $V {
            type Output = $V;
            #[inline(always)]
            fn sub(self, o: $V) -> $V {
                $V { x: self.x - o.x, y: self.y - o.y, z: self.z - o.z }
            }
        }
        impl Neg for $V {
            type Output = $V;
            #[inline(always)]
            fn neg(self) -> $V {
                $V { x: -self.x, y: -self.y, z: -self.z }
            }
        }
        impl Mul<$L> for $V {
            type Output = $V;
            #[inline(always)]
            fn mul(self, s: $L) -> $V {
                $V { x: self.x * s, y: self.y * s, z: self.z * s }
            }
        }
        impl Div<$L> for $V {
            type Output = $V;
            #[inline(always)]
            fn div(self, s: $L) -> $V {
                $V { x: self.x / s, y: self.y / s, z: self.z / s }
            }
        }
        impl AddAssign for $V {
            #[inline(always)]
            fn add_assign(&mut self, o: $V) {
                *self = *self + o;
            }
        }
        impl SubAssign for $V {
            #[inline(always)]
            fn sub_assign(&mut self, o: $V) {
                *self = *self - o;
            }
        }

        /// A 3 × 3 matrix of lanes, by columns (glam's order).
        #[derive(Debug, Clone, Copy)]
        pub(crate) struct $M {
            pub(crate) c: [$V; 3],
        }

        #[allow(dead_code)]
        impl $M {
            #[inline(always)]
            pub(crate) fn diagonal(d: $L) -> $M {
                let z = <$L>::ZERO;
                $M { c: [$V { x: d, y: z, z }, $V { x: z, y: d, z }, $V { x: z, y: z, z: d }] }
            }
            #[inline(always)]
            pub(crate) fn identity() -> $M {
                $M::diagonal(<$L>::splat(1.0))
            }
            #[inline(always)]
            pub(crate) fn from_cols(a: $V, b: $V, c: $V) -> $M {
                $M { c: [a, b, c] }
            }
            #[inline(always)]
            pub(crate) fn scale(self, s: $L) -> $M {
                $M { c: [self.c[0] * s, self.c[1] * s, self.c[2] * s] }
            }
            #[inline(always)]
            pub(crate) fn add(self, o: $M) -> $M {
                $M { c: [self.c[0] + o.c[0], self.c[1] + o.c[1], self.c[2] + o.c[2]] }
            }
            #[inline(always)]
            pub(crate) fn sub(self, o: $M) -> $M {
                $M { c: [self.c[0] - o.c[0], self.c[1] - o.c[1], self.c[2] - o.c[2]] }
            }
            #[inline(always)]
            pub(crate) fn mul_vec(self, v: $V) -> $V {
                let mut r = self.c[0] * v.x;
                r += self.c[1] * v.y;
                r + self.c[2] * v.z
            }
            #[inline(always)]
            pub(crate) fn transpose(self) -> $M {
                let [a, b, c] = self.c;
                $M {
                    c: [
                        $V { x: a.x, y: b.x, z: c.x },
                        $V { x: a.y, y: b.y, z: c.y },
                        $V { x: a.z, y: b.z, z: c.z },
                    ],
                }
            }
            /// glam's `inverse`, lane by lane.
            #[inline(always)]
            pub(crate) fn inverse(self) -> $M {
                let [x, y, z] = self.c;
                let t0 = y.cross(z);
                let t1 = z.cross(x);
                let t2 = x.cross(y);
                let det = z.dot(t2);
                let inv = <$L>::splat(1.0) / det;
                $M::from_cols(t0 * inv, t1 * inv, t2 * inv).transpose()
            }
            #[inline(always)]
            pub(crate) fn blend(keep: $L, t: $M, f: $M) -> $M {
                let b = |a: $V, o: $V| $V {
                    x: keep.blend(a.x, o.x),
                    y: keep.blend(a.y, o.y),
                    z: keep.blend(a.z, o.z),
                };
                $M { c: [b(t.c[0], f.c[0]), b(t.c[1], f.c[1]), b(t.c[2], f.c[2])] }
            }
        }
    };
}

vec3_lanes!(V, M, L, f64);
vec3_lanes!(V8, M8, L8, f32);

impl V {
    #[inline(always)]
    pub(crate) fn load(src: [DVec3; LANES]) -> V {
        V {
            x: L::new([src[0].x, src[1].x, src[2].x, src[3].x]),
            y: L::new([src[0].y, src[1].y, src[2].y, src[3].y]),
            z: L::new([src[0].z, src[1].z, src[2].z, src[3].z]),
        }
    }
    #[inline(always)]
    pub(crate) fn lane(self, k: usize) -> DVec3 {
        DVec3::new(self.x.as_array_ref()[k], self.y.as_array_ref()[k], self.z.as_array_ref()[k])
    }
}

impl M {
    pub(crate) fn load(src: [glam::DMat3; LANES]) -> M {
        let col = |k: usize| V::load([src[0].col(k), src[1].col(k), src[2].col(k), src[3].col(k)]);
        M { c: [col(0), col(1), col(2)] }
    }
}

/// Two four-lane vectors rounded to single precision, side by side: lanes 0–3 from `lo`,
/// 4–7 from `hi` (each `as f32`, round to nearest, as the scalar step rounds).
#[inline(always)]
fn narrow(lo: L, hi: L) -> L8 {
    let (a, b) = (lo.to_array(), hi.to_array());
    L8::new([
        a[0] as f32,
        a[1] as f32,
        a[2] as f32,
        a[3] as f32,
        b[0] as f32,
        b[1] as f32,
        b[2] as f32,
        b[3] as f32,
    ])
}

/// The two halves of an eight-lane vector in double precision (exact).
#[inline(always)]
fn widen(w: L8) -> (L, L) {
    let a = w.to_array();
    (
        L::new([a[0] as f64, a[1] as f64, a[2] as f64, a[3] as f64]),
        L::new([a[4] as f64, a[5] as f64, a[6] as f64, a[7] as f64]),
    )
}

impl V8 {
    #[inline(always)]
    fn narrow(lo: V, hi: V) -> V8 {
        V8 { x: narrow(lo.x, hi.x), y: narrow(lo.y, hi.y), z: narrow(lo.z, hi.z) }
    }
    #[inline(always)]
    fn widen(self) -> (V, V) {
        let ((xl, xh), (yl, yh), (zl, zh)) = (widen(self.x), widen(self.y), widen(self.z));
        (V { x: xl, y: yl, z: zl }, V { x: xh, y: yh, z: zh })
    }
}

impl M8 {
    #[inline(always)]
    fn narrow(lo: M, hi: M) -> M8 {
        M8 { c: std::array::from_fn(|k| V8::narrow(lo.c[k], hi.c[k])) }
    }
}

/// The bodies of a stage grouped for batching: the slots of each model together, models in
/// order of first appearance, slots ascending within each.
#[derive(Debug)]
pub struct Groups<'m> {
    /// Every occupied slot, grouped by model.
    pub order: Vec<usize>,
    /// Each model (compared by address: one per species) and its range of `order`.
    pub ranges: Vec<(&'m BodyModel, std::ops::Range<usize>)>,
}

impl<'m> Groups<'m> {
    /// Groups slots `0..n` by `model_of(slot)` (`None`: an empty slot, left out). Three
    /// allocations whatever the number of models (it runs twice a step): the models are
    /// counted, then each slot is placed after the slots of its model before it.
    pub fn of(n: usize, model_of: impl Fn(usize) -> Option<&'m BodyModel>) -> Self {
        let mut ranges: Vec<(&'m BodyModel, std::ops::Range<usize>)> = Vec::with_capacity(8);
        let find = |ranges: &[(&BodyModel, std::ops::Range<usize>)], m: &BodyModel| {
            ranges.iter().position(|(p, _)| std::ptr::eq(*p, m))
        };
        for i in 0..n {
            if let Some(m) = model_of(i) {
                match find(&ranges, m) {
                    Some(g) => ranges[g].1.end += 1,
                    None => ranges.push((m, 0..1)),
                }
            }
        }
        // Counts to ranges; each range's `end` then serves as its next free place.
        let mut start = 0;
        for (_, r) in ranges.iter_mut() {
            let count = r.end;
            *r = start..start;
            start += count;
        }
        let mut order = vec![0; start];
        for i in 0..n {
            if let Some(m) = model_of(i) {
                let g = find(&ranges, m).expect("counted above");
                order[ranges[g].1.end] = i;
                ranges[g].1.end += 1;
            }
        }
        Groups { order, ranges }
    }
}

/// Mutable references to `items[slot]` for each of `slots` (distinct), in that order.
pub fn take_slots<'a, T>(items: &'a mut [T], slots: &[usize]) -> Vec<&'a mut T> {
    let mut all: Vec<Option<&mut T>> = items.iter_mut().map(Some).collect();
    slots.iter().map(|&i| all[i].take().expect("each slot once")).collect()
}

/// One half of a batch (up to four bodies) in double precision: the step's state and
/// explicit parts, and what its end needs of its start.
#[derive(Debug, Clone)]
struct Half {
    x: [V; NODES],
    v: [V; NODES],
    y: [V; NODES],
    xk: [V; NODES],
    rhs: [V; NODES],
    f: [V; NODES],
    /// The water's and the fins' forces as given (`External::force`, `External::fins`),
    /// kept for the energy bound's work.
    water: [V; NODES],
    fins: [V; NODES],
    rest: [L; SPRINGS],
    tip_drag: [M; 2],
    e_start: L,
    vcm0: V,
    sum_water: V,
    sum_fins: V,
    current: bool,
}

impl Default for Half {
    fn default() -> Self {
        Self {
            x: [V::ZERO; NODES],
            v: [V::ZERO; NODES],
            y: [V::ZERO; NODES],
            xk: [V::ZERO; NODES],
            rhs: [V::ZERO; NODES],
            f: [V::ZERO; NODES],
            water: [V::ZERO; NODES],
            fins: [V::ZERO; NODES],
            rest: [L::ZERO; SPRINGS],
            tip_drag: [M::diagonal(L::ZERO); 2],
            e_start: L::ZERO,
            vcm0: V::ZERO,
            sum_water: V::ZERO,
            sum_fins: V::ZERO,
            current: false,
        }
    }
}

/// The single-precision implicit stage of eight bodies: positions relative to each body's
/// mean node position at the step's start.
#[derive(Debug, Clone)]
struct Single {
    x: [V8; NODES],
    v: [V8; NODES],
    y: [V8; NODES],
    xk: [V8; NODES],
    rhs: [V8; NODES],
    rest: [L8; SPRINGS],
    tip_drag: [M8; 2],
}

impl Default for Single {
    fn default() -> Self {
        Self {
            x: [V8::ZERO; NODES],
            v: [V8::ZERO; NODES],
            y: [V8::ZERO; NODES],
            xk: [V8::ZERO; NODES],
            rhs: [V8::ZERO; NODES],
            rest: [L8::ZERO; SPRINGS],
            tip_drag: [M8::diagonal(L8::ZERO); 2],
        }
    }
}

/// One batch's working arrays, kept per worker to avoid allocation.
#[derive(Debug, Clone, Default)]
pub struct LaneScratch {
    half: [Half; 2],
    single: Single,
}

/// Kinetic + spring energy of the lanes at `x`, `v` (the scalar `kinetic_energy` and
/// `spring_energy`, each summed in node / spring order).
fn energies(model: &BodyModel, x: &[V; NODES], v: &[V; NODES], rest: &[L; SPRINGS]) -> (L, L) {
    let mut ke = L::ZERO;
    for i in 0..NODES {
        ke += splat(0.5 * model.mass[i]) * v[i].dot(v[i]);
    }
    let mut pe = L::ZERO;
    for (s, l) in model.springs.iter().zip(rest) {
        let e = (x[s.a] - x[s.b]).length() - *l;
        pe += splat(0.5 * s.c) * e * e;
    }
    (ke, pe)
}

/// [`step`](super::integrate::step) of `bodies` (one to [`BATCH`] bodies, all of `model`)
/// under `exts`, bit for bit. The explicit parts run four bodies a vector in double
/// precision; the implicit stage eight a vector in single precision (or four in double, as
/// the integrator says). Lanes beyond `bodies.len()` compute a copy of a real body and are
/// discarded.
pub fn step_lanes(model: &BodyModel, bodies: &mut [&mut BodyState], exts: &[External], sc: &mut LaneScratch) {
    let n = bodies.len();
    assert!((1..=BATCH).contains(&n) && exts.len() == n, "a batch holds one to eight bodies");
    let cfg = model.integrator;
    let tau = cfg.theta * cfg.dt;
    let halves = n.div_ceil(LANES);
    let part = |h: usize| h * LANES..n.min((h + 1) * LANES);
    for h in 0..halves {
        begin(model, &mut bodies[part(h)], &exts[part(h)], &mut sc.half[h]);
    }
    if cfg.single_precision {
        implicit_single(model, &mut sc.half[..halves], &mut sc.single, tau);
    } else {
        for half in &mut sc.half[..halves] {
            let (rest, y, xk, rhs) = (&half.rest, &half.y, &mut half.xk, &mut half.rhs);
            let kl: [L; SPRINGS] = std::array::from_fn(|s| splat(tau * tau * model.springs[s].c) * rest[s]);
            for _ in 0..cfg.iterations.max(1) {
                local_global(model, &model.mass, &model.system_inv, &kl, y, xk, rhs);
                if cfg.local_newton {
                    local_newton(model, rest, &half.tip_drag, &half.x, &half.v, y, xk, tau);
                }
            }
        }
    }
    for h in 0..halves {
        finish(model, &mut bodies[part(h)], &exts[part(h)], &mut sc.half[h]);
    }
}

/// The step's start for up to four bodies: muscle work, damping, the energy at the start,
/// the explicit prediction `y` (and the stage's first guess `xk = y`).
fn begin(model: &BodyModel, bodies: &mut [&mut BodyState], exts: &[External], sc: &mut Half) {
    let n = bodies.len();
    let lane = |k: usize| if k < n { k } else { 0 };
    let cfg = model.integrator;
    let tau = cfg.theta * cfg.dt;
    let tau2 = tau * tau;
    for b in bodies.iter_mut() {
        b.energy.muscle_work += muscle_work(model, b);
        b.energy.last_contraction = b.contraction;
    }
    // In a current the energy bound's allowance needs the step's momenta (`Momenta`).
    sc.current = cfg.energy_bound && exts.iter().any(|e| e.current != DVec3::ZERO);
    let current = sc.current;
    let (mut vcm0, mut sum_water, mut sum_fins) = (V::ZERO, V::ZERO, V::ZERO);
    for i in 0..NODES {
        sc.x[i] = V::load(std::array::from_fn(|k| bodies[lane(k)].x[i]));
        sc.v[i] = V::load(std::array::from_fn(|k| bodies[lane(k)].v[i]));
        sc.water[i] = V::load(std::array::from_fn(|k| exts[lane(k)].force[i]));
        sc.fins[i] = V::load(std::array::from_fn(|k| exts[lane(k)].fins[i]));
        sc.f[i] = sc.water[i];
        if current {
            vcm0 += sc.v[i] * splat(model.mass[i]);
            sum_water += sc.f[i];
        }
    }
    for (r, s) in sc.rest.iter_mut().zip(&model.springs) {
        *r = if s.muscle == usize::MAX {
            splat(s.rest)
        } else {
            L::new(std::array::from_fn(|k| model.rest_length(s, &bodies[lane(k)].contraction)))
        };
    }
    let (x, v, f) = (&sc.x, &sc.v, &mut sc.f);
    // Damping (the scalar add_damping_forces).
    if model.spring_damping > 0.0 {
        let sd = splat(model.spring_damping);
        for s in &model.springs {
            let r = x[s.b] - x[s.a];
            let len2 = r.dot(r);
            let rate = (v[s.b] - v[s.a]).dot(r);
            let fd = (r * (sd * rate / len2)).blend_zero(!len2.cmp_le(L::ZERO));
            f[s.a] += fd;
            f[s.b] -= fd;
        }
    }
    if model.node_damping > 0.0 {
        let nd = splat(model.node_damping);
        for i in 0..NODES {
            f[i] -= v[i] * nd;
        }
    }
    sc.e_start = if cfg.energy_bound {
        let (ke, pe) = energies(model, x, v, &sc.rest);
        ke + pe
    } else {
        L::ZERO
    };
    for i in 0..NODES {
        let fins = sc.fins[i];
        f[i] += fins;
        if current {
            sum_fins += fins;
        }
    }
    let stau = splat(tau);
    for i in 0..NODES {
        sc.y[i] = x[i] + v[i] * stau + f[i] * splat(tau2 * model.inv_mass[i]);
    }
    sc.xk = sc.y;
    (sc.vcm0, sc.sum_water, sc.sum_fins) = (vcm0, sum_water, sum_fins);
    sc.tip_drag = std::array::from_fn(|t| M::load(std::array::from_fn(|k| exts[lane(k)].tip_drag[t])));
}

/// Each lane's origin of the single-precision stage: the mean of its body's node positions
/// at the step's start (the scalar `stage_origin`, in its order).
fn origin(x: &[V; NODES]) -> V {
    let mut o = V::ZERO;
    for p in x {
        o += *p;
    }
    o * splat(1.0 / NODES as f64)
}

/// The implicit stage of one or two halves in single precision, eight lanes a vector (a
/// single half fills the upper four lanes with a copy, discarded): positions relative to
/// each body's [`origin`], rounded to `f32`; the stage's result back in double, `o + xk`.
fn implicit_single(model: &BodyModel, halves: &mut [Half], s: &mut Single, tau: f64) {
    let cfg = model.integrator;
    let hi = halves.len() - 1;
    let o = [origin(&halves[0].x), origin(&halves[hi].x)];
    let (lo, up) = (&halves[0], &halves[hi]);
    for i in 0..NODES {
        s.x[i] = V8::narrow(lo.x[i] - o[0], up.x[i] - o[1]);
        s.v[i] = V8::narrow(lo.v[i], up.v[i]);
        s.y[i] = V8::narrow(lo.y[i] - o[0], up.y[i] - o[1]);
    }
    for k in 0..SPRINGS {
        s.rest[k] = narrow(lo.rest[k], up.rest[k]);
    }
    s.tip_drag = std::array::from_fn(|t| M8::narrow(lo.tip_drag[t], up.tip_drag[t]));
    s.xk = s.y;
    let tau2 = tau * tau;
    let kl: [L8; SPRINGS] =
        std::array::from_fn(|k| L8::splat((tau2 * model.springs[k].c) as f32) * s.rest[k]);
    for _ in 0..cfg.iterations.max(1) {
        local_global8(model, &model.mass32, &model.system_inv32, &kl, &s.y, &mut s.xk, &mut s.rhs);
        if cfg.local_newton {
            local_newton8(model, &s.rest, &s.tip_drag, &s.x, &s.v, &s.y, &mut s.xk, tau);
        }
    }
    for i in 0..NODES {
        let (a, b) = s.xk[i].widen();
        halves[0].xk[i] = o[0] + a;
        if hi == 1 {
            halves[1].xk[i] = o[1] + b;
        }
    }
}

/// The step's end for up to four bodies: the stage's momentum balance restored, the
/// extrapolation to the end of the step, the bodies written back and the energy bound.
fn finish(model: &BodyModel, bodies: &mut [&mut BodyState], exts: &[External], sc: &mut Half) {
    let cfg = model.integrator;
    let h = cfg.dt;
    let theta = cfg.theta;
    let tau = theta * h;
    let tau2 = tau * tau;
    let (stau, stau2) = (splat(tau), splat(tau2));
    let tip_drag = sc.tip_drag;
    let (x, v, y, xk) = (&mut sc.x, &mut sc.v, &sc.y, &mut sc.xk);
    if cfg.local_newton || cfg.single_precision {
        let mut r = V::ZERO;
        for i in 0..NODES {
            r += (xk[i] - y[i]) * splat(model.mass[i]);
        }
        if cfg.local_newton {
            for (t, &i) in TIPS.iter().enumerate() {
                r += tip_drag[t].mul_vec((xk[i] - x[i]) * splat(1.0 / tau) - v[i]) * stau2;
            }
        }
        let shift = r / splat(model.total_mass);
        for p in xk.iter_mut() {
            *p -= shift;
        }
    }
    let inv_theta = splat(1.0 / theta);
    let inv_tau2 = splat(1.0 / tau2);
    let sh = splat(h);
    let x0 = *x;
    let tips_v0 = TIPS.map(|i| v[i]);
    for i in 0..NODES {
        let a = (xk[i] - x[i] - v[i] * stau) * inv_tau2;
        x[i] += (xk[i] - x[i]) * inv_theta;
        v[i] += a * sh;
    }
    for (k, b) in bodies.iter_mut().enumerate() {
        for i in 0..NODES {
            b.x[i] = x[i].lane(k);
            b.v[i] = v[i].lane(k);
        }
    }
    if cfg.energy_bound {
        let (mut w_water, mut w_fins) = (L::ZERO, L::ZERO);
        for i in 0..NODES {
            let dx = x[i] - x0[i];
            w_water += sc.water[i].dot(dx);
            w_fins += sc.fins[i].dot(dx);
        }
        // The tips' implicit drag (the scalar `tip_drag_force`).
        let mut tips = V::ZERO;
        if cfg.local_newton {
            for (t, &i) in TIPS.iter().enumerate() {
                let dx = x[i] - x0[i];
                let f = -tip_drag[t].mul_vec(dx / sh - tips_v0[t]);
                w_water += f.dot(dx);
                tips += f;
            }
        }
        let (kinetic, potential) = energies(model, x, v, &sc.rest);
        let total = splat(model.total_mass);
        let vcm1 = if sc.current {
            (0..NODES).fold(V::ZERO, |acc, i| acc + v[i] * splat(model.mass[i])) / total
        } else {
            V::ZERO
        };
        let vcm0 = sc.vcm0 / total;
        let (sum_fins, sum_water, e_start) = (sc.sum_fins, sc.sum_water, sc.e_start);
        for (k, b) in bodies.iter_mut().enumerate() {
            let at = |l: L| l.as_array_ref()[k];
            let momenta = || Momenta {
                vcm0: vcm0.lane(k),
                vcm1: vcm1.lane(k),
                fins: sum_fins.lane(k),
                water: (sum_water + tips).lane(k),
            };
            let allowed = allowance(model, exts[k].current, at(e_start), (at(w_fins), at(w_water)), momenta);
            finish_energy_bound(model, b, allowed, at(potential), at(kinetic));
        }
    }
}

/// The implicit stage's two sweeps for one lane type, in the scalar step's order (made for
/// double precision, four bodies, and single, eight).
macro_rules! stage_lanes {
    ($lg:ident, $ln:ident, $V:ident, $M:ident, $L:ty, $e:ty) => {
        /// The scalar `local_global_iteration` of a fish body, across lanes: `kl` is each
        /// spring's `τ²c` times its rest length, `mass` and `inv` the model's in this precision.
        #[allow(clippy::unnecessary_cast)]
        fn $lg(
            model: &BodyModel,
            mass: &[$e; NODES],
            inv: &[$e],
            kl: &[$L; SPRINGS],
            y: &[$V; NODES],
            xk: &mut [$V; NODES],
            rhs: &mut [$V; NODES],
        ) {
            for i in 0..NODES {
                rhs[i] = y[i] * <$L>::splat(mass[i]);
            }
            for (s, k) in model.springs.iter().zip(kl) {
                let r = xk[s.b] - xk[s.a];
                let len = r.length();
                let d = (r * (*k / len)).blend_zero(len.cmp_gt(<$L>::ZERO));
                rhs[s.a] -= d;
                rhs[s.b] += d;
            }
            for i in 0..NODES {
                let row = &inv[i * NODES..(i + 1) * NODES];
                let mut acc = $V::ZERO;
                for j in 0..NODES {
                    acc += rhs[j] * <$L>::splat(row[j]);
                }
                xk[i] = acc;
            }
        }

        /// The scalar `local_newton` sweep over the two caudal-fin tips, across lanes.
        #[allow(clippy::too_many_arguments, clippy::unnecessary_cast)]
        fn $ln(
            model: &BodyModel,
            rest: &[$L; SPRINGS],
            tip_drag: &[$M; 2],
            x: &[$V; NODES],
            v: &[$V; NODES],
            y: &[$V; NODES],
            xk: &mut [$V; NODES],
            tau: f64,
        ) {
            let tau2 = tau * tau;
            let one = <$L>::splat(1.0);
            let inv_tau = <$L>::splat((1.0 / tau) as $e);
            for (t, &i) in TIPS.iter().enumerate() {
                let m = <$L>::splat((model.mass[i] / tau2) as $e);
                let d = tip_drag[t];
                let mut g = (xk[i] - y[i]) * m + d.mul_vec((xk[i] - x[i]) * inv_tau - v[i]);
                let mut jac = $M::diagonal(m).add(d.scale(inv_tau));
                for &k in &model.tip_springs[t] {
                    let s = &model.springs[k];
                    let j = if s.a == i { s.b } else { s.a };
                    let r = xk[i] - xk[j];
                    let len = r.length();
                    let skip = len.cmp_le(<$L>::ZERO);
                    let inv_len = one / len;
                    let u = r * inv_len;
                    let l = rest[k];
                    let c = <$L>::splat(s.c as $e);
                    let g2 = g + u * (c * (len - l));
                    let uu = $M::from_cols(u * u.x, u * u.y, u * u.z);
                    let geo = (one - l * inv_len).max(<$L>::ZERO);
                    let jac2 = jac.add(uu.add($M::identity().sub(uu).scale(geo)).scale(c));
                    g = $V { x: skip.blend(g.x, g2.x), y: skip.blend(g.y, g2.y), z: skip.blend(g.z, g2.z) };
                    jac = $M::blend(skip, jac, jac2);
                }
                xk[i] -= jac.inverse().mul_vec(g);
            }
        }
    };
}

stage_lanes!(local_global, local_newton, V, M, L, f64);
stage_lanes!(local_global8, local_newton8, V8, M8, L8, f32);
