//! The world's state (MuJoCo's `mjData`): everything that changes while the world runs, and
//! what a snapshot stores. The bodies, motor controllers and fin commands of all
//! fishes are contiguous arrays indexed by slot ([`FishId::index`]); per-fish identity and
//! control are in [`Fish`]; minds and senses are arrays by slot too.
//!
//! Each field's doc names the stage that writes it. Caches (spatial indexes, what fishes show
//! each other) are not state: they are rebuilt from it, so a restored world continues bit
//! for bit as the original would have.

use std::collections::BTreeSet;

use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::food::{Food, FoodId};
use super::hook::HookState;
use super::plants::PlantState;
use crate::body::BodyState;
use crate::fish::{Fish, FishId};
use crate::hydro::FinCommand;
use crate::mind::MindState;
use crate::motor::MotorState;
use crate::senses::SensesTable;

/// Something that happened during a step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub enum WorldEvent {
    /// A fish swallowed a food particle.
    FoodEaten {
        /// The fish that ate.
        fish: FishId,
        /// The particle eaten.
        food: FoodId,
    },
    /// A fish sucked in the bait and is tied to the hook.
    Hooked {
        /// The fish on the hook.
        fish: FishId,
    },
    /// A predator sucked in and swallowed a prey (§6.1); the prey is removed.
    PreyEaten {
        /// The predator that swallowed.
        predator: FishId,
        /// The prey swallowed (no longer live).
        prey: FishId,
    },
    /// A fish's intention changed (codes of [`crate::mind::Intention`]).
    IntentionChanged {
        /// The fish.
        fish: FishId,
        /// The intention's code before the step.
        from: u8,
        /// The intention's code after the step.
        to: u8,
    },
    /// A fish entered a courtship stage (§6.3; codes of [`crate::mind::courtship::Stage`]: 0
    /// none or abandoned, 1 looping, 2 circling, 3 ascending, 4 nuzzling).
    CourtshipStage {
        /// The fish.
        fish: FishId,
        /// The stage's code.
        stage: u8,
    },
    /// A male and a female mated (the end of §6.3's courtship).
    Mated {
        /// The male.
        male: FishId,
        /// The female.
        female: FishId,
    },
    /// A fish whose state went non-finite was reset to rest at its last good position.
    NonFiniteReset {
        /// The fish reset.
        fish: FishId,
    },
    /// Nodes of a fish were still inside a rock after the contacts were resolved.
    ObstaclePenetration {
        /// The fish inside a rock.
        fish: FishId,
    },
    /// A female released eggs after mating and the male fertilized those near him (the life
    /// stage, `crate::world::life`).
    Spawned {
        /// The mother.
        female: FishId,
        /// The father.
        male: FishId,
        /// Eggs released.
        eggs: u32,
        /// Of them, fertilized.
        fertilized: u32,
    },
    /// A larva hatched from a fertilized egg.
    Hatched {
        /// The new fish.
        fish: FishId,
    },
    /// A larva grew a stage (its body rebuilt at the next length; `stage` 255 when grown).
    Grew {
        /// The fish.
        fish: FishId,
        /// The stage reached.
        stage: u8,
    },
    /// A fish starved (hunger at 1 too long) and was removed.
    Starved {
        /// The fish (no longer live).
        fish: FishId,
    },
    /// Two fishes' bodies came to overlap (counted once as they meet, not every step they
    /// stay in contact).
    FishInterpenetration {
        /// One of the fishes.
        a: FishId,
        /// The other.
        b: FishId,
    },
}

/// Counters of things that should not happen (or that the world had to correct), over the
/// whole run: kept by the world, and counted again from a recording's events by its summary
/// ([`crate::record::summary`]), with the same meaning.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Health {
    /// Fishes reset after their state went non-finite (`NonFiniteReset` events).
    pub nonfinite_resets: u64,
    /// Fish-steps that ended with a node inside a rock after the contacts were resolved
    /// (`ObstaclePenetration` events).
    pub obstacle_penetrations: u64,
    /// Times two fishes' bodies came to overlap (`FishInterpenetration` events).
    #[serde(default)]
    pub fish_interpenetrations: u64,
    /// Fish nodes that needed pushing out of a rock (contacts resolved). Counted by the world
    /// only: no event records it, so a summary of a recording has none (and omits it).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub rock_contacts: u64,
    /// The energy bound's clamps and the muscles' work over the run. Kept by the world
    /// only (a summary of a recording has none, and omits it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub energy_bound: Option<crate::body::EnergyBound>,
}

