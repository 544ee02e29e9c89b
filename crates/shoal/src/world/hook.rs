//! The hook and line of "Go Fish!" (paper §1, Plate 1): a line from the surface with a
//! baited hook, moved by a script (descend, wait, rise). A fish that sucks in the bait is
//! hooked: a stiff spring ties its mouth node to the hook, and when the line rises it drags
//! the fish, struggling with its own muscles, to the surface.

use glam::DVec3;
use serde::{Deserialize, Serialize};

/// One step of the hook's script.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "action", rename_all = "lowercase")]
pub enum HookAction {
    /// Lower the hook to `depth` metres below the surface at `speed` m/s.
    Descend { depth: f64, speed: f64 },
    /// Hold still for `seconds`.
    Wait { seconds: f64 },
    /// Raise the hook to the surface at `speed` m/s.
    Rise { speed: f64 },
}

/// The hook, its line and its script.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Hook {
    /// Where the line enters the water (x, y); the line hangs from the surface there.
    pub x: f64,
    pub y: f64,
    pub script: Vec<HookAction>,
    /// Index of the script step in progress and seconds spent in it.
    pub stage: usize,
    pub stage_time: f64,
    /// Current hook position and velocity.
    pub pos: DVec3,
    pub vel: DVec3,
    /// The bait, a food particle (handle index), while not yet taken.
    pub bait: Option<super::food::FoodId>,
    /// The hooked fish, if any.
    pub hooked: Option<crate::fish::FishId>,
    /// Stiffness of the tie to a hooked fish's mouth per unit body mass, 1/s².
    pub tie_stiffness: f64,
    /// Damping of the tie per unit body mass, 1/s.
    pub tie_damping: f64,
}

impl Hook {
    /// A hook at (x, y) hanging at the surface of water `depth` deep.
    pub fn new(x: f64, y: f64, depth: f64, script: Vec<HookAction>) -> Self {
        Self {
            x,
            y,
            script,
            stage: 0,
            stage_time: 0.0,
            pos: DVec3::new(x, y, depth),
            vel: DVec3::ZERO,
            bait: None,
            hooked: None,
            tie_stiffness: 40.0,
            tie_damping: 4.0,
        }
    }

    /// Where the line leaves the surface.
    pub fn line_top(&self, depth: f64) -> DVec3 {
        DVec3::new(self.x, self.y, depth)
    }

    /// Advances the script by `dt` in water `depth` deep.
    pub fn advance(&mut self, dt: f64, depth: f64) {
        let before = self.pos;
        let mut remaining = dt;
        while remaining > 0.0 && self.stage < self.script.len() {
            match self.script[self.stage] {
                HookAction::Descend { depth: d, speed } => {
                    let target = (depth - d).max(0.0);
                    let step = speed.max(0.0) * remaining;
                    if self.pos.z - step <= target {
                        remaining -= (self.pos.z - target) / speed.max(1e-9);
                        self.pos.z = target;
                        self.next();
                    } else {
                        self.pos.z -= step;
                        remaining = 0.0;
                    }
                }
                HookAction::Wait { seconds } => {
                    let left = seconds - self.stage_time;
                    if left <= remaining {
                        remaining -= left.max(0.0);
                        self.next();
                    } else {
                        self.stage_time += remaining;
                        remaining = 0.0;
                    }
                }
                HookAction::Rise { speed } => {
                    let step = speed.max(0.0) * remaining;
                    if self.pos.z + step >= depth {
                        remaining -= (depth - self.pos.z) / speed.max(1e-9);
                        self.pos.z = depth;
                        self.next();
                    } else {
                        self.pos.z += step;
                        remaining = 0.0;
                    }
                }
            }
        }
        self.vel = (self.pos - before) / dt.max(1e-12);
    }

    fn next(&mut self) {
        self.stage += 1;
        self.stage_time = 0.0;
    }

    /// True once the script has run to its end.
    pub fn finished(&self) -> bool {
        self.stage >= self.script.len()
    }
}
