//! Loops over the fluid's cells and faces split into pieces for the threads.
//!
//! Every piece has a fixed size ([`PIECE`] elements, or whole grid rows), never one that
//! depends on the thread count, and each element is computed the same way whatever the
//! piece: results are the same on any number of threads. Sums are taken chunk by chunk
//! ([`CHUNK`] elements) and the chunk sums added in order ([`sum`]), so they too do not
//! depend on the thread count (they differ from a plain left-to-right sum in the last
//! bits). Without the `parallel` feature, on one thread, or on a loop too short to pay for
//! the hand-over ([`PARALLEL_FROM`]), the same pieces run in a plain loop.

#[cfg(feature = "parallel")]
use rayon::prelude::*;

/// Elements per chunk of a sum ([`sum`], [`dot`], [`update2`]): the chunks fix the order
/// in which a sum's terms are added, so this size is part of the results (changing it
/// changes sums in their last bits).
pub const CHUNK: usize = 4096;

/// Elements per piece of a loop that computes each element on its own ([`collect`],
/// [`rows`], ...), where the pieces do not change any result: about 10-50 us
/// of arithmetic, so that handing one to another thread costs little against it, and the
/// paper's 6000-cell settling mesh splits into six.
pub const PIECE: usize = 1024;

/// Fewest elements a loop must have to be split among the threads. Handing pieces to
/// another thread and waiting for it costs some microseconds per loop, and a fluid step
/// runs hundreds of loops. With 16,384 here (and pieces of 4096) the 6000-cell settling
/// mesh ran on one thread: two had made its step slower (9.2 against 7.8 ms, before the
/// allocator kept freed memory, src/cli/malloc.rs). Split from 2048 elements in pieces of
/// 1024, two threads take `bridge run settling --native` from 5.1-5.7 s to 3.3-3.6 s
/// (without the recording, BENCHMARKS.md); below this the same pieces run in a plain loop.
pub const PARALLEL_FROM: usize = 2048;

/// Whether a loop over `len` elements runs on the threads.
#[cfg(feature = "parallel")]
#[inline]
fn split(len: usize) -> bool {
    len >= PARALLEL_FROM && rayon::current_num_threads() > 1
}

/// f(start, chunk) on consecutive pieces of `out` of `len` elements (the last shorter).
pub fn chunks<T: Send, F: Fn(usize, &mut [T]) + Sync>(out: &mut [T], len: usize, f: F) {
    let len = len.max(1);
    #[cfg(feature = "parallel")]
    if split(out.len()) && out.len() > len {
        out.par_chunks_mut(len)
            .enumerate()
            .for_each(|(c, ch)| f(c * len, ch));
        return;
    }
    for (c, ch) in out.chunks_mut(len).enumerate() {
        f(c * len, ch);
    }
}

/// f(row, y, z, values of the row) on every x-row of an `n` grid: `out` holds one value
/// per cell, x fastest. Rows are grouped into pieces of about [`PIECE`] cells.
pub fn rows<F: Fn(usize, usize, usize, &mut [f64]) + Sync>(n: [usize; 3], out: &mut [f64], f: F) {
    let nx = n[0].max(1);
    let per = (PIECE / nx).max(1) * nx;
    chunks(out, per, |start, ch| {
        for (r, row) in ch.chunks_mut(nx).enumerate() {
            let row_index = start / nx + r;
            f(row_index, row_index % n[1], row_index / n[1], row);
        }
    });
}

/// Two new arrays of one value per cell or face of an `n` grid, written row by row:
/// f(row, y, z, row of a, row of b) must write every element of both rows (memory not
/// zeroed first, as [`collect`]).
pub fn collect_rows2<F>(n: [usize; 3], f: F) -> (Vec<f64>, Vec<f64>)
where
    F: Fn(usize, usize, usize, &mut [Slot], &mut [Slot]) + Sync,
{
    let len = n[0] * n[1] * n[2];
    let (mut a, mut b) = (Vec::with_capacity(len), Vec::with_capacity(len));
    rows2(
        n,
        &mut a.spare_capacity_mut()[..len],
        &mut b.spare_capacity_mut()[..len],
        f,
    );
    // SAFETY: the rows cover 0..len of both, and `f` wrote every element of each row (if it
    // panicked, this is not reached and the vectors stay empty).
    unsafe {
        a.set_len(len);
        b.set_len(len);
    }
    (a, b)
}

