//! Schiller and Naumann (1933), a single sphere without void fraction correction:
//! C_d = 24/Re (1 + 0.15 Re^0.687) for Re <= 1000, 0.44 above; Re = rho d |u| / mu;
//! F_d = 1/8 C_d rho pi d^2 |u| u. Tends to Stokes' 3 pi mu d at Re -> 0.

use super::{DragLaw, FluidAt};
use std::f64::consts::PI;

#[derive(Clone, Copy, Debug, Default)]
pub struct SchillerNaumann1933;

impl DragLaw for SchillerNaumann1933 {
    fn beta(&self, f: &FluidAt, d: f64, u: f64) -> f64 {
        let re = f.density * d * u / f.viscosity;
        if re <= 1000.0 {
            // 1/8 (24/Re)(1 + 0.15 Re^0.687) rho pi d^2 u = 3 pi mu d (1 + 0.15 Re^0.687).
            3.0 * PI * f.viscosity * d * (1.0 + 0.15 * re.powf(0.687))
        } else {
            0.125 * 0.44 * f.density * PI * d * d * u
        }
    }
}
