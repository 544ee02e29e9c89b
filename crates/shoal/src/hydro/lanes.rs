//! The face forces of [`add_face_forces`](super::add_face_forces) for up to
//! [`LANES`] bodies of one species at once, each in one SIMD lane, bit for bit the scalar law
//! (the batching and its exactness are those of [`crate::body::lanes`]).

use glam::{DMat3, DVec3};
use wide::{CmpGe, CmpLe};

use crate::body::integrate::External;
use crate::body::lanes::{splat, L, LANES, M, V};
use crate::body::topology::NODES;
use crate::body::{BodyModel, BodyState};

/// [`add_face_forces`](super::add_face_forces) with `step = Some(h)` for `bodies` (one to
/// [`LANES`], all of `model`), each in the uniform current `current[k]`, into `out[k]`
/// (added to what is there). Lanes beyond `bodies.len()` copy the first body and are dropped.
pub fn add_face_forces_lanes(
    model: &BodyModel,
    bodies: &[&BodyState],
    current: &[DVec3; LANES],
    h: f64,
    out: &mut [External],
) {
    let n = bodies.len();
    assert!((1..=LANES).contains(&n) && out.len() == n, "a batch holds one to four bodies");
    let lane = |k: usize| if k < n { k } else { 0 };
    let x: [V; NODES] = std::array::from_fn(|i| V::load(std::array::from_fn(|k| bodies[lane(k)].x[i])));
    let v: [V; NODES] = std::array::from_fn(|i| V::load(std::array::from_fn(|k| bodies[lane(k)].v[i])));
    let cur = V::load(std::array::from_fn(|k| current[lane(k)]));
    let third = splat(1.0 / 3.0);
    let mut f = [V::ZERO; NODES];
    let mut tip = [M::from_cols(V::ZERO, V::ZERO, V::ZERO); 2];
    for face in &model.faces {
        let [a, b, c] = face.nodes;
        let ((xa, va), (xb, vb), (xc, vc)) = ((x[a], v[a]), (x[b], v[b]), (x[c], v[c]));
        let n2 = (xb - xa).cross(xc - xa);
        // The scalar law samples the current at the centroid; in a uniform current the
        // centroid is not needed.
        let vrel = (va + vb + vc) * third - cur;
        let d = n2.dot(vrel);
        // The scalar law skips `d <= 0` (so a NaN still pushes, as there).
        let push = !d.cmp_le(L::ZERO);
        if !push.any() {
            continue;
        }
        let len2 = n2.length();
        // One division a face: the unit normal and the normal speed by the reciprocal.
        let inv = splat(1.0) / len2;
        let nn = n2 * inv;
        let vn = d * inv;
        let mut k = splat(face.coef * 0.5) * len2;
        if let Some(t) = face.tip {
            let add = M::from_cols(nn * nn.x, nn * nn.y, nn * nn.z).scale(k * splat(1.0 / 9.0));
            tip[t] = M::blend(push, tip[t].add(add), tip[t]);
        } else {
            k = k * decay_factor(k * splat(face.inv_mass_sum * (h / 9.0)));
        }
        let fi = (nn * (k * vn * splat(-1.0 / 3.0))).blend_zero(push);
        f[a] += fi;
        f[b] += fi;
        f[c] += fi;
    }
    for (k, o) in out.iter_mut().enumerate() {
        for (i, fi) in f.iter().enumerate() {
            o.force[i] += fi.lane(k);
        }
        for t in 0..2 {
            let m = tip[t];
            o.tip_drag[t] += DMat3::from_cols(m.c[0].lane(k), m.c[1].lane(k), m.c[2].lane(k));
        }
    }
}

