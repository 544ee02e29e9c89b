//! The face forces of [`add_face_forces`](super::add_face_forces) for up to
//! [`LANES`] bodies of one species at once, each in one SIMD lane, bit for bit the scalar law
//! (the batching and its exactness are those of [`crate::body::lanes`]).

use glam::{DMat3, DVec3};
use wide::CmpLe;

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
    let third = splat(3.0);
    let mut f = [V::ZERO; NODES];
    let mut tip = [M::from_cols(V::ZERO, V::ZERO, V::ZERO); 2];
    for face in &model.faces {
        let [a, b, c] = face.nodes;
        let ((xa, va), (xb, vb), (xc, vc)) = ((x[a], v[a]), (x[b], v[b]), (x[c], v[c]));
        let n2 = (xb - xa).cross(xc - xa);
        // The scalar law samples the current at the centroid; in a uniform current the
        // centroid is not needed.
        let vrel = (va + vb + vc) / third - cur;
        let d = n2.dot(vrel);
        // The scalar law skips `d <= 0` (so a NaN still pushes, as there).
        let push = !d.cmp_le(L::ZERO);
        if !push.any() {
            continue;
        }
        let len2 = n2.length();
        let nn = n2 / len2;
        let vn = d / len2;
        let mut k = splat(face.coef * 0.5) * len2;
        if let Some(t) = face.tip {
            let add = M::from_cols(nn * nn.x, nn * nn.y, nn * nn.z).scale(k / splat(9.0));
            tip[t] = M::blend(push, tip[t].add(add), tip[t]);
        } else {
            let lh = k * splat(face.inv_mass_sum) / splat(9.0) * splat(h);
            // exp_m1 has no exact SIMD form: the lanes that push take libm's, one by one.
            let (lh, mut ka) = (lh.to_array(), k.to_array());
            let pushes = push.to_array();
            for j in 0..LANES {
                if pushes[j] != 0.0 && lh[j] > 1e-6 {
                    ka[j] *= -(-lh[j]).exp_m1() / lh[j];
                }
            }
            k = L::new(ka);
        }
        let fi = (nn * (-k * vn / third)).blend_zero(push);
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
