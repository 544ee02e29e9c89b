//! Static obstacles (paper §1, benchmark of §7; DESIGN §8): rocks as spheres, capsules and
//! boxes, with signed distances for contacts and segment tests for occlusion and shade.
//!
//! [`Rock`] is also what a scene file's `[[rock]]` table reads into (`docs/scenes.md`): its
//! serde form is the file's, `shape = "sphere" | "capsule" | "box"` beside the fields that
//! shape has, so the scene parser deserializes straight into it and `shoal run --snapshot`
//! stores rocks the same way.

use std::fmt;

use glam::DVec3;
use serde::de::{self, MapAccess, Visitor};
use serde::ser::SerializeStruct;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// A rock: a static obstacle of one of three shapes. Positions and lengths are metres, in
/// world coordinates (seabed at z = 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Rock {
    /// A ball.
    Sphere {
        /// Centre, metres.
        center: DVec3,
        /// Radius, metres.
        radius: f64,
    },
    /// A cylinder with hemispherical ends from `a` to `b`.
    Capsule {
        /// One end of the axis, metres.
        a: DVec3,
        /// The other end of the axis, metres.
        b: DVec3,
        /// Radius of the cylinder and its ends, metres.
        radius: f64,
    },
    /// A box of half extents `half_extents`, turned by `yaw_deg` about the vertical.
    Box {
        /// Centre, metres.
        center: DVec3,
        /// Half the box's size along its own x, y and z, metres.
        half_extents: DVec3,
        /// Rotation about +z (counter-clockwise seen from above), **degrees**, as the scene
        /// file gives it; [`Rock::yaw`] is the same angle in radians. Kept in degrees so that a
        /// scene written back to TOML reads back to the very same rock.
        yaw_deg: f64,
    },
}

