//! External mode with a fluid (LIGGGHTS + bridgeInterFoam) against the native solver, the
//! OpenFOAM solver against stock interFoam, and the faults of either engine.
//!
//! These need `bridge setup external`. They are ignored (and counted so in the summary) when
//! build.rs found it not done; tests/external_setup.rs fails then if
//! `BRIDGE_REQUIRE_EXTERNAL=1` (as `.ci/run` sets).
//!
//! About 490 lines: each coupled external case against native or theory, sharing the engine
//! set-up; the MPI cases are in tests/external_mpi.rs.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use common::{bridge, processes_mentioning};
use serde_json::Value;

fn run(mode: &str, scene: &str, sets: &[&str], out: &Path) -> Value {
    let mut c = bridge();
    c.arg("run").arg(mode).arg(scene).arg("--out").arg(out);
    for s in sets {
        c.args(["--set", s]);
    }
    let r = c.output().unwrap();
    assert!(
        r.status.success(),
        "{mode} {scene}: {}",
        String::from_utf8_lossy(&r.stderr)
    );
    serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap()
}

fn metric(s: &Value, k: &str) -> f64 {
    s["metrics"][k]
        .as_f64()
        .unwrap_or_else(|| panic!("{k} missing: {}", s["metrics"]))
}

#[test]
#[cfg_attr(
    not(external_engines),
    ignore = "external mode not set up: run `bridge setup external`"
)]
fn settling_external_agrees_with_native() {
    let dir = tempfile::tempdir().unwrap();
    // The particle reaches the bottom of the steady window at about 0.19 s.
    let sets = ["time.end=0.22", "output.vtk=false"];
    let n = run("--native", "settling", &sets, &dir.path().join("n"));
    let e = run("--external", "settling", &sets, &dir.path().join("e"));
    assert_eq!(e["mode"], "external");
    let (vn, ve) = (
        metric(&n, "terminal_velocity"),
        metric(&e, "terminal_velocity"),
    );
    // Two engines, the same coupling code: the fluid solvers differ (MAC + FCT against
    // OpenFOAM's collocated PIMPLE + MULES); 3% is the bound (measured 0.6%).
    assert!(
        (ve / vn - 1.0).abs() < 0.03,
        "terminal velocity: external {ve}, native {vn}"
    );
    let (tn, te) = (
        metric(&n, "water_entry_time"),
        metric(&e, "water_entry_time"),
    );
    assert!(
        (te / tn - 1.0).abs() < 0.01,
        "water entry: external {te}, native {tn}"
    );
    // Both engines ran: their logs are in the run folder, and the fluid advanced.
    for f in [
        "liggghts.log",
        "openfoam.log",
        "probes.csv",
        "trace.csv",
        "particles_final.csv",
    ] {
        assert!(dir.path().join("e").join(f).exists(), "{f} missing");
    }
    assert!(e["cfd_steps"].as_u64().unwrap() > 400);
    assert!(metric(&e, "seconds_openfoam") > 0.0 && metric(&e, "seconds_liggghts") > 0.0);
}

#[test]
#[cfg_attr(
    not(external_engines),
    ignore = "external mode not set up: run `bridge setup external`"
)]
fn consolidation_external_agrees_with_native() {
    let dir = tempfile::tempdir().unwrap();
    let sets = ["time.end=0.25"];
    let n = run("--native", "consolidation", &sets, &dir.path().join("n"));
    let e = run("--external", "consolidation", &sets, &dir.path().join("e"));
    let (sn, se) = (
        metric(&n, "final_settlement"),
        metric(&e, "final_settlement"),
    );
    assert!(
        (se / sn - 1.0).abs() < 0.02,
        "settlement: external {se}, native {sn}"
    );
    assert!((se / metric(&e, "settlement_reference") - 1.0).abs() < 0.02);
    // The pore pressure built up by OpenFOAM's fluid matches the native one.
    let (pn, pe) = (
        metric(&n, "peak_excess_pore_pressure"),
        metric(&e, "peak_excess_pore_pressure"),
    );
    assert!(
        (pe / pn - 1.0).abs() < 0.05,
        "peak pore pressure: external {pe}, native {pn}"
    );
    assert!(metric(&e, "terzaghi_rms") < 0.05);
}

