//! Normal impacts: realised restitution against the input coefficient (theory: the damping
//! of both laws is built to return exactly e), and the Hertz contact duration against the
//! analytical value for a nearly elastic impact.

mod common;
use common::*;
use serde_json::json;

const D: f64 = 0.002;
const RHO: f64 = 2500.0;
const E_MOD: f64 = 1e7;
const NU: f64 = 0.3;
const V0: f64 = 0.5;
const KN: f64 = 1000.0;

fn mass() -> f64 {
    RHO * std::f64::consts::PI / 6.0 * D.powi(3)
}

/// Hertz duration by quadrature of t_c = 2 (delta_max / v) integral_0^1 du/sqrt(1-u^2.5),
/// computed here independently of the solver (substitution u = 1 - s^2, midpoint rule).
fn hertz_duration(m_eff: f64, r_eff: f64, y_star: f64, v: f64) -> f64 {
    let dmax = (15.0 * m_eff * v * v / (16.0 * y_star * r_eff.sqrt())).powf(0.4);
    let n = 100_000;
    let mut integral = 0.0;
    for k in 0..n {
        let s = (k as f64 + 0.5) / n as f64;
        let u: f64 = 1.0 - s * s;
        integral += 2.0 * s / (1.0 - u.powf(2.5)).sqrt() / n as f64;
    }
    2.0 * dmax / v * integral
}

fn contact_time_estimate(model: &str, m_eff: f64, r_eff: f64) -> f64 {
    let y_star = E_MOD / (2.0 * (1.0 - NU * NU));
    match model {
        "hertz" => hertz_duration(m_eff, r_eff, y_star, V0),
        _ => std::f64::consts::PI * (m_eff / KN).sqrt(),
    }
}

fn contact(model: &str) -> serde_json::Value {
    match model {
        "hertz" => json!({"model": "hertz"}),
        _ => {
            json!({"model": "hooke", "normal_stiffness": KN, "tangential_stiffness": 2.0 / 7.0 * KN})
        }
    }
}

/// A particle hitting the plane x = 0 at V0; returns (rebound speed / V0, contact duration).
fn wall_impact(model: &str, e: f64) -> (f64, f64) {
    let m = mass();
    let tc = contact_time_estimate(model, m, D / 2.0);
    let dt = tc / 400.0;
    let x0 = D / 2.0 + 2e-4;
    let end = x0 / V0 + 3.0 * tc;
    let scene = json!({
        "name": format!("wall-impact-{model}-{e}"),
        "gravity": [0, 0, 0],
        "domain": {"min": [-0.01, -0.01, -0.01], "max": [0.01, 0.01, 0.01]},
        "time": {"dt": dt, "end": end, "output_interval": dt},
        "materials": {"m": material(RHO, E_MOD, NU, e, 0.3, 0.0)},
        "contact": contact(model),
        "walls": [{"type": "plane", "point": [0, 0, 0], "normal": [1, 0, 0], "material": "m"}],
        "particles": [{"id": 1, "position": [x0, 0, 0], "velocity": [-V0, 0, 0], "diameter": D, "material": "m"}],
        "trace": [1],
        "output": {"vtk": false}
    });
    let r = run_ok(&scene, &[]);
    let t = r.csv("trace.csv");
    let last = t.rows.len() - 1;
    let rebound = t.f(last, "vx") / V0;
    // Duration: span of outputs with the sphere overlapping the wall.
    let touching: Vec<f64> = (0..t.rows.len())
        .filter(|&k| t.f(k, "x") < D / 2.0)
        .map(|k| t.f(k, "time"))
        .collect();
    let duration = touching.last().unwrap() - touching.first().unwrap() + dt;
    (rebound, duration)
}

