//! Fields of the water (paper §1; DESIGN §8): the current, the temperature and the light.
//!
//! The current is a uniform flow plus vortices whose azimuthal velocity depends only on the
//! distance from their axis, so it is divergence-free; each vortex's strength varies slowly
//! in time. The temperature is warmer near the surface, with warm vents. The light is
//! brightest at the surface, attenuated with depth, and shaded under rocks (shading is
//! evaluated by the world, which knows the rocks).

use glam::DVec3;
use serde::{Deserialize, Serialize};

/// One vortex of the current: flow circling `axis` through `center`, strongest near
/// `core_radius`. In a scene file, a `[[world.current.vortex]]` table.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Vortex {
    /// A point on the axis, metres (`[x, y, z]` in a file; required).
    #[serde(with = "vec3")]
    pub center: DVec3,
    /// Axis direction, any length but zero (normalized on use); the flow turns
    /// counter-clockwise about it. Default `[0, 0, 1]`.
    #[serde(with = "vec3", default = "up")]
    pub axis: DVec3,
    /// Peak azimuthal speed, metres per second (reached near the core radius); negative turns
    /// the other way. Default 0.1.
    #[serde(default = "default_vortex_strength")]
    pub strength: f64,
    /// Core radius, metres. Default 1.
    #[serde(default = "one")]
    pub core_radius: f64,
    /// Period of the slow variation of the strength, seconds: the strength swings between 0.5
    /// and 1.5 times its value, as 1 + 0.5·sin(2πt/period); 0 (the default) = steady.
    #[serde(default)]
    pub period: f64,
}

fn up() -> DVec3 {
    DVec3::Z
}

fn default_vortex_strength() -> f64 {
    0.1
}

fn one() -> f64 {
    1.0
}

fn default_vent_extra() -> f64 {
    5.0
}

/// A vector written as an `[x, y, z]` array of numbers, as scene files and snapshots do.
mod vec3 {
    use glam::DVec3;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer>(v: &DVec3, s: S) -> Result<S::Ok, S::Error> {
        v.to_array().serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<DVec3, D::Error> {
        <[f64; 3]>::deserialize(d).map(DVec3::from_array)
    }
}

/// The water current: a uniform flow plus vortices. The scene file's `[world.current]` table.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CurrentField {
    /// Uniform flow, metres per second. Default `[0, 0, 0]`.
    #[serde(with = "vec3")]
    pub uniform: DVec3,
    /// Vortices added to the uniform flow (`[[world.current.vortex]]` tables).
    #[serde(rename = "vortex")]
    pub vortices: Vec<Vortex>,
}

impl CurrentField {
    /// A uniform current.
    pub fn uniform(v: DVec3) -> Self {
        Self { uniform: v, vortices: Vec::new() }
    }

    /// Water velocity at `p` and time `t`, metres per second.
    pub fn at(&self, p: DVec3, t: f64) -> DVec3 {
        let mut v = self.uniform;
        for vx in &self.vortices {
            if let Some(u) = vx.now(t).velocity(p) {
                v += u;
            }
        }
        v
    }

    /// The field at time `t`, each vortex's axis and strength then written into `vortices`
    /// (cleared first; kept by the caller so that a step allocates nothing): for the many
    /// points a step samples at one time ([`CurrentNow::at`], the same numbers as
    /// [`CurrentField::at`]).
    pub fn now<'a>(&self, t: f64, vortices: &'a mut Vec<VortexNow>) -> CurrentNow<'a> {
        vortices.clear();
        vortices.extend(self.vortices.iter().map(|vx| vx.now(t)));
        CurrentNow { uniform: self.uniform, vortices }
    }
}

/// The current at one instant ([`CurrentField::now`]).
#[derive(Debug, Clone, Copy)]
pub struct CurrentNow<'a> {
    uniform: DVec3,
    vortices: &'a [VortexNow],
}

impl CurrentNow<'_> {
    /// Water velocity at `p`, metres per second.
    pub fn at(&self, p: DVec3) -> DVec3 {
        let mut v = self.uniform;
        for vx in self.vortices {
            if let Some(u) = vx.velocity(p) {
                v += u;
            }
        }
        v
    }
}

/// A vortex at one instant: its unit axis and its strength then.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VortexNow {
    center: DVec3,
    axis: DVec3,
    core_radius: f64,
    strength: f64,
}

impl Vortex {
    /// This vortex at time `t`.
    pub fn now(&self, t: f64) -> VortexNow {
        let s =
            if self.period > 0.0 { 1.0 + 0.5 * (std::f64::consts::TAU * t / self.period).sin() } else { 1.0 };
        VortexNow {
            center: self.center,
            axis: self.axis.try_normalize().unwrap_or(DVec3::Z),
            core_radius: self.core_radius,
            strength: self.strength * s,
        }
    }
}

