//! Finding the pairs within the cutoff.
//!
//! Particles are in cell order, so the neighbours j > i of particle i are the later
//! particles of its own cell and those of the 13 neighbouring cells of higher index; these
//! are visited in ascending cell index, so neighbours come in ascending index without
//! sorting, and each pair is tested once, from its first particle. A pair is listed when
//! |x_i - x_j| < r_i + r_j + skin. The rows (neighbours above each particle) are counted
//! then filled in, both in parallel (one pass on one thread: the same lists); their
//! transpose (the pairs in which each particle is the second one) follows by a counting
//! sort over the pairs, so it holds each particle's pairs in ascending pair index.
//!
//! Walls are tested once per particle and build: a bit mask per particle keeps which
//! walls are near, for the count and the fill.

use super::cells::{CellGrid, CellOrder};
use super::Lists;
use crate::dem::parallel::{self, Csr, Rows, Slices};
use crate::dem::particles::Particles;
use crate::dem::walls::Wall;

/// What a search reads.
pub(super) struct Space<'a> {
    pub grid: &'a CellGrid,
    pub cells: &'a CellOrder,
    pub p: &'a Particles,
    pub skin: f64,
}

/// The rows (dy, dz) of the cells of higher index than (0, 0, 0) beyond its own row, in
/// ascending index: of each, the cells dx = -1, 0, 1, which are consecutive cells and so,
/// the particles being in cell order, one range of particles. With the cell after its own
/// in x, these are the 13 forward neighbours of a cell in 5 ranges rather than 13 (each
/// loop over a cell's 0 to 3 particles ended in a branch the processor mispredicts).
const ROWS: [(i64, i64); 4] = [(1, 0), (-1, 1), (0, 1), (1, 1)];

impl Space<'_> {
    /// Calls `f(j)` for every neighbour j > i, in ascending j.
    #[inline]
    fn upper(&self, i: usize, mut f: impl FnMut(usize)) {
        let (pos, radius) = (&self.p.pos, &self.p.radius);
        let (pi, ri) = (pos[i], radius[i]);
        let start = &self.cells.start;
        let c = self.cells.cell[i] as usize;
        let mut test = |s: usize, e: usize| {
            for j in s..e {
                let cut = ri + radius[j] + self.skin;
                if (pos[j] - pi).norm_squared() < cut * cut {
                    f(j);
                }
            }
        };
        let (cx, cy, cz) = self.grid.coords(c);
        let [nx, ny, nz] = self.grid.dims;
        // The rest of i's own cell and the cell after it in x.
        let next = if cx + 1 < nx { c + 2 } else { c + 1 };
        test(i + 1, start[next] as usize);
        let (lo, hi) = ((cx - 1).max(0), (cx + 1).min(nx - 1));
        for (dy, dz) in ROWS {
            let (y, z) = (cy + dy, cz + dz);
            if y < 0 || y >= ny || z >= nz {
                continue;
            }
            let row = (z * ny + y) * nx;
            test(
                start[(row + lo) as usize] as usize,
                start[(row + hi + 1) as usize] as usize,
            );
        }
    }
}

/// Offsets from counts: `out[0] = 0`, `out[i + 1] = out[i] + counts[i]`.
fn offsets(counts: &[u32], out: &mut Vec<u32>) {
    out.clear();
    out.reserve(counts.len() + 1);
    let mut sum = 0u32;
    out.push(0);
    for &c in counts {
        sum += c;
        out.push(sum);
    }
}

/// The pair lists of `l`: `row`/`partner` (neighbours above each particle) and
/// `col`/`col_pairs` (the pairs in which each particle is the second one), `col_slot`,
/// where each pair is in `col_pairs`, and each pair's particles `first` and `col_second`.
/// `fill` is scratch.
pub(super) fn pairs(space: &Space, fill: &mut Vec<u32>, l: &mut Lists) {
    let n = space.p.len();
    let (row, partner) = (&mut l.row, &mut l.partner);
    if parallel::serial() {
        row.clear();
        row.push(0);
        partner.clear();
        for i in 0..n {
            space.upper(i, |j| partner.push(j as u32));
            row.push(partner.len() as u32);
        }
    } else {
        upper_rows(space, fill, row, partner);
    }
    transpose(n, fill, l);
}