impl Rock {
    /// Every key of a `[[rock]]` table, in the order a scene is written.
    pub const FILE_KEYS: &'static [&'static str] =
        &["shape", "center", "radius", "a", "b", "half_extents", "yaw_deg"];

    /// For a `shape` name, the keys a `[[rock]]` table of that shape must have and the keys
    /// it may have (besides `shape`); `None` for an unknown shape. The scene reader checks
    /// these on the file's tables, where it can point at the offending key.
    pub fn keys_of_shape(shape: &str) -> Option<(&'static [&'static str], &'static [&'static str])> {
        match shape {
            "sphere" => Some((&["center", "radius"], &["center", "radius"])),
            "capsule" => Some((&["a", "b", "radius"], &["a", "b", "radius"])),
            "box" => Some((&["center", "half_extents"], &["center", "half_extents", "yaw_deg"])),
            _ => None,
        }
    }

    /// The shape's name, as a scene file's `shape` spells it.
    pub fn shape_name(&self) -> &'static str {
        match self {
            Rock::Sphere { .. } => "sphere",
            Rock::Capsule { .. } => "capsule",
            Rock::Box { .. } => "box",
        }
    }

    /// A sphere rock of `radius` metres centred at `center` (metres).
    pub fn sphere(center: [f64; 3], radius: f64) -> Rock {
        Rock::Sphere { center: DVec3::from_array(center), radius }
    }

    /// A box's rotation about +z, radians (`yaw_deg.to_radians()`); 0 for the other shapes.
    pub fn yaw(&self) -> f64 {
        match self {
            Rock::Box { yaw_deg, .. } => yaw_deg.to_radians(),
            _ => 0.0,
        }
    }

    /// Signed distance from `p` to the surface (negative inside), metres, and the outward
    /// unit normal of the nearest surface point.
    pub fn distance(&self, p: DVec3) -> (f64, DVec3) {
        match *self {
            Rock::Sphere { center, radius } => {
                let d = p - center;
                let l = d.length();
                (l - radius, if l > 0.0 { d / l } else { DVec3::Z })
            }
            Rock::Capsule { a, b, radius } => {
                let q = closest_on_segment(a, b, p);
                let d = p - q;
                let l = d.length();
                (l - radius, if l > 0.0 { d / l } else { DVec3::Z })
            }
            Rock::Box { center, half_extents, yaw_deg } => {
                let yaw = yaw_deg.to_radians();
                let (c, s) = (yaw.cos(), yaw.sin());
                let d = p - center;
                let local = DVec3::new(c * d.x + s * d.y, -s * d.x + c * d.y, d.z);
                let q = local.abs() - half_extents;
                let outside = q.max(DVec3::ZERO);
                let (dist, n_local) = if outside.length_squared() > 0.0 {
                    let l = outside.length();
                    (l, (outside / l) * local.signum())
                } else {
                    // Inside: nearest face.
                    let (axis, m) = if q.x >= q.y && q.x >= q.z {
                        (DVec3::X, q.x)
                    } else if q.y >= q.z {
                        (DVec3::Y, q.y)
                    } else {
                        (DVec3::Z, q.z)
                    };
                    (m, axis * local.signum())
                };
                let n = DVec3::new(c * n_local.x - s * n_local.y, s * n_local.x + c * n_local.y, n_local.z);
                (dist, n)
            }
        }
    }

    /// A sphere containing the rock: centre and radius, metres.
    pub fn bounding_sphere(&self) -> (DVec3, f64) {
        match *self {
            Rock::Sphere { center, radius } => (center, radius),
            Rock::Capsule { a, b, radius } => ((a + b) * 0.5, a.distance(b) * 0.5 + radius),
            Rock::Box { center, half_extents, .. } => (center, half_extents.length()),
        }
    }

    /// The rock's outline seen from `p` in the horizontal plane, as a circle: its centre at
    /// `p`'s height and its radius, metres (radius 0 where `p` is above or below the rock).
    /// A sphere's or capsule's is its section at that height (a capsule's axis point nearest
    /// `p`); a box's is the circle round its footprint (it overstates a long box's width).
    pub fn outline(&self, p: DVec3) -> (DVec3, f64) {
        let at = |c: DVec3| DVec3::new(c.x, c.y, p.z);
        match *self {
            Rock::Sphere { center, radius } => {
                let dz = p.z - center.z;
                (at(center), (radius * radius - dz * dz).max(0.0).sqrt())
            }
            Rock::Capsule { a, b, radius } => {
                let q = closest_on_segment(a, b, p);
                let dz = p.z - q.z;
                (at(q), (radius * radius - dz * dz).max(0.0).sqrt())
            }
            Rock::Box { center, half_extents, .. } => {
                let over = (p.z - center.z).abs() > half_extents.z;
                (at(center), if over { 0.0 } else { half_extents.x.hypot(half_extents.y) })
            }
        }
    }

    /// True if the segment from `p` to `q` passes through the rock.
    pub fn blocks(&self, p: DVec3, q: DVec3) -> bool {
        let (c, r) = self.bounding_sphere();
        if closest_on_segment(p, q, c).distance_squared(c) > r * r {
            return false;
        }
        match *self {
            Rock::Sphere { center, radius } => closest_on_segment(p, q, center).distance(center) < radius,
            Rock::Capsule { a, b, radius } => segment_distance(p, q, a, b) < radius,
            Rock::Box { center, half_extents, yaw_deg } => {
                let yaw = yaw_deg.to_radians();
                let (c, s) = (yaw.cos(), yaw.sin());
                let to_local = |x: DVec3| {
                    let d = x - center;
                    DVec3::new(c * d.x + s * d.y, -s * d.x + c * d.y, d.z)
                };
                segment_hits_aabb(to_local(p), to_local(q), half_extents)
            }
        }
    }
}

