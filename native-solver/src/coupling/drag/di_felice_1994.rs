//! Di Felice (1994), as written in the paper (Eqs. 4-7):
//!
//! F_d = 1/8 C_d rho pi d^2 |u| u eps^(1 - chi),
//! C_d = (0.63 + 4.8 / sqrt(Re))^2,  Re = eps rho d |u| / mu,
//! chi = 3.7 - 0.65 exp(-(1.5 - log10 Re)^2 / 2),
//!
//! with u = U_f - U_p the interstitial relative velocity. At Re -> 0 the law tends to
//! F = (4.8^2 / 8) pi mu d eps^(-chi) u / ... (finite beta), which is used below Re = 1e-12.

use super::{DragLaw, FluidAt};
use std::f64::consts::PI;

#[derive(Clone, Copy, Debug, Default)]
pub struct DiFelice1994;

/// The exponent chi of the void fraction correction.
pub fn chi(re: f64) -> f64 {
    if re <= 0.0 {
        return 3.7;
    }
    let l = 1.5 - re.log10();
    3.7 - 0.65 * (-0.5 * l * l).exp()
}

impl DragLaw for DiFelice1994 {
    fn beta(&self, f: &FluidAt, d: f64, u: f64) -> f64 {
        let re = f.eps * f.density * d * u / f.viscosity;
        let corr = f.eps.powf(1.0 - chi(re));
        if re < 1e-12 {
            // C_d |u| -> 4.8^2 mu / (eps rho d) as Re -> 0.
            return 0.125 * 4.8 * 4.8 * f.viscosity / (f.eps * d) * PI * d * d * corr;
        }
        let s = 0.63 + 4.8 / re.sqrt();
        0.125 * s * s * f.density * PI * d * d * u * corr
    }
}

#[cfg(test)]
mod tests {
    //! Against the published formulae, evaluated by hand (Python, double precision) and
    //! written out here, so the tests share nothing with the implementation above:
    //!
    //! | Re     | C_d = (0.63 + 4.8/sqrt Re)^2 | chi = 3.7 - 0.65 exp(-(1.5 - log10 Re)^2 / 2) |
    //! |--------|------------------------------|-----------------------------------------------|
    //! | 0.1    | 249.92235528869836           | 3.6714409931447856                            |
    //! | 1      | 29.4849                      | 3.488975896217073                             |
    //! | 10     | 4.6134455288698355           | 3.1263770133200133                            |
    //! | 31.62  | 2.200992160094335            | 3.05 (the minimum, at log10 Re = 1.5)          |
    //! | 100    | 1.2321                       | 3.1263770133200133                            |
    //! | 1000   | 0.6111945528869835           | 3.488975896217073                             |
    //! | 10^4   | 0.459684                     | 3.6714409931447856                            |
    //!
    //! C_d is Dallavalle's single-sphere curve that Di Felice (1994) uses; chi is his fit to
    //! the voidage exponent, which tends to 3.7 at low and high Re and dips to 3.05 at
    //! Re = 10^1.5 = 32.
    use super::*;

    const TABLE: [(f64, f64, f64); 7] = [
        (0.1, 249.922_355_288_698_36, 3.671_440_993_144_785_6),
        (1.0, 29.4849, 3.488_975_896_217_073),
        (10.0, 4.613_445_528_869_835_5, 3.126_377_013_320_013_3),
        (31.622_776_601_683_793, 2.200_992_160_094_335, 3.05),
        (100.0, 1.2321, 3.126_377_013_320_013_3),
        (1000.0, 0.611_194_552_886_983_5, 3.488_975_896_217_073),
        (1e4, 0.459_684, 3.671_440_993_144_785_6),
    ];

    /// Water-like fluid: the speed that gives `re` for a 1 mm sphere at void fraction eps.
    fn case(eps: f64, re: f64) -> (FluidAt, f64, f64) {
        let f = FluidAt {
            density: 1000.0,
            viscosity: 1e-3,
            eps,
        };
        let d = 1e-3;
        (f, d, re * f.viscosity / (eps * f.density * d))
    }

