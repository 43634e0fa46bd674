//! O(N) neighbour search: a cell grid builds Verlet lists with a skin.
//!
//! Pairs whose surfaces are closer than `skin` are listed; the lists stay valid until some
//! particle has moved more than skin/2 since the build (checked by the integrator's drift,
//! [`NeighbourList::moved_too_far`]), so they are rebuilt only when the skin is used up.
//! At each build the particles are put in cell order (neighbours sit close in memory) and
//! the contact histories (tangential displacement, rolling torque) move with their pairs.
//!
//! The lists are a half list in CSR form (each pair once, under its lower index, partners
//! ascending) with its transpose (the pairs in which a particle is the second one), and
//! the histories are stored with the pairs, so the force loop reads them in list order.
//! Particle-wall candidates are listed the same way. Nothing is allocated between builds;
//! a build reuses the buffers of the one before (on more than one thread, the search's
//! pieces also list their pairs in lists of their own, joined into the build's).

mod cells;
mod search;
mod transfer;

use std::collections::HashMap;
use std::time::Instant;

use super::particles::{vec_bytes, Particles};
use super::phases::{Phase, Phases};
use super::walls::Wall;
use crate::math::{Aabb, Vec3};

/// No particle (an index that is not one).
pub const NONE: u32 = u32::MAX;

/// The lists of one build, with the state each pair carries between steps.
#[derive(Clone, Debug, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Lists {
    /// Pairs with first particle i: `row[i]..row[i + 1]`; their second particles
    /// `partner[k] > i`, ascending.
    pub row: Vec<u32>,
    pub partner: Vec<u32>,
    /// Pairs with second particle i: `col_pairs[col[i]..col[i + 1]]`, ascending.
    pub col: Vec<u32>,
    pub col_pairs: Vec<u32>,
    /// Where pair k is in `col_pairs` (its inverse): pair k's force slot is
    /// `ForceBuffers::pairs[col_slot[k]]` (read it with `ForceBuffers::pair`). Not public:
    /// pass 1's threads write the slots through it unchecked for overlap, so it must stay
    /// the permutation that the build made.
    pub(crate) col_slot: Vec<u32>,
    /// The first particle of pair k (the i of `row[i] <= k < row[i + 1]`), and the second
    /// particle of the pair at each place of `col_pairs` (`partner[col_pairs[q]]`): the
    /// force passes run over a piece's pairs in one loop with them, rather than in one
    /// loop per particle, whose end (after 0 to 10 pairs, in no pattern) the processor
    /// mispredicts about once a particle.
    pub first: Vec<u32>,
    pub col_second: Vec<u32>,
    /// 1 where the pair touched at the last force evaluation (its history is live), else 0.
    pub touching: Vec<u8>,
    /// Tangential elastic displacement of the first particle relative to the second (m).
    pub shear: Vec<Vec3>,
    /// Rolling spring torque on the first particle (N m); empty unless the rolling model
    /// keeps one (EPSD).
    pub roll: Vec<Vec3>,
    /// Wall candidates of particle i: `wall_row[i]..wall_row[i + 1]`, walls `wall[k]`.
    pub wall_row: Vec<u32>,
    pub wall: Vec<u16>,
    /// The particle of each candidate (as `first` for the pairs).
    pub wall_particle: Vec<u32>,
    pub wall_touching: Vec<u8>,
    pub wall_shear: Vec<Vec3>,
    pub wall_roll: Vec<Vec3>,
}

impl Lists {
    pub fn pair_count(&self) -> usize {
        self.partner.len()
    }

