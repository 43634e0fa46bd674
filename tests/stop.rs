//! The scene's `stop` criterion (docs/scene-format.md): a run ends at the first output from
//! `min_time` on where the kinetic energy of its region is below the threshold, in both modes,
//! and summary.json's `ended_by` says so; a threshold below what the run reaches lets it go to
//! `time.end`; bad fields are refused naming the field.
//!
//! The scene is the built-in `column` (ten spheres settling on a floor, Hooke k_n = 100 N/m):
//! its kinetic energy decays as a damped oscillator's, from 2e-12 J at 0.02 s to 2e-19 J at
//! 0.2 s, so a threshold of 1e-14 J is crossed well inside the run.

mod common;

use common::{bridge, Csv};
use serde_json::Value;

const THRESHOLD: f64 = 1e-14;

fn column_with_stop(threshold: f64, min_time: f64) -> Value {
    let out = bridge()
        .args(["scenes", "show", "column"])
        .output()
        .unwrap();
    let mut s: Value = serde_json::from_slice(&out.stdout).unwrap();
    s["trace"] = Value::String("all".into());
    s["output"] = serde_json::json!({"vtk": false});
    s["stop"] = serde_json::json!({
        "kinetic_energy_below": threshold, "region": "all", "min_time": min_time
    });
    s
}

/// The kinetic energy of the column at each output, from trace.csv alone (solid spheres
/// of the scene's density): an independent reckoning of what the criterion measured.
fn kinetic_energy(t: &Csv, scene: &Value) -> Vec<(f64, f64)> {
    let r = 0.0005;
    let rho = scene["materials"]["sand"]["density"].as_f64().unwrap();
    let m = rho * 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
    let col = |n: &str| t.header.iter().position(|h| h == n).unwrap();
    let (ct, vx, wx) = (col("time"), col("vx"), col("wx"));
    let mut out: Vec<(f64, f64)> = Vec::new();
    for row in &t.rows {
        let x: Vec<f64> = row.iter().map(|c| c.parse().unwrap_or(f64::NAN)).collect();
        let v2 = x[vx] * x[vx] + x[vx + 1] * x[vx + 1] + x[vx + 2] * x[vx + 2];
        let w2 = x[wx] * x[wx] + x[wx + 1] * x[wx + 1] + x[wx + 2] * x[wx + 2];
        let e = 0.5 * m * (v2 + 0.4 * r * r * w2);
        match out.last_mut() {
            Some(last) if last.0 == x[ct] => last.1 += e,
            _ => out.push((x[ct], e)),
        }
    }
    out
}

fn run(scene: &Value, mode: &str) -> common::Run {
    common::run_scene(scene, &[mode, "--no-record"])
}

/// Checks a stopped run against trace.csv and the floor force; returns the stop time.
fn check_stopped(r: &common::Run, scene: &Value, min_time: f64) -> f64 {
    assert_eq!(r.code(), 0, "{}", r.stderr());
    let s = r.summary();
    assert_eq!(s["status"], "completed");
    assert_eq!(s["ended_by"], "stop.kinetic_energy_below");
    let t_stop = s["simulated_time"].as_f64().unwrap();
    assert!(
        t_stop < 0.2 - 1e-9,
        "stopped at {t_stop}, not before time.end"
    );
    let ke = kinetic_energy(&r.csv("trace.csv"), scene);
    // The run ends at the first output at or after min_time with E < threshold.
    let first = ke
        .iter()
        .find(|(t, e)| *t >= min_time - 1e-12 && *t > 0.0 && *e < THRESHOLD)
        .expect("the energy falls below the threshold");
    assert!(
        (first.0 - t_stop).abs() < 1e-9,
        "first {first:?}, stop {t_stop}"
    );
    let reported = s["metrics"]["stop_kinetic_energy"].as_f64().unwrap();
    // trace.csv rounds nothing (shortest round-trip floats): the same sum to round-off.
    assert!(
        (reported - first.1).abs() <= 1e-9 * first.1,
        "{reported} vs {first:?}"
    );
    // At rest the floor carries the column's weight; the oscillation left holds
    // sqrt(2 k E) = 1.4e-6 N at E = 1e-14 J, 1 % of the weight (1.36e-4 N).
    let c = r.csv("contacts_final.csv");
    let (cw, cf) = (
        c.header.iter().position(|h| h == "wall").unwrap(),
        c.header.iter().position(|h| h == "fz").unwrap(),
    );
    let floor: f64 = c
        .rows
        .iter()
        .filter(|row| !row[cw].is_empty())
        .map(|row| row[cf].parse::<f64>().unwrap())
        .sum();
    let m = 2650.0 * 4.0 / 3.0 * std::f64::consts::PI * 0.0005f64.powi(3);
    let weight = 10.0 * m * 9.81;
    assert!(
        (floor / weight - 1.0).abs() < 0.01,
        "floor {floor} weight {weight}"
    );
    t_stop
}

