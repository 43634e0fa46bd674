//! SIGINT and SIGTERM stop a native run cleanly: exit 130 / 143 (128 + the signal, as a
//! shell reports it), summary.json "interrupted" with the step reached, and every CSV made
//! of whole rows (each as many fields as its header), ending in a newline.

mod common;

use std::process::Stdio;
use std::time::{Duration, Instant};

use common::*;
use serde_json::{json, Value};

/// A small wet scene that would run for minutes: it is stopped long before.
fn long_scene() -> Value {
    json!({
        "name": "long",
        "gravity": [0, 0, -9.81],
        "domain": {"min": [0, 0, 0], "max": [0.01, 0.01, 0.02]},
        "time": {"dt": 1e-5, "end": 1000.0, "output_interval": 1e-3},
        "materials": {"sand": material(2650.0, 5e6, 0.3, 0.5, 0.5, 0.0)},
        "contact": {"model": "hertz"},
        "walls": [{"type": "domain", "material": "sand"}],
        "particles": [
            {"id": 1, "position": [0.005, 0.005, 0.015], "diameter": 0.001, "material": "sand"},
            {"id": 2, "position": [0.005, 0.005, 0.010], "diameter": 0.001, "material": "sand"}
        ],
        "fluid": {
            "cells": [5, 5, 10],
            "phases": {"water": {"density": 998.2, "viscosity": 1e-3}, "air": {"density": 1.2, "viscosity": 1.8e-5}},
            "water_level": 0.012,
            "probes": [{"name": "mid", "position": [0.005, 0.005, 0.005]}]
        },
        "coupling": {"interval": 10},
        "trace": "all",
        "output": {"vtk": false}
    })
}

fn rows_complete(path: &std::path::Path) -> usize {
    let text = std::fs::read_to_string(path).unwrap();
    assert!(
        text.ends_with('\n'),
        "{}: last row cut: {text:?}",
        path.display()
    );
    let mut lines = text.lines();
    let width = lines.next().unwrap().split(',').count();
    let mut n = 0;
    for l in lines {
        assert_eq!(l.split(',').count(), width, "{}: {l}", path.display());
        n += 1;
    }
    n
}

fn interrupt_with(signal: &str, code: i32) {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("scene.json");
    std::fs::write(&scene, long_scene().to_string()).unwrap();
    let out = dir.path().join("out");
    let mut child = bridge()
        .arg("--threads")
        .arg("1")
        .arg("run")
        .arg(&scene)
        .arg("--out")
        .arg(&out)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Wait until the run is under way: summary "running" and a few rows of output.
    let t0 = Instant::now();
    loop {
        let running = std::fs::read_to_string(out.join("summary.json"))
            .ok()
            .and_then(|t| serde_json::from_str::<Value>(&t).ok())
            .is_some_and(|s| s["status"] == "running");
        let rows = std::fs::read_to_string(out.join("fluid.csv"))
            .map(|t| t.lines().count())
            .unwrap_or(0);
        if running && rows >= 4 {
            break;
        }
        assert!(
            t0.elapsed() < Duration::from_secs(60),
            "the run did not start"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let kill = std::process::Command::new("kill")
        .arg(format!("-{signal}"))
        .arg(child.id().to_string())
        .status()
        .unwrap();
    assert!(kill.success());
    let t1 = Instant::now();
    let status = child.wait().unwrap();
    // The native run polls the flag every few hundred steps and at outputs.
    assert!(t1.elapsed() < Duration::from_secs(20), "slow to stop");
    let stderr = std::io::read_to_string(child.stderr.take().unwrap()).unwrap();
    assert_eq!(status.code(), Some(code), "{signal}: {stderr}");
    assert!(stderr.contains("interrupted"), "{stderr}");
    let s: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["status"], "interrupted", "{s}");
    assert_eq!(s["ended_by"], "interrupt", "{s}");
    let steps = s["dem_steps"].as_u64().unwrap();
    assert!(steps > 0 && steps < 100_000_000, "{s}");
    for f in ["trace.csv", "energy.csv", "fluid.csv", "probes.csv"] {
        assert!(rows_complete(&out.join(f)) >= 1, "{f}");
    }
    // The final state is on disk: both particles, whole rows.
    assert_eq!(rows_complete(&out.join("particles_final.csv")), 2);
}

#[test]
fn sigint_stops_a_native_run_with_exit_130_and_whole_outputs() {
    interrupt_with("INT", 130);
}

#[test]
fn sigterm_stops_a_native_run_with_exit_143_and_whole_outputs() {
    interrupt_with("TERM", 143);
}
