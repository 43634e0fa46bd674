//! The 7-point operator of one grid level and its kernels: a cell's neighbour sum, its
//! relaxed value and its residual, without tests ([`Raw`]), for the rows that the sweep
//! ([`super::sweep`]) and the restriction ([`super::coarsen`]) walk.
//! Cells are red where i + j + k is even.

use crate::cfd::par;
pub(crate) use crate::cfd::sides::on_sides;
pub use crate::cfd::sides::Sides;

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

/// A level's arrays as pointers, for the kernels over a row's cells ([`super::sweep`]'s
/// relaxation, [`super::coarsen`]'s restricted residual), which read them without bounds
/// checks and without a test per neighbour (which neighbours a cell has is given as
/// constants): a row's cells are few (10 to 50 on the settling meshes), and slicing its
/// 13 arrays, checked, cost more instructions than computing them (about 270 a row
/// against 27 a cell, callgrind). Every array has the level's cells ([`Raw::of`]); `x` holds
/// values of `T` ([`Value`]). It borrows the arrays for `'a`, as the slices it was made
/// from.
pub struct Raw<'a, T> {
    pub x: *const T,
    b: *const f64,
    diag: *const f64,
    inv: *const f64,
    up: [*const f64; 3],
    /// Strides of y and z.
    sy: usize,
    sz: usize,
    arrays: std::marker::PhantomData<&'a [T]>,
}

impl<'a, T: Value> Raw<'a, T> {
    pub fn of(a: &Stencil<'a>, x: &'a [T], b: &'a [f64]) -> Self {
        let cells = a.cells();
        // The kernels index every array up to the level's last cell (the SAFETY of
        // `neighbours`).
        assert!(
            [x.len(), b.len(), a.diag.len(), a.inv_diag.len()]
                .iter()
                .all(|&l| l == cells)
                && a.up.iter().all(|u| u.len() == cells),
            "multigrid: arrays of another level"
        );
        Self {
            x: x.as_ptr(),
            b: b.as_ptr(),
            diag: a.diag.as_ptr(),
            inv: a.inv_diag.as_ptr(),
            up: a.up.map(|u| u.as_ptr()),
            sy: a.n[0],
            sz: a.n[0] * a.n[1],
            arrays: std::marker::PhantomData,
        }
    }

    /// sum over the neighbours of cell c of coupling * x_nb, in the order -x, +x, -y, +y,
    /// -z, +z: the -x term if `W`, the +x one if `E`, then those of the neighbour rows of
    /// `S` ([`Sides`]).
    ///
    /// # Safety
    /// c is a cell of the level ([`Raw::of`]'s arrays), and each neighbour read exists:
    /// c is not the first of its row if `W`, nor the last if `E`, and its row has the
    /// neighbour rows of `S`. Then every index read is a cell of the level.
    #[inline(always)]
    pub unsafe fn neighbours<const S: u8, const W: bool, const E: bool>(&self, c: usize) -> f64 {
        let (sy, sz) = (self.sy, self.sz);
        let x = |k: usize| (*self.x.add(k)).value();
        let u = |a: usize, k: usize| *self.up[a].add(k);
        let mut v = 0.0;
        if W {
            v += u(0, c - 1) * x(c - 1);
        }
        if E {
            v += u(0, c) * x(c + 1);
        }
        if S & 1 != 0 {
            v += u(1, c - sy) * x(c - sy);
        }
        if S & 2 != 0 {
            v += u(1, c) * x(c + sy);
        }
        if S & 4 != 0 {
            v += u(2, c - sz) * x(c - sz);
        }
        if S & 8 != 0 {
            v += u(2, c) * x(c + sz);
        }
        v
    }

    /// (b + neighbours) / diag at cell c: its relaxed value.
    ///
    /// # Safety
    /// As [`Self::neighbours`].
    #[inline(always)]
    pub unsafe fn relaxed<const S: u8, const W: bool, const E: bool>(&self, c: usize) -> f64 {
        (*self.b.add(c) + self.neighbours::<S, W, E>(c)) * *self.inv.add(c)
    }

    /// (b - A x) at cell c.
    ///
    /// # Safety
    /// As [`Self::neighbours`].
    #[inline(always)]
    pub unsafe fn residual<const S: u8, const W: bool, const E: bool>(&self, c: usize) -> f64 {
        let xc = (*self.x.add(c)).value();
        *self.b.add(c) - (*self.diag.add(c) * xc - self.neighbours::<S, W, E>(c))
    }
}