    /// Every pair: (pair index, first particle, second particle).
    pub fn pairs(&self) -> impl Iterator<Item = (usize, usize, usize)> + '_ {
        self.row.windows(2).enumerate().flat_map(move |(i, w)| {
            (w[0] as usize..w[1] as usize).map(move |k| (k, i, self.partner[k] as usize))
        })
    }

    /// Every wall candidate: (candidate index, particle, wall).
    pub fn wall_pairs(&self) -> impl Iterator<Item = (usize, usize, usize)> + '_ {
        self.wall_row
            .windows(2)
            .enumerate()
            .flat_map(move |(i, w)| {
                (w[0] as usize..w[1] as usize).map(move |k| (k, i, self.wall[k] as usize))
            })
    }

    fn memory_bytes(&self) -> usize {
        vec_bytes(&self.row)
            + vec_bytes(&self.partner)
            + vec_bytes(&self.col)
            + vec_bytes(&self.col_pairs)
            + vec_bytes(&self.col_slot)
            + vec_bytes(&self.first)
            + vec_bytes(&self.col_second)
            + vec_bytes(&self.touching)
            + vec_bytes(&self.shear)
            + vec_bytes(&self.roll)
            + vec_bytes(&self.wall_row)
            + vec_bytes(&self.wall)
            + vec_bytes(&self.wall_particle)
            + vec_bytes(&self.wall_touching)
            + vec_bytes(&self.wall_shear)
            + vec_bytes(&self.wall_roll)
    }
}

/// Buffers a build works in.
#[derive(Clone, Debug, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
struct Scratch {
    cells: cells::CellOrder,
    /// Index at the previous build of each particle (NONE: inserted since).
    old_of: Vec<u32>,
    old_of_sorted: Vec<u32>,
    #[cfg_attr(feature = "serde", serde(default))]
    counts: Vec<u32>,
    /// Near walls of each particle at a build, one bit each.
    #[cfg_attr(feature = "serde", serde(default))]
    wall_masks: Vec<u64>,
    from: Vec<u32>,
}

/// Verlet lists of particle pairs and particle-wall pairs, with their histories.
#[derive(Clone, Debug, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct NeighbourList {
    pub skin: f64,
    pub lists: Lists,
    /// The lists of the previous build (histories are looked up there, buffers reused).
    old: Lists,
    scratch: Scratch,
    /// Keep a rolling history per pair (EPSD).
    roll_history: bool,
    pos_at_build: Vec<Vec3>,
    /// Particle ids in index order at the last build: removals and insertions change the
    /// indices before the next build, ids do not.
    ids_at_build: Vec<u64>,
    pub builds: u64,
}

impl NeighbourList {
    /// Lists with a skin (m); `roll_history`: the rolling model keeps a torque per contact.
    pub fn new(skin: f64, roll_history: bool) -> Self {
        Self {
            skin,
            roll_history,
            ..Default::default()
        }
    }

    /// Were the lists built for `n` particles? (If not, they are stale whatever the
    /// positions.)
    pub fn built_for(&self, n: usize) -> bool {
        self.pos_at_build.len() == n
    }

    /// Has one of the particles `from..from + x.len()`, now at `x`, used up half the skin
    /// since the last build? Every particle is looked at (no early exit: the loop
    /// vectorises). The lists must be [`built_for`](Self::built_for) them.
    #[inline(always)]
    pub fn moved_too_far(&self, x: &[Vec3], from: usize) -> bool {
        let lim2 = (0.5 * self.skin).powi(2);
        x.iter()
            .zip(&self.pos_at_build[from..from + x.len()])
            .fold(false, |far, (p, q)| far | ((p - q).norm_squared() > lim2))
    }

