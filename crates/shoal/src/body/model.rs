//! The species body model (immutable, shared by every fish of a species) and the per-fish
//! body state (DESIGN §2: model vs state).

use glam::DVec3;

use super::params::BodyParams;
use super::topology::{self, Side, SpringClass, NODES};

/// Integrator settings: fixed per model, since the system matrix depends on them.
#[derive(Debug, Clone, Copy, serde::Serialize, serde::Deserialize)]
#[non_exhaustive]
pub struct IntegratorConfig {
    /// Time step, seconds.
    pub dt: f64,
    /// θ of the one-stage θ-method (½: implicit midpoint, 1: backward Euler). A little above ½
    /// keeps the scheme's damping of high frequencies without damping the body's bending.
    pub theta: f64,
    /// Local/global iterations per step with the prefactored matrix (Liu et al. 2013).
    pub iterations: usize,
    /// After each global solve, a Newton step on each light tail node's own equation.
    #[serde(default)]
    pub local_newton: bool,
    /// Never let a step gain kinetic + spring energy beyond the work done on the body.
    #[serde(default)]
    pub energy_bound: bool,
    /// Solve the implicit stage in single precision, positions relative to each body (the
    /// explicit parts, the state and the energy bound stay in double): about twice the
    /// iterations' speed, at a rounding (about 10⁻⁸ of a body length) far below what three
    /// iterations leave unconverged. `false` gives the double-precision stage of earlier
    /// releases, bit for bit.
    #[serde(default = "single_by_default")]
    pub single_precision: bool,
}

fn single_by_default() -> bool {
    true
}

impl IntegratorConfig {
    /// The default integrator of a preset: Shoal's calibrated step, or the paper's implicit
    /// Euler (θ = 1) at dt = 0.055.
    pub fn for_preset(p: super::Preset) -> Self {
        match p {
            super::Preset::Shoal | super::Preset::Plate => Self::default(),
            super::Preset::Paper => Self { dt: 0.055, theta: 1.0, iterations: 3, ..Self::default() },
        }
    }
}

impl Default for IntegratorConfig {
    fn default() -> Self {
        Self {
            dt: 1.0 / 60.0,
            theta: 0.6,
            iterations: 3,
            local_newton: true,
            energy_bound: true,
            single_precision: true,
        }
    }
}

/// One spring of the model.
#[derive(Debug, Clone, Copy)]
pub struct Spring {
    /// First node, index into the 23 nodes.
    pub a: usize,
    /// Second node, index into the 23 nodes.
    pub b: usize,
    /// Spring constant (force per unit length).
    pub c: f64,
    /// Rest length (relaxed muscle), world units.
    pub rest: f64,
    /// Length at full contraction (muscles only; equals `rest` otherwise).
    pub min: f64,
    /// Index into the muscle contraction array, or `usize::MAX`.
    pub muscle: usize,
}

/// One muscle: which spring, which gap, which side.
#[derive(Debug, Clone, Copy)]
pub struct Muscle {
    /// Index into [`BodyModel::springs`].
    pub spring: usize,
    /// 1, 2 or 3 (gap g joins ring g to ring g + 1).
    pub gap: usize,
    /// Which side of the body it pulls.
    pub side: Side,
}

/// One hydrodynamic face.
#[derive(Debug, Clone, Copy)]
pub struct Face {
    /// Nodes, ordered so that the right-hand normal points out of the body.
    pub nodes: [usize; 3],
    /// Water coefficient times area weight for this face.
    pub coef: f64,
    /// Sum of the inverse masses of its three nodes.
    pub inv_mass_sum: f64,
    /// Which caudal-fin tip (index into [`TIPS`]) this face touches, when the integrator
    /// treats that tip's drag implicitly.
    pub tip: Option<usize>,
}

/// The two caudal-fin tips, the bodies' lightest nodes, whose equations get a local Newton
/// step in the integrator.
pub const TIPS: [usize; 2] = [topology::TAIL_TOP, topology::TAIL_BOTTOM];

