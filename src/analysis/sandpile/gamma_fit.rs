//! Maximum-likelihood fit of a Gamma distribution to the local void ratios (Zhao & Shan
//! 2013, Fig. 8), with its standard errors and a Kolmogorov-Smirnov goodness of fit.
//!
//! Density f(x) = x^(k-1) e^(-x/theta) / (Gamma(k) theta^k). The likelihood equations give
//! theta = xbar / k and ln k - psi(k) = s, s = ln xbar - mean(ln x), solved by Newton's
//! method from Minka's start k0 = (3 - s + sqrt((s - 3)^2 + 24 s)) / (12 s).
//!
//! Standard errors from the inverse Fisher information of n samples,
//! I = n [[psi'(k), 1/theta], [1/theta, k/theta^2]]:
//!   Var k = k / (n (k psi'(k) - 1)),   Var theta = theta^2 psi'(k) / (n (k psi'(k) - 1)).
//!
//! Goodness of fit: D = sup |F_n(x) - F(x)| against the fitted Gamma; p-value from the
//! Kolmogorov distribution, Q(lambda) = 2 sum_{j>=1} (-1)^(j-1) exp(-2 j^2 lambda^2) with
//! lambda = (sqrt(n) + 0.12 + 0.11/sqrt(n)) D (Stephens' small-sample form). The parameters
//! are fitted to the same data, which makes D smaller than for a fixed distribution, so this
//! p-value is larger than the exact (Lilliefors-type) one: a small p-value rejects the
//! Gamma shape for sure, a large one does not prove it.
//!
//! statrs gives digamma, the Gamma distribution's pdf and cdf; the trigamma psi' is not in
//! statrs and is written below (recurrence to x >= 20, then the asymptotic series).

use serde::{Deserialize, Serialize};
use statrs::distribution::{Continuous, ContinuousCDF, Gamma};
use statrs::function::gamma::digamma;

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct GammaFit {
    pub samples: usize,
    pub shape: f64,
    pub shape_err: f64,
    /// theta (the mean is shape * scale).
    pub scale: f64,
    pub scale_err: f64,
    pub ks_statistic: f64,
    pub ks_p_value: f64,
}

impl GammaFit {
    pub fn pdf(&self, x: f64) -> f64 {
        Gamma::new(self.shape, 1.0 / self.scale).map_or(f64::NAN, |g| g.pdf(x))
    }
}

/// psi'(x) for x > 0.
pub fn trigamma(mut x: f64) -> f64 {
    let mut acc = 0.0;
    while x < 20.0 {
        acc += 1.0 / (x * x);
        x += 1.0;
    }
    let x2 = 1.0 / (x * x);
    // 1/x + 1/(2x^2) + 1/(6x^3) - 1/(30x^5) + 1/(42x^7) - 1/(30x^9)
    acc + 1.0 / x
        + x2 / 2.0
        + (x2 / x) * (1.0 / 6.0 - x2 * (1.0 / 30.0 - x2 * (1.0 / 42.0 - x2 / 30.0)))
}

/// The fit; None with fewer than 2 samples, a non-positive sample, or all samples equal.
pub fn fit(samples: &[f64]) -> Option<GammaFit> {
    let n = samples.len();
    if n < 2 || samples.iter().any(|&x| !x.is_finite() || x <= 0.0) {
        return None;
    }
    let nf = n as f64;
    let mean = samples.iter().sum::<f64>() / nf;
    let s = mean.ln() - samples.iter().map(|x| x.ln()).sum::<f64>() / nf;
    if s.is_nan() || s <= 0.0 {
        return None;
    }
    let mut k = (3.0 - s + ((s - 3.0).powi(2) + 24.0 * s).sqrt()) / (12.0 * s);
    for _ in 0..50 {
        let g = k.ln() - digamma(k) - s;
        let dg = 1.0 / k - trigamma(k);
        let step = g / dg;
        k = (k - step).max(k / 10.0);
        if step.abs() < 1e-14 * k {
            break;
        }
    }
    let theta = mean / k;
    let det = k * trigamma(k) - 1.0;
    let shape_err = (k / (nf * det)).sqrt();
    let scale_err = (theta * theta * trigamma(k) / (nf * det)).sqrt();
    let dist = Gamma::new(k, 1.0 / theta).ok()?;
    let mut sorted = samples.to_vec();
    sorted.sort_by(f64::total_cmp);
    let d = sorted
        .iter()
        .enumerate()
        .map(|(i, &x)| {
            let f = dist.cdf(x);
            ((i + 1) as f64 / nf - f).max(f - i as f64 / nf)
        })
        .fold(0.0, f64::max);
    Some(GammaFit {
        samples: n,
        shape: k,
        shape_err,
        scale: theta,
        scale_err,
        ks_statistic: d,
        ks_p_value: kolmogorov_q((nf.sqrt() + 0.12 + 0.11 / nf.sqrt()) * d),
    })
}