#[test]
#[cfg_attr(
    not(external_engines),
    ignore = "external mode not set up: run `bridge setup external`"
)]
fn bridge_interfoam_with_void_fraction_one_matches_stock_interfoam() {
    // The dam break of openfoam-case-templates/test: stock interFoam against
    // bridgeInterFoam stepped through the FIFOs with eps = 1 and no particle sources.
    let dir = tempfile::tempdir().unwrap();
    let script =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("openfoam-case-templates/test/test_dambreak.py");
    let out = Command::new("python3")
        .arg(&script)
        .env("BRIDGE_FOAM_TEST_DIR", dir.path())
        .output()
        .expect("python3 runs");
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // The script prints the largest differences; without the continuity correction they
    // are round-off (measured 3e-13 for alpha, 5e-12 m/s for U).
    assert!(text.contains("max"), "{text}");
}

fn foam_pid(dir: &Path) -> Option<u32> {
    let d = dir.to_string_lossy().to_string();
    for e in std::fs::read_dir("/proc").into_iter().flatten().flatten() {
        let cmd = std::fs::read(e.path().join("cmdline")).unwrap_or_default();
        let cmd = String::from_utf8_lossy(&cmd).replace('\0', " ");
        if cmd.contains("bridgeInterFoam") && cmd.contains(&d) {
            return e.file_name().to_string_lossy().parse().ok();
        }
    }
    None
}

/// Starts an external settling run, waits until OpenFOAM steps, applies `signal` to it,
/// and returns (exit status, seconds from the signal to bridge's exit, summary, stderr).
fn fault(signal: &str, timeout: &str) -> (i32, f64, Value, String, PathBuf, tempfile::TempDir) {
    let dir = tempfile::tempdir().unwrap();
    let out = std::fs::canonicalize(dir.path()).unwrap().join("run");
    let child = bridge()
        .args([
            "run",
            "--external",
            "settling",
            "--set",
            "output.vtk=false",
            "--out",
        ])
        .arg(&out)
        .env("BRIDGE_EXTERNAL_TIMEOUT", timeout)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Wait for a few fluid steps (probes.csv rows).
    let t0 = Instant::now();
    let pid = loop {
        let rows = std::fs::read_to_string(out.join("probes.csv"))
            .map(|s| s.lines().count())
            .unwrap_or(0);
        if rows > 30 {
            if let Some(p) = foam_pid(&out) {
                break p;
            }
        }
        assert!(
            t0.elapsed() < Duration::from_secs(60),
            "the run did not start"
        );
        std::thread::sleep(Duration::from_millis(50));
    };
    Command::new("kill")
        .arg(signal)
        .arg(pid.to_string())
        .status()
        .unwrap();
    let t1 = Instant::now();
    let r = child.wait_with_output().unwrap();
    let secs = t1.elapsed().as_secs_f64();
    let s: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    if signal == "-STOP" {
        let _ = Command::new("kill")
            .arg("-KILL")
            .arg(pid.to_string())
            .status();
    }
    (
        r.status.code().unwrap_or(-1),
        secs,
        s,
        String::from_utf8_lossy(&r.stderr).into_owned(),
        out,
        dir,
    )
}

#[test]
#[cfg_attr(
    not(external_engines),
    ignore = "external mode not set up: run `bridge setup external`"
)]
fn a_killed_openfoam_ends_the_run_quickly_and_keeps_the_outputs() {
    let (code, secs, s, err, out, _keep) = fault("-KILL", "60");
    assert_eq!(code, 1, "{err}");
    assert!(secs < 15.0, "took {secs} s");
    assert_eq!(s["status"], "failed");
    let e = s["error"].as_str().unwrap();
    assert!(
        e.contains("OpenFOAM") && e.contains("exited unexpectedly"),
        "{e}"
    );
    // The outputs so far stay on disk.
    let trace = std::fs::read_to_string(out.join("trace.csv")).unwrap();
    assert!(trace.lines().count() > 10);
    assert!(out.join("particles_final.csv").exists());
    let left = processes_mentioning(&out);
    assert!(left.is_empty(), "processes left: {left:?}");
}