fn is_zero(n: &u64) -> bool {
    *n == 0
}

/// Everything about a world that changes while it runs. Read it with
/// [`crate::world::World::state`]; a copy is a snapshot ([`crate::world::World::snapshot`]),
/// which [`crate::world::World::restore`] checks against the model and puts back.
///
/// The per-fish arrays (`fish`, `bodies`, `motors`, `fins`, `senses`, `minds`)
/// all have one entry per slot; a slot whose fish was removed stays until the next fish
/// added takes it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WorldState {
    /// Each slot's fish: species, handle generation, sex, mouth, control.
    pub fish: Vec<Fish>,
    /// Each slot's body: node positions and velocities, muscle contractions. Written by the
    /// motor stage (contractions), the integrate stage and the resolve stage (contacts).
    pub bodies: Vec<BodyState>,
    /// Each slot's motor controllers' commands and clocks. Written by the behavior stage
    /// (commands) and the motor stage (clocks).
    pub motors: Vec<MotorState>,
    /// Each slot's fin command of this step. Written by the motor stage.
    pub fins: Vec<FinCommand>,
    /// What each fish sensed this step ([`SensesTable::get`] by slot). Written by the perceive
    /// stage. Not in a snapshot: it is what the next step's perceive stage writes afresh before
    /// any mind reads it, so a restored world's fishes have empty senses until then.
    #[serde(skip)]
    pub senses: SensesTable,
    /// Each fish's mind. Written by the mind stage (mental state, intention, focus), the
    /// behavior stage (its clocks) and after resolve (meals).
    pub minds: Vec<MindState>,
    /// Free slots, oldest first (a slot freed is reused by the next fish added).
    #[serde(default)]
    pub free: Vec<u32>,
    /// Each plant blade's nodes. Written by the environment stage.
    pub plants: Vec<PlantState>,
    /// Food particles and the bait. Written by the environment stage (drift, suction,
    /// respawn) and the resolve stage (eating).
    pub food: Food,
    /// The hook's progress, if the model has a hook. Written by the environment stage and
    /// the resolve stage (hooking).
    pub hook: Option<HookState>,
    /// Simulated time, seconds.
    pub time: f64,
    /// Steps taken.
    pub steps: u64,
    /// Events of the last step.
    pub events: Vec<WorldEvent>,
    /// Counters over the whole run.
    pub health: Health,
    /// The world's seed.
    pub seed: u64,
    /// The world's random stream (food respawn and scattering).
    pub rng: ChaCha8Rng,
    /// Pairs of fishes (slots, smaller first) whose bodies overlapped at the last step.
    pub fish_touching: BTreeSet<(u32, u32)>,
    /// Whether the mind and behavior stages run (the fishes are autonomous).
    pub autonomous: bool,
    /// Simulated seconds lived by all fishes together (each step adds the live fishes × dt).
    #[serde(default)]
    pub fish_seconds: f64,
    /// The energy accounts of fishes whose slots were taken by new fishes.
    #[serde(default)]
    pub energy_retired: crate::body::EnergyLedger,
    /// Eggs, the ledger of all that lived and the life counts, in a world with life. Written
    /// by the life stage.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub life: Option<super::life::LifeState>,
}

impl WorldState {
    /// The handle of the live fish in `slot`, if any.
    pub fn id(&self, slot: usize) -> Option<FishId> {
        self.fish.get(slot).filter(|f| f.alive).map(|f| f.id(slot))
    }

    /// The slot of `id` if it names a live fish.
    pub fn resolve(&self, id: FishId) -> Option<usize> {
        let i = id.index as usize;
        self.fish.get(i).filter(|f| f.alive && f.generation == id.generation).map(|_| i)
    }

    /// Live fishes' slots, in slot order.
    pub fn live(&self) -> impl Iterator<Item = usize> + '_ {
        self.fish.iter().enumerate().filter(|(_, f)| f.alive).map(|(i, _)| i)
    }

    /// How many fishes live.
    pub fn live_count(&self) -> usize {
        self.fish.iter().filter(|f| f.alive).count()
    }
}