/// Q(lambda) = P(K > lambda) of the Kolmogorov distribution.
pub fn kolmogorov_q(lambda: f64) -> f64 {
    if lambda < 0.2 {
        return 1.0;
    }
    let mut sum = 0.0;
    for j in 1..=100 {
        let jf = j as f64;
        let term = (-2.0 * jf * jf * lambda * lambda).exp();
        sum += if j % 2 == 1 { term } else { -term };
        if term < 1e-16 {
            break;
        }
    }
    (2.0 * sum).clamp(0.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn trigamma_has_its_known_values() {
        // psi'(1) = pi^2/6, psi'(1/2) = pi^2/2, psi'(10) = pi^2/6 - sum_{j=1}^{9} 1/j^2.
        let pi2 = std::f64::consts::PI.powi(2);
        assert!((trigamma(1.0) - pi2 / 6.0).abs() < 1e-12);
        assert!((trigamma(0.5) - pi2 / 2.0).abs() < 1e-12);
        let t10 = pi2 / 6.0 - (1..10).map(|j| 1.0 / (j * j) as f64).sum::<f64>();
        assert!((trigamma(10.0) - t10).abs() < 1e-13);
    }

    #[test]
    fn the_kolmogorov_tail_has_its_tabulated_values() {
        // Q(1.36) = 0.0494 and Q(1.63) = 0.0098 (the 5% and 1% critical values).
        assert!((kolmogorov_q(1.358) - 0.05).abs() < 5e-4);
        assert!((kolmogorov_q(1.628) - 0.01).abs() < 2e-4);
    }

    /// n = 3000 draws from Gamma(k = 9, theta = 0.14) (mean 1.26, like a pile's void ratio),
    /// by inverting statrs' cdf at uniform numbers. The MLE is asymptotically normal with
    /// the errors derived in the module doc, so each estimate lies within 4 of its errors
    /// of the truth (a 6e-5 chance to fail per parameter for a fixed seed, here a fixed pass).
    #[test]
    fn samples_of_a_known_gamma_fit_back_within_their_errors() {
        let (k, theta) = (9.0, 0.14);
        let g = Gamma::new(k, 1.0 / theta).unwrap();
        let mut rng = rand_pcg::Pcg64::seed_from_u64(17);
        let xs: Vec<f64> = (0..3000)
            .map(|_| g.inverse_cdf(rng.gen_range(1e-9..1.0 - 1e-9)))
            .collect();
        let f = fit(&xs).unwrap();
        // Predicted error: k psi'(k) - 1 = 0.05761 at k = 9, so se(k) = sqrt(9 / (3000 * 0.05761))
        // = 0.2282; the fit evaluates it at its own k, within a few per cent of 9 (se ~ k).
        assert!((f.shape_err - 0.2282).abs() < 0.015, "{}", f.shape_err);
        assert!(
            (f.shape - k).abs() < 4.0 * f.shape_err,
            "{} +- {}",
            f.shape,
            f.shape_err
        );
        assert!(
            (f.scale - theta).abs() < 4.0 * f.scale_err,
            "{} +- {}",
            f.scale,
            f.scale_err
        );
        // The mean is fitted exactly: k theta = xbar.
        let mean = xs.iter().sum::<f64>() / xs.len() as f64;
        assert!((f.shape * f.scale - mean).abs() < 1e-12);
        assert!(f.ks_p_value > 0.01, "KS p = {}", f.ks_p_value);
        // Uniform numbers are not Gamma-distributed: the test sees it.
        let u: Vec<f64> = (0..3000).map(|_| rng.gen_range(0.5..2.0)).collect();
        assert!(fit(&u).unwrap().ks_p_value < 1e-3);
    }
}
