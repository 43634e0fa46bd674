//! Single-particle settling (paper section 3.1) against the lone-particle solution with the
//! same drag law, void fraction and buoyancy (`terminal_velocity_reference`, computed by
//! the settling analysis from an RK4 integration in fluid at rest).

mod common;

use common::*;
use serde_json::{json, Value};

/// A column of one fluid with one particle dropped from rest near the top.
#[allow(clippy::too_many_arguments)]
fn column(
    fluid: Value,
    d: f64,
    cells: [usize; 3],
    size: [f64; 3],
    end: f64,
    dt: f64,
    interval: u64,
    two_way: bool,
    method: &str,
) -> Value {
    json!({
        "name": "settling-column",
        "gravity": [0, 0, -9.81],
        "domain": {"min": [0, 0, 0], "max": size},
        "time": {"dt": dt, "end": end, "output_interval": 0.001},
        "materials": {"p": material(3000.0, 5e6, 0.45, 0.3, 0.5, 0.0)},
        "contact": {"model": "hertz"},
        "walls": [{"type": "domain", "material": "p"}],
        "particles": [{"id": 1, "position": [size[0] / 2.0 + 3.7e-5, size[1] / 2.0 + 4.1e-5, size[2] - 2.0 * d - 0.002], "diameter": d, "material": "p"}],
        "trace": [1],
        "output": {"vtk": false},
        "fluid": {"cells": cells, "phases": {"water": fluid}},
        "coupling": {"interval": interval, "void_fraction": method, "two_way": two_way},
        "analysis": {"type": "settling", "particle": 1}
    })
}

/// Downward speed where z first falls to `z`, interpolated between output rows.
fn interpolate(c: &Csv, rows: &[usize], z: f64) -> f64 {
    let k = rows.iter().position(|&k| c.f(k, "z") <= z).unwrap();
    let (a, b) = (rows[k - 1], rows[k]);
    let (za, zb) = (c.f(a, "z"), c.f(b, "z"));
    let s = (za - z) / (za - zb);
    -(c.f(a, "vz") + s * (c.f(b, "vz") - c.f(a, "vz")))
}

fn metric(s: &Value, k: &str) -> f64 {
    s["metrics"][k]
        .as_f64()
        .unwrap_or_else(|| panic!("metric {k} missing: {}", s["metrics"]))
}

fn light(two_way: bool, method: &str) -> Value {
    // Density 10, viscosity 1.5e-5, a 0.1 mm particle of density 3000, cells of 5 d.
    column(
        json!({"density": 10.0, "viscosity": 1.5e-5}),
        1e-4,
        [8, 8, 160],
        [0.004, 0.004, 0.08],
        0.25,
        1.5e-6,
        300,
        two_way,
        method,
    )
}

fn water(two_way: bool, method: &str) -> Value {
    // Water, a 0.5 mm particle, cells of 4 d.
    column(
        json!({"density": 998.2, "viscosity": 9.982e-4}),
        5e-4,
        [10, 10, 40],
        [0.02, 0.02, 0.08],
        1.0,
        1e-5,
        50,
        two_way,
        method,
    )
}

#[test]
fn one_way_settling_matches_the_lone_particle_solution() {
    for (name, scene) in [
        ("light fluid, divided", light(false, "divided")),
        ("water, divided", water(false, "divided")),
        ("water, centre", water(false, "centre")),
    ] {
        let s = run_ok(&scene, &[]).summary();
        let (v, r) = (
            metric(&s, "terminal_velocity"),
            metric(&s, "terminal_velocity_reference"),
        );
        // The fluid stays at rest; what differs is the DEM integrator against RK4 and the
        // output sampling of the window crossings: well under 1%.
        assert!((v / r - 1.0).abs() < 0.01, "{name}: {v} against {r}");
        // Not a stub: the reference is the force balance of the drag law (within the
        // void fraction variation a lone particle makes between cells, 2% at 4 d).
        let b = metric(&s, "terminal_velocity_balance");
        assert!(
            (r / b - 1.0).abs() < 0.02,
            "{name}: reference {r} balance {b}"
        );
    }
}

#[test]
fn two_way_settling_reports_the_self_induced_error() {
    for (name, scene) in [
        ("light fluid", light(true, "divided")),
        ("water", water(true, "divided")),
    ] {
        let s = run_ok(&scene, &[]).summary();
        let e = metric(&s, "self_induced_error");
        // The particle drags its own cell's fluid along and settles faster: positive, and
        // below 10% with cells of 4 diameters or more.
        assert!(e > 0.0 && e < 0.10, "{name}: self-induced error {e}");
        assert!(s["modules"]
            .as_array()
            .unwrap()
            .iter()
            .any(|m| m == "two_way"));
    }
}

