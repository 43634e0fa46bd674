//! The 7-point operator of one grid level and its kernels: A x, the residual and the
//! red-black Gauss-Seidel half-sweep. Cells are red where i + j + k is even.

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

impl Stencil<'_> {
    pub fn cells(&self) -> usize {
        self.n[0] * self.n[1] * self.n[2]
    }

    /// sum over the neighbours of cell c (at x = i, row y, z) of coupling * x_nb.
    #[inline(always)]
    fn neighbours(&self, x: &[f64], c: usize, i: usize, y: usize, z: usize) -> f64 {
        let (nx, sy) = (self.n[0], self.n[0]);
        let sz = self.n[0] * self.n[1];
        let mut v = 0.0;
        if i > 0 {
            v += self.up[0][c - 1] * x[c - 1];
        }
        if i + 1 < nx {
            v += self.up[0][c] * x[c + 1];
        }
        if y > 0 {
            v += self.up[1][c - sy] * x[c - sy];
        }
        if y + 1 < self.n[1] {
            v += self.up[1][c] * x[c + sy];
        }
        if z > 0 {
            v += self.up[2][c - sz] * x[c - sz];
        }
        if z + 1 < self.n[2] {
            v += self.up[2][c] * x[c + sz];
        }
        v
    }

    /// r = b - A x.
    pub fn residual(&self, x: &[f64], b: &[f64], r: &mut [f64]) {
        let nx = self.n[0];
        par::rows(self.n, r, |row, y, z, out| {
            let base = row * nx;
            for (i, o) in out.iter_mut().enumerate() {
                let c = base + i;
                *o = b[c] - (self.diag[c] * x[c] - self.neighbours(x, c, i, y, z));
            }
        });
    }

    /// One half-sweep of red-black Gauss-Seidel: dst = src with the cells of `colour`
    /// (0 red, 1 black) relaxed. Only cells of the other colour are read, so the result
    /// is that of an in-place sweep, in any order and on any number of threads.
    pub fn half_sweep(&self, src: &[f64], b: &[f64], dst: &mut [f64], colour: usize) {
        let nx = self.n[0];
        par::rows(self.n, dst, |row, y, z, out| {
            let base = row * nx;
            for (i, o) in out.iter_mut().enumerate() {
                let c = base + i;
                *o = if (i + y + z) & 1 == colour {
                    (b[c] + self.neighbours(src, c, i, y, z)) * self.inv_diag[c]
                } else {
                    src[c]
                };
            }
        });
    }

    /// A symmetric pair of half-sweeps: red then black (`forward`), or black then red;
    /// `tmp` is scratch of the same length.
    pub fn sweep(&self, x: &mut [f64], b: &[f64], tmp: &mut [f64], forward: bool) {
        let (first, second) = if forward { (0, 1) } else { (1, 0) };
        self.half_sweep(x, b, tmp, first);
        self.half_sweep(tmp, b, x, second);
    }
}
