//! Di Felice (1994), as written in the paper (Eqs. 4-7):
//!
//! F_d = 1/8 C_d rho pi d^2 |u| u eps^(1 - chi),
//! C_d = (0.63 + 4.8 / sqrt(Re))^2,  Re = eps rho d |u| / mu,
//! chi = 3.7 - 0.65 exp(-(1.5 - log10 Re)^2 / 2),
//!
//! with u = U_f - U_p the interstitial relative velocity. At Re -> 0 the law tends to
//! F = (4.8^2 / 8) pi mu d eps^(-chi) u / ... (finite beta), which is used below Re = 1e-12.

use super::{DragLaw, FluidAt};
use std::f64::consts::PI;

#[derive(Clone, Copy, Debug, Default)]
pub struct DiFelice1994;

/// The exponent chi of the void fraction correction.
pub fn chi(re: f64) -> f64 {
    if re <= 0.0 {
        return 3.7;
    }
    let l = 1.5 - re.log10();
    3.7 - 0.65 * (-0.5 * l * l).exp()
}

impl DragLaw for DiFelice1994 {
    fn beta(&self, f: &FluidAt, d: f64, u: f64) -> f64 {
        let re = f.eps * f.density * d * u / f.viscosity;
        let corr = f.eps.powf(1.0 - chi(re));
        if re < 1e-12 {
            // C_d |u| -> 4.8^2 mu / (eps rho d) as Re -> 0.
            return 0.125 * 4.8 * 4.8 * f.viscosity / (f.eps * d) * PI * d * d * corr;
        }
        let s = 0.63 + 4.8 / re.sqrt();
        0.125 * s * s * f.density * PI * d * d * u * corr
    }
}
