//! Geometric multigrid on the pressure grid, used as the preconditioner of conjugate
//! gradients (MGPCG).
//!
//! Levels: the cell grid, then grids coarsened by two along the axes of the smaller cells
//! ([`coarsen`], semi-coarsening where the cells are elongated) down to at most
//! [`COARSEST`] cells, which are solved exactly ([`dense`]). One application is a
//! V-cycle from a zero guess: [`SWEEPS`] red-black Gauss-Seidel sweeps (red then black)
//! before the coarse correction and as many in the reverse colour order after it, the
//! residual summed onto the coarse cells and the coarse correction copied back. Passes over
//! a level's arrays per cycle: the pre-smoothing sweeps (both colours in one pass, in place,
//! in blocks of planes on the threads, [`sweep`]; the first half-sweep against the zero
//! guess reading no neighbour), the residual computed and restricted in one pass, the
//! prolongation, the post-smoothing sweeps. With the
//! restriction the transpose of the prolongation, the post-smoother the adjoint of the
//! pre-smoother and an exact coarsest solve, the V-cycle is a symmetric positive definite
//! operator, as conjugate gradients requires.
//!
//! Every kernel computes each cell the same way on any number of threads ([`par`]), so
//! the preconditioner, and with [`super::par::dot`] the whole solve, does not depend on the
//! thread count.

mod coarsen;
mod dense;
mod stencil;
mod sweep;

use super::pressure::Operator;
use stencil::{Owned, Stencil};

/// Cells of the coarsest level at most (its dense factorisation costs n^3 / 6).
pub const COARSEST: usize = 256;

/// Gauss-Seidel sweeps (each a red and a black half-sweep) before and after the coarse
/// correction on every level. Two halve the conjugate gradient iterations of one (fluid
/// alone, relative residual 1e-10: 40x20x100 settling 24, 18, 18 -> 12, 9, 9; 100^3 dam
/// break 33, 21 -> 15, 10) for about 1.5x the cost of a cycle: 18% fewer instructions per
/// fluid step on 40x20x100 (callgrind), 0.71x the CPU time on 100^3. Three cost as much
/// as two, four more (BENCHMARKS.md).
pub const SWEEPS: usize = 2;

/// A coarse level and its work arrays.
struct Level {
    op: Owned,
    x: Vec<f64>,
    b: Vec<f64>,
}

/// The hierarchy below the pressure grid for one operator.
pub struct Multigrid {
    n: [usize; 3],
    inv_diag: Vec<f64>,
    levels: Vec<Level>,
    coarsest: dense::Dense,
}

fn fine_view<'a>(n: [usize; 3], op: &'a Operator, inv_diag: &'a [f64]) -> Stencil<'a> {
    Stencil {
        n,
        diag: &op.diag,
        up: [&op.up[0], &op.up[1], &op.up[2]],
        inv_diag,
    }
}

impl Multigrid {
    /// The levels of `op` on an `n` grid of cells of size `h`.
    pub fn new(n: [usize; 3], h: [f64; 3], op: &Operator) -> Self {
        let inv_diag = stencil::inverse(&op.diag);
        let mut levels: Vec<Level> = Vec::new();
        let fine = fine_view(n, op, &inv_diag);
        let (mut cells, mut h) = (fine.cells(), h);
        while cells > COARSEST {
            let prev = levels.last().map_or(fine, |l| l.op.view());
            let along = coarsen::coarsened_axes(prev.n, h);
            h = coarsen::coarse_size(h, along);
            let c = coarsen::operator(&prev, coarsen::coarse_dims(prev.n, along));
            cells = c.n[0] * c.n[1] * c.n[2];
            levels.push(Level {
                op: c,
                x: vec![0.0; cells],
                b: vec![0.0; cells],
            });
        }
        let coarsest = dense::Dense::factor(&levels.last().map_or(fine, |l| l.op.view()));
        Self {
            n,
            inv_diag,
            levels,
            coarsest,
        }
    }

    /// Levels including the pressure grid.
    pub fn depth(&self) -> usize {
        self.levels.len() + 1
    }

    /// z = M^-1 r: one V-cycle on A = `op` (the operator this hierarchy was built from).
    pub fn apply(&mut self, op: &Operator, r: &[f64], z: &mut [f64]) {
        let fine = fine_view(self.n, op, &self.inv_diag);
        cycle(fine, z, r, &mut self.levels, &self.coarsest);
    }
}

/// x = V-cycle(b) on level `a`, the coarser levels in `rest`.
fn cycle(a: Stencil, x: &mut [f64], b: &[f64], rest: &mut [Level], coarsest: &dense::Dense) {
    let Some((next, deeper)) = rest.split_first_mut() else {
        coarsest.solve(b, x);
        return;
    };
    for s in 0..SWEEPS {
        a.sweep(x, b, true, s == 0);
    }
    let Level { op, x: xc, b: bc } = next;
    coarsen::restrict_residual(&a, x, b, op.n, bc);
    cycle(op.view(), xc, bc, deeper, coarsest);
    coarsen::prolong_add(a.n, x, op.n, xc);
    for _ in 0..SWEEPS {
        a.sweep(x, b, false, false);
    }
}

#[cfg(test)]
mod tests;