/// Two equal spheres approaching head-on at V0 each; returns separation speed / approach speed.
fn pair_impact(model: &str, e: f64) -> f64 {
    let m = mass();
    let tc = contact_time_estimate(model, m / 2.0, D / 4.0);
    let dt = tc / 400.0;
    let gap = 2e-4;
    let end = gap / (2.0 * V0) + 3.0 * tc;
    let scene = json!({
        "name": format!("pair-impact-{model}-{e}"),
        "gravity": [0, 0, 0],
        "domain": {"min": [-0.01, -0.01, -0.01], "max": [0.01, 0.01, 0.01]},
        "time": {"dt": dt, "end": end, "output_interval": end / 10.0},
        "materials": {"m": material(RHO, E_MOD, NU, e, 0.3, 0.0)},
        "contact": contact(model),
        "particles": [
            {"id": 1, "position": [-(D + gap) / 2.0, 0, 0], "velocity": [V0, 0, 0], "diameter": D, "material": "m"},
            {"id": 2, "position": [(D + gap) / 2.0, 0, 0], "velocity": [-V0, 0, 0], "diameter": D, "material": "m"}
        ],
        "output": {"vtk": false}
    });
    let r = run_ok(&scene, &[]);
    let p = r.csv("particles_final.csv");
    let (v1, v2) = (p.f(0, "vx"), p.f(1, "vx"));
    (v2 - v1) / (2.0 * V0)
}

// Tolerance 1% (issue): the restitution is exact in theory; the time discretisation
// (400 steps per contact) changes it by far less.
#[test]
fn restitution_on_a_wall_hertz_and_hooke() {
    for model in ["hertz", "hooke"] {
        for e in [0.3, 0.7, 0.95] {
            let (rebound, _) = wall_impact(model, e);
            assert!(
                (rebound / e - 1.0).abs() < 0.01,
                "{model} e={e}: realised {rebound}"
            );
        }
    }
}

#[test]
fn restitution_between_two_particles_hertz_and_hooke() {
    for model in ["hertz", "hooke"] {
        for e in [0.3, 0.7, 0.95] {
            let realised = pair_impact(model, e);
            assert!(
                (realised / e - 1.0).abs() < 0.01,
                "{model} e={e}: realised {realised}"
            );
        }
    }
}

// Tolerance 2% (issue): with e = 0.999 the damping lengthens the contact by well under
// 0.1%; the output resolution is 1/400 of the contact.
#[test]
fn hertz_contact_duration_near_elastic() {
    let m = mass();
    let y_star = E_MOD / (2.0 * (1.0 - NU * NU));
    let expected = hertz_duration(m, D / 2.0, y_star, V0);
    let (_, duration) = wall_impact("hertz", 0.999);
    assert!(
        (duration / expected - 1.0).abs() < 0.02,
        "duration {duration} s, theory {expected} s"
    );
}

/// The built-in `drop` carries the impact analysis: its references are free fall, the
/// pair's restitution and the apex it implies.
#[test]
fn the_drop_scenes_impact_analysis_converges_to_its_references() {
    let run = |dt: &str| -> serde_json::Value {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("o");
        let r = bridge()
            .args([
                "run",
                "drop",
                "--no-record",
                "--set",
                "output.vtk=false",
                "--set",
            ])
            .arg(format!("time.dt={dt}"))
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        let s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap())
                .unwrap();
        s["metrics"].clone()
    };
    let f = |m: &serde_json::Value, k: &str| m[k].as_f64().unwrap_or_else(|| panic!("{k}: {m}"));
    let (a, b) = (run("5e-6"), run("2.5e-6"));
    // Free fall from 45 mm to first contact at 0.5 mm: sqrt(2 g 0.0445) = 0.9344 m/s, exact
    // in the integrator (velocity Verlet is exact for constant acceleration).
    assert!((f(&a, "impact_velocity") / f(&a, "impact_velocity_reference") - 1.0).abs() < 1e-9);
    assert_eq!(f(&a, "restitution_reference"), 0.3);
    // The damped contact is integrated to first order in dt (the damping force uses the
    // half-step velocity): the error halves with dt (measured 0.0080 and 0.0038).
    let (ea, eb) = (0.3 - f(&a, "restitution"), 0.3 - f(&b, "restitution"));
    assert!(
        ea > 0.0 && eb > 0.0 && (ea / eb - 2.0).abs() < 0.4,
        "{ea} {eb}"
    );
    assert!(
        eb / 0.3 < 0.015,
        "restitution {} at dt = 2.5e-6",
        f(&b, "restitution")
    );
    let apex = f(&b, "rebound_apex") / f(&b, "rebound_apex_reference");
    assert!((apex - 1.0).abs() < 0.03, "apex ratio {apex}");
}
