//! Divided method: the exact volume of the sphere in every cell it overlaps (paper
//! Fig. 1b), from [`super::overlap::sphere_box_volume`]. A sphere wholly inside one cell
//! costs nothing more than the centre method. The part of a sphere outside the grid
//! (a particle pressed into a wall) adds to no cell; its weights are normalised over the
//! cells it does overlap.

use super::overlap::sphere_box_volume;
use super::Pieces;
use crate::cfd::grid::Grid;
use crate::math::Vec3;

pub(crate) fn pieces(grid: &Grid, x: &Vec3, r: f64) -> Pieces {
    let lo = grid.cell_of(&(x - Vec3::repeat(r)));
    let hi = grid.cell_of(&(x + Vec3::repeat(r)));
    let inside = (0..3).all(|a| {
        lo[a] == hi[a] && x[a] - r >= grid.line(a, lo[a]) && x[a] + r <= grid.line(a, lo[a] + 1)
    });
    let volume = 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
    if inside {
        return vec![(grid.idx(lo) as u32, volume)];
    }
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
