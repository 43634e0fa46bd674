//! `bridge resume`: a native run killed (SIGKILL) or interrupted (SIGINT) and resumed from
//! its checkpoint ends in the same state, bit for bit, as one that never stopped and wrote
//! no checkpoints: the same final particles (positions, velocities), the same fluid fields
//! (the VTK frames), every CSV byte for byte, the same summary figures (timings aside).
//! The reference is the straight run of the same scene on the same thread count: the
//! solver is deterministic, so any difference at all is a resume that lost or changed
//! state (tolerance zero). A checkpoint cut half-way is skipped for the previous one.

mod common;

use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::time::{Duration, Instant};

use common::*;
use serde_json::{json, Value};

/// Dry: 60 spheres poured (random sizes and places from the pour's seed) into a box,
/// with EPSD rolling resistance, so contact and rolling histories, neighbour rebuilds,
/// insertions and the pour's random stream all carry across the checkpoint.
fn dry_scene() -> Value {
    json!({
        "name": "resume-dry",
        "gravity": [0, 0, -9.81],
        "domain": {"min": [0, 0, 0], "max": [0.02, 0.02, 0.04]},
        "time": {"dt": 2e-5, "end": 0.5, "output_interval": 0.01},
        "materials": {"sand": material(2650.0, 5e6, 0.3, 0.5, 0.5, 0.1)},
        "contact": {"model": "hertz", "rolling": "epsd"},
        "walls": [{"type": "domain", "material": "sand"}],
        "pour": {
            "region": {"type": "box", "min": [0.002, 0.002, 0.025], "max": [0.018, 0.018, 0.038]},
            "count": 60, "rate": 600, "interval": 0.01,
            "size_distribution": [[0.0015, 0.0], [0.0025, 1.0]], "material": "sand",
            "velocity": [0, 0, -0.1], "seed": 7
        },
        "trace": "all",
        "output": {"vtk": true}
    })
}

/// Wet: two spheres settling into water under air, with a pour above them, on a 5x5x10
/// two-phase grid (VOF), with probes and the fluid VTK frames.
fn wet_scene() -> Value {
    json!({
        "name": "resume-wet",
        "gravity": [0, 0, -9.81],
        "domain": {"min": [0, 0, 0], "max": [0.01, 0.01, 0.02]},
        "time": {"dt": 1e-5, "end": 0.15, "output_interval": 0.005},
        "materials": {"sand": material(2650.0, 5e6, 0.3, 0.5, 0.5, 0.0)},
        "contact": {"model": "hertz"},
        "walls": [{"type": "domain", "material": "sand"}],
        "particles": [
            {"id": 1, "position": [0.005, 0.005, 0.015], "diameter": 0.001, "material": "sand"},
            {"id": 2, "position": [0.005, 0.005, 0.010], "diameter": 0.001, "material": "sand"}
        ],
        "pour": {
            "region": {"type": "box", "min": [0.002, 0.002, 0.016], "max": [0.008, 0.008, 0.019]},
            "count": 8, "rate": 200, "interval": 0.01, "diameter": 0.001,
            "material": "sand", "velocity": [0, 0, 0], "seed": 3
        },
        "fluid": {
            "cells": [5, 5, 10],
            "phases": {"water": {"density": 998.2, "viscosity": 1e-3}, "air": {"density": 1.2, "viscosity": 1.8e-5}},
            "water_level": 0.012,
            "probes": [{"name": "mid", "position": [0.005, 0.005, 0.005]}]
        },
        "coupling": {"interval": 10},
        "trace": "all",
        "output": {"vtk": true}
    })
}

/// Checkpoints every this many DEM steps in the interrupted runs (the straight runs write
/// none: checkpoints must not change the results).
const EVERY: u64 = 1000;

/// Stop after this step's checkpoint: the dry pour has landed and piles up by then
/// (t = 0.24 s of 0.5 s); the wet particles are in the water (t = 0.07 s of 0.15 s).
const DRY_AFTER: u64 = 12_000;
const WET_AFTER: u64 = 7_000;

fn with_checkpoints(scene: &Value) -> Value {
    let mut s = scene.clone();
    s["checkpoint"] = json!({"every_steps": EVERY});
    s
}

fn write_scene(dir: &Path, name: &str, scene: &Value) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, scene.to_string()).unwrap();
    p
}

