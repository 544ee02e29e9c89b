//! The fish skin the page draws (`viewer/src/fishmesh.ts`), in Rust, and the joint weights
//! that make a skinned copy of it bend as the page's does.
//!
//! The page rebuilds every fish's skin each frame from its 23 nodes: a tube through the snout,
//! the five node rings and a narrowing peduncle, with eyes and fins. A glTF file cannot run
//! that code, so the exporter writes the skin once, in the fish's first exported pose (the
//! bind pose), with a joint per body node. Each joint is animated by its node's position and by
//! the orientation of its node's ring ([`ring_rotations`]), and each vertex is weighted to the
//! nodes the page builds it from (the two ring nodes beside it around each of the two rings
//! around it, or the snout or the tail tips), with non-negative weights as glTF requires.
//! Linear blend skinning then gives the page's skin exactly in the bind pose and a close
//! approximation in any other: the test `skinned_fish_follows_the_pages_skin` measures the
//! difference on a swimming fish.
//!
//! Coordinates here are glTF's (and three.js's): simulation (x, y, z) is (x, z, −y).

use glam::{DMat3, DQuat, DVec3};

/// Points around each cross-section.
pub const AROUND: usize = 16;
/// Subdivisions of each key segment: snout→R1, R1→R2, …, R4→R5, R5→peduncle, peduncle→end.
const SEGMENT_STEPS: [usize; 7] = [5, 3, 3, 3, 3, 2, 3];
const KEYS: usize = SEGMENT_STEPS.len() + 1;
/// Cross-sections along the body.
pub const STATIONS: usize = 23;
const EYE_LON: usize = 8;
const EYE_LAT: usize = 3;
const EYE_VERTS: usize = EYE_LON * EYE_LAT + 2;
const FIN_TRIS: usize = 8;
/// Body vertices (stations × around).
pub const BODY_VERTS: usize = STATIONS * AROUND;
const EYE0: usize = BODY_VERTS;
const FIN0: usize = BODY_VERTS + 2 * EYE_VERTS;
/// Vertices of one fish.
pub const VERTS: usize = BODY_VERTS + 2 * EYE_VERTS + 3 * FIN_TRIS;
/// Nodes of a fish body.
pub const NODES: usize = 23;
/// Joint influences per vertex (two glTF sets of four).
pub const INFLUENCES: usize = 8;
const TAIL_TOP: usize = 21;
const TAIL_BOTTOM: usize = 22;

const fn ring(r: usize) -> usize {
    1 + 4 * r
}

struct Station {
    seg: usize,
    t: f64,
    w: [f64; 4],
}

fn stations() -> Vec<Station> {
    let mut out = Vec::with_capacity(STATIONS);
    for (seg, &n) in SEGMENT_STEPS.iter().enumerate() {
        for i in 0..n {
            out.push(station(seg, i as f64 / n as f64));
        }
    }
    out.push(station(SEGMENT_STEPS.len() - 1, 1.0));
    out
}

fn station(seg: usize, t: f64) -> Station {
    let (t2, t3) = (t * t, t * t * t);
    // Uniform Catmull–Rom basis for keys seg−1 … seg+2.
    Station {
        seg,
        t,
        w: [
            (-t3 + 2.0 * t2 - t) / 2.0,
            (3.0 * t3 - 5.0 * t2 + 2.0) / 2.0,
            (-3.0 * t3 + 4.0 * t2 + t) / 2.0,
            (t3 - t2) / 2.0,
        ],
    }
}

fn key_station(k: usize) -> usize {
    SEGMENT_STEPS[..k].iter().sum()
}

fn eye_dirs() -> Vec<[f64; 3]> {
    // Unit sphere in the eye's frame (out, up, forward): north pole, rings, south pole.
    let mut d = vec![[0.0, 1.0, 0.0]];
    for j in 1..=EYE_LAT {
        let phi = std::f64::consts::PI * j as f64 / (EYE_LAT + 1) as f64;
        for i in 0..EYE_LON {
            let th = 2.0 * std::f64::consts::PI * i as f64 / EYE_LON as f64;
            d.push([phi.sin() * th.cos(), phi.cos(), phi.sin() * th.sin()]);
        }
    }
    d.push([0.0, -1.0, 0.0]);
    d
}

