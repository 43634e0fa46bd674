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
