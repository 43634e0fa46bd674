//! Schiller and Naumann (1933), a single sphere without void fraction correction:
//! C_d = 24/Re (1 + 0.15 Re^0.687) for Re <= 1000, 0.44 above; Re = rho d |u| / mu;
//! F_d = 1/8 C_d rho pi d^2 |u| u. Tends to Stokes' 3 pi mu d at Re -> 0.

use super::{DragLaw, FluidAt};
use std::f64::consts::PI;

#[derive(Clone, Copy, Debug, Default)]
pub struct SchillerNaumann1933;

impl DragLaw for SchillerNaumann1933 {
    fn beta(&self, f: &FluidAt, d: f64, u: f64) -> f64 {
        let re = f.density * d * u / f.viscosity;
        if re <= 1000.0 {
            // 1/8 (24/Re)(1 + 0.15 Re^0.687) rho pi d^2 u = 3 pi mu d (1 + 0.15 Re^0.687).
            3.0 * PI * f.viscosity * d * (1.0 + 0.15 * re.powf(0.687))
        } else {
            0.125 * 0.44 * f.density * PI * d * d * u
        }
    }
}

#[cfg(test)]
mod tests {
    //! Against the published formula evaluated by hand (Python, double precision), and
    //! against the standard drag curve of a sphere as Clift, Grace & Weber (1978, Table 5.2)
    //! fit it to the measurements:
    //!
    //! | Re     | 24/Re (1 + 0.15 Re^0.687), 0.44 above 1000 | standard curve     | difference |
    //! |--------|---------------------------------------------|--------------------|------------|
    //! | 0.1    | 247.4012061455429                           | 244.25732685745928 | +1.3%      |
    //! | 1      | 27.6                                        | 27.156             | +1.6%      |
    //! | 10     | 4.151065940489262                           | 4.258390576302238  | -2.5%      |
    //! | 100    | 1.0917310910948732                          | 1.0870171641572397 | +0.4%      |
    //! | 1000   | 0.438288140019997                           | 0.4710857854203698 | -7.0%      |
    //! | 2000   | 0.44                                        | 0.42113374746322124| +4.5%      |
    //! | 5000   | 0.44                                        | 0.3872751525869864 | +13.6%     |
    //!
    //! Standard curve: 24/Re (1 + 0.1315 Re^(0.82 - 0.05 w)) for Re <= 20, 24/Re (1 + 0.1935
    //! Re^0.6305) to 260, log10 C_d = 1.6435 - 1.1242 w + 0.1558 w^2 to 1500, and -2.4571 +
    //! 2.5558 w - 0.9295 w^2 + 0.1049 w^3 to 1.2e4 (w = log10 Re).
    use super::*;

    const TABLE: [(f64, f64, f64); 7] = [
        (0.1, 247.401_206_145_542_9, 244.257_326_857_459_28),
        (1.0, 27.6, 27.156),
        (10.0, 4.151_065_940_489_262, 4.258_390_576_302_238),
        (100.0, 1.091_731_091_094_873_2, 1.087_017_164_157_239_7),
        (1000.0, 0.438_288_140_019_997, 0.471_085_785_420_369_8),
        (2000.0, 0.44, 0.421_133_747_463_221_24),
        (5000.0, 0.44, 0.387_275_152_586_986_4),
    ];

    fn cd(re: f64, eps: f64) -> f64 {
        let f = FluidAt {
            density: 1000.0,
            viscosity: 1e-3,
            eps,
        };
        let d = 1e-3;
        let u = re * f.viscosity / (f.density * d);
        8.0 * SchillerNaumann1933.beta(&f, d, u) / (f.density * PI * d * d * u)
    }

    #[test]
    fn drag_coefficient_is_the_published_formula() {
        for (re, formula, _) in TABLE {
            // No void fraction correction: the same at eps = 1 and 0.5.
            for eps in [1.0, 0.5] {
                let c = cd(re, eps);
                assert!(
                    (c / formula - 1.0).abs() < 1e-12,
                    "Re {re}: {c} against {formula}"
                );
            }
        }
    }

    #[test]
    fn drag_coefficient_follows_the_standard_curve() {
        for (re, _, curve) in TABLE {
            // The correlation's own deviation from the measured curve (the table above):
            // within 3% up to Re = 100, 7% at Re = 1000; above, 0.44 stands for the Newton
            // regime, where the measured C_d falls from 0.47 to 0.39 (Re 1e3 to 1.2e4).
            let tol = match re {
                r if r <= 100.0 => 0.03,
                r if r <= 1000.0 => 0.075,
                _ => 0.15,
            };
            let c = cd(re, 1.0);
            assert!(
                (c / curve - 1.0).abs() < tol,
                "Re {re}: {c} against {curve}"
            );
        }
    }

    #[test]
    fn force_on_a_millimetre_grain() {
        // d = 1 mm at 0.1 m/s in rho = 1000, mu = 1e-3: Re = 100, C_d = 1.0917310910948732,
        // F = 1/8 C_d rho pi d^2 u^2 = 4.287217969349029e-6 N.
        let f = FluidAt {
            density: 1000.0,
            viscosity: 1e-3,
            eps: 1.0,
        };
        let force = SchillerNaumann1933.beta(&f, 1e-3, 0.1) * 0.1;
        assert!(
            (force / 4.287_217_969_349_029e-6 - 1.0).abs() < 1e-12,
            "{force}"
        );
    }

    #[test]
    fn creeping_flow_limit_is_stokes() {
        // 24/Re: beta -> 3 pi mu d; the correction 0.15 Re^0.687 is 1.2e-7 at Re = 1e-9.
        let f = FluidAt {
            density: 1000.0,
            viscosity: 1e-3,
            eps: 1.0,
        };
        let u = 1e-9 * f.viscosity / (f.density * 1e-3);
        let b = SchillerNaumann1933.beta(&f, 1e-3, u);
        assert!((b / (3.0 * PI * 1e-3 * 1e-3) - 1.0).abs() < 1e-6);
    }
}
