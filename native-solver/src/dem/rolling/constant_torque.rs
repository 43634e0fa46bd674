//! Constant directional torque, Zhou et al. (1999); paper Eq. 17:
//! M_r = -mu_r |F_n| R_r w_r / |w_r|.
//!
//! Parameters: mu_r (dimensionless, the materials' `rolling_friction`).
//! The torque opposes rolling and cannot reverse it within one step: its magnitude is
//! capped at |w_r| / (dt (1/I_i + 1/I_j)) / n, the torque that stops the relative rolling in
//! exactly one step, shared among the n contacts of the busier particle (so that all its
//! contacts together cannot reverse its rotation either, which would make the cap itself
//! unstable). Without the cap the torque flips sign every step at rest (the known chatter
//! of the model); with it a particle on a slope shallower than atan(mu_r) stops, as theory
//! says.

use super::{RollingInput, RollingLaw};
use crate::math::Vec3;

#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ConstantTorque;

impl RollingLaw for ConstantTorque {
    const NAME: &'static str = "constant_torque";

    #[inline(always)]
    fn torque(&self, c: &RollingInput, _n: &Vec3, _history: &mut Vec3) -> Vec3 {
        // mu_r first: no square root for a pair without rolling friction.
        if c.mu_r == 0.0 {
            return Vec3::zeros();
        }
        let w = c.w_roll.norm();
        if w == 0.0 {
            return Vec3::zeros();
        }
        let full = c.mu_r * c.fn_mag * c.r_roll;
        let stop = c.share * w / (c.dt * c.inv_inertia_sum);
        -(full.min(stop) / w) * c.w_roll
    }
}
