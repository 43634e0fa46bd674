//! Normal-tangential contact laws, chosen by name from the scene (`contact.model`).
//!
//! Both laws follow LIGGGHTS' formulation (`model hertz` / `model hooke/stiffness` with
//! `tangential history`), so native and external runs of one scene agree:
//! - normal force  F_n = k_n delta - gamma_n v_n   (along n, from j to i; no clamp, as LIGGGHTS)
//! - tangential    F_t = -k_t s - gamma_t v_t, with the elastic displacement s integrated
//!   from the tangential velocity of the contact point, kept in the tangent plane, and
//!   limited by Coulomb: |k_t s| <= mu |F_n| (when sliding, F_t = -mu |F_n| s/|s|).
//!
//! The damping coefficients reproduce the material's restitution coefficient exactly for
//! both laws; tests check it against theory.

pub mod hertz_mindlin;
pub mod hooke;

pub use hertz_mindlin::HertzMindlin;
pub use hooke::HookeStiffness;

use super::material::PairParams;

/// Stiffness and damping of a contact at the current overlap.
#[derive(Clone, Copy, Debug)]
pub struct ContactCoefficients {
    /// Normal stiffness k_n (N/m): elastic normal force = k_n delta.
    pub kn: f64,
    /// Normal damping gamma_n (N s/m).
    pub gamma_n: f64,
    /// Tangential stiffness k_t (N/m).
    pub kt: f64,
    /// Tangential damping gamma_t (N s/m).
    pub gamma_t: f64,
}

/// A normal-tangential contact law.
pub trait ContactLaw: Sync + Send {
    /// Name used in scenes and summaries (`hertz`, `hooke`).
    const NAME: &'static str;

    /// Coefficients at overlap `delta` (m), effective radius `r_eff` (m), effective mass
    /// `m_eff` (kg), for the pair of materials `p`.
    fn coefficients(
        &self,
        p: &PairParams,
        delta: f64,
        r_eff: f64,
        m_eff: f64,
    ) -> ContactCoefficients;

    /// Elastic energy stored in the normal spring at overlap `delta` (J).
    fn normal_energy(&self, p: &PairParams, delta: f64, r_eff: f64) -> f64;
}

/// The law a scene selects.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ContactModel {
    Hertz(HertzMindlin),
    Hooke(HookeStiffness),
}

impl ContactModel {
    pub fn name(&self) -> &'static str {
        match self {
            ContactModel::Hertz(_) => HertzMindlin::NAME,
            ContactModel::Hooke(_) => HookeStiffness::NAME,
        }
    }

    pub fn normal_energy(&self, p: &PairParams, delta: f64, r_eff: f64) -> f64 {
        match self {
            ContactModel::Hertz(l) => l.normal_energy(p, delta, r_eff),
            ContactModel::Hooke(l) => l.normal_energy(p, delta, r_eff),
        }
    }
}
