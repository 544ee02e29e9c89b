//! The spring-mass fish body (paper §2.1, DESIGN §3): topology, species model, per-fish
//! state, and the implicit integrator.

pub mod frame;
pub mod integrate;
pub mod lanes;
pub mod model;
pub mod params;
pub mod topology;

pub use frame::BodyFrame;
pub use integrate::{step, step_reference, StepScratch};
pub use model::{BodyModel, BodyState, EnergyBound, EnergyLedger, IntegratorConfig};
pub use params::{BodyParams, Preset};
