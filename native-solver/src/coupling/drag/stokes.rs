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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn force_is_three_pi_mu_d_u() {
        // mu = 1e-3 Pa s, d = 0.1 mm, u = 1 mm/s (Re = 0.1 in water):
        // F = 3 pi mu d u = 9.424777960769381e-10 N, whatever the density and void fraction.
        for (density, eps) in [(1000.0, 1.0), (1.2, 0.4)] {
            let f = FluidAt {
                density,
                viscosity: 1e-3,
                eps,
            };
            let force = Stokes.beta(&f, 1e-4, 1e-3) * 1e-3;
            assert!((force / 9.424_777_960_769_381e-10 - 1.0).abs() < 1e-12);
        }
    }
}
