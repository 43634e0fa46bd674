//! Terzaghi's one-dimensional consolidation with one drained face (paper Eqs. 12-16).

use std::f64::consts::PI;

/// Average degree of consolidation U(Tv) = 1 - sum 2/M^2 exp(-M^2 Tv), M = pi (2m+1)/2.
pub fn degree(tv: f64) -> f64 {
    if tv <= 0.0 {
        return 0.0;
    }
    let mut s = 0.0;
    for m in 0..200 {
        let big_m = PI * (2 * m + 1) as f64 / 2.0;
        let term = 2.0 / (big_m * big_m) * (-big_m * big_m * tv).exp();
        s += term;
        if term < 1e-17 {
            break;
        }
    }
    1.0 - s
}

/// Excess pore pressure p/p0 at depth z below the drained face of a layer of height h
/// (Eq. 16, with its sum written over odd n).
pub fn pore_pressure(z_over_h: f64, tv: f64) -> f64 {
    let mut s = 0.0;
    for m in 0..400 {
        let big_m = PI * (2 * m + 1) as f64 / 2.0;
        s += 2.0 / big_m * (big_m * z_over_h).sin() * (-big_m * big_m * tv).exp();
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_values() {
        // Textbook: U = 50% at Tv = 0.197, U = 90% at Tv = 0.848.
        assert!((degree(0.197) - 0.5).abs() < 2e-3);
        assert!((degree(0.848) - 0.9).abs() < 2e-3);
        // Early times: U = sqrt(4 Tv / pi).
        assert!((degree(0.01) - (0.04f64 / PI).sqrt()).abs() < 1e-6);
        assert!((pore_pressure(0.5, 1e-4) - 1.0).abs() < 1e-3);
    }
}