impl Serialize for Rock {
    /// The `[[rock]]` table of a scene file: `shape`, then the shape's keys in the order of
    /// [`Rock::FILE_KEYS`]; a box's `yaw_deg` is left out when it is (positive) zero, the
    /// default it reads back as.
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match *self {
            Rock::Sphere { center, radius } => {
                let mut t = s.serialize_struct("Rock", 3)?;
                t.serialize_field("shape", "sphere")?;
                t.serialize_field("center", &center.to_array())?;
                t.serialize_field("radius", &radius)?;
                t.end()
            }
            Rock::Capsule { a, b, radius } => {
                let mut t = s.serialize_struct("Rock", 4)?;
                t.serialize_field("shape", "capsule")?;
                t.serialize_field("radius", &radius)?;
                t.serialize_field("a", &a.to_array())?;
                t.serialize_field("b", &b.to_array())?;
                t.end()
            }
            Rock::Box { center, half_extents, yaw_deg } => {
                let turned = yaw_deg.to_bits() != 0;
                let mut t = s.serialize_struct("Rock", 3 + usize::from(turned))?;
                t.serialize_field("shape", "box")?;
                t.serialize_field("center", &center.to_array())?;
                t.serialize_field("half_extents", &half_extents.to_array())?;
                if turned {
                    t.serialize_field("yaw_deg", &yaw_deg)?;
                } else {
                    t.skip_field("yaw_deg")?;
                }
                t.end()
            }
        }
    }
}

impl<'de> Deserialize<'de> for Rock {
    /// Reads a `[[rock]]` table (see [`Rock::keys_of_shape`]): `center`, `a`, `b` and
    /// `half_extents` are `[x, y, z]` arrays, metres; `radius` metres; `yaw_deg` degrees,
    /// default 0. A key of another shape, or one the shape needs and lacks, is an error.
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_struct("Rock", Rock::FILE_KEYS, RockVisitor)
    }
}

/// The value of a rock table's `shape` key.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
enum Shape {
    Sphere,
    Capsule,
    Box,
}

/// A key of a rock table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum RockKey {
    Shape,
    Center,
    Radius,
    A,
    B,
    HalfExtents,
    YawDeg,
}

impl<'de> Deserialize<'de> for RockKey {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct KeyVisitor;
        impl Visitor<'_> for KeyVisitor {
            type Value = RockKey;

            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a rock key")
            }

            fn visit_str<E: de::Error>(self, v: &str) -> Result<RockKey, E> {
                Ok(match v {
                    "shape" => RockKey::Shape,
                    "center" => RockKey::Center,
                    "radius" => RockKey::Radius,
                    "a" => RockKey::A,
                    "b" => RockKey::B,
                    "half_extents" => RockKey::HalfExtents,
                    "yaw_deg" => RockKey::YawDeg,
                    _ => return Err(E::unknown_field(v, Rock::FILE_KEYS)),
                })
            }
        }
        d.deserialize_identifier(KeyVisitor)
    }
}

struct RockVisitor;

/// Stores a key's value, refusing a second one.
fn once<T, E: de::Error>(slot: &mut Option<T>, key: &'static str, value: T) -> Result<(), E> {
    if slot.is_some() {
        return Err(E::duplicate_field(key));
    }
    *slot = Some(value);
    Ok(())
}

