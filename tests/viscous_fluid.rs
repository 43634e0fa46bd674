//! A viscous fluid (10 Pa s) at a fluid step beyond the explicit viscous limit runs in the
//! native mode: the fluid splits the step into sub-steps (nu h sum 1/h^2 <= 1/2 each), where
//! the checks used to refuse it. A 1 mm sand sphere settles at Stokes' terminal speed
//! u = (rho_p - rho_f) g d^2 / (18 mu) (Re = 1e-5).

mod common;

use common::*;
use serde_json::{json, Value};

const MU: f64 = 10.0;
const RHO_F: f64 = 998.2;
const RHO_P: f64 = 2650.0;
const D: f64 = 1e-3;
const G: f64 = 9.81;

fn scene(cells: [u32; 3], interval: u64) -> Value {
    json!({
        "name": "viscous",
        "gravity": [0, 0, -G],
        "domain": {"min": [0, 0, 0], "max": [0.01, 0.01, 0.02]},
        "time": {"dt": 1e-5, "end": 0.05, "output_interval": 0.005},
        "materials": {"sand": material(RHO_P, 5e6, 0.3, 0.5, 0.5, 0.0)},
        "contact": {"model": "hertz"},
        "walls": [{"type": "domain", "material": "sand"}],
        "particles": [{"id": 1, "position": [0.005, 0.005, 0.01], "diameter": D, "material": "sand"}],
        "fluid": {"cells": cells, "phases": {"water": {"density": RHO_F, "viscosity": MU}}},
        "coupling": {"interval": interval, "drag": "stokes"},
        "trace": "all",
        "output": {"vtk": false}
    })
}

/// Settling speed at the end, and the most sub-steps a fluid step took.
fn settle(s: &Value) -> (f64, f64) {
    let r = run_ok(s, &[]);
    let t = r.csv("trace.csv");
    let v = -t.f(t.rows.len() - 1, "vz");
    let f = r.csv("fluid.csv");
    let n = (0..f.rows.len())
        .map(|k| f.f(k, "substeps"))
        .fold(0.0, f64::max);
    (v, n)
}

#[test]
fn a_viscous_fluid_past_the_explicit_limit_is_sub_stepped_and_settles_at_stokes_speed() {
    // 5 mm cells, a 5 ms fluid step: viscous number 4.8, so 10 sub-steps.
    let (v, n) = settle(&scene([2, 2, 4], 500));
    assert!(n >= 10.0, "substeps {n}");
    let stokes = (RHO_P - RHO_F) * G * D * D / (18.0 * MU);
    // The drag law sees the void fraction 0.996 of a 5 mm cell holding the sphere, and the
    // fluid it pushes down returns up round it in the 1 cm box: measured 0.4 % below.
    assert!(
        (v / stokes - 1.0).abs() < 0.02,
        "{v:e} vs Stokes {stokes:e}"
    );
}

#[test]
fn sub_stepped_viscosity_agrees_with_the_short_fluid_step() {
    // 2 mm cells: a 0.5 ms fluid step needs 8 sub-steps; 0.05 ms needs none.
    let (long, n_long) = settle(&scene([5, 5, 10], 50));
    let (short, n_short) = settle(&scene([5, 5, 10], 5));
    assert!(n_long >= 8.0 && n_short == 1.0, "{n_long} {n_short}");
    // The sphere relaxes in 1.5e-5 s and the fluid round it in about h^2 / nu = 4e-4 s,
    // so both are at the same quasi-steady speed; the coupling lag differs by the step:
    // measured 1.6e-5 relative.
    assert!((long / short - 1.0).abs() < 1e-3, "{long:e} vs {short:e}");
}

#[test]
fn beyond_a_thousand_sub_steps_the_refusal_gives_the_largest_interval() {
    let r = run_scene(&scene([20, 20, 40], 5000), &[]);
    assert_eq!(r.code(), 1, "{}", r.stderr());
    for n in [
        "coupling.interval",
        "viscosity is explicit",
        "1000 sub-steps",
        "largest safe interval is",
    ] {
        assert!(r.stderr().contains(n), "{}", r.stderr());
    }
}
