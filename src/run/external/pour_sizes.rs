//! A pour's sizes and seed in LIGGGHTS terms: one `particletemplate/sphere` per segment of
//! the scene's cumulative size curve, each with radii uniform over the segment (`radius
//! uniform mass` or `uniform number`, so the curve is linear in d within it, as the native
//! pour draws it) and weighted by the segment's fraction in a
//! `particledistribution/discrete/massbased` (or `numberbased`); and an insertion seed from
//! the scene's `pour.seed` (LIGGGHTS wants primes above 10000).

use std::fmt::Write;

use crate::scene::format::{DistributionBasis, Pour};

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

fn is_prime(n: u64) -> bool {
    n >= 2 && (2..).take_while(|k| k * k <= n).all(|k| n % k != 0)
}

/// The k-th prime from `start` on (k = 0: the first).
fn prime_from(start: u64, k: u64) -> u64 {
    (start..)
        .filter(|&n| is_prime(n))
        .nth(k as usize)
        .expect("primes go on")
}

/// LIGGGHTS' insertion seed for the scene's `pour.seed`: distinct seeds give distinct
/// primes (seed 0 gives 49979687, the seed bridge used before seeds were passed on).
pub fn insertion_seed(seed: u64) -> u64 {
    prime_from(49_979_687, seed.min(100_000))
}

/// The templates and the distribution `pdd` for atom type `t` of density `rho`.
pub fn templates(p: &Pour, t: usize, rho: f64) -> String {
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
                "fix pdd all particledistribution/discrete 32452843 1 pts1 1.0"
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
    for (k, w) in curve.windows(2).enumerate() {
        let frac = w[1][1] - w[0][1];
        if frac <= 0.0 {
            continue;
        }
        let id = format!("pts{}", k + 1);
        let _ = writeln!(
            s,
            "fix {id} all particletemplate/sphere {} atom_type {t} density constant {rho:e} radius uniform {basis} {:e} {:e}",
            prime_from(15_485_863, k as u64),
            0.5 * w[0][0],
            0.5 * w[1][0]
        );
        pairs.push(format!("{id} {frac:e}"));
    }
    let _ = writeln!(
        s,
        "fix pdd all particledistribution/discrete/{basis}based 32452843 {} {}",
        pairs.len(),
        pairs.join(" ")
    );
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seeds_are_distinct_primes() {
        let s: Vec<u64> = (0..4).map(insertion_seed).collect();
        assert_eq!(s[0], 49_979_687);
        assert!(s.windows(2).all(|w| w[1] > w[0]));
        assert!(s.iter().all(|&x| is_prime(x)));
        assert!(!is_prime(49_979_689));
    }
}
