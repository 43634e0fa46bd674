//! From one level to the next coarser: cells aggregated by two along the axes that the
//! level coarsens ([`coarsened_axes`]; the last aggregate of an odd axis holds one cell),
//! the residual summed over each aggregate (restriction R), the coarse correction copied to
//! every cell of its aggregate (prolongation P = R^T).
//!
//! The coarse operator is the Galerkin product R A P rescaled per axis. R A P sums the
//! couplings of the fine faces that make up a coarse face (and the fixed-pressure parts of
//! the diagonals of the aggregated cells); a coarse face normal to a coarsened axis has
//! twice the distance of a fine one, so the operator discretised on the coarse grid with
//! the face coefficients averaged over the fine faces (eps b A / h) is half of R A P there,
//! and equal to it on the faces normal to an axis kept. Coefficients are averaged, so the
//! 1000:1 density jump of water and air and the void fraction carry over to the coarse
//! levels where they are; the doubled coarse correction that the factor gives is the usual
//! over-correction that makes piecewise-constant aggregation converge like a geometric
//! multigrid.
//!
//! Semi-coarsening: point relaxation smooths well only where a cell's couplings are of one
//! size. They go as 1 / h^2 along each axis, so on cells of 1 x 1 x 1.67 mm (the paper's
//! settling mesh) the z coupling is 0.36 of the others, and a full coarsening keeps that
//! ratio on every level. A level coarsens only the axes whose cells are within a factor of
//! √2 of the smallest (couplings within 2 of the strongest), so the others catch up:
//! 1 x 1 x 1.67 mm goes to 2 x 2 x 1.67 mm, then 4 x 4 x 3.33 mm. Conjugate gradient
//! iterations a solve on the settling run to 0.1 s (sampled at the outputs): 13.6 -> 6.0
//! on its 20 x 10 x 30 mesh, 18.1 -> 8.0 on 40 x 20 x 60; cubic cells (20 x 10 x 50, 7.8)
//! coarsen as before.

use super::stencil::{inverse, on_sides, Owned, Raw, Sides, Stencil};
use crate::cfd::par;

/// Rediscretisation factor of the coarse operator against R A P on the faces normal to a
/// coarsened axis (1 on the others).
const COARSE_SCALE: f64 = 0.5;

/// The axes that the next level coarsens, on a level of `n` cells of size `h`: those of
/// more than one cell whose cells are at most √2 times the smallest of them.
pub fn coarsened_axes(n: [usize; 3], h: [f64; 3]) -> [bool; 3] {
    let smallest = (0..3)
        .filter(|&a| n[a] > 1)
        .map(|a| h[a])
        .fold(f64::INFINITY, f64::min);
    [0, 1, 2].map(|a| n[a] > 1 && h[a] <= std::f64::consts::SQRT_2 * smallest)
}

/// Cells along each axis of the next coarser level, coarsening the axes `along`.
pub fn coarse_dims(n: [usize; 3], along: [bool; 3]) -> [usize; 3] {
    [0, 1, 2].map(|a| if along[a] { n[a].div_ceil(2) } else { n[a] })
}

/// Cell size of the next coarser level.
pub fn coarse_size(h: [f64; 3], along: [bool; 3]) -> [f64; 3] {
    [0, 1, 2].map(|a| if along[a] { 2.0 * h[a] } else { h[a] })
}

#[inline]
fn strides(n: [usize; 3]) -> [usize; 3] {
    [1, n[0], n[0] * n[1]]
}

/// Fine index range along axis a of coarse index ic.
#[inline]
fn children(nf: usize, nc: usize, ic: usize) -> std::ops::Range<usize> {
    if nf == nc {
        ic..ic + 1
    } else {
        2 * ic..(2 * ic + 2).min(nf)
    }
}

/// The coarse operator of `fine` on the coarser level of `nc` cells.
pub fn operator(fine: &Stencil, nc: [usize; 3]) -> Owned {
    let nf = fine.n;
    let (sf, sc) = (strides(nf), strides(nc));
    // Per axis, the factor of the faces normal to it.
    let scale = [0, 1, 2].map(|a| if nc[a] != nf[a] { COARSE_SCALE } else { 1.0 });
    // The fixed-pressure part of a cell is of its boundary faces: the largest factor of the
    // axes (of more than one cell) at whose ends the cell is (COARSE_SCALE elsewhere, where
    // it is round-off). Factors are powers of two, so scaling each term or their sum gives
    // the same bits.
    let excess_scale = |x: [usize; 3]| {
        (0..3)
            .filter(|&a| nf[a] > 1 && (x[a] == 0 || x[a] + 1 == nf[a]))
            .map(|a| scale[a])
            .fold(COARSE_SCALE, f64::max)
    };
    let cells = nc[0] * nc[1] * nc[2];
    // Fixed-pressure part of a fine diagonal: diag less its couplings.
    let excess = |c: usize, x: [usize; 3]| {
        let mut e = fine.diag[c];
        for a in 0..3 {
            e -= fine.up[a][c];
            if x[a] > 0 {
                e -= fine.up[a][c - sf[a]];
            }
        }
        e.max(0.0)
    };
    let coords = |c: usize| [c % nc[0], (c / nc[0]) % nc[1], c / (nc[0] * nc[1])];
    // Per coarse cell: the couplings to +x, +y, +z and the summed excess.
    let per_cell: Vec<[f64; 4]> = par::collect(cells, |cc| {
        let x = coords(cc);
        let ranges = [0, 1, 2].map(|a| children(nf[a], nc[a], x[a]));
        let mut out = [0.0; 4];
        for k in ranges[2].clone() {
            for j in ranges[1].clone() {
                for i in ranges[0].clone() {
                    let f = [i, j, k];
                    let c = i + nf[0] * (j + nf[1] * k);
                    out[3] += excess_scale(f) * excess(c, f);
                    for a in 0..3 {
                        if f[a] + 1 == ranges[a].end {
                            out[a] += fine.up[a][c];
                        }
                    }
                }
            }
        }
        [
            scale[0] * out[0],
            scale[1] * out[1],
            scale[2] * out[2],
            out[3],
        ]
    });
    let up: [Vec<f64>; 3] = [0, 1, 2].map(|a| per_cell.iter().map(|v| v[a]).collect());
    let diag = par::collect(cells, |cc| {
        let x = coords(cc);
        let mut d = per_cell[cc][3];
        for a in 0..3 {
            d += up[a][cc];
            if x[a] > 0 {
                d += up[a][cc - sc[a]];
            }
        }
        d
    });
    Owned {
        n: nc,
        inv_diag: inverse(&diag),
        diag,
        up,
    }
}

