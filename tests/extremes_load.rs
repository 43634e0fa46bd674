//! Load: `bridge sweep --jobs 10` runs ten tiny runs at once (more jobs than this machine's
//! cores), five in each mode, and every summary is complete and every run folder holds its
//! own run only; two `bridge run --external` at once in the same working folder share no
//! file (each engine works inside its own run folder). External parts skip with a printed
//! line when the engines are missing, unless BRIDGE_REQUIRE_EXTERNAL=1.

mod common;

use std::collections::BTreeSet;
use std::path::Path;
use std::process::Stdio;

use common::*;
use serde_json::{json, Value};

fn dry() -> Value {
    json!({
        "name": "load",
        "gravity": [0, 0, -9.81],
        "domain": {"min": [0, 0, 0], "max": [0.01, 0.01, 0.02]},
        "time": {"dt": 1e-5, "end": 0.004, "output_interval": 0.001},
        "materials": {"m": material(2650.0, 5e6, 0.3, 0.5, 0.5, 0.0)},
        "contact": {"model": "hertz"},
        "walls": [{"type": "domain", "material": "m"}],
        "particles": [
            {"id": 1, "position": [0.005, 0.005, 0.005], "diameter": 0.001, "material": "m"},
            {"id": 2, "position": [0.005, 0.005, 0.008], "diameter": 0.001, "material": "m"}
        ],
        "output": {"vtk": false}
    })
}

fn wet() -> Value {
    let mut s = dry();
    s["fluid"] = json!({
        "cells": [5, 5, 10],
        "phases": {"water": {"density": 998.2, "viscosity": 1e-3}, "air": {"density": 1.2, "viscosity": 1.8e-5}},
        "water_level": 0.01
    });
    s["coupling"] = json!({"interval": 50});
    s
}

/// Every entry under `dir`, relative, folders included.
fn tree(dir: &Path) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).into_iter().flatten().flatten() {
            let p = e.path();
            out.insert(p.strip_prefix(dir).unwrap().display().to_string());
            if p.is_dir() {
                stack.push(p);
            }
        }
    }
    out
}

fn summary(dir: &Path) -> Value {
    let t = std::fs::read_to_string(dir.join("summary.json"))
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
    serde_json::from_str(&t).unwrap()
}

/// A complete summary of a run of `end` s at `dt`: completed at time.end, every step.
fn assert_complete(dir: &Path, end: f64, dt: f64) {
    let s = summary(dir);
    assert_eq!(s["status"], json!("completed"), "{}: {s}", dir.display());
    assert_eq!(s["ended_by"], json!("time.end"), "{}", dir.display());
    assert_eq!(s["dem_steps"], json!((end / dt).round() as u64), "{s}");
    assert!((s["simulated_time"].as_f64().unwrap() / end - 1.0).abs() < 1e-9);
    assert!(s["wall_seconds"].as_f64().unwrap() > 0.0);
}

#[test]
fn ten_runs_at_once_each_complete_in_its_own_folder() {
    let external = need_liggghts("ten runs at once, external half");
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("load.json");
    std::fs::write(&scene, dry().to_string()).unwrap();
    let ends = [0.002, 0.003, 0.004, 0.005, 0.006];
    let mode = if external { "both" } else { "native" };
    let before = tree(dir.path());
    let out = dir.path().join("sweep");
    let list: Vec<String> = ends.iter().map(|e| e.to_string()).collect();
    let r = bridge()
        .current_dir(dir.path())
        .arg("sweep")
        .arg(&scene)
        .arg("--vary")
        .arg(format!("time.end={}", list.join(",")))
        .args([
            "--mode",
            mode,
            "--reference",
            "finest",
            "--jobs",
            "10",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert!(r.status.success(), "{stderr}");
    let sweep: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("sweep.json")).unwrap()).unwrap();
    let points = sweep["runs"].as_array().unwrap();
    assert_eq!(points.len(), if external { 10 } else { 5 });
    let mut files_of_mode: Vec<(String, BTreeSet<String>)> = Vec::new();
    for p in points {
        let run = Path::new(p["dir"].as_str().unwrap());
        let end: f64 = p["settings"][0][1].as_str().unwrap().parse().unwrap();
        assert_complete(run, end, 1e-5);
        // Its own run: the scene it wrote is its grid point's, in its mode.
        let written: Value =
            serde_json::from_str(&std::fs::read_to_string(run.join("scene.json")).unwrap())
                .unwrap();
        assert_eq!(
            written["time"]["end"].as_f64(),
            Some(end),
            "{}",
            run.display()
        );
        assert_eq!(summary(run)["mode"], p["mode"], "{}", run.display());
        // Its final particles are its own (two, at its end time's positions).
        let fin = Csv::read(&run.join("particles_final.csv"));
        assert_eq!(fin.rows.len(), 2, "{}", run.display());
        files_of_mode.push((p["mode"].as_str().unwrap().into(), tree(run)));
    }
    // No output of one run in another's folder: every run of a mode holds the same files
    // (the same names, none of another run), and nothing landed beside the sweep.
    for mode in ["native", "external"] {
        let sets: Vec<&BTreeSet<String>> = files_of_mode
            .iter()
            .filter(|(m, _)| m == mode)
            .map(|(_, s)| s)
            .collect();
        for s in &sets {
            assert_eq!(*s, sets[0], "{mode}: run folders differ");
        }
    }
    let mut after = tree(dir.path());
    after.retain(|p| !p.starts_with("sweep"));
    assert_eq!(after, before, "files outside the sweep folder");
    println!("{} runs at once in {mode} mode, all complete", points.len());
}

#[test]
fn two_external_runs_in_one_working_folder_share_no_file() {
    if !need_external("two external runs at once") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("wet.json");
    std::fs::write(&scene, wet().to_string()).unwrap();
    let before = tree(dir.path());
    let start = |out: &str| {
        bridge()
            .current_dir(dir.path())
            .args(["run", "--external", "wet.json", "--out", out])
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap()
    };
    let (a, b) = (start("a"), start("b"));
    for (name, child) in [("a", a), ("b", b)] {
        let o = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(o.status.success(), "{name}: {err}");
        assert_complete(&dir.path().join(name), 0.004, 1e-5);
    }
    let (ta, tb) = (tree(&dir.path().join("a")), tree(&dir.path().join("b")));
    assert_eq!(ta, tb, "the two runs wrote different files");
    // Both engines worked inside their run folders: nothing new in the working folder.
    let mut after = tree(dir.path());
    after.retain(|p| !(p == "a" || p == "b" || p.starts_with("a/") || p.starts_with("b/")));
    assert_eq!(after, before, "files in the shared working folder");
    // And the same results (same scene, same engines): each used its own files.
    let fa = std::fs::read_to_string(dir.path().join("a/particles_final.csv")).unwrap();
    let fb = std::fs::read_to_string(dir.path().join("b/particles_final.csv")).unwrap();
    assert_eq!(fa, fb);
}
