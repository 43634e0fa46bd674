//! The moving DEM cases of `bridge bench`, as scenes: native mode builds its model from the
//! scene (`scene::solver::build_model`) and LIGGGHTS gets the input external mode writes for
//! it (`run::external::input::build`), so both codes run the very same case.
//!
//! - [`pile`]: the dry pile of issue 10 (the `pile-wet` scene of issue 15 without its
//!   fluid): 3000 spheres of 2 mm poured at 1500 /s onto a 25 mm disc with a 2 mm ring
//!   baffle, E = 5 MPa, dt = 2e-5 s, 135,000 steps (2.7 s: pouring to rest); spheres that
//!   roll off the panel leave the domain.
//! - [`collapse`]: `n` spheres of 2 mm on a jittered cubic lattice, 10 layers, crashing at
//!   0.5 m/s into the floor of a box and collapsing (E = 5 MPa, dt = 2e-6 s, 20,000 steps
//!   for the 4000-sphere case). The growth curve times the same case at other sizes: the
//!   box grows sideways, so every sphere sees the same history whatever `n`.

use rand::{Rng, SeedableRng};
use serde_json::json;

use super::BenchError;
use crate::scene::format::Scene;

/// The dry pile: 135,000 steps of 2e-5 s.
pub const PILE_STEPS: u64 = 135_000;
/// The 4000-sphere collapse: 20,000 steps of 2e-6 s.
pub const COLLAPSE_STEPS: u64 = 20_000;
pub const COLLAPSE_N: usize = 4000;

const PILE: &str = r#"{"name": "bench-pile", "gravity": [0, 0, -9.81],
 "domain": {"min": [-0.03, -0.03, -0.005], "max": [0.03, 0.03, 0.065]},
 "time": {"dt": 2e-05, "end": 2.7, "output_interval": 0.1},
 "materials": {"sand": {"density": 2700, "youngs_modulus": 5e6, "poisson_ratio": 0.3,
   "restitution": 0.7, "friction": 0.7, "rolling_friction": 0.0}},
 "contact": {"model": "hertz", "rolling": "constant_torque"},
 "walls": [{"type": "disc", "center": [0, 0, 0], "radius": 0.025, "material": "sand"},
           {"type": "ring", "center": [0, 0, 0], "radius": 0.025, "height": 0.002, "material": "sand"}],
 "pour": {"region": {"type": "cylinder", "center": [0, 0, 0.04], "radius": 0.007, "height": 0.02},
   "count": 3000, "rate": 1500, "interval": 0.05, "diameter": 0.002, "material": "sand",
   "velocity": [0, 0, -0.2], "seed": 1},
 "output": {"vtk": false}}"#;

fn checked(v: serde_json::Value) -> Result<Scene, BenchError> {
    let scene = crate::scene::from_value(v)?;
    crate::scene::validate::validate(&scene)?;
    Ok(scene)
}

pub fn pile() -> Result<Scene, BenchError> {
    checked(serde_json::from_str(PILE)?)
}

/// Lattice spacing (m): gaps of 0.2 mm between the 2 mm spheres.
const SPACING: f64 = 2.2e-3;
const LAYERS: usize = 10;

/// `n` spheres, `LAYERS` layers of a square lattice of spacing [`SPACING`] (the last layer
/// partly filled), each sphere moved sideways by up to 0.09 mm at random (seeded) so that
/// the columns buckle, all falling at 0.5 m/s onto the floor 0.1 mm below the first layer.
/// The box (`domain` walls) fits the lattice sideways and is 40 mm high.
pub fn collapse(n: usize) -> Result<Scene, BenchError> {
    let side = ((n as f64 / LAYERS as f64).sqrt().ceil() as usize).max(1);
    let mut rng = rand_pcg::Pcg64::seed_from_u64(11);
    let mut particles = Vec::with_capacity(n);
    'fill: for k in 0.. {
        for j in 0..side {
            for i in 0..side {
                if particles.len() == n {
                    break 'fill;
                }
                let mut jitter = || (rng.gen::<f64>() - 0.5) * 0.18e-3;
                let x = (i as f64 + 0.5) * SPACING + jitter();
                let y = (j as f64 + 0.5) * SPACING + jitter();
                particles.push(json!({
                    "id": particles.len() + 1,
                    "position": [x, y, 1.1e-3 + k as f64 * SPACING],
                    "velocity": [0.0, 0.0, -0.5],
                    "diameter": 2e-3,
                    "material": "sand",
                }));
            }
        }
    }
    let width = side as f64 * SPACING;
    checked(json!({
        "name": format!("bench-collapse-{n}"),
        "domain": {"min": [0.0, 0.0, 0.0], "max": [width, width, 0.04]},
        "time": {"dt": 2e-6, "end": COLLAPSE_STEPS as f64 * 2e-6, "output_interval": 0.01},
        "materials": {"sand": {"density": 2700.0, "youngs_modulus": 5e6, "poisson_ratio": 0.3,
            "restitution": 0.7, "friction": 0.7, "rolling_friction": 0.1}},
        "contact": {"model": "hertz", "rolling": "constant_torque"},
        "walls": [{"type": "domain", "material": "sand"}],
        "particles": particles,
        "output": {"vtk": false},
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cases_are_valid_scenes() {
        let p = pile().unwrap();
        assert_eq!(p.pour.as_ref().unwrap().count, 3000);
        assert_eq!((p.time.end / p.time.dt).round() as u64, PILE_STEPS);
        let c = collapse(COLLAPSE_N).unwrap();
        assert_eq!(c.particles.len(), COLLAPSE_N);
        assert_eq!((c.time.end / c.time.dt).round() as u64, COLLAPSE_STEPS);
        // No sphere starts overlapping another or outside the box.
        let ps = &c.particles;
        for (a, p) in ps.iter().enumerate().take(400) {
            for q in &ps[a + 1..] {
                let d: f64 = (0..3)
                    .map(|k| (p.position[k] - q.position[k]).powi(2))
                    .sum::<f64>()
                    .sqrt();
                assert!(d > 2e-3, "{} and {} overlap", p.id, q.id);
            }
            assert!((0..3).all(|k| p.position[k] > 1e-3 && p.position[k] < c.domain.max[k]));
        }
    }
}
