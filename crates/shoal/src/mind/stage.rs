//! The mind stage (§4, §5): each fish's mental state, intention and focus from its senses of
//! this step ([`super::think`]). Parallel over fishes; each reads only its own state and
//! senses, so the result does not depend on the thread count.

use rayon::prelude::*;

use super::{think, Intention, MindState, SelfView, Surroundings};
use crate::body::frame::Pose;
use crate::fish::Fish;
use crate::senses::SensesTable;
use crate::species::Species;
use crate::world::water::Tank;

/// A fish whose intention changed this step: its slot, the intention before and after.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct IntentionChange {
    /// The fish's slot.
    pub slot: usize,
    /// The intention before the step.
    pub from: Intention,
    /// The intention after the step.
    pub to: Intention,
}

/// Runs the mind of every live fish whose mind drives it ([`MindState::enabled`]: a fish the
/// caller commands has it off) and whose `thinking[slot]` is set, over `dt` seconds since
/// it last thought, each seeing itself as `poses[slot]` (its body as it is now); returns the
/// intention changes in slot order.
#[allow(clippy::too_many_arguments)]
pub fn think_stage(
    minds: &mut [MindState],
    fish: &[Fish],
    poses: &[Pose],
    senses: &SensesTable,
    species: &[Species],
    tank: &Tank,
    thinking: &[bool],
    dt: f64,
) -> Vec<IntentionChange> {
    let males: Vec<bool> = fish.iter().map(|f| f.male).collect();
    let before: Vec<Intention> = minds.iter().map(|m| m.intention).collect();
    minds.par_iter_mut().enumerate().for_each(|(i, st)| {
        let f = &fish[i];
        if !f.alive || !st.enabled || !thinking[i] {
            return;
        }
        let sp = &species[f.species];
        let pose = &poses[i];
        let frame = pose.frame();
        let me = SelfView {
            index: i as u32,
            frame: &frame,
            snout: pose.snout,
            velocity: pose.velocity,
            length: sp.body.length,
            male: f.male,
            species: sp.kin(f.species),
        };
        let around = Surroundings { senses: senses.get(i), species, tank, males: &males };
        think(st, &me, &sp.mind, &around, dt);
    });
    minds
        .iter()
        .zip(before)
        .enumerate()
        .filter(|(i, (st, was))| st.intention != *was && fish[*i].alive)
        .map(|(slot, (st, from))| IntentionChange { slot, from, to: st.intention })
        .collect()
}