impl<'de> Visitor<'de> for RockVisitor {
    type Value = Rock;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // The scene reader words "struct …" as "a table".
        f.write_str("struct Rock")
    }

    fn visit_map<M: MapAccess<'de>>(self, mut map: M) -> Result<Rock, M::Error> {
        // Each value is read as soon as its key is, so an error names the key it is under.
        let mut shape = None;
        let (mut center, mut a, mut b, mut half_extents) = (None, None, None, None);
        let (mut radius, mut yaw_deg) = (None, None);
        while let Some(key) = map.next_key::<RockKey>()? {
            match key {
                RockKey::Shape => once(&mut shape, "shape", map.next_value::<Shape>()?)?,
                RockKey::Center => once(&mut center, "center", map.next_value::<[f64; 3]>()?)?,
                RockKey::Radius => once(&mut radius, "radius", map.next_value::<f64>()?)?,
                RockKey::A => once(&mut a, "a", map.next_value::<[f64; 3]>()?)?,
                RockKey::B => once(&mut b, "b", map.next_value::<[f64; 3]>()?)?,
                RockKey::HalfExtents => {
                    once(&mut half_extents, "half_extents", map.next_value::<[f64; 3]>()?)?
                }
                RockKey::YawDeg => once(&mut yaw_deg, "yaw_deg", map.next_value::<f64>()?)?,
            }
        }
        let shape = shape.ok_or_else(|| de::Error::missing_field("shape"))?;
        let name = match shape {
            Shape::Sphere => "sphere",
            Shape::Capsule => "capsule",
            Shape::Box => "box",
        };
        // The scene reader reports these on the file's table before it gets here; other
        // readers (a snapshot) get them from here.
        let (_, allowed) = Rock::keys_of_shape(name).unwrap_or((&[], &[]));
        let present = [
            ("center", center.is_some()),
            ("radius", radius.is_some()),
            ("a", a.is_some()),
            ("b", b.is_some()),
            ("half_extents", half_extents.is_some()),
            ("yaw_deg", yaw_deg.is_some()),
        ];
        if let Some((k, _)) = present.iter().find(|(k, p)| *p && !allowed.contains(k)) {
            return Err(de::Error::unknown_field(k, allowed));
        }
        fn need<T, E: de::Error>(v: Option<T>, key: &'static str) -> Result<T, E> {
            v.ok_or_else(|| E::missing_field(key))
        }
        let v = DVec3::from_array;
        Ok(match shape {
            Shape::Sphere => {
                Rock::Sphere { center: v(need(center, "center")?), radius: need(radius, "radius")? }
            }
            Shape::Capsule => {
                Rock::Capsule { a: v(need(a, "a")?), b: v(need(b, "b")?), radius: need(radius, "radius")? }
            }
            Shape::Box => Rock::Box {
                center: v(need(center, "center")?),
                half_extents: v(need(half_extents, "half_extents")?),
                yaw_deg: yaw_deg.unwrap_or(0.0),
            },
        })
    }
}

/// The point of segment `a`–`b` nearest to `p`.
pub fn closest_on_segment(a: DVec3, b: DVec3, p: DVec3) -> DVec3 {
    let ab = b - a;
    let l2 = ab.length_squared();
    if l2 <= 0.0 {
        return a;
    }
    a + ab * ((p - a).dot(ab) / l2).clamp(0.0, 1.0)
}

/// Distance between segments `p`–`q` and `a`–`b` (Ericson, Real-Time Collision Detection §5.1.9).
pub fn segment_distance(p: DVec3, q: DVec3, a: DVec3, b: DVec3) -> f64 {
    let d1 = q - p;
    let d2 = b - a;
    let r = p - a;
    let (aa, e, f) = (d1.dot(d1), d2.dot(d2), d2.dot(r));
    let (s, t);
    if aa <= 1e-18 && e <= 1e-18 {
        return p.distance(a);
    }
    if aa <= 1e-18 {
        s = 0.0;
        t = (f / e).clamp(0.0, 1.0);
    } else {
        let c = d1.dot(r);
        if e <= 1e-18 {
            t = 0.0;
            s = (-c / aa).clamp(0.0, 1.0);
        } else {
            let bb = d1.dot(d2);
            let denom = aa * e - bb * bb;
            let mut s0 = if denom > 1e-18 { ((bb * f - c * e) / denom).clamp(0.0, 1.0) } else { 0.0 };
            let mut t0 = (bb * s0 + f) / e;
            if t0 < 0.0 {
                t0 = 0.0;
                s0 = (-c / aa).clamp(0.0, 1.0);
            } else if t0 > 1.0 {
                t0 = 1.0;
                s0 = ((bb - c) / aa).clamp(0.0, 1.0);
            }
            s = s0;
            t = t0;
        }
    }
    (p + d1 * s).distance(a + d2 * t)
}