fn straight(dir: &Path, scene: &Value) -> PathBuf {
    let file = write_scene(dir, "straight.json", scene);
    let out = dir.join("straight");
    let o = bridge()
        .args(["--threads", "1", "run"])
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .args(["--no-record", "--progress", "off"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    out
}

/// The highest step of the checkpoints in a run folder (0: none yet).
fn newest_checkpoint(out: &Path) -> u64 {
    let Ok(d) = std::fs::read_dir(out.join("checkpoint")) else {
        return 0;
    };
    d.filter_map(|e| e.ok())
        .filter_map(|e| {
            let n = e.file_name().to_string_lossy().to_string();
            n.strip_suffix(".ckpt")?.parse().ok()
        })
        .max()
        .unwrap_or(0)
}

/// Starts a checkpointed run and stops it with `signal` ("KILL" or "INT") once it has
/// written the checkpoint of step `after` (past the first contacts, so contact histories
/// are live) and before it ends; the run folder.
fn stopped(dir: &Path, scene: &Value, signal: &str, record: bool, after: u64) -> PathBuf {
    let file = write_scene(dir, "stopped.json", &with_checkpoints(scene));
    let out = dir.join(format!("stopped-{signal}"));
    let mut child = bridge()
        .args(["--threads", "1", "run"])
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .arg(if record { "--record" } else { "--no-record" })
        .args(["--progress", "off"])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while newest_checkpoint(&out) < after {
        assert!(t0.elapsed() < Duration::from_secs(60), "no checkpoint");
        std::thread::sleep(Duration::from_millis(5));
    }
    let _ = std::process::Command::new("kill")
        .arg(format!("-{signal}"))
        .arg(child.id().to_string())
        .status()
        .unwrap();
    let status = child.wait().unwrap();
    let stderr = std::io::read_to_string(child.stderr.take().unwrap()).unwrap();
    let s: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let expected = if signal == "INT" {
        "interrupted"
    } else {
        "running"
    };
    assert_eq!(
        s["status"], expected,
        "{signal}: the run was not stopped mid-way ({status:?}): {stderr}"
    );
    out
}

fn resume(out: &Path) -> String {
    let o = bridge()
        .arg("resume")
        .arg(out)
        .args(["--progress", "off"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(o.status.success(), "resume failed: {stderr}");
    stderr
}

/// Every output file of `a` is in `b` with the same bytes (checkpoints, recordings, the
/// scene with its checkpoint field and summary.json aside), and the summary's figures
/// agree except wall-clock timings.
fn same_outputs(a: &Path, b: &Path) {
    let mut compared = 0;
    for sub in ["", "vtk"] {
        for e in std::fs::read_dir(a.join(sub)).unwrap() {
            let p = e.unwrap().path();
            let name = p.file_name().unwrap().to_string_lossy().to_string();
            let skip = ["summary.json", "scene.json"].contains(&name.as_str())
                || name.ends_with(".mcap")
                || p.is_dir();
            if skip {
                continue;
            }
            let q = b.join(sub).join(&name);
            let (x, y) = (std::fs::read(&p).unwrap(), std::fs::read(&q).unwrap());
            assert!(
                x == y,
                "{}/{name} differs ({} vs {} bytes)",
                a.join(sub).display(),
                x.len(),
                y.len()
            );
            compared += 1;
        }
    }
    assert!(compared >= 8, "only {compared} files compared");
    let read = |d: &Path| -> Value {
        serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap()).unwrap()
    };
    let (sa, sb) = (read(a), read(b));
    assert_eq!(sb["status"], "completed", "{sb}");
    for k in [
        "dem_steps",
        "cfd_steps",
        "exchanges",
        "particles",
        "removed",
    ] {
        assert_eq!(sa[k], sb[k], "{k}");
    }
    assert_eq!(
        sa["simulated_time"].as_f64().unwrap().to_bits(),
        sb["simulated_time"].as_f64().unwrap().to_bits()
    );
    for (k, v) in sa["metrics"].as_object().unwrap() {
        if !k.starts_with("seconds_") {
            assert_eq!(v, &sb["metrics"][k], "metric {k}");
        }
    }
}

#[test]
fn a_dry_pour_killed_and_resumed_ends_bit_identical() {
    let d = tempfile::tempdir().unwrap();
    let reference = straight(d.path(), &dry_scene());
    let out = stopped(d.path(), &dry_scene(), "KILL", false, DRY_AFTER);
    resume(&out);
    same_outputs(&reference, &out);
}

#[test]
fn a_wet_run_killed_and_resumed_ends_bit_identical_and_records_a_second_segment() {
    let d = tempfile::tempdir().unwrap();
    let reference = straight(d.path(), &wet_scene());
    let out = stopped(d.path(), &wet_scene(), "KILL", true, WET_AFTER);
    resume(&out);
    same_outputs(&reference, &out);
    assert!(
        out.join("run.1.mcap").is_file(),
        "no second recording segment"
    );
}

#[test]
fn a_wet_run_interrupted_and_resumed_ends_bit_identical() {
    let d = tempfile::tempdir().unwrap();
    let reference = straight(d.path(), &wet_scene());
    let out = stopped(d.path(), &wet_scene(), "INT", false, WET_AFTER);
    resume(&out);
    same_outputs(&reference, &out);
}

#[test]
fn a_checkpoint_cut_half_way_is_skipped_and_the_previous_one_used() {
    let d = tempfile::tempdir().unwrap();
    let reference = straight(d.path(), &dry_scene());
    let out = stopped(d.path(), &dry_scene(), "INT", false, DRY_AFTER);
    // The interruption wrote the newest checkpoint; wait for the one before it if needed.
    let mut files: Vec<PathBuf> = std::fs::read_dir(out.join("checkpoint"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "ckpt"))
        .collect();
    files.sort();
    assert_eq!(files.len(), 2, "{files:?}");
    let newest = files.last().unwrap();
    let bytes = std::fs::read(newest).unwrap();
    std::fs::write(newest, &bytes[..bytes.len() / 2]).unwrap();
    let stderr = resume(&out);
    assert!(stderr.contains("skipping checkpoint"), "{stderr}");
    same_outputs(&reference, &out);
}

#[test]
fn resume_without_a_checkpoint_says_why() {
    let d = tempfile::tempdir().unwrap();
    let o = bridge().arg("resume").arg(d.path()).output().unwrap();
    assert_eq!(o.status.code(), Some(1));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("no whole checkpoint"), "{e}");
}

/// The engine itself, stopped at chosen steps (an exchange step before its exchange, the
/// step after, steps between exchanges, an output step), saved, restored into a fresh
/// engine and advanced: the particles, the neighbour lists with their histories, the pour
/// and the fluid are the same bytes as the engine's that never stopped.
fn engine_resumes_at(scene: &Value, stops: &[u64], end: u64) {
    use bridge::run::checkpoint::to_bytes;
    use bridge::run::engine::{Engine, Observers};
    use bridge::run::native::NativeEngine;
    let d = tempfile::tempdir().unwrap();
    let file = write_scene(d.path(), "scene.json", scene);
    let (s, _) = bridge::scene::prepare(&file.to_string_lossy(), &[]).unwrap();
    let mut sink = Observers::default();
    let mut straight = NativeEngine::new(&s);
    straight.start(d.path(), &mut sink).unwrap();
    straight.advance(end, &mut sink).unwrap();
    let key = |e: &NativeEngine| {
        let st = e.state();
        let d = &st.dem;
        (
            to_bytes(&(&d.particles, &d.neighbours, &d.pour, d.steps, d.time)),
            to_bytes(&(&st.fluid, &st.void_fraction, &st.forces, st.exchanges)),
        )
    };
    let want = key(&straight);
    for &stop in stops {
        let mut a = NativeEngine::new(&s);
        a.start(d.path(), &mut sink).unwrap();
        a.advance(stop, &mut sink).unwrap();
        let saved = a.save().unwrap();
        let mut b = NativeEngine::new(&s);
        b.restore(&saved).unwrap();
        b.start(d.path(), &mut sink).unwrap();
        b.advance(end, &mut sink).unwrap();
        let got = key(&b);
        assert!(got.0 == want.0, "stopped at {stop}: the particles differ");
        assert!(got.1 == want.1, "stopped at {stop}: the fluid differs");
    }
}

#[test]
fn the_wet_engine_resumed_at_any_step_goes_on_bit_identical() {
    // Exchanges every 10 steps: 6140 stops before the exchange of step 6140.
    engine_resumes_at(&wet_scene(), &[6140, 6141, 6144, 6500], 7000);
}

#[test]
fn the_dry_engine_resumed_at_any_step_goes_on_bit_identical() {
    engine_resumes_at(&dry_scene(), &[12_001, 12_345], 13_000);
}
