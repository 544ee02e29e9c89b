//! Body parameters: the paper's constants and Shoal's calibrated departures from them.
//!
//! Every departure from the paper is documented, with the figure that justified it, in
//! `docs/physics.md`. Values are for a fish one body length long; [`BodyModel`] scales them
//! to a species' body length so that every species swims the same number of body lengths
//! per second and beats its tail at the same rate.
//!
//! [`BodyModel`]: super::BodyModel

use serde::{Deserialize, Serialize};

/// Which constants to build a body from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
#[non_exhaustive]
pub enum Preset {
    /// Shoal's calibrated body (the default).
    #[default]
    Shoal,
    /// The paper's exact constants: masses, springs, ϱ = 0.05 on node velocity, time unit of
    /// one second, the DESIGN geometry.
    Paper,
    /// Shoal's body with pectoral fins that are flat plates ([`FinLaw::Plate`]) and the
    /// controllers calibrated for them.
    Plate,
}

/// The law of the pectoral fins' forces (§2.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum FinLaw {
    /// The paper's lift `−A‖v‖cos(γ)` along the body's up axis, with Shoal's lateral yaw force
    /// and braking drag (`crate::hydro::add_fin_forces_lateral`).
    #[default]
    Lateral,
    /// Each fin a flat plate at an angle of attack to the flow, with a flat plate's lift and
    /// drag (`crate::hydro::add_fin_forces_plate`).
    Plate,
}

impl std::str::FromStr for Preset {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "shoal" | "default" => Ok(Preset::Shoal),
            "paper" => Ok(Preset::Paper),
            "plate" => Ok(Preset::Plate),
            _ => Err(format!("unknown preset `{s}` (expected `shoal`, `paper` or `plate`)")),
        }
    }
}

/// One ring of four nodes: its axial position and cross-section.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub struct RingGeom {
    /// Distance behind the snout, body lengths.
    pub axial: f64,
    /// Half height of the cross-section, body lengths.
    pub half_height: f64,
    /// Half width of the cross-section, body lengths.
    pub half_width: f64,
}

/// All constants of a fish body of one body length.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[non_exhaustive]
pub struct BodyParams {
    /// Node masses in the paper's units (footnote of §2.1), before the length³ scaling of
    /// [`BodyModel::new`](super::BodyModel::new).
    pub masses: [f64; 23],
    /// Spring constant of ring edges, passive lengthwise springs, snout and tail edges.
    pub c_structural: f64,
    /// Spring constant of cross (shear) springs.
    pub c_cross: f64,
    /// Spring constant of muscle springs.
    pub c_muscle: f64,
    /// Multiplies the springs within each ring (the cross-sections), so that the body bends
    /// without its cross-sections collapsing.
    pub ring_scale: f64,
    /// Multiplies the nine springs of the caudal fin (its attachment to R5).
    pub tail_scale: f64,
    /// Multiplies every spring constant: sets the time scale (DESIGN §3 dynamic similarity).
    pub stiffness_scale: f64,
    /// Damping on each spring's elongation rate, force per (body length per second).
    pub spring_damping: f64,
    /// The paper's ϱ: damping on absolute node velocity (eq. 1). Zero in the Shoal preset,
    /// where it would act as a hidden drag.
    pub node_damping: f64,
    /// Water coefficient multiplying the face force `min[0, −A(n·v)] n` (§2.2), force per
    /// (body length² · body length per second).
    pub water: f64,
    /// Multiplies the water coefficient on the caudal-fin faces.
    pub fin_water: f64,
    /// The five rings R1–R5.
    pub rings: [RingGeom; 5],
    /// Caudal-fin tips: distance behind the snout, body lengths.
    pub tail_axial: f64,
    /// Caudal-fin tips: height above (upper tip) and below (lower tip) the axis, body lengths.
    pub tail_half_height: f64,
    /// Minimum muscle length as a fraction of its rest length (contraction factor 1).
    pub muscle_min_fraction: f64,
    /// Maximal tension of a fully recruited white (fast) muscle, as a multiple of its red
    /// muscle spring's pull at full contraction and rest length (`c·(l − l_min)`); 0: no
    /// white muscle. Recruited by the C-start only (`docs/physics.md`, "The white muscle").
    #[serde(default)]
    pub white_muscle: f64,
    /// Area of one pectoral fin (the `A` of §2.4's fin force), per unit body length³.
    pub pectoral_area: f64,
    /// The law of the pectoral fins' forces.
    #[serde(default)]
    pub fin_law: FinLaw,
}

