//! Linear spring-dashpot contact (LIGGGHTS `model hooke/stiffness tangential history`).
//!
//! Parameters: k_n (N/m) and k_t (N/m) from the scene (`contact.normal_stiffness`,
//! `contact.tangential_stiffness`); the restitution e of the materials sets the damping
//! gamma = sqrt(4 m* k / (1 + (pi / ln e)^2)) for the normal (k_n) and tangential (k_t)
//! springs. The damping ratio is then -ln e / sqrt(ln^2 e + pi^2), which makes the
//! half-period rebound speed exactly e times the impact speed.

use super::{ContactCoefficients, ContactLaw, PairParams};
use crate::dem::lanes::Lane;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HookeStiffness {
    /// Normal stiffness k_n, N/m.
    pub kn: f64,
    /// Tangential stiffness k_t, N/m.
    pub kt: f64,
}

impl ContactLaw for HookeStiffness {
    const NAME: &'static str = "hooke";

    #[inline(always)]
    fn coefficients<S: Lane>(
        &self,
        p: &PairParams<S>,
        _delta: S,
        _r_eff: S,
        m_eff: S,
    ) -> ContactCoefficients<S> {
        // beta^2 = 1 / (1 + (pi/ln e)^2), so gamma = 2 |beta| sqrt(m k).
        let b = -p.beta;
        let (kn, kt) = (S::splat(self.kn), S::splat(self.kt));
        ContactCoefficients {
            kn,
            gamma_n: S::splat(2.0) * b * (m_eff * kn).sqrt(),
            kt,
            gamma_t: S::splat(2.0) * b * (m_eff * kt).sqrt(),
        }
    }

    fn normal_energy(&self, _p: &PairParams, delta: f64, _r_eff: f64) -> f64 {
        0.5 * self.kn * delta * delta
    }
}
