//! The void fraction of each fluid cell and the weight of each particle in each cell
//! (paper section 2.4). Both methods give the cell fractions `eps_j = 1 - v_p,j / v_c` and
//! the weights `w_ij` of Eq. 10, with sum_j w_ij = 1 for every particle.
//! - [`centre`]: a particle counts wholly in the cell holding its centre (w = 1 or 0).
//! - [`divided`]: the exact volume of the sphere in every cell it overlaps.

pub mod centre;
pub mod divided;
pub mod overlap;
#[cfg(test)]
mod overlap_quadrature;

use crate::cfd::grid::Grid;
use crate::math::Vec3;

#[cfg(feature = "parallel")]
use rayon::prelude::*;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VoidFractionMethod {
    Centre,
    Divided,
}

impl VoidFractionMethod {
    pub fn name(&self) -> &'static str {
        match self {
            VoidFractionMethod::Centre => "centre",
            VoidFractionMethod::Divided => "divided",
        }
    }
}

/// The cells a particle is spread over, with its weights (compressed rows).
#[derive(Clone, Debug, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Weights {
    /// Particle k owns entries offsets[k]..offsets[k + 1].
    pub offsets: Vec<usize>,
    pub cells: Vec<u32>,
    pub weights: Vec<f64>,
    /// The cell holding each particle's centre (where it reads the fluid).
    pub centre_cell: Vec<u32>,
}

impl Weights {
    pub fn of(&self, k: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        let r = self.offsets[k]..self.offsets[k + 1];
        self.cells[r.clone()]
            .iter()
            .zip(&self.weights[r])
            .map(|(&c, &w)| (c as usize, w))
    }
}

/// Void fraction field and weights for one particle configuration.
#[derive(Clone, Debug, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct VoidFraction {
    /// Void fraction per cell, floored at `void_fraction_min`.
    pub eps: Vec<f64>,
    /// Solid volume per cell (m^3), before the floor.
    pub solid: Vec<f64>,
    pub weights: Weights,
    /// Cells whose void fraction was raised to the floor.
    pub floored: usize,
}

/// Per-particle cell volumes (cell index, volume of the particle in it).
pub(crate) type Pieces = Vec<(u32, f64)>;

/// Computes the void fraction of every cell for particles at `pos` with radii `radius`.
pub fn compute(
    method: VoidFractionMethod,
    grid: &Grid,
    pos: &[Vec3],
    radius: &[f64],
    floor: f64,
) -> VoidFraction {
    let piece = |k: usize| -> Pieces {
        match method {
            VoidFractionMethod::Centre => centre::pieces(grid, &pos[k], radius[k]),
            VoidFractionMethod::Divided => divided::pieces(grid, &pos[k], radius[k]),
        }
    };
    #[cfg(feature = "parallel")]
    let pieces: Vec<Pieces> = (0..pos.len())
        .into_par_iter()
        .with_min_len(256)
        .map(piece)
        .collect();
    #[cfg(not(feature = "parallel"))]
    let pieces: Vec<Pieces> = (0..pos.len()).map(piece).collect();

    let cells = grid.cells();
    let mut solid = vec![0.0; cells];
    let mut w = Weights {
        offsets: Vec::with_capacity(pos.len() + 1),
        ..Default::default()
    };
    w.offsets.push(0);
    for (k, list) in pieces.iter().enumerate() {
        let centre = grid.idx(grid.cell_of(&pos[k])) as u32;
        w.centre_cell.push(centre);
        let total: f64 = list.iter().map(|p| p.1).sum();
        if total > 0.0 {
            for &(c, v) in list {
                solid[c as usize] += v;
                w.cells.push(c);
                w.weights.push(v / total);
            }
        } else {
            // Wholly outside the grid (it is about to be removed): read the nearest cell.
            w.cells.push(centre);
            w.weights.push(1.0);
        }
        w.offsets.push(w.cells.len());
    }
    let vc = grid.cell_volume();
    let mut floored = 0;
    let eps = solid
        .iter()
        .map(|s| {
            let e = 1.0 - s / vc;
            if e < floor {
                floored += 1;
                floor
            } else {
                e
            }
        })
        .collect();
    VoidFraction {
        eps,
        solid,
        weights: w,
        floored,
    }
}

/// The void fraction field the fluid itself is given (both modes): 1 for one-way coupling;
/// otherwise the volume the particles occupy, which is `vf` for the divided method. The
/// centre method's field jumps by a whole particle volume when a centre crosses a face, and
/// in the continuity equation that jump asks the fluid to move it in one step (a 5 m/s spike
/// in the consolidation column): its fluid gets the divided volumes, and the centre method
/// governs what the particles read and how their forces are spread.
pub fn fluid_field(
    method: VoidFractionMethod,
    two_way: bool,
    grid: &Grid,
    pos: &[Vec3],
    radius: &[f64],
    floor: f64,
    vf: &VoidFraction,
) -> Vec<f64> {
    match (two_way, method) {
        (false, _) => vec![1.0; grid.cells()],
        (true, VoidFractionMethod::Centre) => {
            compute(VoidFractionMethod::Divided, grid, pos, radius, floor).eps
        }
        (true, VoidFractionMethod::Divided) => vf.eps.clone(),
    }
}

/// Void fraction a lone particle at `x` makes in the cell holding its centre: what the
/// fluid there reads (the single-particle references use it).
pub fn lone_particle_eps(
    method: VoidFractionMethod,
    grid: &Grid,
    x: &Vec3,
    r: f64,
    floor: f64,
) -> f64 {
    // Only the centre cell's volume: the same number as its entry in `pieces`, without
    // the other cells' overlaps (the settling reference asks this at every step of its
    // trajectory).
    let s = match method {
        VoidFractionMethod::Centre => centre::pieces(grid, x, r)[0].1,
        VoidFractionMethod::Divided => divided::volume_in(grid, x, r, grid.cell_of(x)),
    };
    (1.0 - s / grid.cell_volume()).max(floor)
}
