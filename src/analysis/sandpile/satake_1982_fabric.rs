//! Satake's (1982) contact-normal fabric tensor and two scalar anisotropies (Zhao & Shan
//! 2013, section 4.4 and Table 2).
//!
//!   F = (1/N_c) sum_c n_c (x) n_c      (trace 1; F = I/3 for isotropic normals)
//!
//! over particle-particle contacts c with unit normals n_c. The paper uses "its second
//! invariant" without saying which normalisation; two are reported:
//! - Kanatani's deviator a = 15/2 (F - I/3), the anisotropy sqrt(3/2 a:a) (as in the
//!   paper's reference [14], Guo & Zhao 2013). It is 0 for isotropic normals and 7.5 when
//!   every normal is parallel (F = diag(0, 0, 1)); the headline value.
//! - the principal difference F_1 - F_3 (largest less smallest eigenvalue), from 0 to 1.
//!
//! Finite samples of isotropic normals are not exactly isotropic: with N independent
//! uniformly distributed normals E[(F - I/3):(F - I/3)] = (2/3)/N, so the Kanatani
//! anisotropy has an RMS of 7.5 / sqrt(N) (`isotropic_floor`): values near it are noise.

use nalgebra::{Matrix3, SymmetricEigen};
use native_solver::Vec3;
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Fabric {
    pub contacts: usize,
    /// F, row by row.
    pub tensor: [[f64; 3]; 3],
    /// Eigenvalues of F, largest first.
    pub eigenvalues: [f64; 3],
    /// sqrt(3/2 a:a), a = 15/2 (F - I/3).
    pub kanatani_anisotropy: f64,
    /// F_1 - F_3.
    pub principal_difference: f64,
    /// 7.5 / sqrt(N_c): the RMS anisotropy of N_c isotropic random normals.
    pub isotropic_floor: f64,
}

/// The fabric of the given normals (any length; they are normalised). None without any.
pub fn fabric(normals: impl Iterator<Item = Vec3>) -> Option<Fabric> {
    let mut f = Matrix3::zeros();
    let mut n = 0usize;
    for v in normals {
        let norm = v.norm();
        if norm > 0.0 && norm.is_finite() {
            let u = v / norm;
            f += u * u.transpose();
            n += 1;
        }
    }
    if n == 0 {
        return None;
    }
    f /= n as f64;
    let dev = (f - Matrix3::identity() / 3.0) * 7.5;
    let kanatani = (1.5 * dev.component_mul(&dev).sum()).sqrt();
    let mut eig: Vec<f64> = SymmetricEigen::new(f).eigenvalues.iter().copied().collect();
    eig.sort_by(|a, b| b.total_cmp(a));
    let tensor = [0, 1, 2].map(|r| [0, 1, 2].map(|c| f[(r, c)]));
    Some(Fabric {
        contacts: n,
        tensor,
        eigenvalues: [eig[0], eig[1], eig[2]],
        kanatani_anisotropy: kanatani,
        principal_difference: eig[0] - eig[2],
        isotropic_floor: 7.5 / (n as f64).sqrt(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn lattice_normals_are_isotropic_and_parallel_ones_are_the_maximum() {
        // The 12 FCC neighbour directions (1,1,0)/sqrt2 and permutations: F = I/3 exactly.
        let mut fcc = Vec::new();
        for (a, b) in [(0, 1), (1, 2), (0, 2)] {
            for (sa, sb) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)] {
                let mut v = Vec3::zeros();
                v[a] = sa;
                v[b] = sb;
                fcc.push(v);
            }
        }
        let f = fabric(fcc.into_iter()).unwrap();
        assert!(f.kanatani_anisotropy < 1e-14 && f.principal_difference < 1e-14);
        // All normals vertical: F = diag(0,0,1), a = diag(-2.5,-2.5,5), sqrt(1.5 * 37.5) = 7.5.
        let f = fabric(std::iter::repeat_n(Vec3::z(), 10)).unwrap();
        assert!((f.kanatani_anisotropy - 7.5).abs() < 1e-13);
        assert!((f.principal_difference - 1.0).abs() < 1e-14);
        // Normals spread evenly in the horizontal plane: F = diag(1/2, 1/2, 0),
        // a = diag(1.25, 1.25, -2.5), sqrt(1.5 * 9.375) = 3.75; F1 - F3 = 1/2.
        let ring = (0..36).map(|k| {
            let t = k as f64 * std::f64::consts::PI / 18.0;
            Vec3::new(t.cos(), t.sin(), 0.0)
        });
        let f = fabric(ring).unwrap();
        assert!((f.kanatani_anisotropy - 3.75).abs() < 1e-12);
        assert!((f.principal_difference - 0.5).abs() < 1e-13);
    }

    /// N isotropic random normals: N A^2 / 56.25 is close to chi^2 with 5 degrees of freedom
    /// over 5 (the five independent deviator components), whose 99.9% point is 20.5/5, so
    /// A < 7.5 sqrt(4.1 / N); and A is of the size of its floor, not far below.
    #[test]
    fn random_isotropic_normals_stay_under_their_noise_bound() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(2);
        let n = 20_000;
        let normals = (0..n).map(|_| {
            let z: f64 = rng.gen_range(-1.0..1.0);
            let t: f64 = rng.gen_range(0.0..std::f64::consts::TAU);
            let s = (1.0 - z * z).sqrt();
            Vec3::new(s * t.cos(), s * t.sin(), z)
        });
        let f = fabric(normals).unwrap();
        let bound = 7.5 * (4.1 / n as f64).sqrt();
        assert!(
            f.kanatani_anisotropy < bound,
            "{} >= {bound}",
            f.kanatani_anisotropy
        );
        assert!(f.kanatani_anisotropy > 0.1 * f.isotropic_floor);
        assert!((f.eigenvalues.iter().sum::<f64>() - 1.0).abs() < 1e-12);
    }
}
