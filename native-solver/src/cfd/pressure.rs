//! The pressure equation of the projection and its solver.
//!
//! The 7-point operator sum_f c_f (p_j - p_nb) on the cell grid is symmetric positive
//! (semi-)definite; it is solved by conjugate gradients preconditioned with a geometric
//! multigrid V-cycle ([`PressureSolver::Multigrid`], see [`super::multigrid`]) or with the
//! diagonal incomplete Cholesky factorisation ([`PressureSolver::PcgDic`], as OpenFOAM's
//! `PCG` + `DIC`). Both stop at the same relative residual. Without any fixed pressure
//! face the operator is singular: the right-hand side is made mean-free and cell 0
//! pinned, which selects the solution with p_0 = 0 exactly.
//!
//! The PCG/DIC path takes its dot products left to right, as it always did, so its
//! results are those of the earlier sequential solver to the last bit; the multigrid path
//! takes them chunk by chunk ([`par::dot`]), so neither depends on the thread count.

use super::grid::Grid;
use super::multigrid::Multigrid;
use super::par;
use super::sides::{on_sides, span, Sides};

/// The preconditioner of the pressure solve (`fluid.pressure_solver`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum PressureSolver {
    /// Conjugate gradients with a geometric multigrid V-cycle (MGPCG).
    #[default]
    Multigrid,
    /// Conjugate gradients with the diagonal incomplete Cholesky factorisation.
    PcgDic,
}

impl PressureSolver {
    pub fn module(self) -> &'static str {
        match self {
            PressureSolver::Multigrid => "pressure:mgpcg",
            PressureSolver::PcgDic => "pressure:pcg_dic",
        }
    }
}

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

    /// y = A x, cell by cell: diag x less the -x, +x, -y, +y, -z, +z neighbours' terms in
    /// that order (the order the earlier face-by-face loop added them in); a row's cells
    /// but its x ends by [`apply_row`].
    pub fn apply(&self, grid: &Grid, x: &[f64], y: &mut [f64]) {
        let n = grid.n;
        let s = Self::strides(grid);
        let (u0, u1, u2) = (&self.up[0], &self.up[1], &self.up[2]);
        par::rows(n, y, |row, j, k, out| {
            let base = row * n[0];
            let generic = |i: usize| {
                let c = base + i;
                let mut v = self.diag[c] * x[c];
                if i > 0 {
                    v -= u0[c - 1] * x[c - 1];
                }
                if i + 1 < n[0] {
                    v -= u0[c] * x[c + 1];
                }
                if j > 0 {
                    v -= u1[c - s[1]] * x[c - s[1]];
                }
                if j + 1 < n[1] {
                    v -= u1[c] * x[c + s[1]];
                }
                if k > 0 {
                    v -= u2[c - s[2]] * x[c - s[2]];
                }
                if k + 1 < n[2] {
                    v -= u2[c] * x[c + s[2]];
                }
                v
            };
            if n[0] > 2 {
                on_sides!(
                    Sides::of(j, k, n[1], n[2]),
                    apply_row(self, x, base, s, out)
                );
                out[0] = generic(0);
                out[n[0] - 1] = generic(n[0] - 1);
            } else {
                for (i, o) in out.iter_mut().enumerate() {
                    *o = generic(i);
                }
            }
        });
    }
}