/// `(1 − e^{−x})/x` lane by lane for `x ≥ 0` (1 at 0): the factor that turns a linear drag
/// `−k·v` held over a step into the exact exponential decay of the speed it acts on (see
/// [`add_face_forces`](super::add_face_forces)). The scalar law calls it on one lane, so the
/// two agree bit for bit; it is plain IEEE multiplications, additions and divisions (no fused
/// multiply-add, no libm), so it is also the same on every x86-64 build.
///
/// Written by hand because libm's `expm1` has no vector form and `wide`'s `exp` fuses
/// multiply-adds where the CPU has them (a different result on another build). Below
/// `ln 2 / 2` (every face but the fin tips', whose drag the integrator takes implicitly) it
/// is the series `Σ (−x)ⁿ/(n+1)!` to n = 12 (truncation below 2·10⁻¹⁷), evaluated by
/// Estrin's scheme (a short dependency chain, where Horner's rule was a long one). Above, lane
/// by lane, `e^{−x} = 2⁻ⁿ e^{−r}` with `r = x − n ln 2`, `|r| ≤ ln 2 / 2`, and `e^{−r}` from the
/// same series. Relative error below 10⁻¹⁵ against libm's `-expm1(-x)/x` (the test below).
pub(crate) fn decay_factor(x: L) -> L {
    const HALF_LN2: f64 = 0.5 * std::f64::consts::LN_2;
    let small = series(-x);
    let large = x.cmp_ge(splat(HALF_LN2));
    if !large.any() {
        return small;
    }
    let mut out = small.to_array();
    for (o, &xk) in out.iter_mut().zip(x.as_array_ref()) {
        if xk >= HALF_LN2 {
            *o = decay_factor_large(xk);
        }
    }
    L::new(out)
}

/// `Σ tⁿ/(n+1)!` for n = 0..=12, that is `(eᵗ − 1)/t`, by Estrin's scheme.
#[inline(always)]
fn series(t: L) -> L {
    // 1/(n+1)! for n = 0..=12.
    const C: [f64; 13] = {
        let mut c = [1.0; 13];
        let mut n = 1;
        while n < 13 {
            c[n] = c[n - 1] / (n + 1) as f64;
            n += 1;
        }
        c
    };
    let c = |n: usize| splat(C[n]);
    let t2 = t * t;
    let t4 = t2 * t2;
    let t8 = t4 * t4;
    let p = |n: usize| c(n) + c(n + 1) * t;
    let q0 = p(0) + p(2) * t2;
    let q1 = p(4) + p(6) * t2;
    let q2 = p(8) + p(10) * t2;
    let r0 = q0 + q1 * t4;
    let r1 = q2 + c(12) * t4;
    r0 + r1 * t8
}

/// [`decay_factor`] of one `x ≥ ln 2 / 2`, by range reduction.
fn decay_factor_large(x: f64) -> f64 {
    // ln 2 split so that n·LN2_HI is exact for n < 2¹¹ (fdlibm's split).
    const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000);
    const LN2_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76);
    // Beyond 40, e^{−x} < 10⁻¹⁷ and 1 − e^{−x} rounds to 1.
    let xl = x.min(40.0);
    let n = (xl * std::f64::consts::LOG2_E).round();
    let r = (xl - n * LN2_HI) - n * LN2_LO;
    let e = 1.0 + (-r) * series(splat(-r)).as_array_ref()[0];
    // 2⁻ⁿ built from its bits (1 ≤ n ≤ 58).
    let scale = f64::from_bits(((1023 - n as i64) as u64) << 52);
    (1.0 - e * scale) / x
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Against libm's `-expm1(-x)/x` over fourteen decades and both sides of the switch at
    /// ln 2 / 2: the series and the reduced exponential are each good to a few units in the last
    /// place (relative 1e-15 bounds them with room; an error in a coefficient or in the range
    /// reduction shows as 1e-3 or worse).
    #[test]
    fn decay_factor_matches_libm() {
        const HALF: f64 = 0.5 * std::f64::consts::LN_2;
        let mut worst: f64 = 0.0;
        let mut x = 1e-9;
        while x < 100.0 {
            for &y in &[x, HALF * (1.0 - 1e-15), HALF, HALF * (1.0 + 1e-15)] {
                let got = decay_factor(splat(y)).as_array_ref()[0];
                let want = -(-y).exp_m1() / y;
                worst = worst.max(((got - want) / want).abs());
            }
            x *= 1.037;
        }
        assert!(worst < 1e-15, "worst relative error {worst:e}");
        assert_eq!(decay_factor(splat(0.0)).as_array_ref()[0], 1.0);
        // Lanes are independent: each lane's value is the one it has alone.
        let xs = L::new([1e-4, 0.3, 2.0, 70.0]);
        assert!(decay_factor(xs).to_array().iter().all(|v| v.is_finite()));
        let got = decay_factor(xs).to_array();
        for (k, &xk) in xs.to_array().iter().enumerate() {
            assert_eq!(got[k], decay_factor(splat(xk)).as_array_ref()[0]);
        }
    }
}
