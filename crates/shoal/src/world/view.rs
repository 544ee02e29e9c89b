//! Reading a fish ([`FishView`]) and steering one ([`Command`]).

use glam::DVec3;

use super::{Control, World, WorldError};
use crate::body::topology::NODES;
use crate::body::{frame::com_velocity, BodyFrame, BodyState};
use crate::fish::{Fish, FishId};
use crate::hydro::FinCommand;
use crate::mind::{Intention, MindState};
use crate::motor::MotorState;
use crate::species::Species;

/// A read-only view of one live fish, from [`World::fish`] or [`World::fishes`]. Valid until
/// the world is next changed.
#[derive(Debug, Clone, Copy)]
pub struct FishView<'w> {
    slot: usize,
    species: &'w Species,
    fish: &'w Fish,
    body: &'w BodyState,
    motor: &'w MotorState,
    mind: &'w MindState,
}

impl<'w> FishView<'w> {
    pub(super) fn new(w: &'w World, slot: usize) -> Self {
        let s = &w.state;
        let fish = &s.fish[slot];
        FishView {
            slot,
            species: &w.model.species[fish.species],
            fish,
            body: &s.bodies[slot],
            motor: &s.motors[slot],
            mind: &s.minds[slot],
        }
    }

    /// Its handle.
    pub fn id(&self) -> FishId {
        self.fish.id(self.slot)
    }

    /// Its species' index.
    pub fn species_index(&self) -> usize {
        self.fish.species
    }

    /// Its species.
    pub fn species(&self) -> &'w Species {
        self.species
    }

    /// True for a male.
    pub fn male(&self) -> bool {
        self.fish.male
    }

    /// Body length, metres.
    pub fn length(&self) -> f64 {
        self.species.body.length
    }

    /// The body frame measured from the nodes: centre of mass, forward, left, up.
    pub fn frame(&self) -> BodyFrame {
        BodyFrame::of(&self.species.body, self.body)
    }

    /// Centre of mass, metres.
    pub fn position(&self) -> DVec3 {
        self.frame().com
    }

    /// Unit forward axis of the body frame (snout direction).
    pub fn heading(&self) -> DVec3 {
        self.frame().forward
    }

    /// Velocity of the centre of mass, metres per second.
    pub fn velocity(&self) -> DVec3 {
        com_velocity(&self.species.body, self.body)
    }

    /// Speed of the centre of mass, metres per second.
    pub fn speed(&self) -> f64 {
        self.velocity().length()
    }

    /// Node positions, metres (node order of [`crate::body::topology`]).
    pub fn nodes(&self) -> &'w [DVec3; NODES] {
        &self.body.x
    }

    /// The whole body state: nodes, velocities, contractions.
    pub fn body(&self) -> &'w BodyState {
        self.body
    }

    /// The motor controllers' commands and clocks.
    pub fn motor(&self) -> &'w MotorState {
        self.motor
    }

    /// The mind: habits, mental state, intention, focus, memory.
    pub fn mind(&self) -> &'w MindState {
        self.mind
    }

    /// The current intention (§5).
    pub fn intention(&self) -> Intention {
        self.mind.intention
    }

    /// The behavior routine of the last step (codes of [`crate::behavior::BEHAVIOR_CODES`]).
    pub fn behavior(&self) -> u8 {
        self.mind.behavior
    }

    /// Hunger H, libido L and fear F (§4.2), each in [0, 1].
    pub fn drives(&self) -> (f64, f64, f64) {
        (self.mind.hunger, self.mind.libido, self.mind.fear)
    }

    /// Whether the mouth is open.
    pub fn mouth_open(&self) -> bool {
        self.fish.mouth_open
    }
}

