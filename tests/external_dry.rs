//! External mode on dry scenes: LIGGGHTS driven by bridge agrees with the native solver, and
//! LIGGGHTS failures end the run quickly with a clear error and no process left behind.
//!
//! Tests that need `liggghts` are ignored (and counted so in the summary) when build.rs did
//! not find it on PATH; tests/external_setup.rs fails then if `BRIDGE_REQUIRE_EXTERNAL=1`.

mod common;

use std::time::{Duration, Instant};

use common::{bridge, run_scene, Csv};
use serde_json::{json, Value};

fn builtin(name: &str) -> Value {
    let out = bridge().args(["scenes", "show", name]).output().unwrap();
    serde_json::from_slice(&out.stdout).unwrap()
}

fn column(t: &Csv, name: &str) -> Vec<f64> {
    let k = t.header.iter().position(|h| h == name).unwrap();
    t.rows.iter().map(|r| r[k].parse().unwrap()).collect()
}

/// Processes whose working folder lies under `dir` (pid and command line), after giving
/// exiting ones up to 3 s to go.
fn processes_in(dir: &std::path::Path) -> Vec<String> {
    let t0 = Instant::now();
    loop {
        let found = processes_now(dir);
        if found.is_empty() || t0.elapsed() > Duration::from_secs(3) {
            return found;
        }
        std::thread::sleep(Duration::from_millis(100));
    }
}

fn processes_now(dir: &std::path::Path) -> Vec<String> {
    let dir = std::fs::canonicalize(dir).unwrap_or(dir.to_path_buf());
    let mut found = Vec::new();
    for e in std::fs::read_dir("/proc").into_iter().flatten().flatten() {
        if let Ok(cwd) = std::fs::read_link(e.path().join("cwd")) {
            if cwd.starts_with(&dir) {
                let cmd = std::fs::read(e.path().join("cmdline")).unwrap_or_default();
                found.push(format!(
                    "{} {}",
                    e.file_name().to_string_lossy(),
                    String::from_utf8_lossy(&cmd).replace('\0', " ")
                ));
            }
        }
    }
    found
}

/// Apex height after the first bounce, from a trace.
fn first_apex(t: &Csv) -> f64 {
    let z = column(t, "z");
    let vz = column(t, "vz");
    let up = (1..vz.len())
        .find(|&k| vz[k] > 0.0 && vz[k - 1] < 0.0)
        .unwrap();
    let down = (up..vz.len()).find(|&k| vz[k] < 0.0).unwrap();
    z[up..down].iter().cloned().fold(0.0, f64::max)
}

#[test]
#[cfg_attr(
    not(external_liggghts),
    ignore = "liggghts is not on PATH: run `bridge setup external`"
)]
fn drop_external_agrees_with_native() {
    let mut scene = builtin("drop");
    scene["time"]["output_interval"] = json!(0.0005);
    scene["output"] = json!({"vtk": false});
    let native = run_scene(&scene, &[]);
    let external = run_scene(&scene, &["--external"]);
    assert_eq!(native.code(), 0, "{}", native.stderr());
    assert_eq!(external.code(), 0, "{}", external.stderr());
    let s = external.summary();
    assert_eq!(s["mode"], "external");
    assert_eq!(s["status"], "completed");
    assert!(external.out().join("liggghts.log").is_file());
    let (hn, he) = (
        first_apex(&native.csv("trace.csv")),
        first_apex(&external.csv("trace.csv")),
    );
    // The rebound height goes as e^2: 1 % on it is 0.5 % on the restitution.
    assert!(
        (he / hn - 1.0).abs() < 0.01,
        "apex native {hn}, external {he}"
    );
    let (pn, pe) = (
        native.csv("particles_final.csv"),
        external.csv("particles_final.csv"),
    );
    assert_eq!(pn.header, pe.header);
    let (zn, ze) = (column(&pn, "z")[0], column(&pe, "z")[0]);
    assert!((zn - ze).abs() < 1e-6, "final z native {zn}, external {ze}");
    // One skeleton for both modes: the dry external run is recorded (it used not to be),
    // runs the scene's analysis, counts no exchanges, and its kinetic energy includes the
    // rotation as the native one does (the same definition; the sphere spins after the
    // bounces, so a translational-only figure would differ).
    assert!(external.out().join("run.mcap").is_file());
    let sn = native.summary();
    assert_eq!(s["exchanges"], 0);
    let (rn, re) = (
        sn["metrics"]["restitution"].as_f64().unwrap(),
        s["metrics"]["restitution"]
            .as_f64()
            .expect("impact analysis ran"),
    );
    assert!(
        (re / rn - 1.0).abs() < 0.01,
        "restitution native {rn}, external {re}"
    );
    let (kn, ke) = (
        sn["metrics"]["kinetic_energy"].as_f64().unwrap(),
        s["metrics"]["kinetic_energy"].as_f64().unwrap(),
    );
    // Both runs end with the sphere at rest on the floor to within the contact's
    // oscillation: compare against the larger of the two and the potential energy scale.
    let scale = 3000.0 * std::f64::consts::PI / 6.0 * 1e-9 * 9.81 * 1e-6;
    assert!(
        (kn - ke).abs() < 0.05 * kn.max(ke) + scale,
        "KE native {kn}, external {ke}"
    );
    let e = external.csv("energy.csv");
    assert!(!e.rows.is_empty() && e.rows[0][e.col("elastic")].is_empty());
}