/// The rows in one parallel pass: each piece lists the neighbours of its particles in a
/// list of its own (and their counts), and the lists are joined in particle order. (The
/// lists had been counted in one pass and filled in at offsets from the counts in a
/// second: twice the distance tests, so two threads searched no faster than one.)
fn upper_rows(space: &Space, counts: &mut Vec<u32>, row: &mut Vec<u32>, partner: &mut Vec<u32>) {
    let n = space.p.len();
    // Room for each piece's list from the previous lists' neighbours per particle.
    let per = partner.len() / n.max(1) + 1;
    counts.clear();
    counts.resize(n, 0);
    let piece = Slices::whole(counts);
    let listed = parallel::run(
        piece,
        &|u: Slices<u32>| {
            let mut list = Vec::with_capacity(per * u.data.len());
            for (k, c) in u.data.iter_mut().enumerate() {
                let before = list.len();
                space.upper(u.start + k, |j| list.push(j as u32));
                *c = (list.len() - before) as u32;
            }
            list
        },
        &|mut a: Vec<u32>, mut b: Vec<u32>| {
            a.append(&mut b);
            a
        },
    );
    offsets(counts, row);
    partner.clear();
    partner.extend_from_slice(&listed);
}

/// `col`/`col_pairs` from `row`/`partner` by a counting sort (stable: each particle's pairs
/// in ascending pair index), its inverse `col_slot`, and `first`, `col_second`. `fill` is
/// scratch.
fn transpose(n: usize, fill: &mut Vec<u32>, l: &mut Lists) {
    let Lists {
        row,
        partner,
        col,
        col_pairs,
        col_slot,
        first,
        col_second,
        ..
    } = l;
    owners(row, first);
    col.clear();
    col.resize(n + 1, 0);
    for &j in partner.iter() {
        col[j as usize + 1] += 1;
    }
    for i in 0..n {
        col[i + 1] += col[i];
    }
    fill.clear();
    fill.extend_from_slice(&col[..n]);
    let pairs = partner.len();
    for v in [&mut *col_pairs, &mut *col_slot, &mut *col_second] {
        v.clear();
        v.resize(pairs, 0);
    }
    for i in 0..n {
        for k in row[i] as usize..row[i + 1] as usize {
            let j = partner[k];
            let f = &mut fill[j as usize];
            col_pairs[*f as usize] = k as u32;
            col_second[*f as usize] = j;
            col_slot[k] = *f;
            *f += 1;
        }
    }
}

/// `owner[k]` = the i of `row[i] <= k < row[i + 1]` (`Lists::first` of the pairs,
/// `Lists::wall_particle` of the wall candidates).
pub(super) fn owners(row: &[u32], owner: &mut Vec<u32>) {
    owner.clear();
    for (i, w) in row.windows(2).enumerate() {
        owner.extend((w[0]..w[1]).map(|_| i as u32));
    }
}

/// Wall candidates of every particle: walls closer than radius + skin, in wall order.
/// `masks` (scratch) holds the near walls of each particle, one bit each.
pub(super) fn walls(
    p: &Particles,
    walls: &[Wall],
    skin: f64,
    counts: &mut Vec<u32>,
    masks: &mut Vec<u64>,
    row: &mut Vec<u32>,
    wall: &mut Vec<u16>,
) {
    let n = p.len();
    let words = walls.len().div_ceil(64);
    counts.clear();
    counts.resize(n, 0);
    masks.clear();
    masks.resize(n * words, 0);
    let piece = (
        Slices::whole(counts),
        Rows {
            start: 0,
            width: words,
            data: masks.as_mut_slice(),
        },
    );
    parallel::for_each(piece, &|(c, m): (Slices<u32>, Rows<u64>)| {
        for (k, count) in c.data.iter_mut().enumerate() {
            let i = c.start + k;
            let reach = p.radius[i] + skin;
            let bits = &mut m.data[k * words..(k + 1) * words];
            for (w, x) in walls.iter().enumerate() {
                if matches!(x.gap(&p.pos[i], reach), Some(d) if d < reach) {
                    bits[w / 64] |= 1 << (w % 64);
                }
            }
            *count = bits.iter().map(|b| b.count_ones()).sum();
        }
    });
    offsets(counts, row);
    wall.clear();
    wall.resize(row[n] as usize, 0);
    let piece = Csr::whole(row, wall);
    let masks = &masks[..];
    parallel::for_each(piece, &|c: Csr<u16>| {
        let mut at = 0;
        for i in c.start..c.end {
            for (word, &bits) in masks[i * words..(i + 1) * words].iter().enumerate() {
                let mut b = bits;
                while b != 0 {
                    c.data[at] = (word * 64 + b.trailing_zeros() as usize) as u16;
                    at += 1;
                    b &= b - 1;
                }
            }
        }
    });
}
