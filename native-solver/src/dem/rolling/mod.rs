//! Rolling resistance models, chosen by name (`contact.rolling`).
//!
//! Both act on the rolling part of the relative angular velocity,
//! w_r = (w_i - w_j) minus its component along the contact normal (twisting is free),
//! and use the rolling radius R_r = r_i r_j / (r_i + r_j) (r_i for a wall contact).
//! - [`ConstantTorque`]: Zhou et al. (1999), paper Eq. 17 (LIGGGHTS `rolling_friction cdt`).
//! - [`Epsd`]: elastic-plastic spring-dashpot (LIGGGHTS `rolling_friction epsd`).
//!
//! A model returns the torque on particle i; particle j receives its opposite.

pub mod constant_torque;
pub mod epsd;

pub use constant_torque::ConstantTorque;
pub use epsd::Epsd;

use crate::math::Vec3;

/// What a rolling model sees of one contact.
#[derive(Clone, Copy, Debug)]
pub struct RollingInput {
    /// Rolling friction coefficient of the pair.
    pub mu_r: f64,
    /// Viscous damping ratio (EPSD only).
    pub damping_ratio: f64,
    /// Normal force magnitude |F_n| (N).
    pub fn_mag: f64,
    /// Normal stiffness of the contact (N/m).
    pub kn: f64,
    /// Rolling radius R_r (m).
    pub r_roll: f64,
    /// Rolling relative angular velocity w_r (rad/s), normal part removed.
    pub w_roll: Vec3,
    /// 1/I_i + 1/I_j (1/I_i for a wall).
    pub inv_inertia_sum: f64,
    /// 1 / (contacts of the busier of the two particles), from the last step.
    pub share: f64,
    pub dt: f64,
}

pub trait RollingLaw: Sync + Send {
    const NAME: &'static str;
    /// Torque on particle i. `history` is this contact's rolling spring torque (EPSD).
    fn torque(&self, input: &RollingInput, normal: &Vec3, history: &mut Vec3) -> Vec3;
}

/// No rolling resistance (used whenever every rolling friction is zero).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct NoRolling;

impl RollingLaw for NoRolling {
    const NAME: &'static str = "none";
    #[inline(always)]
    fn torque(&self, _: &RollingInput, _: &Vec3, _: &mut Vec3) -> Vec3 {
        Vec3::zeros()
    }
}

/// The model a scene selects.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RollingModel {
    None,
    ConstantTorque,
    Epsd,
}

impl RollingModel {
    pub fn name(&self) -> &'static str {
        match self {
            RollingModel::None => NoRolling::NAME,
            RollingModel::ConstantTorque => ConstantTorque::NAME,
            RollingModel::Epsd => Epsd::NAME,
        }
    }
}
