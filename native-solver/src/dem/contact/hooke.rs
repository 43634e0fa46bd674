//! Linear spring-dashpot contact (LIGGGHTS `model hooke/stiffness tangential history`).
//!
//! Parameters: k_n (N/m) and k_t (N/m) from the scene (`contact.normal_stiffness`,
//! `contact.tangential_stiffness`); the restitution e of the materials sets the damping
//! gamma = sqrt(4 m* k / (1 + (pi / ln e)^2)) for the normal (k_n) and tangential (k_t)
//! springs. The damping ratio is then -ln e / sqrt(ln^2 e + pi^2), which makes the
//! half-period rebound speed exactly e times the impact speed.

use super::{ContactCoefficients, ContactLaw, PairParams};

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
    fn coefficients(
        &self,
        p: &PairParams,
        _delta: f64,
        _r_eff: f64,
        m_eff: f64,
    ) -> ContactCoefficients {
        // beta^2 = 1 / (1 + (pi/ln e)^2), so gamma = 2 |beta| sqrt(m k).
        let b = -p.beta;
        ContactCoefficients {
            kn: self.kn,
            gamma_n: 2.0 * b * (m_eff * self.kn).sqrt(),
            kt: self.kt,
            gamma_t: 2.0 * b * (m_eff * self.kt).sqrt(),
        }
    }

    fn normal_energy(&self, _p: &PairParams, delta: f64, _r_eff: f64) -> f64 {
        0.5 * self.kn * delta * delta
    }
}
