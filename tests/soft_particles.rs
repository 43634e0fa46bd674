//! Soft particles (Young's modulus below LIGGGHTS' default floor of 5e6 Pa in SI units) run
//! in both modes: external mode gives LIGGGHTS `soft_particles yes`. A sphere of E = 1e5 Pa
//! comes to rest on the floor at the Hertz static overlap
//! delta = (m g / (4/3 E* sqrt(R)))^(2/3), with 1/E* = 2 (1 - nu^2) / E for a wall of the
//! same material, in each mode.

mod common;

use common::*;
use serde_json::{json, Value};

const E: f64 = 1e5;
const NU: f64 = 0.3;
const RHO: f64 = 2650.0;
const D: f64 = 1e-3;
const G: f64 = 9.81;

fn soft_scene() -> Value {
    json!({
        "name": "soft",
        "gravity": [0, 0, -G],
        "domain": {"min": [0, 0, 0], "max": [0.004, 0.004, 0.004]},
        "time": {"dt": 1e-5, "end": 0.1, "output_interval": 0.01},
        "materials": {"gel": material(RHO, E, NU, 0.5, 0.5, 0.0)},
        "contact": {"model": "hertz"},
        "walls": [{"type": "domain", "material": "gel"}],
        "particles": [
            {"id": 1, "position": [0.002, 0.002, 0.0006], "diameter": D, "material": "gel"}
        ],
        "output": {"vtk": false}
    })
}

fn static_overlap() -> f64 {
    let r = D / 2.0;
    let m = RHO * std::f64::consts::PI / 6.0 * D.powi(3);
    let e_star = E / (2.0 * (1.0 - NU * NU));
    (m * G / (4.0 / 3.0 * e_star * r.sqrt())).powf(2.0 / 3.0)
}

fn rest_overlap(r: &Run) -> f64 {
    let t = r.csv("particles_final.csv");
    D / 2.0 - t.f(0, "z")
}

#[test]
fn a_soft_sphere_rests_at_the_hertz_overlap_natively() {
    let r = run_ok(&soft_scene(), &[]);
    let (got, want) = (rest_overlap(&r), static_overlap());
    // The bounce has decayed by about exp(-40) at 0.1 s (damping ratio 0.2 at e = 0.5,
    // period 3 ms), so the sphere is at its static equilibrium to round-off (measured:
    // 4.1024e-6 m, relative difference 1e-13); 1e-4 leaves room for another integrator.
    assert!((got / want - 1.0).abs() < 1e-4, "{got:e} vs {want:e}");
}

#[test]
#[cfg_attr(
    not(external_liggghts),
    ignore = "liggghts is not on PATH: run `bridge setup external`"
)]
fn a_soft_sphere_runs_externally_and_rests_at_the_hertz_overlap() {
    let r = run_scene(&soft_scene(), &["--external"]);
    assert_eq!(r.code(), 0, "{}", r.stderr());
    assert_eq!(r.summary()["status"], "completed");
    let input = std::fs::read_to_string(r.out().join("liggghts/in.liggghts")).unwrap();
    assert!(input.contains("\nsoft_particles yes\n"), "{input}");
    let (got, want) = (rest_overlap(&r), static_overlap());
    // Same settled state as the native test (measured: the same 4.1024e-6 m to 1e-13);
    // LIGGGHTS' dump keeps 16 significant digits.
    assert!((got / want - 1.0).abs() < 1e-4, "{got:e} vs {want:e}");
}