#[test]
#[cfg_attr(
    not(external_engines),
    ignore = "external mode not set up: run `bridge setup external`"
)]
fn a_hung_openfoam_is_stopped_after_the_timeout() {
    // SIGSTOP: the solver neither answers nor exits.
    let (code, secs, s, err, out, _keep) = fault("-STOP", "3");
    assert_eq!(code, 1, "{err}");
    assert!(secs < 15.0, "took {secs} s");
    let e = s["error"].as_str().unwrap();
    assert!(e.contains("OpenFOAM") && e.contains("silent"), "{e}");
    let left = processes_mentioning(&out);
    assert!(left.is_empty(), "processes left: {left:?}");
}

#[test]
#[cfg_attr(
    not(external_engines),
    ignore = "external mode not set up: run `bridge setup external`"
)]
fn a_liggghts_input_error_in_a_fluid_run_names_liggghts() {
    let dir = tempfile::tempdir().unwrap();
    let out = std::fs::canonicalize(dir.path()).unwrap().join("run");
    let t0 = Instant::now();
    let r = bridge()
        .args(["run", "--external", "settling", "--out"])
        .arg(&out)
        .env("BRIDGE_LIGGGHTS_EXTRA", "fix nonsense all no_such_fix")
        .output()
        .unwrap();
    assert!(t0.elapsed() < Duration::from_secs(15));
    assert_eq!(r.status.code(), Some(1));
    let s: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["status"], "failed");
    let e = s["error"].as_str().unwrap();
    assert!(e.contains("LIGGGHTS") && e.contains("ERROR"), "{e}");
    let left = processes_mentioning(&out);
    assert!(left.is_empty(), "processes left: {left:?}");
}

