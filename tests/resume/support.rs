//! What the resume tests share: the scenes, the straight reference run, a run stopped by a
//! signal once it has written a checkpoint, `bridge resume`, and the comparison of two run
//! folders.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use crate::common::*;
use serde_json::{json, Value};

/// Dry: 60 spheres poured (random sizes and places from the pour's seed) into a box,
/// with EPSD rolling resistance, so contact and rolling histories, neighbour rebuilds,
/// insertions and the pour's random stream all carry across the checkpoint.
pub fn dry_scene() -> Value {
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
pub fn wet_scene() -> Value {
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
pub const EVERY: u64 = 1000;

/// Stop after this step's checkpoint: the dry pour has landed and piles up by then
/// (t = 0.24 s of 0.5 s); the wet particles are in the water (t = 0.07 s of 0.15 s).
pub const DRY_AFTER: u64 = 12_000;
pub const WET_AFTER: u64 = 7_000;

pub fn with_checkpoints(scene: &Value) -> Value {
    let mut s = scene.clone();
    s["checkpoint"] = json!({"every_steps": EVERY});
    s
}

pub fn write_scene(dir: &Path, name: &str, scene: &Value) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, scene.to_string()).unwrap();
    p
}

pub fn straight(dir: &Path, scene: &Value) -> PathBuf {
    straight_with(dir, scene, &["--no-record"])
}

/// The run of `scene` that never stops, with `extra` flags, in `dir/straight`.
pub fn straight_with(dir: &Path, scene: &Value, extra: &[&str]) -> PathBuf {
    let file = write_scene(dir, "straight.json", scene);
    let out = dir.join("straight");
    let o = bridge()
        .args(["--threads", "1", "run"])
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .args(extra)
        .args(["--progress", "off"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    out
}

/// The steps of the checkpoints in a run folder, in order.
pub fn checkpoint_steps(out: &Path) -> Vec<u64> {
    let Ok(d) = std::fs::read_dir(out.join("checkpoint")) else {
        return Vec::new();
    };
    let mut v: Vec<u64> = d
        .filter_map(|e| e.ok())
        .filter_map(|e| {
            let n = e.file_name().to_string_lossy().to_string();
            n.strip_suffix(".ckpt")?.parse().ok()
        })
        .collect();
    v.sort_unstable();
    v
}

/// The highest step of the checkpoints in a run folder (0: none yet).
pub fn newest_checkpoint(out: &Path) -> u64 {
    checkpoint_steps(out).last().copied().unwrap_or(0)
}

/// Starts a checkpointed run and stops it with `signal` ("KILL" or "INT") once it has
/// written the checkpoint of step `after` (past the first contacts, so contact histories
/// are live) and before it ends; the run folder.
pub fn stopped(dir: &Path, scene: &Value, signal: &str, record: bool, after: u64) -> PathBuf {
    let file = write_scene(dir, "stopped.json", &with_checkpoints(scene));
    let out = dir.join(format!("stopped-{signal}"));
    let mut cmd = bridge();
    cmd.args(["--threads", "1", "run"])
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .arg(if record { "--record" } else { "--no-record" })
        .args(["--progress", "off"]);
    stop_when(cmd, &out, signal, |o| newest_checkpoint(o) >= after);
    out
}

/// Runs `cmd` (a run or a resume writing into `out`) and stops it with `signal` as soon as
/// `ready(out)`, checking that it had not ended by then.
pub fn stop_when(mut cmd: Command, out: &Path, signal: &str, ready: impl Fn(&Path) -> bool) {
    let mut child = cmd
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while !ready(out) {
        assert!(t0.elapsed() < Duration::from_secs(120), "no checkpoint");
        if let Some(status) = child.try_wait().unwrap() {
            panic!("the run ended ({status}) before it could be stopped");
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    let _ = Command::new("kill")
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
}

pub fn resume(out: &Path) -> String {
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
pub fn same_outputs(a: &Path, b: &Path) {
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
