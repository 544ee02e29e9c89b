//! The world and its step (DESIGN §1). For now the world holds fishes in still or uniformly
//! moving water; the environment, senses and minds join the same step in later stages.

use std::time::Instant;

use glam::DVec3;
use rayon::prelude::*;
use serde::Serialize;

use crate::body::integrate::External;
use crate::body::{self, BodyFrame, BodyModel, BodyParams, BodyState, IntegratorConfig, Preset, StepScratch};
use crate::hydro::{self, FinCommand};
use crate::motor::{self, MotorParams, MotorState};

/// A species: the shared body model and calibrated motor controllers.
#[derive(Debug, Clone)]
pub struct Species {
    pub name: String,
    pub body: BodyModel,
    pub motor: MotorParams,
}

impl Species {
    /// A species from a preset's body and motor calibration.
    pub fn from_preset(name: &str, preset: Preset, length: f64, integrator: IntegratorConfig) -> Self {
        let body = BodyModel::new(BodyParams::preset(preset), length, integrator);
        Self { name: name.to_string(), body, motor: motor::calibrate::motor_params(preset) }
    }

    /// The default species: a Shoal-preset fish one body length long at the default step.
    pub fn default_species() -> Self {
        Self::preset_species(Preset::Shoal)
    }

    /// A fish one body length long with the preset's body, motor calibration and integrator.
    pub fn preset_species(preset: Preset) -> Self {
        Self::from_preset(
            &format!("{preset:?}").to_lowercase(),
            preset,
            1.0,
            IntegratorConfig::for_preset(preset),
        )
    }
}

/// One fish: body and motor state.
#[derive(Debug, Clone, PartialEq)]
pub struct Fish {
    pub species: usize,
    pub body: BodyState,
    pub motor: MotorState,
    /// External forces on each node for this step. Written by the forces stage.
    pub forces: External,
    /// Fin command of this step. Written by the motor stage.
    pub fins: FinCommand,
}

/// Wall-clock seconds spent in each stage, summed over steps.
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct StageTimes {
    pub motor: f64,
    pub forces: f64,
    pub integrate: f64,
}

/// A uniform water current (the fields of later stages generalize it).
#[derive(Debug, Clone, Copy, Default)]
pub struct Water {
    /// Current velocity, world units per second.
    pub current: DVec3,
}

/// The simulated world.
#[derive(Debug, Clone)]
pub struct World {
    pub species: Vec<Species>,
    pub fish: Vec<Fish>,
    pub water: Water,
    /// Simulated time, seconds.
    pub time: f64,
    pub steps: u64,
    pub stage_times: StageTimes,
}

impl World {
    /// An empty world of the given species.
    pub fn new(species: Vec<Species>) -> Self {
        Self {
            species,
            fish: Vec::new(),
            water: Water::default(),
            time: 0.0,
            steps: 0,
            stage_times: StageTimes::default(),
        }
    }

    /// Adds a fish at rest at `pos` heading along `heading`; returns its index.
    pub fn add_fish(&mut self, species: usize, pos: DVec3, heading: DVec3) -> usize {
        let body = self.species[species].body.spawn(pos, heading);
        self.fish.push(Fish {
            species,
            body,
            motor: MotorState::default(),
            forces: External::default(),
            fins: FinCommand::default(),
        });
        self.fish.len() - 1
    }

    /// The time step, seconds (all species share it).
    pub fn dt(&self) -> f64 {
        self.species.first().map_or(IntegratorConfig::default().dt, |s| s.body.integrator.dt)
    }