#[test]
#[cfg_attr(
    not(external_engines),
    ignore = "external mode not set up: run `bridge setup external`"
)]
fn an_interrupted_external_run_leaves_no_engine_behind() {
    let dir = tempfile::tempdir().unwrap();
    let out = std::fs::canonicalize(dir.path()).unwrap().join("run");
    let child = bridge()
        .args([
            "run",
            "--external",
            "settling",
            "--set",
            "output.vtk=false",
            "--out",
        ])
        .arg(&out)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while std::fs::read_to_string(out.join("probes.csv"))
        .map(|s| s.lines().count())
        .unwrap_or(0)
        < 30
    {
        assert!(
            t0.elapsed() < Duration::from_secs(60),
            "the run did not start"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    Command::new("kill")
        .arg("-INT")
        .arg(child.id().to_string())
        .status()
        .unwrap();
    let t1 = Instant::now();
    let r = child.wait_with_output().unwrap();
    assert!(t1.elapsed() < Duration::from_secs(15));
    // 128 + SIGINT, as a shell reports it (tests/interrupt.rs covers SIGTERM).
    assert_eq!(r.status.code(), Some(130));
    let s: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(
        s["status"],
        "interrupted",
        "{}",
        String::from_utf8_lossy(&r.stderr)
    );
    let left = processes_mentioning(&out);
    assert!(left.is_empty(), "processes left: {left:?}");
}

#[test]
fn external_without_the_openfoam_setup_says_how_to_install() {
    let dir = tempfile::tempdir().unwrap();
    let t0 = Instant::now();
    let r = bridge()
        .args(["run", "--external", "settling", "--out"])
        .arg(dir.path().join("run"))
        .env("BRIDGE_CACHE", dir.path().join("empty-cache"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&r.stderr);
    if err.contains("liggghts") && err.contains("apt-get install liggghts") {
        // No LIGGGHTS either: that message comes first, and says how to install.
        assert_eq!(r.status.code(), Some(1));
        return;
    }
    assert_eq!(r.status.code(), Some(1), "{err}");
    assert!(err.contains("bridge setup external"), "{err}");
    assert!(
        t0.elapsed() < Duration::from_secs(5),
        "did not fail at once"
    );
    let check = bridge()
        .args(["setup", "--check"])
        .env("BRIDGE_CACHE", dir.path().join("empty-cache"))
        .output()
        .unwrap();
    assert_eq!(check.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&check.stdout).contains("missing"));
}

/// One external /exchange/scalars message: OpenFOAM's solver figures absent (not read
/// back), bridge's own sums present.
fn external_exchange_scalars_are_what_bridge_measures(v: &Value) {
    // OpenFOAM's solver figures are not read back: absent, not zero.
    for k in ["courant", "pressure_iterations", "substeps"] {
        assert!(v.get(k).is_none(), "{k} published: {v}");
    }
    // The momentum balance is bridge's own sums (shared coupling code): from
    // the second exchange on (the first steps no fluid), round-off as natively
    // (docs/extremes.md: the two sums hold the same terms in another order).
    if v["exchange"].as_u64().unwrap() > 1 {
        let b = v["balance_error"].as_f64().expect("balance_error");
        assert!(b <= 1e-9, "balance_error {b}");
    }
    // What bridge computes from the fields is there.
    assert!(v["fluid_kinetic_energy"].as_f64().unwrap() >= 0.0);
    assert!(v["water_volume"].as_f64().unwrap() > 0.0);
}

#[test]
#[cfg_attr(
    not(external_engines),
    ignore = "external mode not set up: run `bridge setup external`"
)]
fn an_external_run_is_recorded_on_the_native_channels() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let s = run(
        "--external",
        "settling",
        &["time.end=0.05", "output.vtk=false"],
        &out,
    );
    assert_eq!(s["mode"], "external");
    let buf = std::fs::read(out.join("run.mcap")).unwrap();
    let mut counts = std::collections::BTreeMap::<String, usize>::new();
    let mut info_mode = String::new();
    let mut first_exchange = None;
    for m in mcap::MessageStream::new(&buf).unwrap() {
        let m = m.unwrap();
        *counts.entry(m.channel.topic.clone()).or_default() += 1;
        let v: Value = serde_json::from_slice(&m.data).unwrap();
        match m.channel.topic.as_str() {
            "/run/info" => info_mode = v["mode"].as_str().unwrap_or("").to_string(),
            "/exchange/scalars" => {
                first_exchange.get_or_insert(v["exchange"].as_u64().unwrap());
                external_exchange_scalars_are_what_bridge_measures(&v);
            }
            "/output/particles" => {
                // LIGGGHTS' total force is not read back: absent, not zero.
                assert!(v["particles"][0].get("force").is_none(), "{v}");
            }
            "/output/energy" => {
                assert!(v.get("elastic").is_none() && v["translational"].as_f64().is_some());
            }
            _ => {}
        }
    }
    assert_eq!(info_mode, "external");
    // Exchanges are numbered from 1 in both modes (docs/recording.md).
    assert_eq!(first_exchange, Some(1));
    // 5000 DEM steps, an exchange every 50 from t = 0: 101; outputs every 1 ms: 51.
    for (topic, n) in [
        ("/exchange/particles", 101),
        ("/exchange/forces", 101),
        ("/exchange/void_fraction", 101),
        ("/exchange/scalars", 101),
        ("/output/particles", 51),
        ("/output/energy", 51),
        ("/output/fluid", 51),
        ("/scene/particles", 51),
        ("/fluid/fields", 51),
    ] {
        assert_eq!(counts.get(topic).copied(), Some(n), "{topic}: {counts:?}");
    }
    // The replay rebuilds the run's files byte for byte (the unknown columns empty).
    let again = dir.path().join("replay");
    let r = bridge()
        .args(["replay"])
        .arg(out.join("run.mcap"))
        .arg("--out")
        .arg(&again)
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    for f in [
        "trace.csv",
        "energy.csv",
        "fluid.csv",
        "probes.csv",
        "particles_final.csv",
    ] {
        let (a, b) = (
            std::fs::read(out.join(f)).unwrap(),
            std::fs::read(again.join(f)).unwrap(),
        );
        assert!(a == b, "{f} differs after replay");
    }
}
