//! Vertical pressure on the base of the pile in radial rings (Zhao & Shan 2013, section 4.2,
//! Fig. 7 and Table 2).
//!
//! Ring k spans r_k <= r < r_k + w over 0 <= r <= R_c, where R_c = R - rbar (R the panel
//! radius, rbar the mean particle radius: a contact point of a particle resting on the panel
//! lies at most R - r_i from the axis). Its pressure is the sum of the vertical forces of the
//! panel contacts whose contact point lies in it, over its area:
//!
//!   sigma_k = sum_c F_c,z / A_k,   A_k = pi ((r_k + w)^2 - r_k^2).
//!
//! Sampling error: the contacts of a ring are taken as a random (Poisson) set with
//! independent forces, so Var(sum F) = E[N] E[F^2] and
//!
//!   se(sigma_k) = sqrt(sum_c F_c,z^2) / A_k,
//!
//! which counts both the number of contacts and the scatter of their forces; with N
//! similar forces it is sigma_k / sqrt(N). An empty ring gets one mean contact force (over
//! all rings) over its area as its error. Wall forces are correlated over several
//! diameters, so rings are at least two mean diameters wide (R_c / 10 where wider).
//!
//! Normalised by the unit weight times H_a ([`super::unit_weight`] says which unit weight):
//! the dip stress is the centre ring's, the peak stress the largest ring's, and the relative
//! pressure dip is (peak - dip) / peak (Table 2, note a), with
//! se = sqrt((se_dip / peak)^2 + (dip se_peak / peak^2)^2) (independent rings). When the
//! centre ring is the peak the dip is 0 and its error is the centre ring's relative error
//! se_dip / dip (the smallest dip the centre ring could show).

