//! The watchdog stops a run that blows up at the first output or exchange it sees it at,
//! naming the quantity, the DEM step and the particle, and keeps the outputs. `bridge run`
//! refuses every unstable step before it starts, so the scene goes through the library
//! without validation: a column of touching spheres on the floor at 30 times the Rayleigh
//! step, where velocity Verlet's contact oscillation grows by a factor of order
//! (omega dt)^2 ~ 1e3 a step.

use serde_json::json;

use super::common::*;

#[test]
fn the_watchdog_stops_a_blow_up_naming_quantity_step_and_particle() {
    let scene = json!({
        "name": "blow-up",
        "gravity": [0, 0, -9.81],
        "domain": {"min": [0, 0, 0], "max": [0.01, 0.01, 0.02]},
        // The Rayleigh time of these spheres is 6.3e-5 s.
        "time": {"dt": 2e-3, "end": 2.0, "output_interval": 2e-3},
        "materials": {"m": material(2650.0, 5e6, 0.3, 0.5, 0.5, 0.0)},
        "contact": {"model": "hertz"},
        "walls": [{"type": "domain", "material": "m"}],
        "particles": (0..4).map(|k| json!({"id": k + 1,
            "position": [0.005, 0.005, 0.0005 + 0.001 * k as f64 + 1e-5 * k as f64],
            "diameter": 0.001, "material": "m"})).collect::<Vec<_>>(),
        "output": {"vtk": false}
    });
    let scene = bridge::scene::from_value(scene).expect("parses");
    assert!(
        bridge::scene::validate::validate(&scene).is_err(),
        "the step is refused by validation"
    );
    let dir = tempfile::tempdir().unwrap();
    let opts = bridge::run::RunOptions {
        out: dir.path().to_path_buf(),
        progress: bridge::run::ProgressMode::Off,
    };
    let s = bridge::run::run(&scene, "test", &opts, None, None);
    assert_eq!(s.status, bridge::output::summary::Status::Failed);
    let e = s.error.unwrap_or_default();
    assert!(e.starts_with("watchdog: "), "{e}");
    assert!(e.contains("DEM step "), "{e}");
    assert!(e.contains("particle "), "{e}");
    assert!(
        e.contains("kinetic energy") || e.contains("non-finite"),
        "{e}"
    );
    // The step it names is the first output past the bound: well before the end (1000).
    let step: u64 = e
        .split("DEM step ")
        .nth(1)
        .and_then(|t| t.split(' ').next())
        .and_then(|n| n.parse().ok())
        .expect("a step number");
    assert!(step < 100, "{e}");
    // The outputs written before stay: one energy row per step up to the bad one.
    let energy = Csv::read(&dir.path().join("energy.csv"));
    assert_eq!(energy.rows.len() as u64, step, "{e}");
    let written: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(written["status"], json!("failed"));
}
