//! Dynamic plants (paper §1; DESIGN §8): anchored spring-mass chains, integrated with the
//! same prefactored local/global scheme as the fishes, pushed by the current and by fishes
//! swimming through them, and held upright by their buoyancy. A plant is a clump of blades
//! (fronds), each its own chain from its own anchor: a frond hung off a stem by springs is
//! free to spin about the stem, and that zero-stiffness mode drifts.

use glam::DVec3;
use serde::{Deserialize, Serialize};

use crate::body::integrate::{local_global_iteration, prefactor};
use crate::body::model::Spring;

/// Nodes of one blade (node 0 is the anchor).
pub const STEM_NODES: usize = 8;
/// Nodes of one chain.
pub const PLANT_NODES: usize = STEM_NODES;

/// What a scene says about a plant.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct PlantConfig {
    /// Anchor on the seabed, metres.
    pub anchor: DVec3,
    /// Height of the tallest blade, metres.
    pub height: f64,
    /// Number of blades in the clump.
    pub blades: usize,
    /// Radius of the circle the blades' anchors stand on, metres.
    pub spread: f64,
    /// Spring constant of the stem's segments per metre of height, N/m.
    pub stiffness: f64,
    /// Buoyancy, as an upward acceleration of each stem node, m/s².
    pub buoyancy: f64,
    /// Linear drag coefficient of each node against the water, N·s/m per kg.
    pub drag: f64,
}

impl PlantConfig {
    /// A plant anchored at `anchor` (metres, on the seabed), `height` metres tall, with the
    /// default blades, stiffness, buoyancy and drag.
    pub fn at(anchor: DVec3, height: f64) -> Self {
        PlantConfig { anchor, height, ..PlantConfig::default() }
    }
}

impl Default for PlantConfig {
    fn default() -> Self {
        Self {
            anchor: DVec3::ZERO,
            height: 1.0,
            blades: 3,
            spread: 0.06,
            stiffness: 60.0,
            buoyancy: 1.5,
            drag: 3.0,
        }
    }
}

/// The immutable model of one plant: rest shape, masses, springs, prefactored matrix.
#[derive(Debug, Clone)]
pub struct PlantModel {
    /// The blade's own settings (its anchor and height).
    pub config: PlantConfig,
    /// Rest positions relative to the anchor, metres: a straight vertical chain.
    pub rest: [DVec3; PLANT_NODES],
    /// Node masses, kg (the anchor's is huge, so it stays put).
    pub mass: [f64; PLANT_NODES],
    /// The segments of the chain and its bending springs over two segments.
    pub springs: Vec<Spring>,
    rest_lengths: Vec<f64>,
    inv: Vec<f64>,
    dt: f64,
    theta: f64,
}

/// Moving state of one plant. Written by the environment stage.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlantState {
    /// Node positions, metres (node 0 the anchor).
    pub x: [DVec3; PLANT_NODES],
    /// Node velocities, metres per second.
    pub v: [DVec3; PLANT_NODES],
}

const ANCHOR_MASS: f64 = 1e9;
const ITERATIONS: usize = 4;

impl PlantModel {
    /// The model of one blade of `config` (its `anchor` and `height` are the blade's own).
    pub fn new(config: PlantConfig, dt: f64) -> Self {
        let seg = config.height / (STEM_NODES - 1) as f64;
        let mut rest = [DVec3::ZERO; PLANT_NODES];
        for (i, r) in rest.iter_mut().enumerate() {
            *r = DVec3::new(0.0, 0.0, seg * i as f64);
        }
        // Node masses: about 20 g per metre of blade.
        let mut mass = [0.02 * config.height / STEM_NODES as f64; PLANT_NODES];
        mass[0] = ANCHOR_MASS;
        let k_stem = config.stiffness * config.height;
        let mut springs = Vec::new();
        let mut add = |a: usize, b: usize, c: f64| {
            let l = rest[a].distance(rest[b]);
            springs.push(Spring { a, b, c, rest: l, min: l, muscle: usize::MAX })
        };
        for i in 0..STEM_NODES - 1 {
            add(i, i + 1, k_stem);
        }
        // Bending: springs over two segments.
        for i in 0..STEM_NODES - 2 {
            add(i, i + 2, 0.3 * k_stem);
        }
        let theta = 0.6;
        let inv = prefactor(&mass, &springs, theta * dt);
        let rest_lengths = springs.iter().map(|s| s.rest).collect();
        Self { config, rest, mass, springs, rest_lengths, inv, dt, theta }
    }