use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Ring {
    pub r_inner: f64,
    pub r_outer: f64,
    pub contacts: usize,
    /// Sum of the vertical contact forces (N).
    pub force: f64,
    /// Pressure and its sampling error (Pa).
    pub stress: f64,
    pub stress_err: f64,
    /// Divided by the unit weight times H_a.
    pub normalised: f64,
    pub normalised_err: f64,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Profile {
    pub ring_width: f64,
    pub r_outer: f64,
    pub rings: Vec<Ring>,
    /// Unit weight times H_a (Pa), the scale of `normalised`.
    pub scale: f64,
    pub dip_stress: f64,
    pub dip_stress_err: f64,
    pub peak_stress: f64,
    pub peak_stress_err: f64,
    /// Radius of the middle of the peak ring (m).
    pub peak_radius: f64,
    pub relative_pressure_dip: f64,
    pub relative_pressure_dip_err: f64,
}

/// The ring width: at least two mean diameters, R_c / 10 where wider, or `chosen`; then
/// adjusted so that a whole number of rings fills [0, R_c].
pub fn ring_width(r_outer: f64, mean_diameter: f64, chosen: Option<f64>) -> f64 {
    let w = chosen.unwrap_or((2.0 * mean_diameter).max(r_outer / 10.0));
    let n = (r_outer / w).round().max(1.0);
    r_outer / n
}

/// Rings from contact radii and vertical forces; `scale` normalises them.
pub fn profile(r: &[f64], fz: &[f64], r_outer: f64, width: f64, scale: f64) -> Profile {
    let n = (r_outer / width).round().max(1.0) as usize;
    let mut sum = vec![0.0; n];
    let mut sum2 = vec![0.0; n];
    let mut count = vec![0usize; n];
    for (ri, fi) in r.iter().zip(fz) {
        let k = ((ri / width).floor().max(0.0) as usize).min(n - 1);
        sum[k] += fi;
        sum2[k] += fi * fi;
        count[k] += 1;
    }
    let total: usize = count.iter().sum();
    let mean_force = sum.iter().sum::<f64>() / total.max(1) as f64;
    let rings: Vec<Ring> = (0..n)
        .map(|k| {
            let (a, b) = (k as f64 * width, (k + 1) as f64 * width);
            let area = std::f64::consts::PI * (b * b - a * a);
            // An empty ring: the error is one mean contact's force over its area.
            let e = if count[k] == 0 {
                mean_force.abs()
            } else {
                sum2[k].sqrt()
            } / area;
            let s = sum[k] / area;
            Ring {
                r_inner: a,
                r_outer: b,
                contacts: count[k],
                force: sum[k],
                stress: s,
                stress_err: e,
                normalised: s / scale,
                normalised_err: e / scale,
            }
        })
        .collect();
    let dip = &rings[0];
    let (pk, peak) = rings
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.normalised.total_cmp(&b.1.normalised))
        .expect("at least one ring");
    let (d, ed, p, ep) = (
        dip.normalised,
        dip.normalised_err,
        peak.normalised,
        peak.normalised_err,
    );
    let (rel, rel_err) = if pk == 0 {
        (0.0, if d > 0.0 { ed / d } else { f64::NAN })
    } else {
        let rel = (p - d) / p;
        (rel, ((ed / p).powi(2) + (d * ep / (p * p)).powi(2)).sqrt())
    };
    Profile {
        ring_width: width,
        r_outer,
        scale,
        dip_stress: d,
        dip_stress_err: ed,
        peak_stress: p,
        peak_stress_err: ep,
        peak_radius: 0.5 * (peak.r_inner + peak.r_outer),
        relative_pressure_dip: rel,
        relative_pressure_dip_err: rel_err,
        rings,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// Contacts placed uniformly at random (6875 points on a 6 x 6 square, of which the
    /// unit disc holds about 600: a nearly Poisson set) with forces uniform on [0.5, 1.5] N:
    /// the true pressure is 6875 / 36 (1 N per point) everywhere on the disc, and the ring
    /// errors must describe the scatter of the rings about it.
    #[test]
    fn a_uniform_random_load_gives_a_flat_profile_within_its_sampling_errors() {
        let (big_r, n) = (1.0, 6875);
        let truth = n as f64 / 36.0;
        let mut rng = rand_pcg::Pcg64::seed_from_u64(5);
        let (mut within1, mut total, mut dips_ok) = (0, 0, 0);
        let trials = 100;
        for _ in 0..trials {
            let (mut r, mut f) = (Vec::new(), Vec::new());
            for _ in 0..n {
                let (x, y): (f64, f64) = (rng.gen_range(-3.0..3.0), rng.gen_range(-3.0..3.0));
                let force = rng.gen_range(0.5..1.5);
                if x.hypot(y) <= big_r {
                    r.push(x.hypot(y));
                    f.push(force);
                }
            }
            let w = ring_width(big_r, 0.1, None);
            let p = profile(&r, &f, big_r, w, truth);
            assert_eq!(p.rings.len(), 5);
            for ring in &p.rings {
                let z = (ring.normalised - 1.0) / ring.normalised_err;
                assert!(z.abs() < 5.0, "a ring {z:.1} errors off a flat profile");
                within1 += (z.abs() < 1.0) as usize;
                total += 1;
            }
            // No dip: (peak - dip) stays within three of its errors (the peak is the largest
            // of five noisy rings, so it sits above the truth by about one error).
            dips_ok += (p.relative_pressure_dip <= 3.0 * p.relative_pressure_dip_err) as usize;
        }
        // About 68% of the rings lie within one error if the errors are right (normal
        // approximation; 500 rings: +-2.1% binomial scatter, so 60-76% at four sigma).
        let frac = within1 as f64 / total as f64;
        assert!(
            (0.60..0.76).contains(&frac),
            "{frac} of rings within one error"
        );
        assert!(
            dips_ok >= 95,
            "{dips_ok} of {trials} profiles show no significant dip"
        );
    }

    #[test]
    fn an_empty_ring_has_the_error_of_one_mean_contact() {
        let p = profile(&[0.5, 0.6], &[1.0, 3.0], 1.0, 0.25, 1.0);
        let a0 = std::f64::consts::PI * 0.0625;
        assert_eq!(p.rings[0].contacts, 0);
        assert!((p.rings[0].stress_err - 2.0 / a0).abs() < 1e-12);
        assert_eq!(p.dip_stress, 0.0);
        assert!((p.relative_pressure_dip - 1.0).abs() < 1e-15);
    }

    #[test]
    fn a_centre_peak_has_no_dip() {
        let p = profile(&[0.05, 0.05, 0.5], &[2.0, 2.0, 1.0], 1.0, 0.25, 1.0);
        assert_eq!(p.relative_pressure_dip, 0.0);
        assert!((p.relative_pressure_dip_err - 0.5f64.sqrt()).abs() < 1e-12);
    }
}
