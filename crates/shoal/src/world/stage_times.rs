//! How long each stage of the step took ([`StageTimes`]), and the clock that times them.

use std::time::Instant;

use serde::{Deserialize, Serialize};

/// Wall-clock seconds spent in each stage, summed over steps ([`super::World::stage_times`]).
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize)]
pub struct StageTimes {
    /// Hook, food and plants.
    pub environment: f64,
    /// Spatial indexes, vision, smell, temperature, light.
    pub perceive: f64,
    /// Mental state, intention and focus.
    pub mind: f64,
    /// Behavior routines and the courtship signal.
    pub behave: f64,
    /// Motor controllers.
    pub motor: f64,
    /// Face forces, fins, suction, the hook's pull.
    pub forces: f64,
    /// The implicit step of every body.
    pub integrate: f64,
    /// Contacts, resets, eating, hooking, swallowing, meals.
    pub resolve: f64,
}

impl StageTimes {
    /// The stages' names and times, in step order.
    pub fn stages(&self) -> [(&'static str, f64); 8] {
        [
            ("environment", self.environment),
            ("perceive", self.perceive),
            ("mind", self.mind),
            ("behave", self.behave),
            ("motor", self.motor),
            ("forces", self.forces),
            ("integrate", self.integrate),
            ("resolve", self.resolve),
        ]
    }

    /// The sum over all stages.
    pub fn total(&self) -> f64 {
        self.stages().iter().map(|s| s.1).sum()
    }
}

/// Times consecutive stages.
pub(super) struct Clock(Instant);

impl Clock {
    pub(super) fn start() -> Self {
        Clock(Instant::now())
    }

    /// Seconds since the last lap (or the start).
    pub(super) fn lap(&mut self) -> f64 {
        let now = Instant::now();
        let dt = (now - self.0).as_secs_f64();
        self.0 = now;
        dt
    }
}
