//! Time-step limits of explicit DEM and expected overlaps.
//!
//! - Rayleigh time (surface wave across a particle; LIGGGHTS' check):
//!   t_R = pi r sqrt(rho / G) / (0.1631 nu + 0.8766).
//! - Hertz contact duration of an elastic impact at speed v:
//!   t_c = 2 (delta_max / v) * I, delta_max = (15 m* v^2 / (16 Y* sqrt(R*)))^(2/5),
//!   I = integral_0^1 du / sqrt(1 - u^(5/2)) = (2/5) B(2/5, 1/2) = 1.471 638.
//!   Damping lengthens the contact, so this is the shortest duration.
//! - Hooke contact duration: t_c = pi / (omega_0 sqrt(1 - zeta^2)), omega_0 = sqrt(k_n / m*),
//!   zeta = -beta.

use std::f64::consts::PI;

/// integral_0^1 (1 - u^(5/2))^(-1/2) du = (2/5) Gamma(2/5) Gamma(1/2) / Gamma(9/10).
pub const HERTZ_DURATION_INTEGRAL: f64 = 1.471_637_592_162_352;

pub fn rayleigh_time(radius: f64, density: f64, shear_modulus: f64, poisson: f64) -> f64 {
    PI * radius * (density / shear_modulus).sqrt() / (0.1631 * poisson + 0.8766)
}

/// Largest overlap of an elastic Hertz impact at speed `v` (m).
pub fn hertz_max_overlap(y_star: f64, r_eff: f64, m_eff: f64, v: f64) -> f64 {
    (15.0 * m_eff * v * v / (16.0 * y_star * r_eff.sqrt())).powf(0.4)
}

/// Duration of an elastic Hertz impact at speed `v` (s).
pub fn hertz_contact_time(y_star: f64, r_eff: f64, m_eff: f64, v: f64) -> f64 {
    2.0 * hertz_max_overlap(y_star, r_eff, m_eff, v) / v * HERTZ_DURATION_INTEGRAL
}

/// Duration of a damped linear contact (s); `beta` = ln e / sqrt(ln^2 e + pi^2).
pub fn hooke_contact_time(kn: f64, m_eff: f64, beta: f64) -> f64 {
    let w0 = (kn / m_eff).sqrt();
    PI / (w0 * (1.0 - beta * beta).sqrt())
}

/// Largest overlap of an undamped linear impact at speed `v` (m).
pub fn hooke_max_overlap(kn: f64, m_eff: f64, v: f64) -> f64 {
    v * (m_eff / kn).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn duration_integral_by_quadrature() {
        // Substitute u = 1 - s^2 to remove the endpoint singularity, then midpoint rule.
        let n = 200_000;
        let mut sum = 0.0;
        for k in 0..n {
            let s = (k as f64 + 0.5) / n as f64;
            let u: f64 = 1.0 - s * s;
            sum += 2.0 * s / (1.0 - u.powf(2.5)).sqrt() / n as f64;
        }
        assert!((sum - HERTZ_DURATION_INTEGRAL).abs() < 1e-6, "{sum}");
    }

    #[test]
    fn rayleigh_matches_liggghts_reference() {
        // external-engines.md: 2 mm, 2700 kg/m^3, E = 70 GPa, nu = 0.3 -> 1.075e-6 s.
        let g = 70e9 / (2.0 * 1.3);
        let t = rayleigh_time(1e-3, 2700.0, g, 0.3);
        assert!((t / 1.075e-6 - 1.0).abs() < 0.005, "{t}");
    }
}