/// A sphere hits the floor at 1 m/s without gravity: rebound speed / impact speed.
fn rebound(extra: &[&str], model: &str) -> f64 {
    let mut scene = json!({
        "name": "restitution",
        "gravity": [0, 0, 0],
        "domain": {"min": [-0.01, -0.01, 0], "max": [0.01, 0.01, 0.02]},
        "time": {"dt": 1e-6, "end": 0.0015, "output_interval": 0.0005},
        "materials": {
            "m": {"density": 3000, "youngs_modulus": 5e6, "poisson_ratio": 0.3, "restitution": 0.5, "friction": 0.3}
        },
        "contact": {"model": model},
        "walls": [{"type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1], "material": "m"}],
        "particles": [{"id": 1, "position": [0, 0, 0.0009], "velocity": [0, 0, -1], "diameter": 0.001, "material": "m"}],
        "trace": [1],
        "output": {"vtk": false}
    });
    if model == "hooke" {
        scene["contact"]["normal_stiffness"] = json!(200.0);
        scene["contact"]["tangential_stiffness"] = json!(57.0);
        scene["time"]["end"] = json!(0.004);
    }
    let r = run_scene(&scene, extra);
    assert_eq!(r.code(), 0, "{}", r.stderr());
    let vz = column(&r.csv("trace.csv"), "vz");
    let last = *vz.last().unwrap();
    assert!(last > 0.0, "no rebound: {vz:?}");
    last / 1.0
}

#[test]
#[cfg_attr(
    not(external_liggghts),
    ignore = "liggghts is not on PATH: run `bridge setup external`"
)]
fn restitution_external_agrees_with_native() {
    for model in ["hertz", "hooke"] {
        let n = rebound(&[], model);
        let e = rebound(&["--external"], model);
        assert!(
            (e / n - 1.0).abs() < 0.01,
            "{model}: native {n}, external {e}"
        );
        assert!(
            (e / 0.5 - 1.0).abs() < 0.02,
            "{model}: external {e} against e = 0.5"
        );
    }
}

#[test]
#[cfg_attr(
    not(external_liggghts),
    ignore = "liggghts is not on PATH: run `bridge setup external`"
)]
fn liggghts_error_ends_the_run_quickly() {
    let scene = builtin("drop");
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("scene.json");
    std::fs::write(&path, scene.to_string()).unwrap();
    let out = dir.path().join("out");
    let t0 = Instant::now();
    let o = bridge()
        .args(["run", "--external"])
        .arg(&path)
        .arg("--out")
        .arg(&out)
        .env("BRIDGE_LIGGGHTS_EXTRA", "no_such_command 1 2 3")
        .output()
        .unwrap();
    let secs = t0.elapsed().as_secs_f64();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    assert!(secs < 15.0, "took {secs} s");
    let s: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["status"], "failed");
    let err = s["error"].as_str().unwrap();
    assert!(err.contains("LIGGGHTS") && err.contains("ERROR"), "{err}");
    assert!(err.contains("no_such_command"), "{err}");
    assert!(stderr.contains("LIGGGHTS"), "{stderr}");
    assert!(out.join("liggghts.log").is_file());
    assert!(out.join("particles_final.csv").is_file());
    assert!(
        processes_in(&out).is_empty(),
        "left behind: {:?}",
        processes_in(&out)
    );
}

#[test]
fn silent_liggghts_is_stopped_after_the_timeout() {
    // A stand-in that says nothing and never ends: needs no LIGGGHTS.
    let dir = tempfile::tempdir().unwrap();
    let fake = dir.path().join("liggghts");
    std::fs::write(&fake, "#!/bin/sh\necho 'LIGGGHTS (fake)'\nexec sleep 300\n").unwrap();
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(&fake, std::fs::Permissions::from_mode(0o755)).unwrap();
    let out = dir.path().join("out");
    let t0 = Instant::now();
    let o = bridge()
        .args(["run", "--external", "drop", "--out"])
        .arg(&out)
        .env("BRIDGE_LIGGGHTS", &fake)
        .env("BRIDGE_EXTERNAL_TIMEOUT", "2")
        .output()
        .unwrap();
    let secs = t0.elapsed().as_secs_f64();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    assert!(secs < 15.0, "took {secs} s");
    assert!(
        stderr.contains("LIGGGHTS") && stderr.contains("silent"),
        "{stderr}"
    );
    let s: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["status"], "failed");
    std::thread::sleep(Duration::from_millis(200));
    assert!(
        processes_in(&out).is_empty(),
        "left behind: {:?}",
        processes_in(&out)
    );
}

