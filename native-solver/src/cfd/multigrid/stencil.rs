//! The 7-point operator of one grid level and its kernels: the residual of a cell and the
//! in-place red-black Gauss-Seidel sweep. Cells are red where i + j + k is even.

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

    /// (b - A x) at cell c (at x = i, row y, z).
    #[inline(always)]
    pub fn residual_at(&self, x: &[f64], b: &[f64], c: usize, i: usize, y: usize, z: usize) -> f64 {
        b[c] - (self.diag[c] * x[c] - self.neighbours(x, c, i, y, z))
    }

    /// Relaxes the cells of `colour` (0 red, 1 black) in plane z, in place: each reads only
    /// cells of the other colour, so the order within the plane does not matter.
    fn relax_plane(&self, x: &mut [f64], b: &[f64], z: usize, colour: usize) {
        let (nx, ny) = (self.n[0], self.n[1]);
        for y in 0..ny {
            let base = nx * (y + ny * z);
            for i in ((colour + y + z) & 1..nx).step_by(2) {
                let c = base + i;
                x[c] = (b[c] + self.neighbours(x, c, i, y, z)) * self.inv_diag[c];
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