fn angle(j: usize) -> f64 {
    2.0 * std::f64::consts::PI * j as f64 / AROUND as f64
}

/// Triangle indices of one fish (vertices from 0), as the page winds them.
pub fn indices() -> Vec<u32> {
    let mut out = Vec::new();
    for s in 0..STATIONS - 1 {
        for j in 0..AROUND {
            let j1 = (j + 1) % AROUND;
            let a = s * AROUND + j;
            let b = (s + 1) * AROUND + j;
            let c = s * AROUND + j1;
            let d = (s + 1) * AROUND + j1;
            out.extend([a, b, c, b, d, c].map(|v| v as u32));
        }
    }
    for e in 0..2 {
        let v0 = EYE0 + e * EYE_VERTS;
        let south = v0 + EYE_VERTS - 1;
        let ring_v = |j: usize, i: usize| v0 + 1 + (j - 1) * EYE_LON + (i % EYE_LON);
        let mut t = |a: usize, b: usize, c: usize| {
            // The two eyes' frames are mirror images: the left one winds the other way.
            let (b, c) = if e == 0 { (c, b) } else { (b, c) };
            out.extend([a as u32, b as u32, c as u32]);
        };
        for i in 0..EYE_LON {
            t(v0, ring_v(1, i + 1), ring_v(1, i));
            for j in 1..EYE_LAT {
                t(ring_v(j, i), ring_v(j, i + 1), ring_v(j + 1, i));
                t(ring_v(j, i + 1), ring_v(j + 1, i + 1), ring_v(j + 1, i));
            }
            t(south, ring_v(EYE_LAT, i), ring_v(EYE_LAT, i + 1));
        }
    }
    out.extend((0..3 * FIN_TRIS).map(|f| (FIN0 + f) as u32));
    out
}

/// Section centres and half axes (a: sideways, b: up) at every station.
struct Sections {
    c: Vec<DVec3>,
    a: Vec<DVec3>,
    b: Vec<DVec3>,
    tail: DVec3,
}

fn sections(p: &[DVec3; NODES]) -> Sections {
    let mut kc = [DVec3::ZERO; KEYS];
    let mut ka = [DVec3::ZERO; KEYS];
    let mut kb = [DVec3::ZERO; KEYS];
    for r in 0..5 {
        let (tl, tr, br, bl) = (p[ring(r)], p[ring(r) + 1], p[ring(r) + 2], p[ring(r) + 3]);
        kc[r + 1] = (tl + tr + br + bl) / 4.0;
        ka[r + 1] = (tl + bl - tr - br) / 4.0 * std::f64::consts::SQRT_2;
        kb[r + 1] = (tl + tr - br - bl) / 4.0 * std::f64::consts::SQRT_2;
    }
    let tail = (p[TAIL_TOP] + p[TAIL_BOTTOM]) / 2.0;
    kc[0] = p[0];
    ka[0] = ka[1];
    kb[0] = kb[1];
    let r5 = kc[5];
    kc[6] = r5 + 0.25 * (tail - r5);
    ka[6] = 0.45 * ka[5];
    kb[6] = 0.4 * kb[5];
    kc[7] = r5 + 0.55 * (tail - r5);
    ka[7] = ka[6];
    kb[7] = kb[6];
    let key = |i: isize| -> DVec3 {
        if i < 0 {
            2.0 * kc[0] - kc[1]
        } else if i as usize >= KEYS {
            2.0 * kc[KEYS - 1] - kc[KEYS - 2]
        } else {
            kc[i as usize]
        }
    };
    let mut s = Sections { c: vec![], a: vec![], b: vec![], tail };
    for st in stations() {
        let mut x = DVec3::ZERO;
        for q in 0..4 {
            x += st.w[q] * key(st.seg as isize - 1 + q as isize);
        }
        s.c.push(x);
        let i0 = st.seg;
        let i1 = (st.seg + 1).min(KEYS - 1);
        let (f, u) = if st.seg == 0 {
            (st.t.powf(0.6), 1.0)
        } else if st.seg == KEYS - 2 {
            ((1.0 - st.t).powf(0.7), 0.0)
        } else {
            (1.0, st.t * st.t * (3.0 - 2.0 * st.t))
        };
        s.a.push(f * (ka[i0] + u * (ka[i1] - ka[i0])));
        s.b.push(f * (kb[i0] + u * (kb[i1] - kb[i0])));
    }
    s
}