/// Slab test of segment `p`–`q` against the box |x| ≤ half.
fn segment_hits_aabb(p: DVec3, q: DVec3, half: DVec3) -> bool {
    let d = q - p;
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for k in 0..3 {
        let (pk, dk, hk) = (p[k], d[k], half[k]);
        if dk.abs() < 1e-15 {
            if pk.abs() > hk {
                return false;
            }
        } else {
            let (mut a, mut b) = ((-hk - pk) / dk, (hk - pk) / dk);
            if a > b {
                std::mem::swap(&mut a, &mut b);
            }
            t0 = t0.max(a);
            t1 = t1.min(b);
            if t0 > t1 {
                return false;
            }
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The rocks whose bounding sphere's footprint comes within `radius` of (x, y), found by
    /// looking at every rock: what [`RockIndex::near`] must include.
    fn brute(rocks: &[Rock], x: f64, y: f64, radius: f64) -> Vec<u32> {
        (0..rocks.len() as u32)
            .filter(|&i| {
                let (c, r) = rocks[i as usize].bounding_sphere();
                (c.x - x).hypot(c.y - y) <= r + radius
            })
            .collect()
    }

    #[test]
    fn a_kept_rock_index_follows_the_rocks_it_is_updated_with() {
        let field = |shift: f64| -> Vec<Rock> {
            (0..40)
                .map(|i| {
                    let f = i as f64;
                    Rock::Sphere {
                        center: DVec3::new((7.3 * f + shift) % 30.0, (3.1 * f) % 20.0, 0.0),
                        radius: 0.4 + 0.05 * f,
                    }
                })
                .collect()
        };
        let mut kept = RockIndex::default();
        for (k, shift) in [0.0, 0.0, 4.5, 4.5, 11.0].into_iter().enumerate() {
            let rocks = field(shift);
            let cell = if k == 4 { 3.0 } else { 2.0 };
            kept.update(&rocks, 30.0, 20.0, cell);
            let fresh = RockIndex::build(&rocks, 30.0, 20.0, cell);
            for (x, y, r) in [(1.0, 1.0, 0.5), (15.0, 10.0, 3.0), (29.0, 19.0, 1.0), (7.0, 12.0, 0.0)] {
                let (mut a, mut b) = (Vec::new(), Vec::new());
                kept.near(x, y, r, &mut a);
                fresh.near(x, y, r, &mut b);
                assert_eq!(a, b, "update {k} at ({x}, {y})");
                let want = brute(&rocks, x, y, r);
                assert!(
                    want.iter().all(|i| a.contains(i)),
                    "update {k} at ({x}, {y}): {a:?} lacks some of {want:?}"
                );
            }
        }
    }

    #[test]
    fn signed_distances_of_each_shape() {
        let s = Rock::Sphere { center: DVec3::ZERO, radius: 1.0 };
        assert!((s.distance(DVec3::new(2.0, 0.0, 0.0)).0 - 1.0).abs() < 1e-12);
        assert!(s.distance(DVec3::new(0.5, 0.0, 0.0)).0 < 0.0);
        let c = Rock::Capsule { a: DVec3::ZERO, b: DVec3::new(0.0, 0.0, 2.0), radius: 0.5 };
        let (d, n) = c.distance(DVec3::new(1.0, 0.0, 1.0));
        assert!((d - 0.5).abs() < 1e-12 && (n - DVec3::X).length() < 1e-12);
        let b = Rock::Box { center: DVec3::ZERO, half_extents: DVec3::new(2.0, 1.0, 1.0), yaw_deg: 90.0 };
        // Turned 90°: the long side now lies along y.
        assert!(b.distance(DVec3::new(0.0, 1.9, 0.0)).0 < 0.0);
        assert!(b.distance(DVec3::new(1.9, 0.0, 0.0)).0 > 0.0);
        let (d, n) = b.distance(DVec3::new(0.0, 0.0, 1.5));
        assert!((d - 0.5).abs() < 1e-12 && (n - DVec3::Z).length() < 1e-9);
    }

    #[test]
    fn rocks_are_written_and_read_as_scene_files_have_them() {
        let rocks = [
            Rock::Sphere { center: DVec3::new(1.0, 2.0, 0.0), radius: 0.5 },
            Rock::Capsule { a: DVec3::ZERO, b: DVec3::new(0.0, 0.0, 2.0), radius: 0.3 },
            Rock::Box { center: DVec3::splat(1.0), half_extents: DVec3::new(0.5, 0.3, 0.2), yaw_deg: 20.0 },
            Rock::Box { center: DVec3::splat(1.0), half_extents: DVec3::splat(0.5), yaw_deg: 0.0 },
            Rock::Box { center: DVec3::splat(1.0), half_extents: DVec3::splat(0.5), yaw_deg: -0.0 },
        ];
        let text: Vec<String> = rocks.iter().map(|r| toml::to_string(r).unwrap()).collect();
        assert_eq!(text[0], "shape = \"sphere\"\ncenter = [1.0, 2.0, 0.0]\nradius = 0.5\n");
        assert_eq!(text[1], "shape = \"capsule\"\nradius = 0.3\na = [0.0, 0.0, 0.0]\nb = [0.0, 0.0, 2.0]\n");
        assert!(text[2].ends_with("half_extents = [0.5, 0.3, 0.2]\nyaw_deg = 20.0\n"), "{}", text[2]);
        // An unturned box leaves out its yaw, as the files that never give one.
        assert!(!text[3].contains("yaw_deg"), "{}", text[3]);
        for (r, t) in rocks.iter().zip(&text) {
            let back: Rock = toml::from_str(t).unwrap();
            assert_eq!(back.to_string_bits(), r.to_string_bits(), "{t}");
            let json: Rock = serde_json::from_str(&serde_json::to_string(r).unwrap()).unwrap();
            assert_eq!(json.to_string_bits(), r.to_string_bits());
        }
        // The yaw is the file's degrees; the geometry turns by its radians.
        assert_eq!(rocks[2].yaw(), 20.0f64.to_radians());
        let box_ = toml::from_str::<Rock>("shape = \"box\"\ncenter = [1, 1, 1]\nhalf_extents = [1, 1, 1]\n")
            .unwrap();
        assert_eq!(box_, Rock::Box { center: DVec3::ONE, half_extents: DVec3::ONE, yaw_deg: 0.0 });
        // Keys of another shape, missing keys and unknown keys are refused.
        for bad in [
            "shape = \"sphere\"\ncenter = [1, 1, 1]\nradius = 1\nyaw_deg = 3\n",
            "shape = \"capsule\"\na = [1, 1, 1]\nradius = 1\n",
            "shape = \"sphere\"\ncentre = [1, 1, 1]\nradius = 1\n",
            "center = [1, 1, 1]\nradius = 1\n",
            "shape = \"cube\"\n",
        ] {
            assert!(toml::from_str::<Rock>(bad).is_err(), "{bad}");
        }
        assert!(["sphere", "capsule", "box"].iter().all(|s| Rock::keys_of_shape(s).is_some()));
    }

    impl Rock {
        /// The rock with every number as its bits, so that -0.0 and 0.0 differ.
        fn to_string_bits(self) -> String {
            let b = |v: DVec3| v.to_array().map(f64::to_bits);
            match self {
                Rock::Sphere { center, radius } => format!("s {:?} {}", b(center), radius.to_bits()),
                Rock::Capsule { a, b: e, radius } => format!("c {:?} {:?} {}", b(a), b(e), radius.to_bits()),
                Rock::Box { center, half_extents, yaw_deg } => {
                    format!("b {:?} {:?} {}", b(center), b(half_extents), yaw_deg.to_bits())
                }
            }
        }
    }

    #[test]
    fn segments_are_blocked_only_through_the_rock() {
        for r in [
            Rock::Sphere { center: DVec3::ZERO, radius: 1.0 },
            Rock::Capsule { a: DVec3::new(0.0, 0.0, -1.0), b: DVec3::new(0.0, 0.0, 1.0), radius: 1.0 },
            Rock::Box { center: DVec3::ZERO, half_extents: DVec3::splat(1.0), yaw_deg: 0.3f64.to_degrees() },
        ] {
            assert!(r.blocks(DVec3::new(-3.0, 0.0, 0.0), DVec3::new(3.0, 0.0, 0.0)), "{r:?}");
            assert!(!r.blocks(DVec3::new(-3.0, 2.0, 0.0), DVec3::new(3.0, 2.0, 0.0)), "{r:?}");
            assert!(!r.blocks(DVec3::new(-3.0, 0.0, 0.0), DVec3::new(-2.0, 0.0, 0.0)), "{r:?}");
        }
    }
}

/// Rocks binned by the columns of a 2-D grid over the seabed, so that a fish looks only at
/// the rocks near it (for occlusion, shade and contacts) however many the world has.
#[derive(Debug, Clone, Default)]
pub struct RockIndex {
    cell: f64,
    nx: usize,
    ny: usize,
    /// `starts[c]..starts[c + 1]` index `items` for column cell c.
    starts: Vec<u32>,
    items: Vec<u32>,
    /// What the index was built from (tank width, length, asked cell; the rocks), so that
    /// [`update`](Self::update) rebuilds only when that changes.
    key: [f64; 3],
    rocks: Vec<Rock>,
}

impl RockIndex {
    /// Bins `rocks` over the floor of a tank of horizontal extent `size` (x, y).
    pub fn build(rocks: &[Rock], size_x: f64, size_y: f64, cell: f64) -> Self {
        let mut index = Self::default();
        index.update(rocks, size_x, size_y, cell);
        index
    }

    /// Makes this the index [`build`](Self::build) gives for these arguments, rebuilding (in
    /// place, keeping its allocations) only when they differ from the last ones: the rocks of
    /// a world are static, so a stage that updates its index every step rebuilds it once.
    pub fn update(&mut self, rocks: &[Rock], size_x: f64, size_y: f64, cell: f64) {
        let key = [size_x, size_y, cell];
        if !self.starts.is_empty() && self.key == key && self.rocks[..] == *rocks {
            return;
        }
        self.key = key;
        self.rocks.clear();
        self.rocks.extend_from_slice(rocks);
        let cell = cell.max(size_x.max(size_y) / 256.0).max(1e-6);
        let nx = ((size_x / cell).ceil() as usize).max(1);
        let ny = ((size_y / cell).ceil() as usize).max(1);
        (self.cell, self.nx, self.ny) = (cell, nx, ny);
        // A counting sort of (rock, column) pairs: count each column's rocks, sum, place.
        let columns = |r: &Rock| {
            let (c, rad) = r.bounding_sphere();
            let (x0, x1) = (Self::clamp_cell(c.x - rad, cell, nx), Self::clamp_cell(c.x + rad, cell, nx));
            let (y0, y1) = (Self::clamp_cell(c.y - rad, cell, ny), Self::clamp_cell(c.y + rad, cell, ny));
            (y0..=y1).flat_map(move |y| (x0..=x1).map(move |x| y * nx + x))
        };
        self.starts.clear();
        self.starts.resize(nx * ny + 1, 0);
        for r in rocks {
            for c in columns(r) {
                self.starts[c + 1] += 1;
            }
        }
        for c in 0..nx * ny {
            self.starts[c + 1] += self.starts[c];
        }
        let mut fill = self.starts[..nx * ny].to_vec();
        self.items.clear();
        self.items.resize(self.starts[nx * ny] as usize, 0);
        // Rocks in ascending order within each column, as `near` expects.
        for (i, r) in rocks.iter().enumerate() {
            for c in columns(r) {
                self.items[fill[c] as usize] = i as u32;
                fill[c] += 1;
            }
        }
    }

    fn clamp_cell(v: f64, cell: f64, n: usize) -> usize {
        ((v / cell).floor().max(0.0) as usize).min(n - 1)
    }

    /// Appends to `out`, sorted and without repeats, the rocks whose footprint may reach within
    /// `radius` of (x, y).
    pub fn near(&self, x: f64, y: f64, radius: f64, out: &mut Vec<u32>) {
        if self.starts.is_empty() {
            return;
        }
        let start = out.len();
        let (x0, x1) = (
            Self::clamp_cell(x - radius, self.cell, self.nx),
            Self::clamp_cell(x + radius, self.cell, self.nx),
        );
        let (y0, y1) = (
            Self::clamp_cell(y - radius, self.cell, self.ny),
            Self::clamp_cell(y + radius, self.cell, self.ny),
        );
        for cy in y0..=y1 {
            for cx in x0..=x1 {
                let c = cy * self.nx + cx;
                out.extend_from_slice(&self.items[self.starts[c] as usize..self.starts[c + 1] as usize]);
            }
        }
        out[start..].sort_unstable();
        let mut w = start;
        for r in start..out.len() {
            if r == start || out[r] != out[w - 1] {
                out[w] = out[r];
                w += 1;
            }
        }
        out.truncate(w);
    }
}
