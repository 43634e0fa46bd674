//! Contact force evaluation.
//!
//! Two passes over the particles, so that results never depend on the number of threads:
//! 1. [`pairs`]: every particle i computes the contacts of its half-list pairs (i, j > i),
//!    updates their histories, sums their forces and torques on i onto its body force and
//!    keeps the force and the torque on j in the pair's slot (when all particles are of
//!    one material, the kernel runs on [`batch`]es of pairs, to the same bits);
//! 2. [`gather`]: every particle adds the slots of the pairs in which it is the second
//!    particle, then its wall contacts (computed there, [`walls`]; in batches too when
//!    every particle-wall contact has one material pair), and, when asked, takes the half
//!    kick of the integrator with the new force.
//!
//! Each particle's sum has one fixed order, whatever the threads: body force, its pairs
//! with higher indices (ascending), its pairs with lower indices (ascending), its walls.
//!
//! Pairs and walls not touching are skipped. (The previous version added their zero
//! force; that changes nothing: x + 0 = x for every x but -0, and no sum here is -0: a
//! torque sum starts at +0 and a force sum at the body force m g + F_fluid, neither -0,
//! and in round-to-nearest a sum is -0 only when both terms are.)

mod batch;
mod gather;
pub mod kernel;
mod pairs;
mod walls;

pub use kernel::{History, PairForce};

use super::contact::ContactLaw;
use super::material::TableView;
use super::neighbours::{Lists, NeighbourList};
use super::particles::{vec_bytes, Particles};
use super::phases::{Phase, Phases};
use super::rolling::RollingLaw;
use super::walls::Wall;
use crate::math::Vec3;
use std::time::Instant;

/// The force on the first particle of a touching pair, the torque on the second, and the
/// overlap (m, <= 0 at a touch without overlap). Valid where the pair is touching.
#[derive(Clone, Copy, Debug, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct PairSlot {
    pub force: Vec3,
    pub torque_j: Vec3,
    pub overlap: f64,
}

/// The force of a touching wall contact on its particle and the overlap (m).
#[derive(Clone, Copy, Debug, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct WallSlot {
    pub force: Vec3,
    pub overlap: f64,
}

/// Per-pair results of the last force evaluation (kept for outputs and energy).
#[derive(Clone, Debug, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ForceBuffers {
    /// In the order of the column lists (`lists.col_pairs`), so that pass 2 reads a
    /// particle's pairs as second one in a row (pass 1 writes them scattered, which does not
    /// stall it as scattered reads stalled pass 2); pair k's is [`Self::pair`]. Valid where
    /// the pair is touching.
    pairs: Vec<PairSlot>,
    /// 1 where the pair touches, in the order of `pairs`: set by pass 1 for the touching
    /// pairs only and cleared by pass 2 as it reads them, so all 0 between evaluations (not
    /// kept in checkpoints). Which pairs touch is `lists.touching`.
    #[cfg_attr(feature = "serde", serde(skip))]
    on: Vec<u8>,
    /// By wall candidate; valid where `lists.wall_touching` is set.
    pub walls: Vec<WallSlot>,
    /// Contact counts being made (swapped with the particles' at the end).
    contacts: Vec<u32>,
}

impl ForceBuffers {
    /// Bytes allocated by the buffers.
    pub fn memory_bytes(&self) -> usize {
        vec_bytes(&self.pairs)
            + vec_bytes(&self.on)
            + vec_bytes(&self.walls)
            + vec_bytes(&self.contacts)
    }

    /// The slot of pair k of `lists` (valid where `lists.touching[k]` is set); None before
    /// the first evaluation with these lists.
    pub fn pair(&self, lists: &Lists, k: usize) -> Option<&PairSlot> {
        let &at = lists.col_slot.get(k)?;
        self.pairs.get(at as usize)
    }
}

/// Everything the force loops read.
pub struct ForceContext<'a, L, R> {
    pub law: &'a L,
    pub rolling: &'a R,
    pub table: TableView<'a>,
    pub walls: &'a [Wall],
    pub dt: f64,
    /// Gravity (m/s^2): body force m g plus the particle's fluid force.
    pub gravity: Vec3,
}

// Copied into each piece, so the loops hold it in registers.
impl<L, R> Clone for ForceContext<'_, L, R> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<L, R> Copy for ForceContext<'_, L, R> {}

/// Forces, torques and contact counts of every particle (into `particles.force`,
/// `.torque`, `.contacts`), histories updated. `kick`: also the closing half kick
/// v += dt/2 F/m, w += dt/2 T/I with the new forces.
pub fn evaluate<L: ContactLaw, R: RollingLaw>(
    ctx: &ForceContext<L, R>,
    particles: &mut Particles,
    nl: &mut NeighbourList,
    out: &mut ForceBuffers,
    kick: bool,
    phases: &mut Phases,
) {
    let n = particles.len();
    out.pairs.resize(nl.lists.pair_count(), PairSlot::default());
    out.on.resize(nl.lists.pair_count(), 0);
    out.walls.resize(nl.lists.wall.len(), WallSlot::default());
    out.contacts.resize(n, 0);
    let start = Instant::now();
    pairs::evaluate(ctx, particles, &mut nl.lists, out);
    let start = phases.add(Phase::Pairs, start);
    gather::finish(ctx, particles, &mut nl.lists, out, kick);
    phases.add(Phase::Gather, start);
    std::mem::swap(&mut particles.contacts, &mut out.contacts);
}