#[test]
fn stops_at_rest_before_time_end_natively() {
    let scene = column_with_stop(THRESHOLD, 0.02);
    let r = run(&scene, "--native");
    let t = check_stopped(&r, &scene, 0.02);
    // stop.csv holds every output's figure up to the stop.
    let s = r.csv("stop.csv");
    assert_eq!(s.header, ["time", "particles", "kinetic_energy"]);
    assert_eq!(s.rows.last().unwrap()[0].parse::<f64>().unwrap(), t);
}

#[test]
fn min_time_holds_the_stop_back() {
    let early = check_stopped(
        &run(&column_with_stop(THRESHOLD, 0.0), "--native"),
        &column_with_stop(THRESHOLD, 0.0),
        0.0,
    );
    let late = check_stopped(
        &run(&column_with_stop(THRESHOLD, 0.15), "--native"),
        &column_with_stop(THRESHOLD, 0.15),
        0.15,
    );
    assert!(early < 0.15 && (late - 0.15).abs() < 1e-9, "{early} {late}");
}

#[test]
fn a_threshold_below_the_floor_runs_to_time_end() {
    // The column's energy is still 2e-19 J at 0.2 s: 1e-30 J is never reached.
    let r = run(&column_with_stop(1e-30, 0.0), "--native");
    assert_eq!(r.code(), 0, "{}", r.stderr());
    let s = r.summary();
    assert_eq!(s["ended_by"], "time.end");
    assert!((s["simulated_time"].as_f64().unwrap() - 0.2).abs() < 1e-9);
    assert!(s["metrics"]["stop_kinetic_energy"].as_f64().unwrap() > 1e-30);
}

#[test]
fn stops_at_rest_in_external_mode() {
    if !common::need_liggghts("stops_at_rest_in_external_mode") {
        return;
    }
    let scene = column_with_stop(THRESHOLD, 0.02);
    let native = check_stopped(&run(&scene, "--native"), &scene, 0.02);
    let external = check_stopped(&run(&scene, "--external"), &scene, 0.02);
    // Both integrate the same Hooke column: the energies cross 1e-14 J within an output
    // interval or two of each other (0.005 s each).
    assert!(
        (native - external).abs() <= 0.0101,
        "native {native}, external {external}"
    );
}

fn errors_of(scene: &Value) -> String {
    let r = common::run_scene(scene, &["--no-record"]);
    assert_eq!(r.code(), 1);
    r.stderr()
}

#[test]
fn bad_stop_fields_are_refused_naming_them() {
    let mut s = column_with_stop(-1.0, 0.5);
    let e = errors_of(&s);
    assert!(
        e.contains("stop.kinetic_energy_below: must be a positive number"),
        "{e}"
    );
    assert!(
        !e.contains("stop.min_time"),
        "a min_time after time.end is allowed: {e}"
    );
    s["stop"]["kinetic_energy_below"] = 1e-9.into();
    s["stop"]["min_time"] = 0.0.into();
    s["stop"]["region"] = "panel".into();
    let e = errors_of(&s);
    assert!(
        e.contains("stop.region: \"panel\" needs a `disc` wall"),
        "{e}"
    );
    s["stop"]["region"] = "pannel".into();
    let e = errors_of(&s);
    assert!(e.contains("stop.region: must be \"panel\", \"all\""), "{e}");
    s["stop"]["region"] = serde_json::json!({"type": "box", "min": [0, 0, 1], "max": [1, 1, 0]});
    let e = errors_of(&s);
    assert!(e.contains("stop.region.max[2]: must be greater"), "{e}");
    s["stop"] = serde_json::json!({"kinetic_energy_below": 1e-9, "region": "all", "mintime": 1});
    let e = errors_of(&s);
    assert!(
        e.contains("unknown key 'mintime'; did you mean 'min_time'?"),
        "{e}"
    );
}
