//! Buoyancy from the averaged density of the cell holding the particle centre (paper
//! Eq. 8, with the sign written out): F_b = -rho V_p g.

use crate::math::Vec3;

#[inline]
pub fn buoyancy(density: f64, volume: f64, gravity: &Vec3) -> Vec3 {
    -density * volume * gravity
}