/// An element of an array being written ([`collect_rows2`]).
pub type Slot = std::mem::MaybeUninit<f64>;

/// [`rows`] over two arrays of the same `n` grid at once: f(row, y, z, row of a, row of b).
fn rows2<T: Send, F>(n: [usize; 3], a: &mut [T], b: &mut [T], f: F)
where
    F: Fn(usize, usize, usize, &mut [T], &mut [T]) + Sync,
{
    let nx = n[0].max(1);
    let per = (PIECE / nx).max(1) * nx;
    let work = |start: usize, ca: &mut [T], cb: &mut [T]| {
        for (r, (ra, rb)) in ca.chunks_mut(nx).zip(cb.chunks_mut(nx)).enumerate() {
            let row = start / nx + r;
            f(row, row % n[1], row / n[1], ra, rb);
        }
    };
    #[cfg(feature = "parallel")]
    if split(a.len()) {
        a.par_chunks_mut(per)
            .zip(b.par_chunks_mut(per))
            .enumerate()
            .for_each(|(c, (ca, cb))| work(c * per, ca, cb));
        return;
    }
    for (c, (ca, cb)) in a.chunks_mut(per).zip(b.chunks_mut(per)).enumerate() {
        work(c * per, ca, cb);
    }
}

/// sum over j < n of f(j): chunk sums added in chunk order.
pub fn sum<F: Fn(usize) -> f64 + Sync>(n: usize, f: F) -> f64 {
    let part = |c: usize| {
        let end = ((c + 1) * CHUNK).min(n);
        (c * CHUNK..end).map(&f).sum::<f64>()
    };
    let parts = n.div_ceil(CHUNK);
    #[cfg(feature = "parallel")]
    if split(n) {
        let v: Vec<f64> = (0..parts).into_par_iter().map(part).collect();
        return v.iter().sum();
    }
    (0..parts).map(part).sum()
}

/// f(start, chunk of a, chunk of b) on the [`CHUNK`]-element pieces of `a` and `b` (of the
/// same length), the chunk results added in chunk order: a pass that updates two arrays and
/// returns a sum of theirs, which is [`sum`]'s where each chunk's result is its elements'
/// sum from left to right.
pub fn update2<F>(a: &mut [f64], b: &mut [f64], f: F) -> f64
where
    F: Fn(usize, &mut [f64], &mut [f64]) -> f64 + Sync,
{
    #[cfg(feature = "parallel")]
    if split(a.len()) {
        let v: Vec<f64> = a
            .par_chunks_mut(CHUNK)
            .zip(b.par_chunks_mut(CHUNK))
            .enumerate()
            .map(|(c, (ca, cb))| f(c * CHUNK, ca, cb))
            .collect();
        return v.iter().sum();
    }
    a.chunks_mut(CHUNK)
        .zip(b.chunks_mut(CHUNK))
        .enumerate()
        .map(|(c, (ca, cb))| f(c * CHUNK, ca, cb))
        .sum()
}

/// f(z0, z1) on consecutive blocks [z0, z1) of the planes 0..n of a grid of `cells`
/// cells: one block per thread (at most one per plane) where the grid is large enough to
/// split, else one block 0..n. For kernels whose results do not depend on the blocks
/// (the red-black sweep, [`super::multigrid`]).
pub fn plane_blocks<F: Fn(usize, usize) + Sync>(n: usize, cells: usize, f: F) {
    #[cfg(feature = "parallel")]
    if split(cells) && n > 1 {
        let blocks = rayon::current_num_threads().min(n);
        let lo = |k: usize| k * n / blocks;
        (0..blocks)
            .into_par_iter()
            .for_each(|k| f(lo(k), lo(k + 1)));
        return;
    }
    let _ = cells;
    f(0, n);
}

/// x . y by [`sum`].
pub fn dot(x: &[f64], y: &[f64]) -> f64 {
    sum(x.len(), |j| x[j] * y[j])
}

/// (0..n).map(f).collect(), in parallel chunks.
pub fn collect<T: Send, F: Fn(usize) -> T + Sync>(n: usize, f: F) -> Vec<T> {
    written(n, PIECE, |start, ch| {
        for (k, o) in ch.iter_mut().enumerate() {
            o.write(f(start + k));
        }
    })
}