/// (A x) on cells 0 < i < nx - 1 of the row starting at cell `base`, whose neighbour rows
/// are `S` ([`Sides`]): [`Operator::apply`]'s terms in its order, without the tests. Every
/// array is taken as a slice of the row's inner cells, all of one length, so the loop has
/// no bounds checks and vectorises (each cell's products and differences as before: the
/// same bits).
#[inline(always)]
fn apply_row<const S: u8>(op: &Operator, x: &[f64], base: usize, s: [usize; 3], out: &mut [f64]) {
    let nx = out.len();
    let (c0, m) = (base + 1, nx - 2);
    // The first inner cell of a neighbour row; a missing one is never read, and its
    // slices are the row's own.
    let nb = |has: bool, at: usize| if has { at } else { c0 };
    let [u0, u1, u2] = [&op.up[0][..], &op.up[1][..], &op.up[2][..]];
    let o = &mut out[1..nx - 1];
    let (d, xc) = (span(&op.diag, c0, m), span(x, c0, m));
    let (uw, xw) = (span(u0, c0 - 1, m), span(x, c0 - 1, m));
    let (ue, xe) = (span(u0, c0, m), span(x, c0 + 1, m));
    let ys = nb(S & 1 != 0, c0.wrapping_sub(s[1]));
    let (us, xs) = (span(u1, ys, m), span(x, ys, m));
    let (un, xn) = (span(u1, c0, m), span(x, nb(S & 2 != 0, c0 + s[1]), m));
    let zs = nb(S & 4 != 0, c0.wrapping_sub(s[2]));
    let (ub, xb) = (span(u2, zs, m), span(x, zs, m));
    let (ut, xt) = (span(u2, c0, m), span(x, nb(S & 8 != 0, c0 + s[2]), m));
    for k in 0..m {
        let mut v = d[k] * xc[k];
        v -= uw[k] * xw[k];
        v -= ue[k] * xe[k];
        if S & 1 != 0 {
            v -= us[k] * xs[k];
        }
        if S & 2 != 0 {
            v -= un[k] * xn[k];
        }
        if S & 4 != 0 {
            v -= ub[k] * xb[k];
        }
        if S & 8 != 0 {
            v -= ut[k] * xt[k];
        }
        o[k] = v;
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
#[allow(clippy::too_many_arguments)]
pub fn solve(
    grid: &Grid,
    op: &mut Operator,
    b: &mut [f64],
    p: &mut [f64],
    singular: bool,
    tolerance: f64,
    max_iterations: usize,
    solver: PressureSolver,
) -> SolveStats {
    if singular {
        pin(op, b);
    }
    let op = &*op;
    let limits = (tolerance, max_iterations);
    match solver {
        PressureSolver::PcgDic => {
            let dic = Dic::factor(grid, op);
            let pre = |r: &[f64], z: &mut [f64]| dic.apply(op, r, z);
            cg(grid, op, b, p, limits, pre, Dot::Ordered)
        }
        PressureSolver::Multigrid => {
            let mut mg = Multigrid::new(grid.n, grid.h, op);
            let pre = |r: &[f64], z: &mut [f64]| mg.apply(op, r, z);
            cg(grid, op, b, p, limits, pre, Dot::Chunked)
        }
    }
}

/// How conjugate gradients takes its dot products.
#[derive(Clone, Copy)]
enum Dot {
    /// Left to right over the whole vectors (the PCG/DIC path's, as it always did).
    Ordered,
    /// By [`par::dot`]'s chunks, the update of p and r fused with r.r in one pass.
    Chunked,
}

impl Dot {
    fn dot(self, x: &[f64], y: &[f64]) -> f64 {
        match self {
            Dot::Ordered => x.iter().zip(y).map(|(a, b)| a * b).sum::<f64>(),
            Dot::Chunked => par::dot(x, y),
        }
    }

    /// p += alpha d, r -= alpha q; returns r.r. Chunked: one pass, each chunk's r.r summed
    /// left to right as [`par::dot`] sums it, so the same number as the three passes.
    fn update(self, p: &mut [f64], r: &mut [f64], d: &[f64], q: &[f64], alpha: f64) -> f64 {
        match self {
            Dot::Ordered => {
                axpy(p, alpha, d);
                axpy(r, -alpha, q);
                self.dot(r, r)
            }
            Dot::Chunked => par::update2(p, r, |st, cp, cr| {
                let (d, q) = (&d[st..st + cp.len()], &q[st..st + cr.len()]);
                for (v, w) in cp.iter_mut().zip(d) {
                    *v += alpha * w;
                }
                cr.iter_mut()
                    .zip(q)
                    .map(|(v, w)| {
                        *v += -alpha * w;
                        *v * *v
                    })
                    .sum::<f64>()
            }),
        }
    }
}

/// x += s y.
fn axpy(x: &mut [f64], s: f64, y: &[f64]) {
    par::chunks(x, par::PIECE, |st, ch| {
        for (k, v) in ch.iter_mut().enumerate() {
            *v += s * y[st + k];
        }
    });
}

/// Preconditioned conjugate gradients from the guess in p, to |r| <= tolerance |b|.
fn cg(
    grid: &Grid,
    op: &Operator,
    b: &[f64],
    p: &mut [f64],
    (tolerance, max_iterations): (f64, usize),
    mut precondition: impl FnMut(&[f64], &mut [f64]),
    how: Dot,
) -> SolveStats {
    let dot = |x: &[f64], y: &[f64]| how.dot(x, y);
    let n = b.len();
    let bnorm = dot(b, b).sqrt();
    let mut r = vec![0.0; n];
    op.apply(grid, p, &mut r);
    par::chunks(&mut r, par::PIECE, |st, ch| {
        for (k, v) in ch.iter_mut().enumerate() {
            *v = b[st + k] - *v;
        }
    });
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
        rnorm = how.update(p, &mut r, &d, &q, alpha).sqrt();
        stats.iterations = it;
        if rnorm <= tolerance * bnorm {
            stats.converged = true;
            break;
        }
        precondition(&r, &mut z);
        let rz_new = dot(&r, &z);
        let beta = rz_new / rz;
        rz = rz_new;
        par::chunks(&mut d, par::PIECE, |st, ch| {
            for (k, v) in ch.iter_mut().enumerate() {
                *v = z[st + k] + beta * *v;
            }
        });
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
