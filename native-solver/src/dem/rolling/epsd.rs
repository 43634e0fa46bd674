//! Elastic-plastic spring-dashpot rolling resistance (Iwashita & Oda 1998; Ai et al. 2011,
//! model C; LIGGGHTS `rolling_friction epsd`).
//!
//! Parameters: mu_r (the materials' `rolling_friction`) and the viscous damping ratio
//! eta_r (`rolling_viscous_damping`).
//! - rolling stiffness k_r = 2.25 k_n mu_r^2 R_r^2 (N m / rad),
//! - spring torque M_k += -k_r w_r dt, kept perpendicular to n, limited to
//!   mu_r |F_n| R_r (fully mobilised: plastic, no damping),
//! - damping torque M_d = -eta_r 2 sqrt(I_r k_r) w_r with I_r = 1/(1/I_i + 1/I_j),
//!   applied while the spring is not fully mobilised.

use super::{RollingInput, RollingLaw};
use crate::math::Vec3;

#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Epsd;

impl RollingLaw for Epsd {
    const NAME: &'static str = "epsd";

    #[inline(always)]
    fn torque(&self, c: &RollingInput, n: &Vec3, history: &mut Vec3) -> Vec3 {
        if c.mu_r == 0.0 {
            *history = Vec3::zeros();
            return Vec3::zeros();
        }
        let kr = 2.25 * c.kn * c.mu_r * c.mu_r * c.r_roll * c.r_roll;
        // Keep the stored torque in the current tangent plane.
        let h = *history - history.dot(n) * n;
        let mut mk = h - kr * c.dt * c.w_roll;
        let limit = c.mu_r * c.fn_mag * c.r_roll;
        let m = mk.norm();
        if m > limit {
            mk *= if m > 0.0 { limit / m } else { 0.0 };
            *history = mk;
            mk
        } else {
            *history = mk;
            let cr = c.damping_ratio * 2.0 * (kr / c.inv_inertia_sum).sqrt();
            mk - cr * c.w_roll
        }
    }
}
