//! Normal impacts: realised restitution against the restitution each law's damping gives in
//! theory (the input e: exactly for Hooke, and for Hertz by the contact equation integrated
//! here), and the Hertz contact duration against the analytical value for a nearly elastic
//! impact.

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

/// The restitution that the Hertz law's damping gives, from the contact's own equation
/// rather than from the solver: with LIGGGHTS' gamma_n = -2 sqrt(5/6) beta sqrt(S_n m*),
/// S_n = 2 Y* sqrt(R* delta), k_n = 4/3 Y* sqrt(R* delta) and beta = ln e / sqrt(ln^2 e +
/// pi^2), the overlap obeys, made dimensionless, x'' = -x^1.5 - sqrt(5) (-beta) x^0.25 x'
/// (no clamp of the force, as LIGGGHTS), for any impact speed. Integrated here by RK4 from
/// x = 0, x' = 1 to the end of contact (x back to 0) with 1e5 steps per unit time (the
/// contact lasts about 3.2): the ratio of the speeds out and in, to about 1e-8.
fn hertz_restitution(e: f64) -> f64 {
    let beta = e.ln() / (e.ln().powi(2) + std::f64::consts::PI.powi(2)).sqrt();
    let c = 5f64.sqrt() * -beta;
    let acc = |x: f64, v: f64| {
        let x = x.max(0.0);
        -x.powf(1.5) - c * x.powf(0.25) * v
    };
    let h = 1e-5;
    let (mut x, mut v) = (0.0f64, 1.0f64);
    loop {
        let (k1x, k1v) = (v, acc(x, v));
        let (k2x, k2v) = (v + 0.5 * h * k1v, acc(x + 0.5 * h * k1x, v + 0.5 * h * k1v));
        let (k3x, k3v) = (v + 0.5 * h * k2v, acc(x + 0.5 * h * k2x, v + 0.5 * h * k2v));
        let (k4x, k4v) = (v + h * k3v, acc(x + h * k3x, v + h * k3v));
        let x1 = x + h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
        let v1 = v + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        if x1 < 0.0 && v1 < 0.0 {
            // Interpolate the speed at x = 0.
            return -(v + (v1 - v) * x / (x - x1));
        }
        (x, v) = (x1, v1);
    }
}

/// The restitution each contact law's damping gives by theory: the linear spring-dashpot
/// (Hooke) returns e exactly (analytically); Hertz from [`hertz_restitution`].
fn theory(model: &str, e: f64) -> f64 {
    match model {
        "hertz" => hertz_restitution(e),
        _ => e,
    }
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

#[test]
fn the_hertz_damping_returns_the_input_restitution() {
    // What makes the input e the theory of the tests below: the dimensionless Hertz
    // equation with the factor 2 sqrt(5/6) returns e (to the 1e-8 of the integration).
    for e in [0.3, 0.7, 0.95, 0.999] {
        let r = hertz_restitution(e);
        assert!((r / e - 1.0).abs() < 1e-6, "e = {e}: {r}");
    }
}

// Tolerance 1% (issue): the time discretisation (400 steps per contact) changes the
// restitution by far less.
#[test]
fn restitution_on_a_wall_hertz_and_hooke() {
    for model in ["hertz", "hooke"] {
        for e in [0.3, 0.7, 0.95] {
            let (rebound, _) = wall_impact(model, e);
            let t = theory(model, e);
            assert!(
                (rebound / t - 1.0).abs() < 0.01,
                "{model} e={e}: realised {rebound}, theory {t}"
            );
        }
    }
}

#[test]
fn restitution_between_two_particles_hertz_and_hooke() {
    for model in ["hertz", "hooke"] {
        for e in [0.3, 0.7, 0.95] {
            let realised = pair_impact(model, e);
            let t = theory(model, e);
            assert!(
                (realised / t - 1.0).abs() < 0.01,
                "{model} e={e}: realised {realised}, theory {t}"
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

/// The built-in `drop` carries the impact analysis: its metrics against numbers computed
/// here from the scene (a 1 mm sphere dropped from rest at z = 45 mm onto the floor z = 0,
/// Hertz, e = 0.3 for the particle and the wall, outputs every 2 ms).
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
    let g: f64 = 9.81;
    let z_contact: f64 = 0.0005; // floor + radius
                                 // Free fall from 45 mm to first contact: sqrt(2 g 0.0445) = 0.93440 m/s, exact in the
                                 // integrator (velocity Verlet is exact for constant acceleration) and in the analysis
                                 // (the sampled speed carried to the contact height by energy conservation).
    let v_fall = (2.0 * g * (0.045 - z_contact)).sqrt();
    for m in [&a, &b] {
        let v = f(m, "impact_velocity");
        assert!(
            (v / v_fall - 1.0).abs() < 1e-9,
            "impact {v}, free fall {v_fall}"
        );
    }
    // The restitution of the Hertz damping for the pair's e = 0.3, from the contact equation.
    let e = hertz_restitution(0.3);
    // The damped contact is integrated to first order in dt (the damping force uses the
    // half-step velocity): the error halves with dt (measured 0.0080 and 0.0038).
    let (ea, eb) = (e - f(&a, "restitution"), e - f(&b, "restitution"));
    assert!(
        ea > 0.0 && eb > 0.0 && (ea / eb - 2.0).abs() < 0.4,
        "{ea} {eb}"
    );
    assert!(
        eb / e < 0.015,
        "restitution {} at dt = 2.5e-6, theory {e}",
        f(&b, "restitution")
    );
    // The apex of the free flight after the bounce, z_c + (e_run v)^2 / (2 g), from the
    // rebound speed the run had. The trace samples every 2 ms and the analysis takes the
    // highest sample still moving up: it lies below the apex by at most g (2 ms)^2 / 2 =
    // 20 um (0.4% of the apex).
    for m in [&a, &b] {
        let apex = z_contact + (f(m, "restitution") * v_fall).powi(2) / (2.0 * g);
        let below = apex - f(m, "rebound_apex");
        assert!(
            (-1e-9..=g * 0.002f64.powi(2) / 2.0).contains(&below),
            "apex {} against {apex}",
            f(m, "rebound_apex")
        );
    }
}
