//! Finding the pairs within the cutoff, in two passes over the particles (both parallel):
//! count the neighbours of each particle, then fill them in at offsets from the counts.
//!
//! Particles are in cell order, and the 27 cells around a particle are visited in
//! ascending cell index, so neighbours come in ascending index without sorting. A pair is
//! listed when |x_i - x_j| < r_i + r_j + skin, the same test from both particles (squares
//! and sums are symmetric), so particle i finds itself in the row of every lower
//! neighbour j exactly when it lists j.

use super::cells::{CellGrid, CellOrder};
use crate::dem::parallel::{self, Csr, Slices};
use crate::dem::particles::Particles;
use crate::dem::walls::Wall;

/// What a search reads.
pub(super) struct Space<'a> {
    pub grid: &'a CellGrid,
    pub cells: &'a CellOrder,
    pub p: &'a Particles,
    pub skin: f64,
}

impl Space<'_> {
    /// Calls `f(j)` for every neighbour j != i, in ascending j.
    #[inline]
    fn neighbours(&self, i: usize, mut f: impl FnMut(usize)) {
        let (pos, radius) = (&self.p.pos, &self.p.radius);
        let (pi, ri) = (pos[i], radius[i]);
        let (cx, cy, cz) = self.grid.coords(self.cells.cell[i] as usize);
        for dz in -1i64..=1 {
            for dy in -1i64..=1 {
                for dx in -1i64..=1 {
                    let Some(c) = self.grid.index(cx + dx, cy + dy, cz + dz) else {
                        continue;
                    };
                    let (s, e) = (
                        self.cells.start[c] as usize,
                        self.cells.start[c + 1] as usize,
                    );
                    for j in s..e {
                        // The same test from both particles (a + b == b + a exactly).
                        let cut = ri + radius[j] + self.skin;
                        if j != i && (pos[j] - pi).norm_squared() < cut * cut {
                            f(j);
                        }
                    }
                }
            }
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

/// The pair lists: `row`/`partner` (neighbours above each particle) and `col`/`col_pairs`
/// (the pairs in which each particle is the second one). `upper` and `lower` are scratch.
#[allow(clippy::too_many_arguments)]
pub(super) fn pairs(
    space: &Space,
    upper: &mut Vec<u32>,
    lower: &mut Vec<u32>,
    row: &mut Vec<u32>,
    partner: &mut Vec<u32>,
    col: &mut Vec<u32>,
    col_pairs: &mut Vec<u32>,
) {
    let n = space.p.len();
    upper.clear();
    upper.resize(n, 0);
    lower.clear();
    lower.resize(n, 0);
    let counts = (
        Slices {
            start: 0,
            data: upper.as_mut_slice(),
        },
        Slices {
            start: 0,
            data: lower.as_mut_slice(),
        },
    );
    parallel::for_each(counts, &|(u, l): (Slices<u32>, Slices<u32>)| {
        for k in 0..u.data.len() {
            let i = u.start + k;
            let (mut nu, mut nl) = (0, 0);
            space.neighbours(i, |j| if j > i { nu += 1 } else { nl += 1 });
            u.data[k] = nu;
            l.data[k] = nl;
        }
    });
    offsets(upper, row);
    offsets(lower, col);
    partner.clear();
    partner.resize(row[n] as usize, 0);
    // The lower neighbours' indices first, turned into pair indices below.
    col_pairs.clear();
    col_pairs.resize(col[n] as usize, 0);
    let rows = (
        Csr {
            start: 0,
            end: n,
            row,
            data: partner.as_mut_slice(),
        },
        Csr {
            start: 0,
            end: n,
            row: col,
            data: col_pairs.as_mut_slice(),
        },
    );
    parallel::for_each(rows, &|(u, l): (Csr<u32>, Csr<u32>)| {
        let (mut a, mut b) = (0, 0);
        for i in u.start..u.end {
            space.neighbours(i, |j| {
                if j > i {
                    u.data[a] = j as u32;
                    a += 1;
                } else {
                    l.data[b] = j as u32;
                    b += 1;
                }
            });
        }
    });
    let (row, partner) = (&*row, &*partner);
    let lower_rows = Csr {
        start: 0,
        end: n,
        row: col,
        data: col_pairs.as_mut_slice(),
    };
    parallel::for_each(lower_rows, &|mut l: Csr<u32>| {
        for i in l.start..l.end {
            for slot in l.of(i) {
                let j = *slot as usize;
                let (s, e) = (row[j] as usize, row[j + 1] as usize);
                let at = partner[s..e]
                    .binary_search(&(i as u32))
                    .expect("the pair test is symmetric");
                *slot = (s + at) as u32;
            }
        }
    });
}

/// Wall candidates of every particle: walls closer than radius + skin, in wall order.
pub(super) fn walls(
    p: &Particles,
    walls: &[Wall],
    skin: f64,
    counts: &mut Vec<u32>,
    row: &mut Vec<u32>,
    wall: &mut Vec<u16>,
) {
    let near = |i: usize, w: &Wall| {
        let reach = p.radius[i] + skin;
        matches!(w.distance(&p.pos[i], reach), Some((d, _)) if d < reach)
    };
    counts.clear();
    counts.resize(p.len(), 0);
    let piece = Slices {
        start: 0,
        data: counts.as_mut_slice(),
    };
    parallel::for_each(piece, &|c: Slices<u32>| {
        for (k, n) in c.data.iter_mut().enumerate() {
            *n = walls.iter().filter(|w| near(c.start + k, w)).count() as u32;
        }
    });
    offsets(counts, row);
    wall.clear();
    wall.resize(row[p.len()] as usize, 0);
    let piece = Csr {
        start: 0,
        end: p.len(),
        row,
        data: wall.as_mut_slice(),
    };
    parallel::for_each(piece, &|c: Csr<u16>| {
        let mut at = 0;
        for i in c.start..c.end {
            for (w, x) in walls.iter().enumerate() {
                if near(i, x) {
                    c.data[at] = w as u16;
                    at += 1;
                }
            }
        }
    });
}