fn unit(v: DVec3) -> DVec3 {
    let l = v.length();
    if l > 0.0 {
        v / l
    } else {
        v
    }
}

/// One fish's skin as the page draws it: positions and normals of [`VERTS`] vertices from its
/// 23 nodes (glTF coordinates).
pub fn fish_skin(p: &[DVec3; NODES]) -> (Vec<DVec3>, Vec<DVec3>) {
    let s = sections(p);
    let mut pos = vec![DVec3::ZERO; VERTS];
    let mut nrm = vec![DVec3::ZERO; VERTS];
    for st in 0..STATIONS {
        let (a, b) = (s.a[st], s.b[st]);
        let (a2, b2) = (a.length_squared(), b.length_squared());
        let end = st == 0 || st == STATIONS - 1 || a2 < 1e-16 || b2 < 1e-16;
        let (n, m) = if st == 0 { (1, 0) } else { (st - 1, st) };
        let mut t = s.c[n] - s.c[m];
        if st == 0 || st == STATIONS - 1 {
            t = -t;
        }
        let q = if st == 0 { 1 } else { STATIONS - 2 };
        let qa = 1.0 / (s.a[q].length() + 1e-30);
        let qb = 1.0 / (s.b[q].length() + 1e-30);
        let tl = 0.95 / (t.length() + 1e-30);
        for j in 0..AROUND {
            let (sn, cs) = angle(j).sin_cos();
            let v = st * AROUND + j;
            pos[v] = s.c[st] + cs * a + sn * b;
            let n = if end {
                0.3 * (cs * s.a[q] * qa + sn * s.b[q] * qb) + t * tl
            } else {
                cs * a / (a2 + 1e-30) + sn * b / (b2 + 1e-30)
            };
            nrm[v] = unit(n);
        }
    }
    // Eyes, on the head at station 3.
    let st = 3;
    let (a, b) = (s.a[st], s.b[st]);
    let (al, bl) = (a.length() + 1e-30, b.length() + 1e-30);
    let fw = unit(s.c[0] - s.c[st]);
    let r = 0.38 * al.min(bl);
    let dirs = eye_dirs();
    for e in 0..2 {
        let side = if e == 0 { 1.0 } else { -1.0 };
        let c = s.c[st] + side * 0.8 * a + 0.3 * b;
        let out = side * a / al;
        let up = b / bl;
        for (i, d) in dirs.iter().enumerate() {
            let n = d[1] * out + d[0] * up + d[2] * fw;
            let v = EYE0 + e * EYE_VERTS + i;
            pos[v] = c + r * n;
            nrm[v] = n;
        }
    }
    for (i, (q, _)) in fin_points(&s, p).into_iter().enumerate() {
        pos[FIN0 + i] = q;
    }
    for f in 0..FIN_TRIS {
        let v = FIN0 + 3 * f;
        let n = unit((pos[v + 1] - pos[v]).cross(pos[v + 2] - pos[v]));
        nrm[v..v + 3].fill(n);
    }
    (pos, nrm)
}

/// Where a fin vertex comes from: a station point (station, x, y: centre + x·a + y·b), or a
/// mix of a station's centre and the tail tips' midpoint.
#[derive(Clone, Copy)]
enum FinPoint {
    At(usize, f64, f64),
    Node(usize),
    /// lerp(centre of station, tail midpoint, t).
    TowardsTail(usize, f64),
}

fn fin_sources() -> Vec<FinPoint> {
    use FinPoint::*;
    let (r1, r2, r3, r4, r5, ped) =
        (key_station(1), key_station(2), key_station(3), key_station(4), key_station(5), key_station(6));
    let root = At(ped, 0.0, 0.0);
    let root_top = At(r5, 0.0, 0.9);
    let root_bot = At(r5, 0.0, -0.9);
    let notch = TowardsTail(ped, 0.55);
    let (top, bot) = (Node(TAIL_TOP), Node(TAIL_BOTTOM));
    let mut v = vec![root, root_top, top, root, top, notch, root, notch, bot, root, bot, root_bot];
    // Dorsal fin: the apex is lerp(centre, top, 1.9) of station r2 + 2, i.e. (0, 1.9).
    v.extend([At(r2, 0.0, 0.9), At(r2 + 2, 0.0, 1.9), At(r3 + 1, 0.0, 0.9)]);
    for side in [1.0, -1.0] {
        v.extend([At(r1 + 1, side * 0.85, -0.45), At(r2, side * 1.9, -1.0), At(r1 + 2, side * 0.85, -0.5)]);
    }
    v.extend([At(r4, 0.0, -0.9), At(r5, 0.0, -0.9), At(r4 + 2, 0.0, -2.0)]);
    v
}

