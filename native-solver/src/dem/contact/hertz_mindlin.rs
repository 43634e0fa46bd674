//! Hertz-Mindlin contact (LIGGGHTS `model hertz tangential history`).
//!
//! Parameters (from the two materials, see [`PairParams`]):
//! - Y* (Pa), G* (Pa): effective Young's and shear moduli,
//! - beta = ln e / sqrt(ln^2 e + pi^2) from the restitution coefficient e.
//!
//! With S_n = 2 Y* sqrt(R* delta) and S_t = 8 G* sqrt(R* delta):
//! k_n = 4/3 Y* sqrt(R* delta), gamma_n = -2 sqrt(5/6) beta sqrt(S_n m*),
//! k_t = S_t,                   gamma_t = -2 sqrt(5/6) beta sqrt(S_t m*).
//!
//! The damping grows as delta^(1/4), so the restitution coefficient does not depend on
//! the impact speed; with the factor 2 sqrt(5/6) it equals e (the nondimensional
//! equation x'' = -x^1.5 - sqrt(5)(-beta) x^0.25 x' returns exactly e).

use super::{ContactCoefficients, ContactLaw, PairParams};

#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HertzMindlin;

const TWO_SQRT_FIVE_SIXTHS: f64 = 1.825_741_858_350_553_8; // 2 sqrt(5/6)

impl ContactLaw for HertzMindlin {
    const NAME: &'static str = "hertz";

    #[inline(always)]
    fn coefficients(
        &self,
        p: &PairParams,
        delta: f64,
        r_eff: f64,
        m_eff: f64,
    ) -> ContactCoefficients {
        let sqrt_rd = (r_eff * delta).sqrt();
        let sn = 2.0 * p.y_star * sqrt_rd;
        let st = 8.0 * p.g_star * sqrt_rd;
        let damp = -TWO_SQRT_FIVE_SIXTHS * p.beta;
        ContactCoefficients {
            kn: 4.0 / 3.0 * p.y_star * sqrt_rd,
            gamma_n: damp * (sn * m_eff).sqrt(),
            kt: st,
            gamma_t: damp * (st * m_eff).sqrt(),
        }
    }

    fn normal_energy(&self, p: &PairParams, delta: f64, r_eff: f64) -> f64 {
        // integral of 4/3 Y* sqrt(R*) d^(3/2) from 0 to delta.
        8.0 / 15.0 * p.y_star * r_eff.sqrt() * delta.powf(2.5)
    }
}
