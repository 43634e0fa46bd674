//! Stokes drag on a sphere, F_d = 3 pi mu d u: valid for Re below about 0.1. With it a
//! lone particle settles as u(t) = u_t (1 - exp(-t / tau)), u_t = (rho_p - rho_f) d^2 g /
//! (18 mu), tau = rho_p d^2 / (18 mu) (the paper's Eq. 11 with its exponents corrected).

use super::{DragLaw, FluidAt};
use std::f64::consts::PI;

#[derive(Clone, Copy, Debug, Default)]
pub struct Stokes;

impl DragLaw for Stokes {
    fn beta(&self, f: &FluidAt, d: f64, _u: f64) -> f64 {
        3.0 * PI * f.viscosity * d
    }
}
