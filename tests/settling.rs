//! Single-particle settling (paper section 3.1) against a lone particle in fluid at rest,
//! computed here ([`lone`]) with its own Di Felice drag, force balance and integration, so
//! that it shares no code with the run's drag path; and the settling analysis' own reference
//! (`terminal_velocity_reference`, which uses the solver's drag code) against the same.

mod common;

use common::*;
use serde_json::{json, Value};

#[path = "settling/lone.rs"]
mod lone;

/// The independent window speeds of the particle of `scene` (one fluid phase, starting from
/// rest) with the void fraction of a cell holding the whole particle (slowest: the most drag
/// correction) and of a cell holding none of it (fastest): the run's void fraction lies
/// between, and exactly at the first for the centre method. Read from the run: the window.
fn independent(scene: &Value, summary: &Value) -> (f64, f64) {
    let f = &scene["fluid"]["phases"]["water"];
    let p = &scene["particles"][0];
    let d = p["diameter"].as_f64().unwrap();
    let size: Vec<f64> = (0..3)
        .map(|k| scene["domain"]["max"][k].as_f64().unwrap())
        .collect();
    let cells: Vec<f64> = (0..3)
        .map(|k| scene["fluid"]["cells"][k].as_f64().unwrap())
        .collect();
    let cell = (0..3).map(|k| size[k] / cells[k]).product::<f64>();
    let eps_full = 1.0 - std::f64::consts::PI / 6.0 * d.powi(3) / cell;
    let case = |eps: f64| lone::Case {
        law: lone::Law::DiFelice,
        rho_f: f["density"].as_f64().unwrap(),
        mu: f["viscosity"].as_f64().unwrap(),
        rho_p: scene["materials"]["p"]["density"].as_f64().unwrap(),
        d,
        g: 9.81,
        eps,
    };
    let w = &summary["metrics"]["steady_window"];
    let (z_lo, z_hi) = (w[0].as_f64().unwrap(), w[1].as_f64().unwrap());
    let z0 = p["position"][2].as_f64().unwrap();
    (
        case(eps_full).window_speed(z0, z_hi, z_lo),
        case(1.0).window_speed(z0, z_hi, z_lo),
    )
}

/// |x| within [lo, hi] widened by the relative tolerance `tol`.
fn within(x: f64, (lo, hi): (f64, f64), tol: f64) -> bool {
    x >= lo * (1.0 - tol) && x <= hi * (1.0 + tol)
}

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
        // The independent lone particle, bracketed by the void fraction of its cell.
        let (slow, fast) = independent(&scene, &s);
        let bracket = if name.ends_with("centre") {
            (slow, slow)
        } else {
            (slow, fast)
        };
        eprintln!("{name}: run {v}, analysis reference {r}, independent {bracket:?}");
        // The fluid stays at rest; what differs is the DEM integrator against the midpoint
        // rule and the output sampling (1 ms) of the window crossings: well under 1%.
        assert!(
            within(v, bracket, 0.01),
            "{name}: {v} against the independent {bracket:?}"
        );
        // The analysis' own reference (the solver's drag code, RK4) is the same physics.
        assert!(
            within(r, bracket, 1e-3),
            "{name}: reference {r} against the independent {bracket:?}"
        );
        // And the run against that reference, with the void fraction it actually had.
        assert!((v / r - 1.0).abs() < 0.01, "{name}: {v} against {r}");
    }
}