    /// Rebuilds the lists, reordering `particles` by cell. Histories follow their pairs.
    pub fn rebuild(
        &mut self,
        particles: &mut Particles,
        walls: &[Wall],
        domain: &Aabb,
        phases: &mut Phases,
    ) {
        let n = particles.len();
        self.map_to_last_build(&particles.id);
        let start = Instant::now();
        let grid = cells::CellGrid::new(domain, 2.0 * particles.max_radius() + self.skin, n);
        let sc = &mut self.scratch;
        sc.cells.sort(&grid, &particles.pos);
        sc.old_of_sorted.clear();
        if sc.cells.is_identity() {
            sc.old_of_sorted.extend_from_slice(&sc.old_of);
        } else {
            particles.permute(&sc.cells.order);
            let old_of = &sc.old_of;
            sc.old_of_sorted
                .extend(sc.cells.order.iter().map(|&k| old_of[k as usize]));
        }
        let start = phases.add(Phase::ListsSort, start);
        std::mem::swap(&mut self.lists, &mut self.old);
        let l = &mut self.lists;
        let space = search::Space {
            grid: &grid,
            cells: &sc.cells,
            p: particles,
            skin: self.skin,
        };
        search::pairs(&space, &mut sc.counts, l);
        let start = phases.add(Phase::ListsSearch, start);
        let old = &self.old;
        transfer::sources(old, &sc.old_of_sorted, &l.row, &l.partner, &mut sc.from);
        let pairs = transfer::Histories {
            touching: &old.touching,
            shear: &old.shear,
            roll: &old.roll,
        };
        l.roll.clear();
        let roll = self.roll_history.then_some(&mut l.roll);
        transfer::carry(&sc.from, &pairs, &mut l.touching, &mut l.shear, roll);
        let start = phases.add(Phase::ListsHistories, start);
        self.list_walls(particles, walls);
        phases.add(Phase::ListsWalls, start);
        self.pos_at_build.clear();
        self.pos_at_build.extend_from_slice(&particles.pos);
        self.ids_at_build.clear();
        self.ids_at_build.extend_from_slice(&particles.id);
        self.builds += 1;
    }

    /// The wall candidates of the particles, now in cell order, with their histories
    /// carried from the previous lists (part of [`Self::rebuild`]).
    fn list_walls(&mut self, particles: &Particles, walls: &[Wall]) {
        let (sc, l, old) = (&mut self.scratch, &mut self.lists, &self.old);
        search::walls(
            particles,
            walls,
            self.skin,
            &mut sc.counts,
            &mut sc.wall_masks,
            &mut l.wall_row,
            &mut l.wall,
        );
        search::owners(&l.wall_row, &mut l.wall_particle);
        transfer::wall_sources(old, &sc.old_of_sorted, &l.wall_row, &l.wall, &mut sc.from);
        let histories = transfer::Histories {
            touching: &old.wall_touching,
            shear: &old.wall_shear,
            roll: &old.wall_roll,
        };
        l.wall_roll.clear();
        let roll = self.roll_history.then_some(&mut l.wall_roll);
        transfer::carry(
            &sc.from,
            &histories,
            &mut l.wall_touching,
            &mut l.wall_shear,
            roll,
        );
    }

    /// `scratch.old_of`: the index at the last build of each particle (by id).
    fn map_to_last_build(&mut self, ids: &[u64]) {
        let old_of = &mut self.scratch.old_of;
        old_of.clear();
        if ids == self.ids_at_build.as_slice() {
            old_of.extend(0..ids.len() as u32);
            return;
        }
        let index: HashMap<u64, u32> = self
            .ids_at_build
            .iter()
            .enumerate()
            .map(|(k, &id)| (id, k as u32))
            .collect();
        old_of.extend(ids.iter().map(|id| index.get(id).copied().unwrap_or(NONE)));
    }

    /// Bytes allocated by the lists and their buffers.
    pub fn memory_bytes(&self) -> usize {
        let sc = &self.scratch;
        self.lists.memory_bytes()
            + self.old.memory_bytes()
            + sc.cells.memory_bytes()
            + vec_bytes(&sc.old_of)
            + vec_bytes(&sc.old_of_sorted)
            + vec_bytes(&sc.counts)
            + vec_bytes(&sc.wall_masks)
            + vec_bytes(&sc.from)
            + vec_bytes(&self.pos_at_build)
            + vec_bytes(&self.ids_at_build)
    }
}