/// Everything about a species' body that never changes during a run.
#[derive(Debug, Clone)]
pub struct BodyModel {
    /// The constants it was built from, for a fish of one body length.
    pub params: BodyParams,
    /// Body length, world units (metres in scene files).
    pub length: f64,
    /// The integrator settings the system matrix was factored for.
    pub integrator: IntegratorConfig,
    /// Rest positions in the body frame (x forward, y left, z up; centre of mass at origin).
    pub rest: [DVec3; NODES],
    /// Node masses, mass units: the paper's masses times length³.
    pub mass: [f64; NODES],
    /// `1 / mass` per node.
    pub inv_mass: [f64; NODES],
    /// Sum of the node masses, mass units.
    pub total_mass: f64,
    /// All 91 springs, in [`topology::springs`] order.
    pub springs: Vec<Spring>,
    /// The 12 muscles, in spring order: gap 1's four, then gap 2's, then gap 3's.
    pub muscles: Vec<Muscle>,
    /// The hydrodynamic faces of the surface (§2.2), oriented outward.
    pub faces: Vec<Face>,
    /// Spring damping coefficient on elongation rate, world units.
    pub spring_damping: f64,
    /// The paper's ϱ on node velocity, world units.
    pub node_damping: f64,
    /// Pectoral fin area `A` (§2.4), world units.
    pub pectoral_area: f64,
    /// The law of the pectoral fins' forces.
    pub fin_law: super::params::FinLaw,
    /// Inverse of the constant system matrix `M + τ²·L_c` (τ = θ·dt), row-major 23 × 23,
    /// computed once from its Cholesky factor; only the right-hand side changes per step.
    pub(crate) system_inv: Vec<f64>,
    /// [`Self::system_inv`] rounded to single precision, for the single-precision stage.
    pub(crate) system_inv32: Vec<f32>,
    /// The node masses rounded to single precision.
    pub(crate) mass32: [f32; NODES],
    /// For each caudal-fin tip, the springs touching it (for the local Newton step).
    pub(crate) tip_springs: [Vec<usize>; 2],
}