#[test]
fn the_papers_settling_case_slows_at_the_surface_and_bounces() {
    for method in ["divided", "centre"] {
        let tmp = tempfile::tempdir().unwrap();
        let o = tmp.path().join("o");
        let r = bridge()
            .args(["run", "settling", "--set"])
            .arg(format!("coupling.void_fraction={method}"))
            .args(["--set", "output.vtk=false", "--out"])
            .arg(&o)
            .output()
            .unwrap();
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        let dir = o.display().to_string();
        let s: Value =
            serde_json::from_str(&std::fs::read_to_string(format!("{dir}/summary.json")).unwrap())
                .unwrap();
        let trace = Csv::read(std::path::Path::new(&format!("{dir}/trace.csv")));
        let level = 0.024166666666666666;
        // Speed when the centre reaches the surface, and 5 mm lower.
        let rows = trace.of_id(1);
        let at = |z: f64| interpolate(&trace, &rows, z);
        // The centre reaches the transitional layer (alpha = 0.5 from 25 mm down) after
        // falling 20 mm through air: sqrt(2 g h) = 0.626 m/s less about 1% of air drag.
        // Against the lone-particle trajectory (the same air drag in cells the size of the
        // particle: 1% for divided, 5% for centre below free fall).
        let (entry, below) = (at(0.025), at(level - 0.005));
        let reference = Csv::read(std::path::Path::new(&format!("{dir}/reference.csv")));
        let all: Vec<usize> = (0..reference.rows.len()).collect();
        let entry_ref = interpolate(&reference, &all, 0.025);
        assert!(
            (entry / entry_ref - 1.0).abs() < 0.01,
            "{method}: entry {entry} against {entry_ref}"
        );
        assert!(entry > 0.9 * (2.0f64 * 9.81 * 0.020).sqrt());
        assert!(
            below < 0.5 * entry,
            "{method}: {below} m/s 5 mm under the surface after {entry}"
        );
        assert!(metric(&s, "bounce_velocity") > 0.0, "{method}: no bounce");
        let v = metric(&s, "terminal_velocity");
        let rf = metric(&s, "terminal_velocity_reference");
        // Cells as large as the particle: the self-induced error of the unresolved method
        // is largest here. Spread over the four cells it straddles (divided) it stays
        // below 10%; held in one cell (centre) the particle drags that cell's water along
        // and settles much faster (measured 79%): reported, not bounded.
        if method == "divided" {
            assert!((v / rf - 1.0).abs() < 0.10, "{method}: {v} against {rf}");
        } else {
            assert!(v > rf, "{method}: {v} against {rf}");
        }
        assert!(metric(&s, "water_entry_time") > 0.06);
        // The water stayed: volume conserved through the open top to 1e-9.
        let wv = metric(&s, "water_volume");
        assert!(
            (wv / (0.02 * 0.01 * level) - 1.0).abs() < 1e-9,
            "water volume {wv}"
        );
    }
}

#[test]
fn semi_implicit_drag_is_stable_with_a_fluid_step_far_beyond_the_relaxation_time() {
    // A 0.1 mm particle in water relaxes in tau = rho_p d^2 / (18 mu) = 1.7 ms; the fluid
    // step is 20 ms, 12 tau. Explicit drag is refused at this interval (bad_scenes tests
    // that); semi-implicit drag must run and settle at the lone-particle speed.
    for two_way in [false, true] {
        let scene = column(
            json!({"density": 998.2, "viscosity": 9.982e-4}),
            1e-4,
            [4, 4, 25],
            [0.0032, 0.0032, 0.02],
            2.2,
            2e-6,
            10_000,
            two_way,
            "divided",
        );
        let s = run_ok(&scene, &[]).summary();
        let (v, r) = (
            metric(&s, "terminal_velocity"),
            metric(&s, "terminal_velocity_reference"),
        );
        // One-way: the drag is exact at the held fluid velocity (fluid at rest): 1%.
        // Two-way: the self-induced error, which at Re ~ 1 scales as d / h (cells of 8 d
        // here; 10.6% was measured with 5 d), within 10%.
        let tol = if two_way { 0.10 } else { 0.01 };
        assert!(
            (v / r - 1.0).abs() < tol,
            "two_way {two_way}: {v} against {r}"
        );
        assert!(s["metrics"]["fluid_dt"].as_f64().unwrap() > 10.0 * 1.6e-3);
    }
}