fn fin_points(s: &Sections, p: &[DVec3; NODES]) -> Vec<(DVec3, FinPoint)> {
    fin_sources()
        .into_iter()
        .map(|f| {
            let q = match f {
                FinPoint::At(st, x, y) => s.c[st] + x * s.a[st] + y * s.b[st],
                FinPoint::Node(n) => p[n],
                FinPoint::TowardsTail(st, t) => s.c[st] + t * (s.tail - s.c[st]),
            };
            (q, f)
        })
        .collect()
}

// ---------------------------------------------------------------------------------------
// Weights

/// A vertex's joints (node indices) and weights, summing to 1, largest first; unused entries
/// are (0, 0).
pub type Influences = [(u16, f32); INFLUENCES];

/// Sparse weights over the 23 nodes.
type Mix = [f64; NODES];

/// Ring r's weights for a direction θ around it (None: its centre). The nodes lie at 45°
/// (top-left), 135°, 225°, 315° of the page's ellipse; a direction between two of them is
/// shared between those two, linearly in angle.
fn ring_mix(r: usize, theta: Option<f64>, w: f64, m: &mut Mix) {
    match theta {
        None => (0..4).for_each(|k| m[ring(r) + k] += w / 4.0),
        Some(th) => {
            let phi = (th.to_degrees() - 45.0).rem_euclid(360.0) / 90.0;
            let i0 = (phi.floor() as usize) % 4;
            let f = phi - phi.floor();
            m[ring(r) + i0] += w * (1.0 - f);
            m[ring(r) + (i0 + 1) % 4] += w * f;
        }
    }
}

/// Key k's weights (0 snout, 1–5 rings, 6 and 7 the peduncle) for a direction θ.
fn key_mix(k: usize, theta: Option<f64>, w: f64, m: &mut Mix) {
    match k {
        0 => m[0] += w,
        1..=5 => ring_mix(k - 1, theta, w, m),
        _ => {
            // The peduncle's centre is R5 + t·(tail − R5), t = 0.25 and 0.55.
            let t = if k == 6 { 0.25 } else { 0.55 };
            ring_mix(4, theta, w * (1.0 - t), m);
            m[TAIL_TOP] += w * t / 2.0;
            m[TAIL_BOTTOM] += w * t / 2.0;
        }
    }
}

/// Weights of a point of station `st` in direction θ (None: on its centre line): the two
/// keys around the station, linearly by the station's place between them.
fn station_mix(st: usize, theta: Option<f64>, m: &mut Mix) {
    let s = &stations()[st];
    let k1 = (s.seg + 1).min(KEYS - 1);
    key_mix(s.seg, theta, 1.0 - s.t, m);
    key_mix(k1, theta, s.t, m);
}

fn influences(m: &Mix) -> Influences {
    let mut v: Vec<(u16, f64)> =
        m.iter().enumerate().filter(|(_, &w)| w > 1e-9).map(|(i, &w)| (i as u16, w)).collect();
    v.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
    v.truncate(INFLUENCES);
    let sum: f64 = v.iter().map(|e| e.1).sum();
    let mut out = [(0u16, 0f32); INFLUENCES];
    for (o, e) in out.iter_mut().zip(&v) {
        *o = (e.0, (e.1 / sum) as f32);
    }
    // The sum exactly 1 in f32, as glTF validators check it: the largest takes the rest.
    let rest: f32 = out[1..].iter().map(|e| e.1).sum();
    out[0].1 = 1.0 - rest;
    out
}

