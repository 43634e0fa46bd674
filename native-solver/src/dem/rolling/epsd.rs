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
use crate::dem::lanes::{Lane, V3};

#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Epsd;

impl RollingLaw for Epsd {
    const NAME: &'static str = "epsd";

    #[inline(always)]
    fn torque<S: Lane>(&self, c: &RollingInput<S>, n: &V3<S>, history: &mut V3<S>) -> V3<S> {
        let zero = S::splat(0.0);
        let none = c.mu_r.eq(zero);
        if S::all(none) {
            *history = V3::zeros();
            return V3::zeros();
        }
        let kr = S::splat(2.25) * c.kn * c.mu_r * c.mu_r * c.r_roll * c.r_roll;
        // Keep the stored torque in the current tangent plane.
        let h = *history - n.scale(history.dot(n));
        let mut mk = h - c.w_roll.scale(kr * S::splat(c.dt));
        let limit = c.mu_r * c.fn_mag * c.r_roll;
        let m = mk.norm();
        // Fully mobilised: the spring stretched no further than the limit, no damping
        // (x 1 keeps an elastic lane's spring as it is, to the bit).
        let plastic = m.gt(limit);
        let cap = S::select(m.gt(zero), limit / m, zero);
        mk = mk.scale(S::select(plastic, cap, S::splat(1.0)));
        let cr = c.damping_ratio * S::splat(2.0) * (kr / c.inv_inertia_sum).sqrt();
        let torque = V3::select(plastic, mk, mk - c.w_roll.scale(cr));
        *history = V3::select(none, V3::zeros(), mk);
        V3::select(none, V3::zeros(), torque)
    }
}
