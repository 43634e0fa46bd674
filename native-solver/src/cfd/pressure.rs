//! The pressure equation of the projection and its solver.
//!
//! The 7-point operator sum_f c_f (p_j - p_nb) on the cell grid is symmetric positive
//! (semi-)definite; it is solved by conjugate gradients preconditioned with the diagonal
//! incomplete Cholesky factorisation (DIC, as OpenFOAM's `PCG` + `DIC`). Without any fixed
//! pressure face the operator is singular: the right-hand side is made mean-free and
//! cell 0 pinned, which selects the solution with p_0 = 0 exactly.

use super::grid::Grid;

/// The operator: diagonal and the coupling to the +x, +y, +z neighbour of each cell.
#[derive(Clone, Debug, Default)]
pub struct Operator {
    pub diag: Vec<f64>,
    pub up: [Vec<f64>; 3],
}

impl Operator {
    pub fn zeros(cells: usize) -> Self {
        Self {
            diag: vec![0.0; cells],
            up: [vec![0.0; cells], vec![0.0; cells], vec![0.0; cells]],
        }
    }

    fn strides(grid: &Grid) -> [usize; 3] {
        [1, grid.n[0], grid.n[0] * grid.n[1]]
    }

    /// y = A x.
    pub fn apply(&self, grid: &Grid, x: &[f64], y: &mut [f64]) {
        let s = Self::strides(grid);
        for j in 0..x.len() {
            y[j] = self.diag[j] * x[j];
        }
        for a in 0..3 {
            let up = &self.up[a];
            for j in 0..x.len() {
                let c = up[j];
                if c != 0.0 {
                    let n = j + s[a];
                    y[j] -= c * x[n];
                    y[n] -= c * x[j];
                }
            }
        }
    }
}

/// Outcome of a solve.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SolveStats {
    pub iterations: usize,
    /// Final residual 2-norm over the right-hand side 2-norm.
    pub relative_residual: f64,
    pub converged: bool,
}

/// Solves A p = b in place (p holds the initial guess). `singular`: no fixed pressure.
pub fn solve(
    grid: &Grid,
    op: &mut Operator,
    b: &mut [f64],
    p: &mut [f64],
    singular: bool,
    tolerance: f64,
    max_iterations: usize,
) -> SolveStats {
    let n = b.len();
    if singular {
        pin(op, b);
    }
    let dic = Dic::factor(grid, op);
    let precondition = |r: &[f64], z: &mut [f64]| dic.apply(op, r, z);
    let dot = |x: &[f64], y: &[f64]| x.iter().zip(y).map(|(a, b)| a * b).sum::<f64>();
    let bnorm = dot(b, b).sqrt();
    let mut r = vec![0.0; n];
    op.apply(grid, p, &mut r);
    for j in 0..n {
        r[j] = b[j] - r[j];
    }
    let mut stats = SolveStats::default();
    if bnorm == 0.0 {
        p.iter_mut().for_each(|x| *x = 0.0);
        stats.converged = true;
        return stats;
    }
    let mut rnorm = dot(&r, &r).sqrt();
    if rnorm <= tolerance * bnorm {
        stats.relative_residual = rnorm / bnorm;
        stats.converged = true;
        return stats;
    }
    let mut z = vec![0.0; n];
    precondition(&r, &mut z);
    let mut d = z.clone();
    let mut rz = dot(&r, &z);
    let mut q = vec![0.0; n];
    for it in 1..=max_iterations {
        op.apply(grid, &d, &mut q);
        let dq = dot(&d, &q);
        if dq <= 0.0 {
            break;
        }
        let alpha = rz / dq;
        for j in 0..n {
            p[j] += alpha * d[j];
            r[j] -= alpha * q[j];
        }
        rnorm = dot(&r, &r).sqrt();
        stats.iterations = it;
        if rnorm <= tolerance * bnorm {
            stats.converged = true;
            break;
        }
        precondition(&r, &mut z);
        let rz_new = dot(&r, &z);
        let beta = rz_new / rz;
        rz = rz_new;
        for j in 0..n {
            d[j] = z[j] + beta * d[j];
        }
    }
    stats.relative_residual = rnorm / bnorm;
    stats
}

/// Makes the singular (all-Neumann) system solvable: a mean-free right-hand side, and cell
/// 0 pinned by doubling its diagonal (so its solution is p_0 = 0).
fn pin(op: &mut Operator, b: &mut [f64]) {
    let mean = b.iter().sum::<f64>() / b.len() as f64;
    b.iter_mut().for_each(|x| *x -= mean);
    op.diag[0] *= 2.0;
    if op.diag[0] == 0.0 {
        op.diag[0] = 1.0;
    }
}

/// The diagonal incomplete Cholesky preconditioner: the modified diagonal's inverse.
struct Dic {
    dinv: Vec<f64>,
    strides: [usize; 3],
}

impl Dic {
    fn factor(grid: &Grid, op: &Operator) -> Self {
        let n = op.diag.len();
        let s = Operator::strides(grid);
        let mut dinv = vec![0.0; n];
        for j in 0..n {
            let mut d = op.diag[j];
            for a in 0..3 {
                if j >= s[a] {
                    let l = j - s[a];
                    let c = op.up[a][l];
                    if c != 0.0 {
                        d -= c * c * dinv[l];
                    }
                }
            }
            dinv[j] = if d > 0.0 { 1.0 / d } else { 0.0 };
        }
        Self { dinv, strides: s }
    }

    /// z = M^-1 r: the forward then the backward substitution.
    fn apply(&self, op: &Operator, r: &[f64], z: &mut [f64]) {
        let (n, s, dinv) = (r.len(), self.strides, &self.dinv);
        for j in 0..n {
            let mut v = r[j];
            for a in 0..3 {
                if j >= s[a] {
                    let l = j - s[a];
                    v += op.up[a][l] * z[l];
                }
            }
            z[j] = v * dinv[j];
        }
        for j in (0..n).rev() {
            let mut v = 0.0;
            for a in 0..3 {
                let u = j + s[a];
                if u < n {
                    v += op.up[a][j] * z[u];
                }
            }
            z[j] += dinv[j] * v;
        }
    }
}