impl BodyModel {
    /// Builds the model of a fish `length` long from `params`.
    ///
    /// Masses scale with length³ and spring constants with length³ and water coefficients
    /// with length, so that every size of fish moves through the same body lengths per second
    /// at the same tail-beat frequency (a choice: it keeps one time step valid for all).
    pub fn new(params: BodyParams, length: f64, integrator: IntegratorConfig) -> Self {
        let l3 = length.powi(3);
        let mut rest = [DVec3::ZERO; NODES];
        rest[topology::SNOUT] = DVec3::ZERO;
        for (r, g) in params.rings.iter().enumerate() {
            let o = topology::ring(r);
            let (h, w) = (g.half_height, g.half_width);
            // top-left, top-right, bottom-right, bottom-left; y points left.
            let corners = [(w, h), (-w, h), (-w, -h), (w, -h)];
            for (k, (y, z)) in corners.iter().enumerate() {
                rest[o + k] = DVec3::new(-g.axial, *y, *z);
            }
        }
        rest[topology::TAIL_TOP] = DVec3::new(-params.tail_axial, 0.0, params.tail_half_height);
        rest[topology::TAIL_BOTTOM] = DVec3::new(-params.tail_axial, 0.0, -params.tail_half_height);
        let mut mass = [0.0; NODES];
        for i in 0..NODES {
            mass[i] = params.masses[i] * l3;
            rest[i] *= length;
        }
        let total_mass: f64 = mass.iter().sum();
        let com = rest.iter().zip(&mass).map(|(p, m)| *p * *m).sum::<DVec3>() / total_mass;
        for p in rest.iter_mut() {
            *p -= com;
        }
        let inv_mass = mass.map(|m| 1.0 / m);

        let kappa = params.stiffness_scale;
        let mut springs = Vec::with_capacity(topology::SPRINGS);
        let mut muscles = Vec::new();
        for (si, s) in topology::springs().into_iter().enumerate() {
            let c = match s.class {
                SpringClass::Structural => params.c_structural,
                SpringClass::Cross => params.c_cross,
                SpringClass::Muscle => params.c_muscle,
            } * kappa
                * l3
                * if s.in_ring { params.ring_scale } else { 1.0 }
                * if s.in_tail { params.tail_scale } else { 1.0 };
            let l0 = rest[s.a].distance(rest[s.b]);
            let (min, muscle) = match s.muscle {
                Some((gap, side)) => {
                    muscles.push(Muscle { spring: si, gap, side });
                    (l0 * params.muscle_min_fraction, muscles.len() - 1)
                }
                None => (l0, usize::MAX),
            };
            springs.push(Spring { a: s.a, b: s.b, c, rest: l0, min, muscle });
        }

        // Orient faces outward: away from the body axis point at the face's axial position.
        let faces = topology::faces()
            .into_iter()
            .map(|f| {
                let [a, b, c] = f.nodes;
                let n = (rest[b] - rest[a]).cross(rest[c] - rest[a]);
                let centroid = (rest[a] + rest[b] + rest[c]) / 3.0;
                let axis_pt = DVec3::new(centroid.x, 0.0, 0.0);
                let mut out = centroid - axis_pt;
                if f.nodes.contains(&topology::SNOUT) {
                    // Snout faces also face forward.
                    out += DVec3::X * out.length();
                }
                let nodes = if n.dot(out) >= 0.0 { [a, b, c] } else { [a, c, b] };
                let fin = f.nodes.contains(&topology::TAIL_TOP) || f.nodes.contains(&topology::TAIL_BOTTOM);
                let coef = params.water * length * f.weight * if fin { params.fin_water } else { 1.0 };
                let inv_mass_sum = nodes.iter().map(|&i| 1.0 / mass[i]).sum();
                let tip = TIPS.iter().position(|t| nodes.contains(t)).filter(|_| integrator.local_newton);
                Face { nodes, coef, inv_mass_sum, tip }
            })
            .collect();

        let sqrt_k = kappa.sqrt();
        let mut model = Self {
            spring_damping: params.spring_damping * sqrt_k * l3,
            node_damping: params.node_damping * sqrt_k * l3,
            pectoral_area: params.pectoral_area * l3,
            fin_law: params.fin_law,
            params,
            length,
            integrator,
            rest,
            mass,
            inv_mass,
            total_mass,
            springs,
            muscles,
            faces,
            system_inv: Vec::new(),
            system_inv32: Vec::new(),
            mass32: mass.map(|m| m as f32),
            tip_springs: [Vec::new(), Vec::new()],
        };
        model.tip_springs = TIPS.map(|i| {
            (0..model.springs.len()).filter(|&k| model.springs[k].a == i || model.springs[k].b == i).collect()
        });
        model.system_inv = model.factor_system();
        model.system_inv32 = model.system_inv.iter().map(|&v| v as f32).collect();
        model
    }

    /// `M + τ²·L_c`, Cholesky-factored once, stored as its inverse for a dense 23 × 23
    /// multiply per coordinate per iteration (cheaper at this size than two triangular solves).
    fn factor_system(&self) -> Vec<f64> {
        super::integrate::prefactor(&self.mass, &self.springs, self.integrator.theta * self.integrator.dt)
    }

    /// Current rest length of spring `s` given the muscle contraction factors.
    #[inline]
    pub fn rest_length(&self, s: &Spring, contraction: &[f64; topology::MUSCLES]) -> f64 {
        if s.muscle == usize::MAX {
            s.rest
        } else {
            let c = contraction[s.muscle].clamp(0.0, 1.0);
            s.rest - c * (s.rest - s.min)
        }
    }

    /// A body at rest, placed at `pos` with its forward axis along `heading` (horizontal
    /// heading and world up kept upright).
    pub fn spawn(&self, pos: DVec3, heading: DVec3) -> BodyState {
        let fwd = DVec3::new(heading.x, heading.y, 0.0).try_normalize().unwrap_or(DVec3::X);
        let left = DVec3::Z.cross(fwd);
        let mut x = [DVec3::ZERO; NODES];
        for i in 0..NODES {
            let r = self.rest[i];
            x[i] = pos + fwd * r.x + left * r.y + DVec3::Z * r.z;
        }
        BodyState {
            x,
            v: [DVec3::ZERO; NODES],
            contraction: [0.0; topology::MUSCLES],
            white: 0.0,
            energy: EnergyLedger::default(),
        }
    }
}