impl BodyParams {
    /// Parameters of the named preset.
    pub fn preset(p: Preset) -> Self {
        match p {
            Preset::Shoal => Self::shoal(),
            Preset::Paper => Self::paper(),
            Preset::Plate => Self { fin_law: FinLaw::Plate, ..Self::shoal() },
        }
    }

    /// The paper's masses (footnote of §2.1; "13 ≤ i ≤ 19" read as 13–20).
    pub fn paper_masses() -> [f64; 23] {
        let mut m = [0.0; 23];
        for (i, mi) in m.iter_mut().enumerate() {
            *mi = match i {
                0 | 13..=20 => 1.1,
                1..=4 | 9..=12 => 6.6,
                5..=8 => 11.0,
                _ => 0.165,
            };
        }
        m
    }

    /// The paper's exact constants with the DESIGN §3 geometry.
    pub fn paper() -> Self {
        Self {
            masses: Self::paper_masses(),
            c_structural: 30.0,
            c_cross: 38.0,
            c_muscle: 28.0,
            ring_scale: 1.0,
            tail_scale: 1.0,
            stiffness_scale: 1.0,
            spring_damping: 0.0,
            node_damping: 0.05,
            // The paper gives no water coefficient; this is the best of a scan (docs/physics.md).
            water: 300.0,
            fin_water: 1.0,
            rings: [
                RingGeom { axial: 0.15, half_height: 0.08, half_width: 0.05 },
                RingGeom { axial: 0.35, half_height: 0.11, half_width: 0.07 },
                RingGeom { axial: 0.60, half_height: 0.08, half_width: 0.05 },
                RingGeom { axial: 0.82, half_height: 0.035, half_width: 0.025 },
                RingGeom { axial: 0.88, half_height: 0.03, half_width: 0.02 },
            ],
            tail_axial: 1.0,
            tail_half_height: 0.12,
            muscle_min_fraction: 0.5,
            // The paper's fish has one muscle per spring (§2.1).
            white_muscle: 0.0,
            pectoral_area: 0.5,
            fin_law: FinLaw::Lateral,
        }
    }

    /// Shoal's calibrated body (see `docs/physics.md` for every departure from the paper).
    pub fn shoal() -> Self {
        let mut rings = Self::paper().rings;
        // A thicker caudal peduncle (R4, R5) keeps the tail from folding at full stroke and
        // braces the fin tips against snapping through R5's plane.
        rings[3] = RingGeom { axial: 0.82, half_height: 0.05, half_width: 0.035 };
        rings[4] = RingGeom { axial: 0.88, half_height: 0.05, half_width: 0.035 };
        Self {
            stiffness_scale: 100.0,
            spring_damping: 0.0,
            node_damping: 0.0,
            water: 800.0,
            fin_water: 25.0,
            tail_scale: 2.0,
            rings,
            tail_half_height: 0.16,
            // A = w·a for two fins of a ≈ 0.015 BL² each under the body's own water law.
            pectoral_area: 24.0,
            white_muscle: WHITE_MUSCLE,
            ..Self::paper()
        }
    }
}

/// The Shoal preset's white muscle (`BodyParams::white_muscle`): the C-start's strength.
const WHITE_MUSCLE: f64 = 1.0;