/// coarse[J] = sum over the aggregate J of the residual (b - A x)[j] of `fine`: the
/// residual computed where it is summed, never stored (the sum in the order of a stored
/// residual's restriction: row by row, x fastest, each fine row's pair summed first). The
/// fine rows of a coarse row are taken one after the other, each adding its pairs (its
/// cells, where x is not coarsened) to every coarse cell of the row ([`add_row`]), which
/// keeps that order.
pub fn restrict_residual(fine: &Stencil, x: &[f64], b: &[f64], nc: [usize; 3], coarse: &mut [f64]) {
    let nf = fine.n;
    let pairs = nc[0] != nf[0];
    par::rows(nc, coarse, |_, y, z, out| {
        // (Pointers do not go to other threads: each row takes its own.)
        let raw = Raw::of(fine, x, b);
        out.fill(0.0);
        for k in children(nf[2], nc[2], z) {
            for j in children(nf[1], nc[1], y) {
                let base = nf[0] * (j + nf[1] * k);
                let sides = Sides::of(j, k, nf[1], nf[2]);
                on_sides!(sides, add_row(&raw, base, nf[0], pairs, out));
            }
        }
    });
}

/// Fine cells whose residuals [`add_row`] holds at once.
const BLOCK: usize = 64;

/// out[i] += the residuals of the fine cells of coarse cell i in the fine row of nxf
/// cells starting at cell `base` (neighbour rows `S`, [`Sides`]), each pair summed first:
/// the residuals of a block of fine cells at a time, then their sums in pairs (every
/// coarse cell but an odd row's last has two; a row of one cell is not coarsened), or,
/// without `pairs` (x not coarsened), each cell's own.
#[inline(always)]
fn add_row<const S: u8>(raw: &Raw<'_, f64>, base: usize, nxf: usize, pairs: bool, out: &mut [f64]) {
    if nxf == 1 {
        // SAFETY: `base` is the one cell of a row with the neighbour rows `S`.
        out[0] += unsafe { raw.residual::<S, false, false>(base) };
        return;
    }
    let mut r = [0.0; BLOCK];
    for f0 in (0..nxf).step_by(BLOCK) {
        let f1 = (f0 + BLOCK).min(nxf);
        let (lo, hi) = (f0.max(1), f1.min(nxf - 1));
        // SAFETY: `base` starts a row of the level with the neighbour rows `S`
        // (restrict_residual), and each cell is of that row, the first without W and the
        // last without E.
        unsafe {
            for (q, o) in r[lo - f0..hi - f0].iter_mut().enumerate() {
                *o = raw.residual::<S, true, true>(base + lo + q);
            }
            if f0 == 0 {
                r[0] = raw.residual::<S, false, true>(base);
            }
            if f1 == nxf {
                r[nxf - 1 - f0] = raw.residual::<S, true, false>(base + nxf - 1);
            }
        }
        let len = f1 - f0;
        if !pairs {
            for (o, v) in out[f0..f1].iter_mut().zip(&r[..len]) {
                *o += v;
            }
            continue;
        }
        for (i, o) in out[f0 / 2..f1.div_ceil(2)].iter_mut().enumerate() {
            let f = 2 * i;
            *o += if f + 1 < len { r[f] + r[f + 1] } else { r[f] };
        }
    }
}

/// fine[j] += coarse[aggregate of j].
pub fn prolong_add(nf: [usize; 3], fine: &mut [f64], nc: [usize; 3], coarse: &[f64]) {
    let half = |a: usize, v: usize| if nf[a] == nc[a] { v } else { v / 2 };
    par::rows(nf, fine, |_, y, z, out| {
        let base = nc[0] * (half(1, y) + nc[1] * half(2, z));
        let row = &coarse[base..base + nc[0]];
        // Along x the fine cells go in pairs (the last alone on an odd row), unless x is
        // not coarsened (one cell).
        let shift = (nf[0] != nc[0]) as u32;
        for (i, o) in out.iter_mut().enumerate() {
            *o += row[i >> shift];
        }
    });
}