    /// Advances the world by one time step. Stages, in order, each timed:
    ///
    /// 1. **motor** (§2.3, §2.4): controllers → muscle contractions and fin angles;
    /// 2. **forces** (§2.2, §2.4): hydrodynamic face forces and pectoral fin forces;
    /// 3. **integrate** (§2.1): the prefactored implicit step of every body.
    ///
    /// Fishes are independent within each stage and run in parallel in index order, so the
    /// result does not depend on the thread count.
    pub fn step(&mut self) {
        let species = &self.species;
        let current = self.water.current;

        let t0 = Instant::now();
        self.fish.par_iter_mut().for_each(|f| {
            let sp = &species[f.species];
            let frame = BodyFrame::of(&sp.body, &f.body);
            let dt = sp.body.integrator.dt;
            f.fins =
                motor::motor_step(&sp.motor, &sp.body, &mut f.motor, &frame, dt, &mut f.body.contraction);
        });
        let t1 = Instant::now();
        self.fish.par_iter_mut().for_each(|f| {
            let sp = &species[f.species];
            fish_forces(&sp.body, &f.body, &f.fins, current, Some(sp.body.integrator.dt), &mut f.forces);
        });
        let t2 = Instant::now();
        self.fish.par_iter_mut().for_each_init(StepScratch::default, |scratch, f| {
            let sp = &species[f.species];
            body::step(&sp.body, &mut f.body, &f.forces, scratch);
        });
        let t3 = Instant::now();

        self.stage_times.motor += (t1 - t0).as_secs_f64();
        self.stage_times.forces += (t2 - t1).as_secs_f64();
        self.stage_times.integrate += (t3 - t2).as_secs_f64();
        self.steps += 1;
        self.time = self.steps as f64 * self.dt();
    }
}

/// External forces on one body: water face forces and pectoral fins, in a uniform current.
///
/// `step`: the time step the forces will be held over (see [`hydro::add_face_forces`]), or
/// `None` for the plain law.
pub fn fish_forces(
    model: &BodyModel,
    st: &BodyState,
    fins: &FinCommand,
    current: DVec3,
    step: Option<f64>,
    out: &mut External,
) {
    *out = External::default();
    hydro::add_face_forces(model, st, |_| current, step, out);
    let frame = BodyFrame::of(model, st);
    let vrel = body::frame::com_velocity(model, st) - current;
    hydro::add_fin_forces(model, &frame, vrel, fins, &mut out.fins);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn swimming_world() -> World {
        let mut w = World::new(vec![Species::default_species()]);
        for i in 0..24 {
            let a = i as f64 * 0.7;
            let f = w.add_fish(0, DVec3::new(i as f64 * 3.0, 0.0, 0.0), DVec3::new(a.cos(), a.sin(), 0.0));
            w.fish[f].motor.speed = 0.2 + 0.8 * (i % 5) as f64 / 4.0;
        }
        let motor = w.species[0].motor.clone();
        w.fish[3].motor.request_turn(&motor, 60.0);
        w.fish[7].motor.request_turn(&motor, -135.0);
        w
    }

    fn run_on(threads: usize, steps: usize) -> World {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        let mut w = swimming_world();
        for _ in 0..steps {
            pool.install(|| w.step());
        }
        w
    }

    #[test]
    fn world_step_is_identical_for_any_thread_count() {
        let one = run_on(1, 300);
        let two = run_on(2, 300);
        for (a, b) in one.fish.iter().zip(&two.fish) {
            // Bit-identical, not merely close.
            assert_eq!(a.body, b.body);
            assert_eq!(a.motor, b.motor);
        }
        // And the fishes did move.
        let moved = one.fish[0].body.x[0].distance(swimming_world().fish[0].body.x[0]);
        assert!(moved > 0.3, "fish 0 moved only {moved}");
    }

    #[test]
    fn world_fish_swim_like_the_calibration_swimmer() {
        // The world's step and the calibration's single-fish step are the same physics.
        let mut w = World::new(vec![Species::default_species()]);
        w.add_fish(0, DVec3::ZERO, DVec3::X);
        w.fish[0].motor.speed = 0.7;
        let mut s = crate::motor::calibrate::Swimmer::new(Species::default_species());
        s.motor.speed = 0.7;
        for _ in 0..200 {
            w.step();
            s.step();
        }
        assert_eq!(w.fish[0].body, s.body);
    }
}