/// (0..cells).map(|c| f(c, coordinates of c)).collect() over an `n` grid (x fastest), in
/// pieces of whole rows: the coordinates come from the row, not from a division per element.
pub fn collect_grid<T, F>(n: [usize; 3], f: F) -> Vec<T>
where
    T: Send,
    F: Fn(usize, [usize; 3]) -> T + Sync,
{
    let nx = n[0].max(1);
    let per = (PIECE / nx).max(1) * nx;
    written(n[0] * n[1] * n[2], per, |start, ch| {
        for (r, row) in ch.chunks_mut(nx).enumerate() {
            let index = start / nx + r;
            let (y, z) = (index % n[1], index / n[1]);
            for (i, o) in row.iter_mut().enumerate() {
                o.write(f(index * nx + i, [i, y, z]));
            }
        }
    })
}

/// A new array of one value per cell of an `n` grid, written row by row: f(row, y, z,
/// the row's elements) must write every element of the row (memory not zeroed first, as
/// [`collect`]).
pub fn collect_rows<T, F>(n: [usize; 3], f: F) -> Vec<T>
where
    T: Send,
    F: Fn(usize, usize, usize, &mut [std::mem::MaybeUninit<T>]) + Sync,
{
    let nx = n[0].max(1);
    let per = (PIECE / nx).max(1) * nx;
    written(n[0] * n[1] * n[2], per, |start, ch| {
        for (r, row) in ch.chunks_mut(nx).enumerate() {
            let index = start / nx + r;
            f(index, index % n[1], index / n[1], row);
        }
    })
}

/// A vector of `n` elements that `fill` writes, piece by piece of `per` elements
/// ([`chunks`]), into memory that is not zeroed first: a fluid step built about 45 arrays
/// this way, and zeroing them was 4% of the 6000-cell mesh's step (calloc). `fill` must
/// write every element of the piece it is given.
fn written<T, F>(n: usize, per: usize, fill: F) -> Vec<T>
where
    T: Send,
    F: Fn(usize, &mut [std::mem::MaybeUninit<T>]) + Sync,
{
    let mut v = Vec::with_capacity(n);
    chunks(&mut v.spare_capacity_mut()[..n], per, fill);
    // SAFETY: the pieces that `chunks` gives cover 0..n, and `fill` wrote every element of
    // each (if it panicked, this is not reached and the vector stays empty).
    unsafe { v.set_len(n) };
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sums_and_rows_cover_every_element_once() {
        let n = 3 * CHUNK + 17;
        let x: Vec<f64> = (0..n).map(|j| j as f64).collect();
        // Integers below 2^53 add exactly in any order.
        assert_eq!(sum(n, |j| x[j]), (n * (n - 1) / 2) as f64);
        let g = [7, 5, 300];
        let mut out = vec![0.0; g[0] * g[1] * g[2]];
        rows(g, &mut out, |row, y, z, r| {
            assert_eq!(row, y + g[1] * z);
            for (i, v) in r.iter_mut().enumerate() {
                *v = (i + g[0] * row) as f64;
            }
        });
        assert!(out.iter().enumerate().all(|(j, &v)| v == j as f64));
    }

    #[test]
    fn collected_arrays_hold_every_element_on_one_and_two_threads() {
        // 10,500 cells in rows of 7: split into pieces on two threads (from PARALLEL_FROM),
        // one loop on one; every element must be written, with its own index.
        let g = [7, 5, 300];
        let cells = g[0] * g[1] * g[2];
        for threads in [1, 2] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let (grid, (a, b), flat) = pool.install(|| {
                let grid = collect_grid(g, |c, x| (c, x[0] + g[0] * (x[1] + g[1] * x[2])));
                let pair = collect_rows2(g, |row, _, _, ra, rb| {
                    for (i, (x, y)) in ra.iter_mut().zip(rb.iter_mut()).enumerate() {
                        x.write((i + g[0] * row) as f64);
                        y.write(-((i + g[0] * row) as f64));
                    }
                });
                (grid, pair, collect(cells, |c| c))
            });
            assert!(grid.iter().enumerate().all(|(j, &(c, x))| c == j && x == j));
            assert!(a.iter().enumerate().all(|(j, &v)| v == j as f64));
            assert!(b.iter().enumerate().all(|(j, &v)| v == -(j as f64)));
            assert!(flat.iter().enumerate().all(|(j, &c)| c == j));
            assert_eq!(
                (grid.len(), a.len(), b.len(), flat.len()),
                (cells, cells, cells, cells)
            );
        }
    }
}
