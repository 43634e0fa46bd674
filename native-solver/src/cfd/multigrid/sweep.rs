//! The symmetric red-black Gauss-Seidel sweep of a level, in place, in blocks of planes
//! that run on the threads.
//!
//! A half-sweep relaxes the cells of one colour, each from the cells of the other colour
//! only, so the order the cells of a colour are relaxed in does not change their values.
//! A block of planes [z0, z1) goes through its planes once (the wavefront): the first
//! colour of plane z, then the second colour of plane z - 1, whose first-colour
//! neighbours (planes z - 2 to z) are then all relaxed, while the first colour of plane z
//! read the second colour of plane z - 1 before its relaxation. The second colour of a
//! block's first and last plane waits for a second step: it needs the first colour of the
//! neighbouring blocks' planes, which read it before. In the first step no block writes a
//! cell that another block reads, and in the second step the blocks read only the first
//! colour, which nobody writes any more. So every cell gets the value of two whole
//! half-sweeps, bit for bit, with about half the memory traffic of two passes, and the
//! same value for any number of blocks: the results do not depend on the thread count.
//!
//! The threads share the array as `AtomicU64` cells holding the f64 bits; their relaxed
//! loads and stores are plain moves, and rayon's join orders the two steps.

use std::sync::atomic::{AtomicU64, Ordering::Relaxed};

use super::stencil::{on_sides, span, Row, Stencil, Value};
use crate::cfd::par;

impl Value for AtomicU64 {
    #[inline(always)]
    fn value(&self) -> f64 {
        f64::from_bits(self.load(Relaxed))
    }
}

#[inline(always)]
fn store(s: &AtomicU64, v: f64) {
    s.store(v.to_bits(), Relaxed);
}

// `shared` reinterprets f64 as AtomicU64: the same size, and (on the targets this builds
// for) the same alignment.
const _: () = assert!(
    std::mem::size_of::<f64>() == std::mem::size_of::<AtomicU64>()
        && std::mem::align_of::<f64>() == std::mem::align_of::<AtomicU64>()
);

/// `x` as cells the threads may load and store.
fn shared(x: &mut [f64]) -> &[AtomicU64] {
    // SAFETY: AtomicU64 has the size and alignment of f64 (asserted above) and any bits
    // are a valid value of both; the exclusive borrow of `x` lasts as long as the view, so
    // nothing else reads or writes the memory meanwhile.
    unsafe { &*(x as *mut [f64] as *const [AtomicU64]) }
}

/// Relaxes the cells i0, i0 + 2, ... of `row` (i0 = 0 or 1; nx > 2 cells), whose neighbour
/// rows are `S` ([`Sides`]): the x ends by [`Row::end_neighbours`], the others by
/// [`inner_cells`].
#[inline(always)]
fn relax_row<const S: u8>(row: &Row<AtomicU64>, i0: usize, nx: usize) {
    let relax = |i: usize, nb: f64| store(&row.x[0][i], (row.b[i] + nb) * row.inv_diag[i]);
    let lo = if i0 == 0 {
        relax(0, row.end_neighbours::<S>(0));
        2
    } else {
        i0
    };
    // The cells lo, lo + 2, ... < nx - 1.
    let count = (nx - 1).saturating_sub(lo).div_ceil(2);
    if count > 0 {
        inner_cells::<S>(row, lo, count);
    }
    let last = lo + 2 * count;
    if last + 1 == nx {
        relax(last, row.end_neighbours::<S>(last));
    }
}

