//! Divided method: the exact volume of the sphere in every cell it overlaps (paper
//! Fig. 1b), in closed form ([`super::overlap`]). A sphere wholly inside one cell costs
//! nothing more than the centre method; one spanning several cells evaluates the
//! overlap function once per shared cell corner. The part of a sphere outside the grid
//! (a particle pressed into a wall) adds to no cell; its weights are normalised over the
//! cells it does overlap.

use super::overlap::{beyond, from_corners, reaches, sphere_box_volume};
use super::Pieces;
use crate::cfd::grid::Grid;
use crate::math::Vec3;

/// The volume of the sphere inside one cell: the entry of [`pieces`] for that cell (0 when
/// it has none), computed alone, for callers that need one cell only.
pub(crate) fn volume_in(grid: &Grid, x: &Vec3, r: f64, cell: [usize; 3]) -> f64 {
    let lo = grid.cell_of(&(x - Vec3::repeat(r)));
    let hi = grid.cell_of(&(x + Vec3::repeat(r)));
    let inside = (0..3).all(|a| {
        lo[a] == hi[a] && x[a] - r >= grid.line(a, lo[a]) && x[a] + r <= grid.line(a, lo[a] + 1)
    });
    if inside {
        return if cell == lo {
            4.0 / 3.0 * std::f64::consts::PI * r * r * r
        } else {
            0.0
        };
    }
    if (0..3).any(|a| cell[a] < lo[a] || cell[a] > hi[a]) {
        return 0.0;
    }
    let (i, j, k) = (cell[0], cell[1], cell[2]);
    let bl = [grid.line(0, i), grid.line(1, j), grid.line(2, k)];
    let bh = [
        grid.line(0, i + 1),
        grid.line(1, j + 1),
        grid.line(2, k + 1),
    ];
    sphere_box_volume([x.x, x.y, x.z], r, bl, bh).max(0.0)
}

pub(crate) fn pieces(grid: &Grid, x: &Vec3, r: f64) -> Pieces {
    let lo = grid.cell_of(&(x - Vec3::repeat(r)));
    let hi = grid.cell_of(&(x + Vec3::repeat(r)));
    let inside = (0..3).all(|a| {
        lo[a] == hi[a] && x[a] - r >= grid.line(a, lo[a]) && x[a] + r <= grid.line(a, lo[a] + 1)
    });
    if inside {
        return vec![(
            grid.idx(lo) as u32,
            4.0 / 3.0 * std::f64::consts::PI * r * r * r,
        )];
    }
    let n = [hi[0] - lo[0] + 1, hi[1] - lo[1] + 1, hi[2] - lo[2] + 1];
    if n.iter().any(|&m| m > MAX_SPAN) {
        return cell_by_cell(grid, x, r, lo, hi);
    }
    // The cells' grid lines relative to the centre, clamped to the sphere: the corners of
    // neighbouring cells are shared, so `beyond` is evaluated once per corner.
    let mut planes = [[0.0; MAX_SPAN + 1]; 3];
    for (a, p) in planes.iter_mut().enumerate() {
        for (m, v) in p.iter_mut().take(n[a] + 1).enumerate() {
            *v = (grid.line(a, lo[a] + m) - x[a]).clamp(-r, r);
        }
    }
    let side = MAX_SPAN + 1;
    let mut table = [0.0; (MAX_SPAN + 1) * (MAX_SPAN + 1) * (MAX_SPAN + 1)];
    for k in 0..=n[2] {
        for j in 0..=n[1] {
            for i in 0..=n[0] {
                table[i + side * (j + side * k)] =
                    beyond(r, planes[0][i], planes[1][j], planes[2][k]);
            }
        }
    }
    let mut out = Vec::with_capacity(8);
    for k in 0..n[2] {
        for j in 0..n[1] {
            for i in 0..n[0] {
                let bl = [planes[0][i], planes[1][j], planes[2][k]];
                let bh = [planes[0][i + 1], planes[1][j + 1], planes[2][k + 1]];
                if !reaches(r, bl, bh) {
                    continue;
                }
                let w = |di: usize, dj: usize, dk: usize| {
                    table[i + di + side * (j + dj + side * (k + dk))]
                };
                let v = from_corners([
                    [[w(0, 0, 0), w(0, 0, 1)], [w(0, 1, 0), w(0, 1, 1)]],
                    [[w(1, 0, 0), w(1, 0, 1)], [w(1, 1, 0), w(1, 1, 1)]],
                ])
                .max(0.0);
                if v > 0.0 {
                    let cell = [lo[0] + i, lo[1] + j, lo[2] + k];
                    out.push((grid.idx(cell) as u32, v));
                }
            }
        }
    }
    out
}

/// Cells spanned along one axis beyond which [`pieces`] goes cell by cell instead of
/// through its table of shared corners (on the stack): cells under 2/5 of the radius.
const MAX_SPAN: usize = 5;

/// [`pieces`] one cell at a time, for spheres spanning more than [`MAX_SPAN`] cells.
fn cell_by_cell(grid: &Grid, x: &Vec3, r: f64, lo: [usize; 3], hi: [usize; 3]) -> Pieces {
    let mut out = Vec::with_capacity(8);
    let c = [x.x, x.y, x.z];
    for k in lo[2]..=hi[2] {
        for j in lo[1]..=hi[1] {
            for i in lo[0]..=hi[0] {
                let cell = [i, j, k];
                let bl = [grid.line(0, i), grid.line(1, j), grid.line(2, k)];
                let bh = [
                    grid.line(0, i + 1),
                    grid.line(1, j + 1),
                    grid.line(2, k + 1),
                ];
                let v = sphere_box_volume(c, r, bl, bh);
                if v > 0.0 {
                    out.push((grid.idx(cell) as u32, v));
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Aabb;

    #[test]
    fn one_cell_volume_is_that_cells_entry_of_pieces() {
        // Cells of half the diameter (the sphere spans three along each axis), and a sphere
        // wholly inside a cell: every cell's volume, alone, is its entry in `pieces`.
        let g = Grid::new(
            &Aabb::new(Vec3::zeros(), Vec3::new(0.01, 0.01, 0.02)),
            [20, 10, 40],
        );
        for (x, r) in [
            (Vec3::new(0.0051, 0.0047, 0.0123), 5e-4),
            (Vec3::new(0.00525, 0.00275, 0.01025), 1e-4),
            (Vec3::new(0.0003, 0.0098, 0.0002), 5e-4),
        ] {
            let list = pieces(&g, &x, r);
            for k in 0..g.n[2] {
                for j in 0..g.n[1] {
                    for i in 0..g.n[0] {
                        let c = g.idx([i, j, k]) as u32;
                        let want = list.iter().find(|p| p.0 == c).map_or(0.0, |p| p.1);
                        assert_eq!(volume_in(&g, &x, r, [i, j, k]), want);
                    }
                }
            }
        }
    }
}