impl VortexNow {
    /// Its flow at `p`, metres per second (`None` on the axis itself, or for a vortex without
    /// a core).
    fn velocity(&self, p: DVec3) -> Option<DVec3> {
        let a = self.axis;
        let d = p - self.center;
        let radial = d - a * d.dot(a);
        let rho2 = radial.length_squared();
        if rho2 < 1e-18 || self.core_radius <= 0.0 {
            return None;
        }
        let rho = rho2.sqrt();
        let rc = self.core_radius;
        // Lamb–Oseen profile: solid-body rotation inside the core, 1/ρ outside; 1.566 scales
        // its peak (≈ 0.638 at ρ ≈ 1.12 rc) to about the stated strength.
        let x = rho2 / (rc * rc);
        // Beyond 38 core radii squared e^{−x} < 2⁻⁵⁴ and 1 − e^{−x} rounds to exactly 1: the
        // same number without libm's `exp` (most points a step samples are far from a vortex).
        let decay = if x > 38.0 { 1.0 } else { 1.0 - (-x).exp() };
        let profile = (rc / rho) * decay * 1.566;
        Some(a.cross(radial / rho) * (self.strength * profile))
    }
}

/// A warm (or cold) vent in the temperature field: `extra` degrees at its centre, fading as
/// exp(−r²/radius²). In a scene file, a `[[world.temperature.vent]]` table.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Vent {
    /// Centre, metres (`[x, y, z]` in a file; required).
    #[serde(with = "vec3")]
    pub position: DVec3,
    /// Radius of the plume (Gaussian e-folding distance), metres. Default 1.
    #[serde(default = "one")]
    pub radius: f64,
    /// Degrees added at the centre, °C; negative for a cold seep. Default 5.
    #[serde(default = "default_vent_extra")]
    pub extra: f64,
}

/// Water temperature, °C: linear from the bottom to the surface, plus vents. The scene file's
/// `[world.temperature]` table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TemperatureField {
    /// At the surface, °C. Default 24.
    pub surface: f64,
    /// At z = 0, °C. Default 16.
    pub bottom: f64,
    /// Warm (or cold) vents (`[[world.temperature.vent]]` tables).
    #[serde(rename = "vent")]
    pub vents: Vec<Vent>,
}

impl Default for TemperatureField {
    fn default() -> Self {
        Self { surface: 24.0, bottom: 16.0, vents: Vec::new() }
    }
}

impl TemperatureField {
    /// Temperature at `p` in water of depth `depth` (surface at z = depth).
    pub fn at(&self, p: DVec3, depth: f64) -> f64 {
        let f = (p.z / depth.max(1e-9)).clamp(0.0, 1.0);
        let mut t = self.bottom + (self.surface - self.bottom) * f;
        for v in &self.vents {
            let r2 = (p - v.position).length_squared();
            t += v.extra * (-r2 / (v.radius * v.radius).max(1e-12)).exp();
        }
        t
    }
}

/// Light from above: `surface · exp(−attenuation · depth)`, with shade cast by rocks. The
/// scene file's `[world.light]` table.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LightField {
    /// Brightness just below the surface, relative (1 = daylight). Default 1.
    pub surface: f64,
    /// Attenuation per metre of depth, 1/m. Default 0.08.
    pub attenuation: f64,
    /// Fraction of the light that remains in a rock's shade. Default 0.3.
    pub shade: f64,
}

impl Default for LightField {
    fn default() -> Self {
        Self { surface: 1.0, attenuation: 0.08, shade: 0.3 }
    }
}

impl LightField {
    /// Light at `p` in water of depth `depth`, before shading.
    pub fn open_water(&self, p: DVec3, depth: f64) -> f64 {
        self.surface * (-(depth - p.z).max(0.0) * self.attenuation).exp()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vortex_current_is_divergence_free_and_turns_about_its_axis() {
        let f = CurrentField {
            uniform: DVec3::new(0.1, 0.0, 0.0),
            vortices: vec![Vortex {
                center: DVec3::new(5.0, 5.0, 0.0),
                axis: DVec3::Z,
                strength: 0.3,
                core_radius: 1.5,
                period: 0.0,
            }],
        };
        let h = 1e-4;
        for p in [DVec3::new(5.5, 5.2, 1.0), DVec3::new(7.0, 3.0, 2.0), DVec3::new(4.0, 6.1, 0.5)] {
            let div = (f.at(p + DVec3::X * h, 0.0).x - f.at(p - DVec3::X * h, 0.0).x
                + f.at(p + DVec3::Y * h, 0.0).y
                - f.at(p - DVec3::Y * h, 0.0).y
                + f.at(p + DVec3::Z * h, 0.0).z
                - f.at(p - DVec3::Z * h, 0.0).z)
                / (2.0 * h);
            assert!(div.abs() < 1e-6, "divergence {div} at {p}");
        }
        // East of the centre the flow goes north (counter-clockwise about +z).
        let v = f.at(DVec3::new(6.5, 5.0, 0.0), 0.0) - f.uniform;
        assert!(v.y > 0.2 && v.x.abs() < 1e-12, "{v}");
        assert!((v.length() - 0.3).abs() < 0.05, "peak speed {}", v.length());
    }

    #[test]
    fn temperature_and_light_fall_with_depth() {
        let t = TemperatureField::default();
        assert!(t.at(DVec3::new(0.0, 0.0, 9.0), 10.0) > t.at(DVec3::new(0.0, 0.0, 1.0), 10.0));
        let l = LightField::default();
        assert!(
            l.open_water(DVec3::new(0.0, 0.0, 9.0), 10.0) > l.open_water(DVec3::new(0.0, 0.0, 1.0), 10.0)
        );
        assert_eq!(l.open_water(DVec3::new(0.0, 0.0, 10.0), 10.0), 1.0);
    }
}