/// The joint weights of every vertex of a fish (the same for every fish: they depend only on
/// where the page builds each vertex from).
pub fn weights() -> Vec<Influences> {
    let mut out = Vec::with_capacity(VERTS);
    for st in 0..STATIONS {
        for j in 0..AROUND {
            let mut m = [0.0; NODES];
            station_mix(st, Some(angle(j)), &mut m);
            out.push(influences(&m));
        }
    }
    // The eyes move with the head: R1, rigidly.
    for _ in 0..2 * EYE_VERTS {
        let mut m = [0.0; NODES];
        ring_mix(0, None, 1.0, &mut m);
        out.push(influences(&m));
    }
    for f in fin_sources() {
        let mut m = [0.0; NODES];
        match f {
            FinPoint::At(st, x, y) => {
                station_mix(st, if x == 0.0 && y == 0.0 { None } else { Some(y.atan2(x)) }, &mut m)
            }
            FinPoint::Node(n) => m[n] = 1.0,
            FinPoint::TowardsTail(st, t) => {
                let mut c = [0.0; NODES];
                station_mix(st, None, &mut c);
                for (mi, ci) in m.iter_mut().zip(c) {
                    *mi = (1.0 - t) * ci;
                }
                m[TAIL_TOP] += t / 2.0;
                m[TAIL_BOTTOM] += t / 2.0;
            }
        }
        out.push(influences(&m));
    }
    out
}

/// The orientation of each ring (R1…R5) from the nodes: +x towards the snout along the body,
/// +y the ring's up (its top nodes minus its bottom ones, square to +x), +z the cross product.
pub fn ring_rotations(p: &[DVec3; NODES]) -> [DQuat; 5] {
    let c: Vec<DVec3> =
        (0..5).map(|r| (p[ring(r)] + p[ring(r) + 1] + p[ring(r) + 2] + p[ring(r) + 3]) / 4.0).collect();
    let tail = (p[TAIL_TOP] + p[TAIL_BOTTOM]) / 2.0;
    std::array::from_fn(|r| {
        let ahead = if r == 0 { p[0] } else { c[r - 1] };
        let behind = if r == 4 { tail } else { c[r + 1] };
        let fw = unit(ahead - behind);
        let up_raw = p[ring(r)] + p[ring(r) + 1] - p[ring(r) + 2] - p[ring(r) + 3];
        let up = unit(up_raw - up_raw.dot(fw) * fw);
        let side = fw.cross(up);
        if !(fw.is_finite() && up.is_finite()) || fw.length_squared() < 0.5 || up.length_squared() < 0.5 {
            return DQuat::IDENTITY;
        }
        DQuat::from_mat3(&DMat3::from_cols(fw, up, side)).normalize()
    })
}

/// The ring whose orientation node `n`'s joint takes: its own ring; R1 for the snout, R5 for
/// the tail tips.
pub fn joint_ring(n: usize) -> usize {
    match n {
        0 => 0,
        TAIL_TOP | TAIL_BOTTOM => 4,
        _ => (n - 1) / 4,
    }
}

/// Linear blend skinning of bind-pose vertices, as a glTF viewer does it: each joint's
/// transform moves it from (bind position, bind rotation) to (position, rotation).
#[cfg(test)]
pub fn skin_vertices(
    bind_pos: &[DVec3],
    w: &[Influences],
    bind: (&[DVec3; NODES], &[DQuat; 5]),
    now: (&[DVec3; NODES], &[DQuat; 5]),
) -> Vec<DVec3> {
    bind_pos
        .iter()
        .zip(w)
        .map(|(&v, inf)| {
            let mut out = DVec3::ZERO;
            for &(j, wt) in inf {
                if wt == 0.0 {
                    continue;
                }
                let j = j as usize;
                let r = joint_ring(j);
                let local = bind.1[r].inverse() * (v - bind.0[j]);
                out += wt as f64 * (now.0[j] + now.1[r] * local);
            }
            out
        })
        .collect()
}

