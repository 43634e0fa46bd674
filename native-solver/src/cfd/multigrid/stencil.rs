//! The 7-point operator of one grid level and its kernels: the residual of a cell and the
//! in-place red-black Gauss-Seidel sweep. Cells are red where i + j + k is even.

use std::cell::Cell;

use crate::cfd::par;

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
    fn neighbours_by(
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

    /// The arrays around row (y, z) where the row has neighbours on all four sides in y
    /// and z (and at least three cells), else None: its cells but the two x ends take the
    /// branch-free [`Row::neighbours`].
    #[inline]
    pub fn inner_row<'x, T>(
        &self,
        x: &'x [T],
        b: &'x [f64],
        y: usize,
        z: usize,
    ) -> Option<Row<'x, T>>
    where
        'a: 'x,
    {
        let (nx, ny, nz) = (self.n[0], self.n[1], self.n[2]);
        if !(y > 0 && y + 1 < ny && z > 0 && z + 1 < nz && nx > 2) {
            return None;
        }
        let sz = nx * ny;
        let c = nx * (y + ny * z);
        let at = |v: &'x [T], c: usize| &v[c..c + nx];
        let up = |v: &'a [f64], c: usize| &v[c..c + nx];
        Some(Row {
            x: [
                at(x, c),
                at(x, c - nx),
                at(x, c + nx),
                at(x, c - sz),
                at(x, c + sz),
            ],
            up: [
                up(self.up[0], c),
                up(self.up[1], c - nx),
                up(self.up[1], c),
                up(self.up[2], c - sz),
                up(self.up[2], c),
            ],
            diag: up(self.diag, c),
            inv_diag: up(self.inv_diag, c),
            b: &b[c..c + nx],
        })
    }

    /// Relaxes the cells of `colour` (0 red, 1 black) in plane z, in place: each reads only
    /// cells of the other colour, so the order within the plane does not matter. Rows
    /// inside the grid in y and z take [`Row`]'s branch-free sum but for their x ends.
    fn relax_plane(&self, x: &mut [f64], b: &[f64], z: usize, colour: usize) {
        let (nx, ny) = (self.n[0], self.n[1]);
        let x = Cell::from_mut(x).as_slice_of_cells();
        let get = |k: usize| x[k].get();
        for y in 0..ny {
            let base = nx * (y + ny * z);
            let first = (colour + y + z) & 1;
            let generic = |i: usize| {
                let c = base + i;
                x[c].set((b[c] + self.neighbours_by(get, c, i, y, z)) * self.inv_diag[c]);
            };
            let Some(row) = self.inner_row(x, b, y, z) else {
                (first..nx).step_by(2).for_each(generic);
                continue;
            };
            if first == 0 {
                generic(0);
            }
            let mut i = 2 - first;
            while i + 1 < nx {
                row.x[0][i].set((row.b[i] + row.neighbours(i)) * row.inv_diag[i]);
                i += 2;
            }
            if i + 1 == nx {
                generic(i);
            }
        }
    }

    /// Plane z of the first half-sweep from a zero guess: the cells of `colour` relaxed
    /// against zero neighbours ((b + 0) / diag, the half-sweep's arithmetic), the others 0.
    fn start_plane(&self, x: &mut [f64], b: &[f64], z: usize, colour: usize) {
        let (nx, ny) = (self.n[0], self.n[1]);
        for y in 0..ny {
            let base = nx * (y + ny * z);
            for i in 0..nx {
                let c = base + i;
                x[c] = if (i + y + z) & 1 == colour {
                    (b[c] + 0.0) * self.inv_diag[c]
                } else {
                    0.0
                };
            }
        }
    }

    /// A symmetric pair of red-black Gauss-Seidel half-sweeps in place: red then black
    /// (`forward`), or black then red; `from_zero`: x is taken as zero (and overwritten).
    ///
    /// One pass over the arrays, plane by plane: the first colour of plane z, then the
    /// second colour of plane z - 1, whose neighbours of the first colour (planes z - 2 to
    /// z) are then all relaxed, while the first colour of plane z has read the second
    /// colour of plane z - 1 before its relaxation. Every cell therefore gets the value of
    /// two whole half-sweeps, bit for bit, with half the memory traffic. Sequential.
    pub fn sweep(&self, x: &mut [f64], b: &[f64], forward: bool, from_zero: bool) {
        let (first, second) = if forward { (0, 1) } else { (1, 0) };
        let nz = self.n[2];
        for z in 0..=nz {
            if z < nz {
                if from_zero {
                    self.start_plane(x, b, z, first);
                } else {
                    self.relax_plane(x, b, z, first);
                }
            }
            if z > 0 {
                self.relax_plane(x, b, z - 1, second);
            }
        }
    }
}

/// A cell's value, read from a plain or a shared (`Cell`) array.
pub trait Value {
    fn value(&self) -> f64;
}

impl Value for f64 {
    #[inline(always)]
    fn value(&self) -> f64 {
        *self
    }
}

impl Value for Cell<f64> {
    #[inline(always)]
    fn value(&self) -> f64 {
        self.get()
    }
}

/// One grid row inside the grid in y and z ([`Stencil::inner_row`]): x of the row and of its
/// -y, +y, -z, +z neighbour rows, the couplings to them (`up[0]` the row's +x ones, then
/// -y, +y, -z, +z), and the row's diagonal, inverse diagonal and right-hand side.
pub struct Row<'x, T> {
    pub x: [&'x [T]; 5],
    pub up: [&'x [f64]; 5],
    pub diag: &'x [f64],
    pub inv_diag: &'x [f64],
    pub b: &'x [f64],
}

impl<T: Value> Row<'_, T> {
    /// [`Stencil::neighbours_by`] of cell i of the row, 0 < i < nx - 1: the same products
    /// added in the same order, without the tests.
    #[inline(always)]
    pub fn neighbours(&self, i: usize) -> f64 {
        let (x, u) = (&self.x, &self.up);
        let mut v = 0.0;
        v += u[0][i - 1] * x[0][i - 1].value();
        v += u[0][i] * x[0][i + 1].value();
        v += u[1][i] * x[1][i].value();
        v += u[2][i] * x[2][i].value();
        v += u[3][i] * x[3][i].value();
        v += u[4][i] * x[4][i].value();
        v
    }

    /// (b - A x) at cell i of the row, 0 < i < nx - 1, as [`Stencil::residual_at`].
    #[inline(always)]
    pub fn residual(&self, i: usize) -> f64 {
        self.b[i] - (self.diag[i] * self.x[0][i].value() - self.neighbours(i))
    }
}