/// The part of a fish's body that changes every step.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BodyState {
    /// Node positions, world units. Written by the integrate stage.
    pub x: [DVec3; NODES],
    /// Node velocities, world units per second. Written by the integrate stage.
    pub v: [DVec3; NODES],
    /// Muscle contraction factors in [0, 1] (§2.2), one per muscle. Written by the motor stage.
    pub contraction: [f64; topology::MUSCLES],
    /// Recruitment of the white (fast) muscle in [0, 1]: each muscle's white fibres pull with
    /// this fraction of [`BodyParams::white_muscle`]'s tension times its contraction. Written
    /// by the motor stage (the C-start recruits it); 0 in every other gait.
    #[serde(default)]
    pub white: f64,
    /// What the muscles put into the body and what the energy bound took out, since the fish
    /// was made. Written by the integrate stage.
    #[serde(default)]
    pub energy: EnergyLedger,
}

/// The energy accounts of one body: the muscles' work and the energy bound's clamps
/// (`docs/physics.md`, "Energy").
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EnergyLedger {
    /// Steps at whose end the energy bound scaled the internal velocities down.
    pub clamps: u64,
    /// Kinetic energy those clamps removed, joules.
    pub removed: f64,
    /// The muscles' positive work, joules: at each step, the rise of the muscle springs'
    /// energy when their rest lengths change to the step's contractions, at the step's
    /// starting positions (a fall, when a muscle relaxes, is not counted).
    pub muscle_work: f64,
    /// The contractions of the previous step (what `muscle_work` compares against).
    pub last_contraction: [f64; topology::MUSCLES],
}

impl EnergyLedger {
    /// The sum of `ledgers` (`last_contraction` left at zero).
    pub fn total<'a>(ledgers: impl IntoIterator<Item = &'a EnergyLedger>) -> EnergyLedger {
        ledgers.into_iter().fold(EnergyLedger::default(), |mut t, l| {
            t.clamps += l.clamps;
            t.removed += l.removed;
            t.muscle_work += l.muscle_work;
            t
        })
    }
}

/// How much the energy bound (`docs/physics.md`, "Energy") had to take out.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EnergyBound {
    /// Body-steps the bound clamped.
    pub clamps: u64,
    /// Simulated seconds of fish-time measured (each fish's seconds, summed).
    pub seconds: f64,
    /// Clamps per simulated second of one fish (over all fishes' seconds).
    pub clamps_per_s: f64,
    /// Energy removed, joules.
    pub removed_j: f64,
    /// The muscles' positive work, joules.
    pub muscle_work_j: f64,
    /// Energy removed as a fraction of the muscles' work (0 when they did none).
    pub removed_fraction: f64,
}

impl EnergyBound {
    /// The figures of `ledger` over `fish_seconds` of simulated fish-time.
    pub fn of(ledger: &EnergyLedger, fish_seconds: f64) -> Self {
        EnergyBound {
            clamps: ledger.clamps,
            seconds: fish_seconds,
            clamps_per_s: if fish_seconds > 0.0 { ledger.clamps as f64 / fish_seconds } else { 0.0 },
            removed_j: ledger.removed,
            muscle_work_j: ledger.muscle_work,
            removed_fraction: if ledger.muscle_work > 0.0 {
                ledger.removed / ledger.muscle_work
            } else {
                0.0
            },
        }
    }

    /// The figures of several trials together (their clamps and energies summed, the rate
    /// over their summed seconds).
    pub fn sum<'a>(parts: impl IntoIterator<Item = &'a EnergyBound>) -> Self {
        let (mut ledger, mut seconds) = (EnergyLedger::default(), 0.0);
        for p in parts {
            ledger.clamps += p.clamps;
            ledger.removed += p.removed_j;
            ledger.muscle_work += p.muscle_work_j;
            seconds += p.seconds;
        }
        EnergyBound::of(&ledger, seconds)
    }
}