/// sRGB byte to linear.
pub fn linear(c: u8) -> f64 {
    let c = c as f64 / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

fn linear_rgb(rgb: Option<&[u8; 3]>, fallback: [u8; 3]) -> DVec3 {
    let c = rgb.copied().unwrap_or(fallback);
    DVec3::new(linear(c[0]), linear(c[1]), linear(c[2]))
}

/// Dark pattern value in [0, 1] of a skin point (station s, around j), as the page has it.
fn pattern_dark(pattern: &str, s: usize, j: usize, seed: u32) -> f64 {
    let u = s as f64 / (STATIONS - 1) as f64;
    let (up, side) = angle(j).sin_cos();
    let on = match pattern {
        "stripes" => u > 0.15 && u < 0.85 && up.abs() < 0.45 && side.abs() > 0.9,
        "bars" => u > 0.2 && u < 0.85 && up > -0.4 && (u * 28.0).sin() > 0.3,
        "spots" => {
            if !(0.15..=0.9).contains(&u) || up < -0.3 {
                false
            } else {
                let h = ((s as f64 * 12.9898 + j as f64 * 78.233 + seed as f64) * 43758.5453).sin();
                h - h.floor() > 0.78
            }
        }
        _ => false,
    };
    if on {
        1.0
    } else {
        0.0
    }
}

/// One fish's vertex colors (linear RGB), as the page paints them: body on the back, belly
/// below, the pattern darkened in, fins in the fin color, dark eyes with a light rim. `seed`
/// is the fish's id (it places the spots).
pub fn fish_colors(colors: &[[u8; 3]], pattern: &str, seed: u32) -> Vec<[f32; 3]> {
    let body = linear_rgb(colors.first(), [0xe8, 0xa3, 0x3d]);
    let belly = linear_rgb(colors.get(1).or(colors.first()), [0xf6, 0xe7, 0xc1]);
    let fin = linear_rgb(colors.get(2).or(colors.first()), [0xd9, 0x76, 0x2b]);
    let f = |c: DVec3| [c.x as f32, c.y as f32, c.z as f32];
    let mut out = Vec::with_capacity(VERTS);
    for s in 0..STATIONS {
        for j in 0..AROUND {
            let up = angle(j).sin();
            let k = ((up + 0.35) / 0.7).clamp(0.0, 1.0);
            let mut c = belly.lerp(body, k * k * (3.0 - 2.0 * k));
            c *= 1.0 - 0.55 * pattern_dark(pattern, s, j, seed);
            out.push(f(c));
        }
    }
    for _ in 0..2 {
        for d in eye_dirs() {
            out.push(if d[1] > 0.3 { [0.02, 0.02, 0.03] } else { [0.85, 0.8, 0.55] });
        }
    }
    out.extend(std::iter::repeat_n(f(fin), 3 * FIN_TRIS));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A straight fish of length 1 along −x (glTF), snout at the origin, as the species'
    /// geometry has it (DESIGN §3): rings at 0.15 … 0.88 with their half heights and widths.
    fn straight() -> [DVec3; NODES] {
        let rings = [
            (0.15, 0.08, 0.05),
            (0.35, 0.11, 0.07),
            (0.60, 0.08, 0.05),
            (0.82, 0.035, 0.025),
            (0.88, 0.03, 0.02),
        ];
        let mut p = [DVec3::ZERO; NODES];
        for (r, &(x, h, w)) in rings.iter().enumerate() {
            // Top-left, top-right, bottom-right, bottom-left, the fish's own left being
            // up × forward.
            let fw = DVec3::X;
            let up = DVec3::Y;
            let left = up.cross(fw);
            let c = DVec3::new(-x, 0.0, 0.0);
            p[ring(r)] = c + h * up + w * left;
            p[ring(r) + 1] = c + h * up - w * left;
            p[ring(r) + 2] = c - h * up - w * left;
            p[ring(r) + 3] = c - h * up + w * left;
        }
        p[TAIL_TOP] = DVec3::new(-1.0, 0.12, 0.0);
        p[TAIL_BOTTOM] = DVec3::new(-1.0, -0.12, 0.0);
        p
    }

    /// Bends the straight fish along a circular arc of curvature k (1/BL) in the horizontal
    /// plane, the way a tail beat or a turn bends it.
    fn bent(k: f64) -> [DVec3; NODES] {
        straight().map(|q| {
            let s = -q.x; // arc length from the snout
            let (sn, cs) = (k * s).sin_cos();
            let r = 1.0 / k;
            // The centre line goes along −x, bending towards +z; the offset from it (q.z)
            // stays normal to the arc.
            let centre = DVec3::new(-r * sn, q.y, r * (1.0 - cs));
            let normal = DVec3::new(sn, 0.0, cs); // ∂/∂z rotated
            centre + q.z * normal
        })
    }

    #[test]
    fn weights_are_normalized_and_non_negative() {
        let w = weights();
        assert_eq!(w.len(), VERTS);
        for inf in &w {
            let sum: f32 = inf.iter().map(|e| e.1).sum();
            assert!((sum - 1.0).abs() < 1e-6, "sum {sum}");
            assert!(inf.iter().all(|e| e.1 >= 0.0 && (e.0 as usize) < NODES));
        }
    }

    #[test]
    fn skin_passes_through_the_ring_nodes_as_the_page_says() {
        // At a ring station the page's ellipse passes through the four nodes (θ = 45°, …).
        let p = straight();
        let (pos, _) = fish_skin(&p);
        for r in 0..5 {
            let st = key_station(r + 1);
            for k in 0..4 {
                let j = (2 + 4 * k) % AROUND; // 45° + 90°·k
                let d = (pos[st * AROUND + j] - p[ring(r) + k]).length();
                assert!(d < 1e-12, "ring {r} node {k}: {d}");
            }
        }
    }

    /// The skinned copy against the page's skin rebuilt from the nodes, on bodies bent like a
    /// swimming fish's: the largest vertex distance, in body lengths.
    #[test]
    fn skinned_fish_follows_the_pages_skin() {
        let bind = straight();
        let bind_rot = ring_rotations(&bind);
        let (bind_pos, _) = fish_skin(&bind);
        let w = weights();
        for (k, limit) in [(0.5, 0.005), (1.0, 0.012), (2.0, 0.03)] {
            let now = bent(k);
            let rot = ring_rotations(&now);
            let (page, _) = fish_skin(&now);
            let skinned = skin_vertices(&bind_pos, &w, (&bind, &bind_rot), (&now, &rot));
            let worst = page.iter().zip(&skinned).map(|(a, b)| (*a - *b).length()).fold(0.0, f64::max);
            eprintln!("curvature {k}/BL: largest skin difference {worst:.5} BL");
            assert!(worst < limit, "curvature {k}: {worst} BL");
        }
    }
}

#[cfg(test)]
mod swimming {
    use super::*;

    /// The same comparison on the fishes of the built-in tank as they swim, eat and turn for
    /// 20 simulated seconds, each skinned from its pose at the start.
    #[test]
    fn skinned_swimmers_follow_the_pages_skin() {
        let scene = shoal::scene::default_scene();
        let mut world = shoal::scene::build_world(&scene);
        let gl = |p: &DVec3| DVec3::new(p.x, p.z, -p.y);
        let pose = |w: &shoal::world::World| -> Vec<[DVec3; NODES]> {
            w.fishes().map(|f| f.nodes().each_ref().map(gl)).collect()
        };
        let bind = pose(&world);
        let bind_rot: Vec<[DQuat; 5]> = bind.iter().map(ring_rotations).collect();
        let bind_pos: Vec<Vec<DVec3>> = bind.iter().map(|p| fish_skin(p).0).collect();
        let lengths: Vec<f64> =
            bind.iter().map(|p| (p[0] - (p[TAIL_TOP] + p[TAIL_BOTTOM]) / 2.0).length()).collect();
        let w = weights();
        let (mut worst, mut sum, mut count) = (0.0f64, 0.0, 0usize);
        let steps = (20.0 / world.dt()) as usize;
        for k in 1..=steps {
            world.step();
            if k % 60 != 0 {
                continue;
            }
            for (i, now) in pose(&world).iter().enumerate() {
                let (page, _) = fish_skin(now);
                let sk =
                    skin_vertices(&bind_pos[i], &w, (&bind[i], &bind_rot[i]), (now, &ring_rotations(now)));
                for (a, b) in page.iter().zip(&sk) {
                    let e = (*a - *b).length() / lengths[i];
                    worst = worst.max(e);
                    sum += e;
                    count += 1;
                }
            }
        }
        let mean = sum / count as f64;
        eprintln!("swimming: skin difference mean {mean:.5} BL, largest {worst:.5} BL");
        // Measured: mean 0.0025 BL, largest 0.024 BL (a fin tip in a sharp turn).
        assert!(mean < 0.005, "mean skin difference {mean} BL");
        assert!(worst < 0.05, "largest skin difference {worst} BL");
    }
}
