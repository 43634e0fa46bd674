//! A sphere on an inclined plane (a tilted plane wall): sliding at g(sin a - mu cos a),
//! rolling without slip at 5/7 g sin a, and rolling resistance stopping it on a slope
//! shallower than atan(mu_r) after the distance theory gives.

mod common;
use common::*;
use serde_json::json;

const D: f64 = 0.002;
const G: f64 = 9.81;

/// Runs a sphere on the plane through the origin with normal (-sin a, 0, cos a), starting
/// at rest (or at v0 downhill, rolling) on its surface. Returns (t, s, v) along the
/// downhill direction -(cos a, 0, sin a).
fn slope_run(angle_deg: f64, mu: f64, mu_r: f64, v0: f64, end: f64) -> Vec<(f64, f64, f64)> {
    slope_run_with(angle_deg, mu, mu_r, v0, end, "constant_torque", 0.0)
}

fn slope_run_with(
    angle_deg: f64,
    mu: f64,
    mu_r: f64,
    v0: f64,
    end: f64,
    rolling: &str,
    rolling_damping: f64,
) -> Vec<(f64, f64, f64)> {
    let a = angle_deg.to_radians();
    let n = [-a.sin(), 0.0, a.cos()];
    let down = [-a.cos(), 0.0, -a.sin()];
    let r = D / 2.0;
    // Start resting at its static Hertz overlap is not needed: e = 0.5 damps the settling.
    let pos = [r * n[0], 0.0, r * n[2]];
    // Rolling without slip downhill: w = n x v / r.
    let v = [v0 * down[0], 0.0, v0 * down[2]];
    let w = [
        (n[1] * v[2] - n[2] * v[1]) / r,
        (n[2] * v[0] - n[0] * v[2]) / r,
        (n[0] * v[1] - n[1] * v[0]) / r,
    ];
    let scene = json!({
        "name": "incline",
        "gravity": [0, 0, -G],
        "domain": {"min": [-0.8, -0.01, -0.5], "max": [0.01, 0.01, 0.01]},
        "time": {"dt": 1e-5, "end": end, "output_interval": 0.002},
        "materials": {"m": {
            "density": 2500.0, "youngs_modulus": 1e7, "poisson_ratio": 0.3, "restitution": 0.5,
            "friction": mu, "rolling_friction": mu_r, "rolling_viscous_damping": rolling_damping
        }},
        "contact": {"model": "hertz", "rolling": rolling},
        "walls": [{"type": "plane", "point": [0, 0, 0], "normal": n, "material": "m"}],
        "particles": [{"id": 1, "position": pos, "velocity": v, "angular_velocity": w, "diameter": D, "material": "m"}],
        "trace": [1],
        "output": {"vtk": false}
    });
    let run = run_ok(&scene, &[]);
    let t = run.csv("trace.csv");
    (0..t.rows.len())
        .map(|k| {
            let s = t.f(k, "x") * down[0] + t.f(k, "z") * down[2]
                - (pos[0] * down[0] + pos[2] * down[2]);
            let v = t.f(k, "vx") * down[0] + t.f(k, "vz") * down[2];
            (t.f(k, "time"), s, v)
        })
        .collect()
}

/// Downhill acceleration from a least-squares fit of v(t) after the contact has settled.
fn acceleration(rows: &[(f64, f64, f64)]) -> f64 {
    let fit: Vec<&(f64, f64, f64)> = rows.iter().filter(|r| r.0 >= 0.05).collect();
    let t: Vec<f64> = fit.iter().map(|r| r.0).collect();
    let v: Vec<f64> = fit.iter().map(|r| r.2).collect();
    slope(&t, &v)
}

// Tolerance 1% (issue). The Hertz contact settles within ~10 ms (e = 0.5); the fit starts
// at 50 ms. Remaining errors: lever arm r instead of r - delta (delta/r ~ 1e-3).
#[test]
fn sliding_sphere_accelerates_at_g_sin_minus_mu_cos() {
    let (angle, mu): (f64, f64) = (30.0, 0.1); // slides: tan a > 7/2 mu
    let a = angle.to_radians();
    let expected = G * (a.sin() - mu * a.cos());
    let got = acceleration(&slope_run(angle, mu, 0.0, 0.0, 0.3));
    assert!(
        (got / expected - 1.0).abs() < 0.01,
        "got {got}, theory {expected}"
    );
}

