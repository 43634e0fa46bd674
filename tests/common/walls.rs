//! Scenes for the wall tests (tests/wall_parity.rs, tests/wall_mesh_limits.rs): particles
//! shot at one wall without gravity, run in both modes, compared per particle.
#![allow(dead_code)]

use std::f64::consts::PI;

use serde_json::{json, Value};

use super::{bridge, run_scene, Csv};

/// Particle radius (m), speed (m/s), restitution, duration (s).
pub const RP: f64 = 0.001;
pub const V: f64 = 0.2;
pub const E: f64 = 0.5;
pub const T_END: f64 = 0.02;
/// Wall radius of the round walls (m).
pub const R: f64 = 0.01;

pub struct Shot {
    pub pos: [f64; 3],
    pub vel: [f64; 3],
    pub what: &'static str,
    /// Whether it touches the wall (otherwise it must fly straight in both modes).
    pub touches: bool,
    /// Whether the mesh's offset eps lies across the approach (a rim struck from above half
    /// a radius beyond it) rather than along it.
    pub across: bool,
}

pub fn shot(what: &'static str, pos: [f64; 3], vel: [f64; 3], touches: bool) -> Shot {
    Shot {
        pos,
        vel,
        what,
        touches,
        across: false,
    }
}

/// A point at azimuth `az` (degrees from +x), distance `rho` from the z axis, height `z`.
pub fn at(az: f64, rho: f64, z: f64) -> [f64; 3] {
    let a = az.to_radians();
    [rho * a.cos(), rho * a.sin(), z]
}

/// A velocity of radial component `vr` at azimuth `az`, axial `vz`.
pub fn radial(az: f64, vr: f64, vz: f64) -> [f64; 3] {
    let a = az.to_radians();
    [vr * a.cos(), vr * a.sin(), vz]
}

/// Azimuth (degrees) of the centre of facet k of a mesh N round the z axis.
pub fn facet_centre(n: usize, k: usize) -> f64 {
    90.0 + (k as f64 + 0.5) * 360.0 / n as f64
}

pub fn scene(name: &str, lo: [f64; 3], hi: [f64; 3], walls: Value, shots: &[Shot]) -> Value {
    let particles: Vec<Value> = shots
        .iter()
        .enumerate()
        .map(|(i, s)| json!({"id": i, "position": s.pos, "velocity": s.vel, "diameter": 2.0 * RP, "material": "m"}))
        .collect();
    json!({
        "name": name,
        "gravity": [0, 0, 0],
        "domain": {"min": lo, "max": hi},
        "time": {"dt": 1e-5, "end": T_END, "output_interval": 0.0005},
        "materials": {"m": {"density": 2500, "youngs_modulus": 5e6, "poisson_ratio": 0.3,
            "restitution": E, "friction": 0.3, "rolling_friction": 0.05}},
        "contact": {"model": "hertz"},
        "walls": walls,
        "particles": particles,
        "trace": "all",
        "output": {"vtk": false}
    })
}

/// (segments round, largest distance to the exact surface) of each meshed wall, from
/// `bridge check --external`.
pub fn meshes(scene: &Value) -> Vec<(usize, f64)> {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("scene.json");
    std::fs::write(&path, scene.to_string()).unwrap();
    let o = bridge()
        .args(["check", "--external", "--no-estimate"])
        .arg(&path)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    text.lines()
        .filter(|l| l.contains(": mesh of "))
        .map(|l| {
            let n = l.split('(').nth(1).unwrap().split(' ').next().unwrap();
            let d = l
                .split("exact surface ")
                .nth(1)
                .unwrap()
                .split(' ')
                .next()
                .unwrap();
            (n.parse().unwrap_or(0), d.parse().unwrap())
        })
        .collect()
}

/// Per particle: (largest position difference over the trace, velocity difference at the
/// end, native velocity change from start to end).
pub fn both_modes(scene: &Value) -> Vec<(f64, f64, f64)> {
    let native = run_scene(scene, &[]);
    let external = run_scene(scene, &["--external"]);
    assert_eq!(native.code(), 0, "{}", native.stderr());
    assert_eq!(external.code(), 0, "{}", external.stderr());
    let (tn, te) = (native.csv("trace.csv"), external.csv("trace.csv"));
    let n = scene["particles"].as_array().unwrap().len();
    (0..n as u64)
        .map(|id| {
            let (a, b) = (tn.of_id(id), te.of_id(id));
            assert_eq!(a.len(), b.len(), "particle {id}: trace lengths");
            let get = |t: &Csv, row: usize, c: [&str; 3]| c.map(|c| t.f(row, c));
            let dist = |p: [f64; 3], q: [f64; 3]| {
                ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
            };
            let (xyz, vel) = (["x", "y", "z"], ["vx", "vy", "vz"]);
            let dx = a
                .iter()
                .zip(&b)
                .map(|(&i, &j)| dist(get(&tn, i, xyz), get(&te, j, xyz)))
                .fold(0.0, f64::max);
            let (la, lb) = (*a.last().unwrap(), *b.last().unwrap());
            let dv = dist(get(&tn, la, vel), get(&te, lb, vel));
            let change = dist(get(&tn, la, vel), get(&tn, a[0], vel));
            (dx, dv, change)
        })
        .collect()
}

pub const LO: [f64; 3] = [-0.02, -0.02, -0.01];
pub const HI: [f64; 3] = [0.02, 0.02, 0.025];

/// The segments round of the one meshed wall of `walls`, and its reported error; checks
/// that the report is the inscribed polygon's R (1 - cos(pi/N)).
pub fn mesh_of(walls: &Value, r_max: f64) -> (usize, f64) {
    let probe = scene(
        "probe",
        LO,
        HI,
        walls.clone(),
        &[shot("", [0.0, 0.0, 0.02], [0.0; 3], false)],
    );
    let m = meshes(&probe);
    assert_eq!(m.len(), 1, "{m:?}");
    let (n, d) = m[0];
    let formula = r_max * (1.0 - (PI / n as f64).cos());
    // The report is printed to 4 significant digits.
    assert!(
        (d / formula - 1.0).abs() < 1e-3,
        "reported {d:e}, R (1 - cos(pi/N)) = {formula:e}"
    );
    // The facet count keeps the mesh within 1% of the particle radius.
    assert!(d <= 0.01 * RP * 1.001, "{d:e}");
    (n, d)
}
