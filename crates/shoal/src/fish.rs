//! A fish's identity and its per-fish data other than its body: the handle ([`FishId`]) and
//! [`Fish`] (species, sex, mouth, who drives it). The bodies of all fishes, their motor
//! controllers, fins and forces live in contiguous arrays of the world's state, by slot
//! (the hot/cold split of Box2D's `b2BodyState`): see [`crate::world::WorldState`].
//! In a world with life, a fish also carries its [`Lineage`]: genome, parents, generation.

use glam::DVec3;
use serde::{Deserialize, Serialize};

use crate::body::topology::MUSCLES;
use crate::genome::Lineage;
use crate::hydro::FinCommand;

/// A handle to a fish: its slot and the slot's generation. When a fish is removed (eaten),
/// its slot is free for the next fish added, with the generation one higher, so a handle
/// held from before never resolves to the slot's next tenant.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct FishId {
    /// The slot: the fish's index in the state's arrays.
    pub index: u32,
    /// How many fishes held this slot before this one.
    pub generation: u32,
}

impl FishId {
    /// The slot as an index into the state's arrays.
    pub fn slot(self) -> usize {
        self.index as usize
    }
}

impl std::fmt::Display for FishId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "fish {}", self.index)?;
        if self.generation > 0 {
            write!(f, " (generation {})", self.generation)?;
        }
        Ok(())
    }
}

/// Who drives a fish's muscles and fins.
///
/// The direct commands are boxed, so that the fishes left to their controllers (nearly all)
/// carry 16 bytes for it rather than 136.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[non_exhaustive]
pub enum Control {
    /// Its motor controllers, commanded by its mind (in an autonomous world) or by the caller's
    /// motor commands.
    #[default]
    Controllers,
    /// The caller sets the twelve muscle contractions and the fins directly each step; the
    /// motor controllers and the mind leave the fish alone until it is released.
    Direct {
        /// Contraction factor of each muscle in [0, 1] (muscle order of
        /// [`crate::body::topology`]).
        muscles: Box<[f64; MUSCLES]>,
        /// The pectoral fins.
        fins: Box<FinCommand>,
    },
}

/// One fish slot's data other than the body arrays.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Fish {
    /// Index of its species in the world model.
    pub species: usize,
    /// The generation of the slot's handle.
    pub generation: u32,
    /// Whether the slot holds a live fish (false once eaten, until the slot is reused).
    pub alive: bool,
    /// Sex (§4.1 habits): true for a male.
    pub male: bool,
    /// Mouth open: its suction draws food in and food at the mouth is swallowed (§6.1).
    /// Written by the behavior stage.
    pub mouth_open: bool,
    /// Centre of mass at the end of the last finite step, metres. Written by the resolve
    /// stage.
    pub last_com: DVec3,
    /// Who drives its muscles and fins.
    #[serde(default)]
    pub control: Control,
    /// Its lineage and genome, in a world with life (`crate::world::life`); none otherwise
    /// (boxed: 8 bytes a fish without it rather than 176).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub life: Option<Box<Lineage>>,
}

impl Fish {
    /// The handle of this fish in `slot`.
    pub fn id(&self, slot: usize) -> FishId {
        FishId { index: slot as u32, generation: self.generation }
    }
}
