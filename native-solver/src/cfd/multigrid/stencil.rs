//! The 7-point operator of one grid level and its kernels: the residual of a cell, and the
//! branch-free rows that the residual and the sweep ([`super::sweep`]) take inside the grid.
//! Cells are red where i + j + k is even.

use crate::cfd::par;
pub(crate) use crate::cfd::sides::on_sides;
pub use crate::cfd::sides::{span, Sides};

/// A level's operator, borrowed: `up[a][c]` couples cell c to its +a neighbour (0 at the
/// +a end of the grid), `inv_diag` is 1 / diag (0 where diag is not positive: a cell
/// without equation keeps zero).
#[derive(Clone, Copy)]
pub struct Stencil<'a> {
    pub n: [usize; 3],
    pub diag: &'a [f64],
    pub up: [&'a [f64]; 3],
    pub inv_diag: &'a [f64],
}

/// An owned level operator.
#[derive(Clone, Debug, Default)]
pub struct Owned {
    pub n: [usize; 3],
    pub diag: Vec<f64>,
    pub up: [Vec<f64>; 3],
    pub inv_diag: Vec<f64>,
}

impl Owned {
    pub fn view(&self) -> Stencil<'_> {
        Stencil {
            n: self.n,
            diag: &self.diag,
            up: [&self.up[0], &self.up[1], &self.up[2]],
            inv_diag: &self.inv_diag,
        }
    }
}

/// 1 / diag where positive, else 0.
pub fn inverse(diag: &[f64]) -> Vec<f64> {
    par::collect(
        diag.len(),
        |c| if diag[c] > 0.0 { 1.0 / diag[c] } else { 0.0 },
    )
}

impl<'a> Stencil<'a> {
    pub fn cells(&self) -> usize {
        self.n[0] * self.n[1] * self.n[2]
    }

    /// sum over the neighbours of cell c (at x = i, row y, z) of coupling * x_nb, in the
    /// order -x, +x, -y, +y, -z, +z; `x` gives a cell's value.
    #[inline(always)]
    pub fn neighbours_by(
        &self,
        x: impl Fn(usize) -> f64,
        c: usize,
        i: usize,
        y: usize,
        z: usize,
    ) -> f64 {
        let (nx, sy) = (self.n[0], self.n[0]);
        let sz = self.n[0] * self.n[1];
        let mut v = 0.0;
        if i > 0 {
            v += self.up[0][c - 1] * x(c - 1);
        }
        if i + 1 < nx {
            v += self.up[0][c] * x(c + 1);
        }
        if y > 0 {
            v += self.up[1][c - sy] * x(c - sy);
        }
        if y + 1 < self.n[1] {
            v += self.up[1][c] * x(c + sy);
        }
        if z > 0 {
            v += self.up[2][c - sz] * x(c - sz);
        }
        if z + 1 < self.n[2] {
            v += self.up[2][c] * x(c + sz);
        }
        v
    }

    /// (b - A x) at cell c (at x = i, row y, z).
    #[inline(always)]
    pub fn residual_at(&self, x: &[f64], b: &[f64], c: usize, i: usize, y: usize, z: usize) -> f64 {
        b[c] - (self.diag[c] * x[c] - self.neighbours_by(|k| x[k], c, i, y, z))
    }

    /// The arrays around row (y, z) and which of its -y, +y, -z, +z neighbour rows exist
    /// ([`Sides`]), for rows of at least three cells (else None): their cells but the two
    /// x ends take the row kernels, the same sums without the tests. A missing
    /// neighbour row's slices are the row's own, never read.
    #[inline]
    pub fn row<'x, T>(
        &self,
        x: &'x [T],
        b: &'x [f64],
        y: usize,
        z: usize,
    ) -> Option<(Row<'x, T>, Sides)>
    where
        'a: 'x,
    {
        let (nx, ny, nz) = (self.n[0], self.n[1], self.n[2]);
        if nx <= 2 {
            return None;
        }
        let sides = Sides::of(y, z, ny, nz);
        let sz = nx * ny;
        let c = nx * (y + ny * z);
        let at = |v: &'x [T], c: usize| &v[c..c + nx];
        let up = |v: &'a [f64], c: usize| &v[c..c + nx];
        let below = |has: bool, stride: usize| if has { c - stride } else { c };
        let above = |has: bool, stride: usize| if has { c + stride } else { c };
        let [my, py, mz, pz] = sides.has();
        Some((
            Row {
                x: [
                    at(x, c),
                    at(x, below(my, nx)),
                    at(x, above(py, nx)),
                    at(x, below(mz, sz)),
                    at(x, above(pz, sz)),
                ],
                up: [
                    up(self.up[0], c),
                    up(self.up[1], below(my, nx)),
                    up(self.up[1], c),
                    up(self.up[2], below(mz, sz)),
                    up(self.up[2], c),
                ],
                diag: up(self.diag, c),
                inv_diag: up(self.inv_diag, c),
                b: &b[c..c + nx],
            },
            sides,
        ))
    }
}