    /// The blades of a clump: each blade's config (own anchor on the spread circle, heights
    /// from 70% to 100% of the tallest).
    pub fn blades(config: PlantConfig) -> Vec<PlantConfig> {
        let n = config.blades.max(1);
        (0..n)
            .map(|k| {
                let a = k as f64 * std::f64::consts::TAU / n as f64;
                let r = if n == 1 { 0.0 } else { config.spread };
                PlantConfig {
                    anchor: config.anchor + DVec3::new(a.cos(), a.sin(), 0.0) * r,
                    height: config.height * (1.0 - 0.3 * k as f64 / n as f64),
                    blades: 1,
                    ..config
                }
            })
            .collect()
    }

    /// The plant standing upright at its anchor.
    pub fn upright(&self) -> PlantState {
        let mut x = self.rest;
        for p in x.iter_mut() {
            *p += self.config.anchor;
        }
        PlantState { x, v: [DVec3::ZERO; PLANT_NODES] }
    }

    /// One step under the water velocity `water(p)` and extra forces `push` (from fishes).
    pub fn step(&self, st: &mut PlantState, water: impl Fn(DVec3) -> DVec3, push: &[DVec3; PLANT_NODES]) {
        let h = self.dt;
        let tau = self.theta * h;
        let tau2 = tau * tau;
        let mut y = [DVec3::ZERO; PLANT_NODES];
        let c = &self.config;
        for i in 1..PLANT_NODES {
            // Drag towards the water's velocity with the exact decay over the step, so a light
            // frond never overshoots the flow.
            let u = water(st.x[i]);
            let lh = c.drag * h;
            let k = if lh > 1e-9 { -(-lh).exp_m1() / lh } else { 1.0 };
            let lift = c.buoyancy * self.mass[i];
            let f = (u - st.v[i]) * (c.drag * k * self.mass[i]) + DVec3::Z * lift + push[i];
            y[i] = st.x[i] + st.v[i] * tau + f * (tau2 / self.mass[i]);
        }
        y[0] = c.anchor;
        let mut xk = y;
        let mut rhs = [DVec3::ZERO; PLANT_NODES];
        for _ in 0..ITERATIONS {
            local_global_iteration(
                &self.mass,
                &self.springs,
                &self.rest_lengths,
                &self.inv,
                &y,
                &mut xk,
                &mut rhs,
                tau2,
            );
        }
        for i in 0..PLANT_NODES {
            let a = (xk[i] - st.x[i] - st.v[i] * tau) / tau2;
            st.x[i] += (xk[i] - st.x[i]) / self.theta;
            st.v[i] += a * h;
        }
        st.x[0] = c.anchor;
        st.v[0] = DVec3::ZERO;
    }

    /// Horizontal distance of the stem's top from above its anchor, metres.
    pub fn tip_offset(&self, st: &PlantState) -> f64 {
        let d = st.x[STEM_NODES - 1] - self.config.anchor;
        (d.x * d.x + d.y * d.y).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plant_bends_downstream_and_springs_back_upright() {
        let m = PlantModel::new(PlantConfig::default(), 1.0 / 60.0);
        let mut st = m.upright();
        let none = [DVec3::ZERO; PLANT_NODES];
        let current = DVec3::new(0.3, 0.0, 0.0);
        for _ in 0..1200 {
            m.step(&mut st, |_| current, &none);
        }
        let tip = st.x[STEM_NODES - 1] - m.config.anchor;
        assert!(tip.x > 0.2 * m.config.height, "tip moved {:.3} m downstream", tip.x);
        assert!(tip.y.abs() < 0.02 * m.config.height, "tip moved {:.3} m across", tip.y);
        for _ in 0..1800 {
            m.step(&mut st, |_| DVec3::ZERO, &none);
        }
        let off = m.tip_offset(&st);
        assert!(off < 0.05 * m.config.height, "tip still {off:.3} m off upright");
        assert!(st.x.iter().all(|p| p.is_finite()));
    }
}