/// A command to one fish ([`World::command`]). Swim, turn, pitch, steer and brake go to its motor
/// controllers (§2.3, §2.4), as the behavior routines' do; muscles and fins bypass the
/// controllers. Any command takes the fish out of its mind's hands until
/// [`World::release`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Command {
    /// The swim-MC's speed parameter in [0, 1].
    Swim {
        /// Speed parameter in [0, 1] (0 stops the gait).
        speed: f64,
    },
    /// A turn-MC turn by this many degrees, positive to the left.
    Turn {
        /// Turn angle, degrees, positive to the left (over 90° composed of equal turns).
        degrees: f64,
    },
    /// The pectoral fins' pitch in [−1, 1], positive nose up.
    Pitch {
        /// Pitch command in [−1, 1]: +1 full ascend, −1 full descend.
        amount: f64,
    },
    /// Steering while swimming in [−1, 1], positive to the left
    /// ([`crate::motor::MotorState::steer`]): the gait keeps beating round an arc, held until
    /// changed (a turn-MC or a C-start under way takes precedence).
    Steer {
        /// Steering in [−1, 1]: +1 full left, −1 full right.
        amount: f64,
    },
    /// The pectoral fins' brake in [0, 1].
    Brake {
        /// Brake command in [0, 1]: the fraction of the full braking force (fins across the
        /// flow, γ = π).
        amount: f64,
    },
    /// Contraction factors of the twelve muscles in [0, 1], held until changed or released.
    Muscles([f64; crate::body::topology::MUSCLES]),
    /// The pectoral fins' angles, held until changed or released.
    Fins(FinCommand),
    /// Opens or closes the mouth (an open mouth sucks in food, §6.1).
    Mouth {
        /// True opens the mouth, false closes it.
        open: bool,
    },
}

/// Reading and steering fishes.
impl World {
    /// Moves a fish bodily by `shift` metres, nodes and all, between steps: placement (a
    /// scene's, a test's), never locomotion.
    pub fn translate_fish(&mut self, id: FishId, shift: DVec3) -> Result<(), WorldError> {
        let i = self.slot(id)?;
        for x in self.state.bodies[i].x.iter_mut() {
            *x += shift;
        }
        self.state.fish[i].last_com += shift;
        self.index.forget_looks();
        Ok(())
    }

    /// The handle of the live fish in `slot`, if any.
    pub fn id(&self, slot: usize) -> Option<FishId> {
        self.state.id(slot)
    }

    /// Handles of the live fishes, in slot order.
    pub fn ids(&self) -> impl Iterator<Item = FishId> + '_ {
        self.state.live().map(|i| self.state.fish[i].id(i))
    }

    /// The live fish of `id`, or `None` if it was removed.
    pub fn fish(&self, id: FishId) -> Option<FishView<'_>> {
        self.state.resolve(id).map(|i| FishView::new(self, i))
    }

    /// Views of the live fishes, in slot order.
    pub fn fishes(&self) -> impl Iterator<Item = FishView<'_>> + '_ {
        self.state.live().map(|i| FishView::new(self, i))
    }

    /// A live fish's mind, to change its state (hunger, habits) between steps.
    pub fn mind_mut(&mut self, id: FishId) -> Option<&mut MindState> {
        let i = self.state.resolve(id)?;
        Some(&mut self.state.minds[i])
    }

    /// Steers a fish (see [`Command`]). Any command takes the fish out of its mind's hands
    /// until [`World::release`]; `Muscles` and `Fins` also take it out of its motor
    /// controllers' hands.
    pub fn command(&mut self, id: FishId, command: Command) -> Result<(), WorldError> {
        let i = self.slot(id)?;
        let sp = &self.model.species[self.state.fish[i].species];
        let (f, ms, mind) = (&mut self.state.fish[i], &mut self.state.motors[i], &mut self.state.minds[i]);
        mind.enabled = false;
        let direct = match &f.control {
            Control::Direct { muscles, fins } => (**muscles, **fins),
            Control::Controllers => (self.state.bodies[i].contraction, FinCommand::default()),
        };
        match command {
            Command::Swim { speed } => ms.speed = speed.clamp(0.0, 1.0),
            Command::Turn { degrees } => ms.request_turn(&sp.motor, degrees),
            Command::Pitch { amount } => ms.pitch = amount.clamp(-1.0, 1.0),
            Command::Steer { amount } => ms.steer = amount.clamp(-1.0, 1.0),
            Command::Brake { amount } => ms.brake = amount.clamp(0.0, 1.0),
            Command::Muscles(muscles) => {
                f.control = Control::Direct { muscles: Box::new(muscles), fins: Box::new(direct.1) }
            }
            Command::Fins(fins) => {
                f.control = Control::Direct { muscles: Box::new(direct.0), fins: Box::new(fins) }
            }
            Command::Mouth { open } => f.mouth_open = open,
        }
        Ok(())
    }

    /// Gives a fish back to its motor controllers and (in an autonomous world) its mind.
    pub fn release(&mut self, id: FishId) -> Result<(), WorldError> {
        let i = self.slot(id)?;
        self.state.fish[i].control = Control::Controllers;
        self.state.minds[i].enabled = true;
        Ok(())
    }
}
