//! A pour's sizes in LIGGGHTS terms. LIGGGHTS 3.8's `particletemplate/sphere` takes
//! only `radius constant`, so a size curve becomes a discrete distribution: each segment of
//! the scene's cumulative curve (within which the native pour draws d uniformly, by mass or by
//! number) is cut into [`SUB_BINS`] equal sub-intervals, one constant-radius template at each
//! middle with a quarter of the segment's fraction, weighted in a
//! `particledistribution/discrete/massbased` (or `numberbased`) whose seed the caller derives
//! from the scene's `pour.seed`.

use std::fmt::Write;

use crate::scene::format::{DistributionBasis, Pour};

/// Constant sizes per segment of a size curve.
pub const SUB_BINS: usize = 4;

/// The pour's representative diameter: its diameter, or the mean of its curve's segment
/// middles weighted by their fractions.
pub fn representative_diameter(p: &Pour) -> f64 {
    match (&p.diameter, &p.size_distribution) {
        (Some(d), _) => *d,
        (None, Some(c)) => c
            .windows(2)
            .map(|w| 0.5 * (w[0][0] + w[1][0]) * (w[1][1] - w[0][1]))
            .sum(),
        (None, None) => 0.0,
    }
}

/// The largest diameter the pour inserts.
pub fn largest_diameter(p: &Pour) -> f64 {
    p.diameter
        .or_else(|| {
            p.size_distribution
                .as_ref()
                .and_then(|c| c.last())
                .map(|x| x[0])
        })
        .unwrap_or(0.0)
}

/// The templates and the distribution `pdd` for atom type `t` of density `rho`.
pub fn templates(p: &Pour, t: usize, rho: f64, pdd_seed: u64) -> String {
    let mut s = String::new();
    let curve: Vec<[f64; 2]> = match (&p.diameter, &p.size_distribution) {
        (Some(d), _) => {
            let _ = writeln!(
                s,
                "fix pts1 all particletemplate/sphere 15485863 atom_type {t} density constant {rho:e} radius constant {:e}",
                0.5 * d
            );
            let _ = writeln!(
                s,
                "fix pdd all particledistribution/discrete {pdd_seed} 1 pts1 1.0"
            );
            return s;
        }
        (None, Some(c)) => c.clone(),
        (None, None) => return s,
    };
    let basis = match p.distribution_basis {
        DistributionBasis::Mass => "mass",
        DistributionBasis::Number => "number",
    };
    let mut pairs = Vec::new();
    // Each template its own seed: the successive primes from 15485863 on.
    let mut seed = 15_485_863 - 1;
    for w in curve.windows(2) {
        let frac = w[1][1] - w[0][1];
        if frac <= 0.0 {
            continue;
        }
        for j in 0..SUB_BINS {
            let x = (j as f64 + 0.5) / SUB_BINS as f64;
            let d = w[0][0] + x * (w[1][0] - w[0][0]);
            let id = format!("pts{}", pairs.len() + 1);
            seed = super::input::next_prime(seed + 1);
            let _ = writeln!(
                s,
                "fix {id} all particletemplate/sphere {} atom_type {t} density constant {rho:e} radius constant {:e}",
                seed,
                0.5 * d
            );
            pairs.push(format!("{id} {:e}", frac / SUB_BINS as f64));
        }
    }
    let _ = writeln!(
        s,
        "fix pdd all particledistribution/discrete/{basis}based {pdd_seed} {} {}",
        pairs.len(),
        pairs.join(" ")
    );
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_curve_becomes_constant_templates_with_its_fractions() {
        let p: Pour = serde_json::from_value(serde_json::json!({
            "region": {"type": "box", "min": [0, 0, 0], "max": [1, 1, 1]},
            "count": 10, "rate": 1, "material": "sand",
            "size_distribution": [[0.001, 0], [0.002, 0.25], [0.003, 1]]
        }))
        .unwrap();
        let t = templates(&p, 1, 2700.0, 32452843);
        let radii: Vec<f64> = t
            .lines()
            .filter_map(|l| l.split("radius constant ").nth(1))
            .map(|r| r.parse().unwrap())
            .collect();
        assert_eq!(radii.len(), 2 * SUB_BINS);
        // Seeds: the successive primes from 15485863 (the millionth prime) on.
        let seeds: Vec<&str> = t
            .lines()
            .filter_map(|l| l.split_whitespace().nth(4))
            .take(3)
            .collect();
        assert_eq!(seeds, ["15485863", "15485867", "15485917"]);
        // Sub-bin middles: 1.125 mm ... 2.875 mm diameters.
        assert!((radii[0] - 0.5 * 1.125e-3).abs() < 1e-12, "{radii:?}");
        assert!((radii[7] - 0.5 * 2.875e-3).abs() < 1e-12, "{radii:?}");
        let pdd = t.lines().last().unwrap();
        assert!(pdd.starts_with("fix pdd all particledistribution/discrete/massbased 32452843 8 "));
        // Words: fix pdd all STYLE SEED N, then N pairs `ptsK weight`.
        let w: Vec<f64> = pdd
            .split_whitespace()
            .skip(7)
            .step_by(2)
            .map(|x| x.parse().unwrap())
            .collect();
        assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-12, "{w:?}");
        assert!((w[0] - 0.0625).abs() < 1e-12 && (w[7] - 0.1875).abs() < 1e-12);
    }
}
