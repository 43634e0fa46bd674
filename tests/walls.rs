//! Every wall shape against Hertz theory: a sphere resting on it under a known normal load
//! N sits at the static overlap delta = (N / (4/3 Y* sqrt(r)))^(2/3).

mod common;
use common::*;
use serde_json::{json, Value};

const D: f64 = 0.002;
const R: f64 = D / 2.0;
const RHO: f64 = 2500.0;
const E_MOD: f64 = 1e7;
const NU: f64 = 0.3;
const G: f64 = 9.81;

fn weight() -> f64 {
    RHO * std::f64::consts::PI / 6.0 * D.powi(3) * G
}

fn hertz_static_overlap(load: f64) -> f64 {
    let y_star = E_MOD / (2.0 * (1.0 - NU * NU));
    (load / (4.0 / 3.0 * y_star * R.sqrt())).powf(2.0 / 3.0)
}

/// Runs one sphere at `pos` under `gravity` against `wall`; returns its final position.
fn rest_on(wall: Value, pos: [f64; 3], gravity: [f64; 3]) -> [f64; 3] {
    let scene = json!({
        "name": "wall-rest",
        "gravity": gravity,
        "domain": {"min": [-0.02, -0.02, -0.02], "max": [0.02, 0.02, 0.02]},
        "time": {"dt": 1e-5, "end": 0.3, "output_interval": 0.01},
        // Friction holds against sliding; EPSD rolling resistance (a rolling spring) holds
        // against rolling, which friction alone does not stop on a slope.
        "materials": {"m": {
            "density": RHO, "youngs_modulus": E_MOD, "poisson_ratio": NU, "restitution": 0.3,
            "friction": 1.5, "rolling_friction": 1.5, "rolling_viscous_damping": 0.3
        }},
        "contact": {"model": "hertz", "rolling": "epsd"},
        "walls": [wall],
        "particles": [{"id": 1, "position": pos, "diameter": D, "material": "m"}],
        "output": {"vtk": false}
    });
    let r = run_ok(&scene, &[]);
    let p = r.csv("particles_final.csv");
    [p.f(0, "x"), p.f(0, "y"), p.f(0, "z")]
}

// Tolerance 1%: the Hertz static overlap is exact; after 0.3 s of damped settling (e = 0.3)
// the residual oscillation is negligible.
fn assert_overlap(what: &str, overlap: f64, load: f64) {
    let expected = hertz_static_overlap(load);
    assert!(
        (overlap / expected - 1.0).abs() < 0.01,
        "{what}: overlap {overlap} m, theory {expected} m"
    );
}

#[test]
fn disc_carries_a_sphere() {
    let wall = json!({"type": "disc", "center": [0, 0, 0], "radius": 0.01, "material": "m"});
    let p = rest_on(wall, [0.005, 0.0, R], [0.0, 0.0, -G]);
    assert_overlap("disc", R - p[2], weight());
}

#[test]
fn cylinder_holds_a_sphere_pressed_outwards() {
    let wall = json!({"type": "cylinder", "center": [0, 0, -0.01], "radius": 0.01, "height": 0.02, "material": "m"});
    let p = rest_on(wall, [0.01 - R, 0.0, 0.0], [G, 0.0, 0.0]);
    let dist = 0.01 - (p[0] * p[0] + p[1] * p[1]).sqrt();
    assert_overlap("cylinder", R - dist, weight());
}

#[test]
fn cone_hopper_wall_carries_its_normal_share() {
    // Radius 4 mm at z = 0 to 12 mm at z = 8 mm: a 45 degree wall. Friction 1.5 > tan 45 holds it.
    let wall = json!({"type": "cone", "center": [0, 0, 0], "radius_bottom": 0.004, "radius_top": 0.012, "height": 0.008, "material": "m"});
    let s = std::f64::consts::FRAC_1_SQRT_2;
    let surface = [0.008, 0.0, 0.004];
    let pos = [surface[0] - R * s, 0.0, surface[2] + R * s];
    let p = rest_on(wall, pos, [0.0, 0.0, -G]);
    let rho = (p[0] * p[0] + p[1] * p[1]).sqrt();
    let dist = (p[2] + 0.004 - rho) * s; // distance to the line rho = zeta + 4 mm
    assert_overlap("cone", R - dist, weight() * s);
}

#[test]
fn ring_baffle_rim_carries_a_sphere() {
    let wall = json!({"type": "ring", "center": [0, 0, 0], "radius": 0.01, "height": 0.002, "material": "m"});
    let p = rest_on(wall, [0.01, 0.0, 0.002 + R], [0.0, 0.0, -G]);
    let rho = (p[0] * p[0] + p[1] * p[1]).sqrt();
    let dist = ((rho - 0.01).powi(2) + (p[2] - 0.002).powi(2)).sqrt();
    assert_overlap("ring rim", R - dist, weight());
}

#[test]
fn tilted_plane_and_domain_box() {
    let n = [0.0, 0.6, 0.8];
    let wall = json!({"type": "plane", "point": [0, 0, 0], "normal": n, "material": "m"});
    let p = rest_on(wall, [0.0, R * n[1], R * n[2]], [0.0, 0.0, -G]);
    assert_overlap("plane", R - (p[1] * n[1] + p[2] * n[2]), weight() * n[2]);
    let wall = json!({"type": "domain", "material": "m"});
    let p = rest_on(wall, [0.0, 0.0, -0.02 + R], [0.0, 0.0, -G]);
    assert_overlap("domain floor", R - (p[2] + 0.02), weight());
}