/// A cell's value, read from a plain array or from the threads' shared one
/// ([`super::sweep`]).
pub trait Value {
    fn value(&self) -> f64;
}

impl Value for f64 {
    #[inline(always)]
    fn value(&self) -> f64 {
        *self
    }
}

/// One grid row ([`Stencil::row`]): x of the row and of its -y, +y, -z, +z neighbour rows,
/// the couplings to them (`up[0]` the row's +x ones, then -y, +y, -z, +z), and the row's
/// diagonal, inverse diagonal and right-hand side.
pub struct Row<'x, T> {
    pub x: [&'x [T]; 5],
    pub up: [&'x [f64]; 5],
    pub diag: &'x [f64],
    pub inv_diag: &'x [f64],
    pub b: &'x [f64],
}

impl<T: Value> Row<'_, T> {
    /// [`Stencil::neighbours_by`] of the row's first or last cell (i = 0 or nx - 1), whose
    /// -x or +x neighbour is missing, where the neighbour rows of `S` ([`Sides`]) exist: the
    /// same products added in the same order, with only the x tests.
    #[inline(always)]
    pub fn end_neighbours<const S: u8>(&self, i: usize) -> f64 {
        let (x, u, nx) = (&self.x, &self.up, self.b.len());
        let mut v = 0.0;
        if i > 0 {
            v += u[0][i - 1] * x[0][i - 1].value();
        }
        if i + 1 < nx {
            v += u[0][i] * x[0][i + 1].value();
        }
        for k in 1..5 {
            if S & (1 << (k - 1)) != 0 {
                v += u[k][i] * x[k][i].value();
            }
        }
        v
    }

    /// (b - A x) at the row's first or last cell, as [`Stencil::residual_at`].
    #[inline(always)]
    pub fn end_residual<const S: u8>(&self, i: usize) -> f64 {
        self.b[i] - (self.diag[i] * self.x[0][i].value() - self.end_neighbours::<S>(i))
    }
}

impl Row<'_, f64> {
    /// out[j] = (b - A x) at cell lo + j of the row, for cells 0 < lo + j < nx - 1: the
    /// terms of [`Stencil::residual_at`] in its order, without the tests, and with every
    /// array taken as a slice of out's length, so the loop has no bounds checks and
    /// vectorises.
    #[inline(always)]
    pub fn residuals<const S: u8>(&self, lo: usize, out: &mut [f64]) {
        let m = out.len();
        let (b, d, xc) = (
            span(self.b, lo, m),
            span(self.diag, lo, m),
            span(self.x[0], lo, m),
        );
        let (uw, xw) = (span(self.up[0], lo - 1, m), span(self.x[0], lo - 1, m));
        let (ue, xe) = (span(self.up[0], lo, m), span(self.x[0], lo + 1, m));
        let side = |k: usize| (span(self.up[k], lo, m), span(self.x[k], lo, m));
        let ((us, xs), (un, xn)) = (side(1), side(2));
        let ((ub, xb), (ut, xt)) = (side(3), side(4));
        for (j, o) in out.iter_mut().enumerate() {
            let mut v = 0.0;
            v += uw[j] * xw[j];
            v += ue[j] * xe[j];
            if S & 1 != 0 {
                v += us[j] * xs[j];
            }
            if S & 2 != 0 {
                v += un[j] * xn[j];
            }
            if S & 4 != 0 {
                v += ub[j] * xb[j];
            }
            if S & 8 != 0 {
                v += ut[j] * xt[j];
            }
            *o = b[j] - (d[j] * xc[j] - v);
        }
    }
}