#[test]
fn stokes_settling_matches_the_closed_form() {
    // A 0.1 mm sphere in water under Stokes drag (one-way; Re = 1, the law is linear by
    // definition): the run's window speed against the closed form, which depends on neither
    // the void fraction nor the cells. The DEM integrator and the output sampling (1 ms,
    // tau = 1.67 ms; the crossings fall in the steady part, where z is linear) give well
    // under 1%.
    let mut scene = column(
        json!({"density": 998.2, "viscosity": 9.982e-4}),
        1e-4,
        [4, 4, 25],
        [0.0032, 0.0032, 0.02],
        1.8,
        2e-6,
        10_000,
        false,
        "divided",
    );
    scene["coupling"]["drag"] = json!("stokes");
    let s = run_ok(&scene, &[]).summary();
    let v = metric(&s, "terminal_velocity");
    let w = &s["metrics"]["steady_window"];
    let z0 = scene["particles"][0]["position"][2].as_f64().unwrap();
    let depths = (z0 - w[1].as_f64().unwrap(), z0 - w[0].as_f64().unwrap());
    let [ut, _, exact] = lone::stokes_closed_form(998.2, 9.982e-4, 3000.0, 1e-4, depths);
    eprintln!("stokes: run {v}, closed form {exact}, u_t {ut}");
    assert!((v / exact - 1.0).abs() < 0.01, "{v} against {exact}");
    // The window starts 3 relaxation lengths down: its mean is within 0.1% of u_t.
    assert!((exact / ut - 1.0).abs() < 1e-3, "{exact} {ut}");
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
        // Against the independent lone particle too: faster than the slowest, by less
        // than 10% over the fastest.
        let v = metric(&s, "terminal_velocity");
        let (slow, fast) = independent(&scene, &s);
        eprintln!("{name}: two-way {v}, independent ({slow}, {fast}), error {e}");
        assert!(
            v > slow && v < 1.10 * fast,
            "{name}: {v} against the independent ({slow}, {fast})"
        );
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
        // Free fall bounds it above (drag and buoyancy only slow it).
        let fall = (2.0f64 * 9.81 * 0.020).sqrt();
        assert!(
            entry > 0.9 * fall && entry < fall,
            "{method}: entry {entry}, free fall {fall}"
        );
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
        let run = run_ok(&scene, &[]);
        let s = run.summary();
        let (v, r) = (
            metric(&s, "terminal_velocity"),
            metric(&s, "terminal_velocity_reference"),
        );
        let bracket = independent(&scene, &s);
        eprintln!(
            "semi-implicit two_way {two_way}: run {v}, reference {r}, independent {bracket:?}"
        );
        // One-way: the drag is exact at the held fluid velocity (fluid at rest): 1%.
        // Two-way: the self-induced error, which at Re ~ 1 scales as d / h (cells of 8 d
        // here; 10.6% was measured with 5 d), within 10%, and faster.
        let tol = if two_way { 0.10 } else { 0.01 };
        assert!(
            within(v, bracket, tol),
            "two_way {two_way}: {v} against the independent {bracket:?}"
        );
        if two_way {
            assert!(v > bracket.0, "two_way: {v} against {bracket:?}");
        }
        assert!(
            (v / r - 1.0).abs() < tol,
            "two_way {two_way}: {v} against {r}"
        );
        // Stable: beta is taken at the speed of the last fluid step and held for 12 tau, so
        // the speed goes to W / beta(u_n) at each step (in the first one W / beta(0), 28%
        // fast: C_d Re is 29.5 at Re = 1 against 23.04 at 0), a fixed-point iteration that
        // converges by the factor d ln beta / d ln u = 0.12 per step and would diverge if
        // unstable. After 10 fluid steps (0.2 s) every traced speed above the window's
        // bottom is the independent terminal speed (within tol).
        let t = run.csv("trace.csv");
        let z_lo = s["metrics"]["steady_window"][0].as_f64().unwrap();
        let settled: Vec<f64> = (0..t.rows.len())
            .filter(|&k| t.f(k, "time") >= 0.2 && t.f(k, "z") >= z_lo)
            .map(|k| -t.f(k, "vz"))
            .collect();
        assert!(settled.len() > 100, "{} samples", settled.len());
        for u in settled {
            assert!(
                within(u, bracket, tol),
                "two_way {two_way}: {u} m/s against {bracket:?}"
            );
        }
    }
}