#[test]
fn rolling_sphere_accelerates_at_five_sevenths_g_sin() {
    let (angle, mu): (f64, f64) = (20.0, 0.5); // rolls: tan a < 7/2 mu
    let expected = 5.0 / 7.0 * G * angle.to_radians().sin();
    let got = acceleration(&slope_run(angle, mu, 0.0, 0.0, 0.3));
    assert!(
        (got / expected - 1.0).abs() < 0.01,
        "got {got}, theory {expected}"
    );
}

// Theory: rolling with the constant torque mu_r N r decelerates at
// 5/7 g (mu_r cos a - sin a), so it stops after v0^2 / (2 * that). Tolerance 3%: the
// start-up transient of the contact (first ~5 ms of a 60 ms roll) is the numerical error.
// At rest the constant-torque model (paper Eq. 17) has no static state: it acts only
// against a rotation, so each step the friction torque restarts the rolling that the next
// step stops. The analysis of velocity Verlet gives a creep speed of dt * g sin a / 0.4
// (2e-5 m/s here), vanishing as dt -> 0; the test bounds the creep by that.
#[test]
fn rolling_resistance_stops_a_sphere_on_a_shallow_slope() {
    let (angle, mu, mu_r, v0, dt): (f64, f64, f64, f64, f64) = (5.0, 0.5, 0.2, 0.05, 1e-5);
    let a = angle.to_radians();
    assert!(
        a.tan() < mu_r,
        "the slope must be shallower than the rolling resistance angle"
    );
    let decel = 5.0 / 7.0 * G * (mu_r * a.cos() - a.sin());
    let expected = v0 * v0 / (2.0 * decel);
    let rows = slope_run(angle, mu, mu_r, v0, 0.4);
    let stop = rows
        .iter()
        .find(|r| r.0 > 0.01 && r.2.abs() < 1e-3)
        .expect("it stops");
    assert!(
        (stop.1 / expected - 1.0).abs() < 0.03,
        "stopped after {} m, theory {expected} m",
        stop.1
    );
    let (_, s_end, v_end) = *rows.last().unwrap();
    assert!(v_end.abs() < 1e-4, "still moving at {v_end} m/s");
    let s_mid = rows.iter().find(|r| r.0 >= 0.2).unwrap().1;
    let creep = (s_end - s_mid) / 0.2;
    let bound = dt * G * a.sin() / 0.4;
    assert!(
        creep.abs() < 1.5 * bound,
        "creeps at {creep} m/s, model bound {bound} m/s"
    );
}

// The EPSD model has a rolling spring, so it holds the sphere truly at rest: it stops after
// about the same distance (its spring adds a small elastic roll-back) and then stays put.
#[test]
fn epsd_rolling_resistance_holds_a_sphere_at_rest() {
    let (angle, mu, mu_r, v0): (f64, f64, f64, f64) = (5.0, 0.5, 0.2, 0.05);
    let a = angle.to_radians();
    let decel = 5.0 / 7.0 * G * (mu_r * a.cos() - a.sin());
    let expected = v0 * v0 / (2.0 * decel);
    let rows = slope_run_with(angle, mu, mu_r, v0, 0.4, "epsd", 0.3);
    let (_, s_end, v_end) = *rows.last().unwrap();
    assert!(v_end.abs() < 1e-6, "still moving at {v_end} m/s");
    let s_mid = rows.iter().find(|r| r.0 >= 0.2).unwrap().1;
    assert!(
        (s_end - s_mid).abs() < 1e-8,
        "moves {} m at rest",
        s_end - s_mid
    );
    assert!(
        (s_end / expected - 1.0).abs() < 0.05,
        "stopped after {s_end} m, theory {expected} m"
    );
}
