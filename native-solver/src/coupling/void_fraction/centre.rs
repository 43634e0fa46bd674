//! Centre method: the whole particle volume goes to the cell holding its centre
//! (paper Fig. 1a; w_ij = 1 for that cell, 0 elsewhere).

use super::Pieces;
use crate::cfd::grid::Grid;
use crate::math::Vec3;

pub(crate) fn pieces(grid: &Grid, x: &Vec3, r: f64) -> Pieces {
    let c = grid.idx(grid.cell_of(x)) as u32;
    vec![(c, 4.0 / 3.0 * std::f64::consts::PI * r * r * r)]
}
