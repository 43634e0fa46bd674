//! Materials and the per-pair contact parameters derived from them.

use std::f64::consts::PI;

/// A granular material (or a wall material). SI units.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct Material {
    /// Particle density, kg/m^3.
    pub density: f64,
    /// Young's modulus E, Pa.
    pub youngs_modulus: f64,
    /// Poisson ratio nu, in [0, 0.5).
    pub poisson_ratio: f64,
    /// Coefficient of restitution e, in (0, 1]; sets the normal and tangential damping.
    pub restitution: f64,
    /// Coulomb friction coefficient mu (sliding), >= 0.
    #[cfg_attr(feature = "serde", serde(default))]
    pub friction: f64,
    /// Rolling friction coefficient mu_r (paper Eq. 17), >= 0.
    #[cfg_attr(feature = "serde", serde(default))]
    pub rolling_friction: f64,
    /// Viscous damping ratio of the EPSD rolling model (LIGGGHTS `coeffRollViscousDamping`).
    #[cfg_attr(feature = "serde", serde(default))]
    pub rolling_viscous_damping: f64,
}

impl Material {
    /// Shear modulus G = E / (2 (1 + nu)).
    pub fn shear_modulus(&self) -> f64 {
        self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))
    }
}

/// Contact parameters of one pair of materials, computed once per run.
///
/// Mixing rules (the same LIGGGHTS applies to the per-material values bridge writes for it):
/// effective moduli from both materials; restitution, friction and rolling friction are the
/// arithmetic mean of the two materials (equal values give that value).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairParams {
    /// Effective Young's modulus Y* = 1 / ((1-nu1^2)/E1 + (1-nu2^2)/E2).
    pub y_star: f64,
    /// Effective shear modulus G* = 1 / (2(2-nu1)(1+nu1)/E1 + 2(2-nu2)(1+nu2)/E2).
    pub g_star: f64,
    pub restitution: f64,
    /// beta = ln e / sqrt(ln^2 e + pi^2) (<= 0), LIGGGHTS' damping factor.
    pub beta: f64,
    pub friction: f64,
    pub rolling_friction: f64,
    pub rolling_viscous_damping: f64,
}

impl PairParams {
    pub fn new(a: &Material, b: &Material) -> Self {
        let y_star = 1.0
            / ((1.0 - a.poisson_ratio.powi(2)) / a.youngs_modulus
                + (1.0 - b.poisson_ratio.powi(2)) / b.youngs_modulus);
        let g_star = 1.0
            / (2.0 * (2.0 - a.poisson_ratio) * (1.0 + a.poisson_ratio) / a.youngs_modulus
                + 2.0 * (2.0 - b.poisson_ratio) * (1.0 + b.poisson_ratio) / b.youngs_modulus);
        let restitution = 0.5 * (a.restitution + b.restitution);
        Self {
            y_star,
            g_star,
            restitution,
            beta: damping_beta(restitution),
            friction: 0.5 * (a.friction + b.friction),
            rolling_friction: 0.5 * (a.rolling_friction + b.rolling_friction),
            rolling_viscous_damping: 0.5 * (a.rolling_viscous_damping + b.rolling_viscous_damping),
        }
    }
}

/// beta(e) = ln e / sqrt(ln^2 e + pi^2); 0 for e = 1 (no damping).
pub fn damping_beta(e: f64) -> f64 {
    let l = e.ln();
    if l == 0.0 {
        0.0
    } else {
        l / (l * l + PI * PI).sqrt()
    }
}

/// The table of [`PairParams`] for every ordered pair of materials.
#[derive(Clone, Debug)]
pub struct PairTable {
    n: usize,
    pairs: Vec<PairParams>,
}

impl PairTable {
    pub fn new(materials: &[Material]) -> Self {
        let n = materials.len();
        let mut pairs = Vec::with_capacity(n * n);
        for a in materials {
            for b in materials {
                pairs.push(PairParams::new(a, b));
            }
        }
        Self { n, pairs }
    }

    #[inline(always)]
    pub fn get(&self, a: u16, b: u16) -> &PairParams {
        &self.pairs[a as usize * self.n + b as usize]
    }

    /// The table as a plain slice (for the force loops: a copy held in registers).
    pub fn view(&self) -> TableView<'_> {
        TableView {
            n: self.n,
            pairs: &self.pairs,
        }
    }
}

/// A borrowed [`PairTable`].
#[derive(Clone, Copy, Debug)]
pub struct TableView<'a> {
    n: usize,
    pairs: &'a [PairParams],
}

impl<'a> TableView<'a> {
    #[inline(always)]
    pub fn get(&self, a: u16, b: u16) -> &'a PairParams {
        &self.pairs[a as usize * self.n + b as usize]
    }
}