#[test]
fn external_without_liggghts_says_how_to_install() {
    let t0 = Instant::now();
    let o = bridge()
        .args(["run", "--external", "drop", "--out"])
        .arg(tempfile::tempdir().unwrap().path().join("out"))
        .env("BRIDGE_LIGGGHTS", "/nonexistent/liggghts")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    assert!(t0.elapsed() < Duration::from_secs(5));
    assert!(stderr.contains("bridge setup external"), "{stderr}");
    assert!(stderr.contains("apt-get install liggghts"), "{stderr}");
}

#[test]
#[cfg_attr(
    not(external_liggghts),
    ignore = "liggghts is not on PATH: run `bridge setup external`"
)]
fn external_contacts_match_native() {
    // The Hooke column at rest: every contact force is the weight above it, in both modes.
    let dir = tempfile::tempdir().unwrap();
    let mut rows = Vec::new();
    for mode in ["--native", "--external"] {
        let out = dir.path().join(mode.trim_start_matches('-'));
        let r = bridge()
            .args(["run", mode, "column", "--out"])
            .arg(&out)
            .output()
            .unwrap();
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        rows.push(Csv::read(&out.join("contacts_final.csv")));
    }
    assert_eq!(rows[0].header, rows[1].header);
    assert_eq!(
        rows[0].rows.len(),
        rows[1].rows.len(),
        "contact counts differ"
    );
    for (a, b) in rows[0].rows.iter().zip(&rows[1].rows) {
        assert_eq!(a[0..3], b[0..3], "contact pairs differ");
        let fa: f64 = a[5].parse().unwrap();
        let fb: f64 = b[5].parse().unwrap();
        // The same Hooke law and integrator in both codes: round-off apart (measured 1e-8).
        assert!((fa - fb).abs() <= 1e-6 * fa.abs(), "fz {fa} against {fb}");
    }
}

/// A pour into a box without walls: every particle falls out. External mode counts what
/// the pour inserted (LIGGGHTS' own count) and what left the box, as the native mode does.
#[test]
#[cfg_attr(
    not(external_liggghts),
    ignore = "liggghts is not on PATH: run `bridge setup external`"
)]
fn external_counts_inserted_and_removed_like_native() {
    let mut scene = json!({
        "name": "pour-through",
        "gravity": [0, 0, -9.81],
        "domain": {"min": [-0.005, -0.005, 0], "max": [0.005, 0.005, 0.01]},
        "time": {"dt": 1e-5, "end": 0.08, "output_interval": 0.01},
        "materials": {"m": {"density": 2500, "youngs_modulus": 5e6, "poisson_ratio": 0.3, "restitution": 0.5, "friction": 0.3}},
        "contact": {"model": "hertz"},
        "pour": {"region": {"type": "box", "min": [-0.004, -0.004, 0.006], "max": [0.004, 0.004, 0.009]},
            "count": 20, "rate": 4000, "interval": 0.001, "diameter": 0.001, "material": "m"},
        "output": {"vtk": false}
    });
    // Inserted at 6-9 mm in the first 5 ms: at 0.08 s all have fallen out of the box (free
    // fall: 29-31 mm); at 0.04 s (6.0-7.8 mm of fall) those inserted low are out and those
    // inserted high are not: inserted = removed + present either way.
    for (end, all_gone) in [(0.08, true), (0.04, false)] {
        scene["time"]["end"] = json!(end);
        for mode in [&[][..], &["--external"][..]] {
            let r = run_scene(&scene, mode);
            assert_eq!(r.code(), 0, "{}", r.stderr());
            let s = r.summary();
            let (n, removed) = (
                s["particles"].as_u64().unwrap(),
                s["removed"].as_u64().unwrap(),
            );
            assert_eq!(s["metrics"]["inserted"], 20, "{mode:?} {s}");
            assert_eq!(n + removed, 20, "{mode:?} {s}");
            if all_gone {
                assert_eq!(removed, 20, "{mode:?} {s}");
            } else {
                assert!(removed > 0 && n > 0, "{mode:?} {s}");
            }
        }
    }
}
