//! Shoal: a physics-based virtual marine world of autonomous artificial fishes, after
//! Tu & Terzopoulos, "Artificial Fishes: Physics, Locomotion, Perception, Behavior"
//! (SIGGRAPH 1994).
//!
//! Modules follow the paper's subsystems: [`body`] (§2.1), [`hydro`] (§2.2, §2.4),
//! [`motor`] (§2.3, §2.4), [`senses`] (§3), [`mind`] (§4, §5), [`behavior`] (§5.1, §6)
//! and [`world`] (the step).

pub mod behavior;
pub mod body;
pub mod hydro;
pub mod mind;
pub mod motor;
pub mod record;
pub mod scene;
pub mod senses;
pub mod world;