/// Relaxes `count` > 0 cells lo, lo + 2, ... inside the row: [`Stencil::neighbours_by`]'s
/// sum without the tests, the same products added in the same order, with every array
/// taken as a slice that ends at the last cell's neighbour, so the loop has no bounds
/// checks (27 instructions a cell, against 37 with them).
#[inline(always)]
fn inner_cells<const S: u8>(row: &Row<AtomicU64>, lo: usize, count: usize) {
    let len = 2 * count - 1;
    let (x, u) = (&row.x, &row.up);
    let (xw, uw) = (span(x[0], lo - 1, len), span(u[0], lo - 1, len));
    let (xe, ue) = (span(x[0], lo + 1, len), span(u[0], lo, len));
    let xc = span(x[0], lo, len);
    let (b, inv) = (span(row.b, lo, len), span(row.inv_diag, lo, len));
    // A missing neighbour row's slices are the row's own (never read).
    let side = |k: usize| (span(x[k], lo, len), span(u[k], lo, len));
    let ((xs, us), (xn, un)) = (side(1), side(2));
    let ((xb, ub), (xt, ut)) = (side(3), side(4));
    for k in 0..count {
        let j = 2 * k;
        let mut v = 0.0;
        v += uw[j] * xw[j].value();
        v += ue[j] * xe[j].value();
        if S & 1 != 0 {
            v += us[j] * xs[j].value();
        }
        if S & 2 != 0 {
            v += un[j] * xn[j].value();
        }
        if S & 4 != 0 {
            v += ub[j] * xb[j].value();
        }
        if S & 8 != 0 {
            v += ut[j] * xt[j].value();
        }
        store(&xc[j], (b[j] + v) * inv[j]);
    }
}

impl Stencil<'_> {
    /// Relaxes the cells of `colour` (0 red, 1 black) in plane z. Rows of more than two
    /// cells take the row kernels ([`relax_row`]).
    fn relax_plane(&self, x: &[AtomicU64], b: &[f64], z: usize, colour: usize) {
        let (nx, ny) = (self.n[0], self.n[1]);
        let get = |k: usize| x[k].value();
        for y in 0..ny {
            let base = nx * (y + ny * z);
            let first = (colour + y + z) & 1;
            let generic = |i: usize| {
                let c = base + i;
                let v = (b[c] + self.neighbours_by(get, c, i, y, z)) * self.inv_diag[c];
                store(&x[c], v);
            };
            match self.row(x, b, y, z) {
                Some((row, sides)) => on_sides!(sides, relax_row(&row, first, nx)),
                None => (first..nx).step_by(2).for_each(generic),
            }
        }
    }

    /// Plane z of the first half-sweep from a zero guess: the cells of `colour` relaxed
    /// against zero neighbours ((b + 0) / diag, the half-sweep's arithmetic), the others 0.
    fn start_plane(&self, x: &[AtomicU64], b: &[f64], z: usize, colour: usize) {
        let (nx, ny) = (self.n[0], self.n[1]);
        for y in 0..ny {
            let base = nx * (y + ny * z);
            for i in 0..nx {
                let c = base + i;
                let v = if (i + y + z) & 1 == colour {
                    (b[c] + 0.0) * self.inv_diag[c]
                } else {
                    0.0
                };
                store(&x[c], v);
            }
        }
    }

    /// A symmetric pair of red-black half-sweeps in place: red then black (`forward`), or
    /// black then red; `from_zero`: x is taken as zero (and overwritten). See the module.
    pub fn sweep(&self, x: &mut [f64], b: &[f64], forward: bool, from_zero: bool) {
        let (first, second) = if forward { (0, 1) } else { (1, 0) };
        let (nz, cells) = (self.n[2], self.cells());
        let x = shared(x);
        par::plane_blocks(nz, cells, |z0, z1| {
            for z in z0..z1 {
                if from_zero {
                    self.start_plane(x, b, z, first);
                } else {
                    self.relax_plane(x, b, z, first);
                }
                if z >= z0 + 2 {
                    self.relax_plane(x, b, z - 1, second);
                }
            }
        });
        par::plane_blocks(nz, cells, |z0, z1| {
            self.relax_plane(x, b, z0, second);
            if z1 - 1 > z0 {
                self.relax_plane(x, b, z1 - 1, second);
            }
        });
    }
}
