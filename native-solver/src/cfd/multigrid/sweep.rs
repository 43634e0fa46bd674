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

use super::stencil::{on_sides, Raw, Sides, Stencil, Value};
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

/// Relaxes the cells i0, i0 + 2, ... (i0 = 0 or 1) of the row of nx cells starting at cell
/// `base`, whose neighbour rows are `S` ([`Sides`]): the x ends with their one x
/// neighbour (none in a row of one cell), the cells between with both.
#[inline(always)]
fn relax_row<const S: u8>(raw: &Raw<'_, AtomicU64>, base: usize, i0: usize, nx: usize) {
    // SAFETY: `base` starts a row of the level with the neighbour rows `S` (relax_plane),
    // and each cell below is of that row, the first without W, the last without E.
    unsafe {
        let relax = |c: usize, v: f64| store(&*raw.x.add(c), v);
        if nx == 1 {
            if i0 == 0 {
                relax(base, raw.relaxed::<S, false, false>(base));
            }
            return;
        }
        if i0 == 0 {
            relax(base, raw.relaxed::<S, false, true>(base));
        }
        let mut i = if i0 == 0 { 2 } else { i0 };
        while i + 1 < nx {
            relax(base + i, raw.relaxed::<S, true, true>(base + i));
            i += 2;
        }
        if i + 1 == nx {
            relax(base + i, raw.relaxed::<S, true, false>(base + i));
        }
    }
}

impl Stencil<'_> {
    /// Relaxes the cells of `colour` (0 red, 1 black) in plane z, row by row
    /// ([`relax_row`]).
    fn relax_plane(&self, x: &[AtomicU64], b: &[f64], z: usize, colour: usize) {
        let (nx, ny, nz) = (self.n[0], self.n[1], self.n[2]);
        let raw = Raw::of(self, x, b);
        for y in 0..ny {
            let first = (colour + y + z) & 1;
            let sides = Sides::of(y, z, ny, nz);
            on_sides!(sides, relax_row(&raw, nx * (y + ny * z), first, nx));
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