    #[test]
    fn drag_coefficient_is_dallavalles_at_void_fraction_one() {
        for (re, cd, _) in TABLE {
            let (f, d, u) = case(1.0, re);
            // beta = 1/8 C_d rho pi d^2 |u| (eps = 1: no correction).
            let cd_run = 8.0 * DiFelice1994.beta(&f, d, u) / (f.density * PI * d * d * u);
            // Round-off of a few operations only.
            assert!(
                (cd_run / cd - 1.0).abs() < 1e-12,
                "Re {re}: {cd_run} against {cd}"
            );
        }
    }

    #[test]
    fn chi_is_the_published_fit() {
        for (re, _, chi_ref) in TABLE {
            assert!((chi(re) - chi_ref).abs() < 1e-12, "Re {re}: {}", chi(re));
            // And in the force: at the same Re, beta(eps) u(eps) = beta(1) u(1) eps^(1-chi)
            // with u(eps) = u(1) / eps, so beta(eps) / beta(1) = eps^(-chi).
            let (f1, d, u1) = case(1.0, re);
            let (fe, _, ue) = case(0.5, re);
            let ratio = DiFelice1994.beta(&fe, d, ue) / DiFelice1994.beta(&f1, d, u1);
            let chi_run = -ratio.ln() / 0.5f64.ln();
            assert!((chi_run - chi_ref).abs() < 1e-10, "Re {re}: chi {chi_run}");
        }
        // 3.7 at both ends, 3.05 at the minimum (Re = 10^1.5), symmetric in log10 Re.
        assert!((chi(1e-4) - 3.7).abs() < 1e-4 && (chi(1e7) - 3.7).abs() < 1e-4);
        for re in [1.0, 20.0, 40.0, 500.0] {
            assert!(chi(re) > 3.05);
            assert!((chi(re) - chi(1e3 / re)).abs() < 1e-12);
        }
    }

    #[test]
    fn force_on_a_millimetre_grain() {
        // d = 1 mm at 0.1 m/s relative speed in rho = 1000, mu = 1e-3 (Re = 100 at eps = 1):
        // F = 1/8 C_d rho pi d^2 u^2 = 1/8 1.2321 1000 pi 1e-6 0.01 = 4.83844538560998e-6 N.
        // At eps = 0.6: Re = 60, C_d = 1.5616934425954152, chi = 3.074664501166958,
        // eps^(1-chi) = 2.885770074503676, F = 1.7697723185026732e-5 N.
        let f = |eps: f64| FluidAt {
            density: 1000.0,
            viscosity: 1e-3,
            eps,
        };
        let force = |eps: f64| DiFelice1994.beta(&f(eps), 1e-3, 0.1) * 0.1;
        assert!((force(1.0) / 4.838_445_385_609_98e-6 - 1.0).abs() < 1e-12);
        assert!((force(0.6) / 1.769_772_318_502_673_2e-5 - 1.0).abs() < 1e-12);
    }

    #[test]
    fn creeping_flow_limit_is_dallavalles_stokes_constant() {
        // Re -> 0: C_d -> 4.8^2 / Re = 23.04 / Re, i.e. beta -> (23.04 / 24) 3 pi mu d
        // eps^(-3.7) = 0.96 3 pi mu d eps^(-3.7); the branch below Re = 1e-12 must join it.
        for eps in [1.0f64, 0.7] {
            let stokes = 0.96 * 3.0 * PI * 1e-3 * 1e-3 * eps.powf(-3.7);
            for re in [1e-9, 1.1e-12, 0.9e-12, 0.0] {
                let (f, d, u) = case(eps, re);
                let b = DiFelice1994.beta(&f, d, u);
                // The next term of (0.63 + 4.8 / sqrt Re)^2 is 2 0.63 sqrt(Re) / 4.8 = 8e-6
                // at Re = 1e-9.
                assert!(
                    (b / stokes - 1.0).abs() < 1e-5,
                    "eps {eps} Re {re}: {b} {stokes}"
                );
            }
        }
    }
}
