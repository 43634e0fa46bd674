//! Faults under MPI: a killed OpenFOAM rank, a stopped LIGGGHTS rank and Ctrl-C each end the
//! run within 15 s, naming the engine and the rank, with no process left behind and the
//! outputs kept. SIGINT and SIGTERM in the middle of a chunk that would last over ten
//! minutes, serial and on 2 ranks, end a coupled run the same way (status "interrupted").

use super::*;

/// The pid of MPI rank `rank` of the engine whose command line holds `engine` and `dir`.
fn rank_pid(engine: &str, dir: &Path, rank: u32) -> Option<u32> {
    let d = dir.to_string_lossy().to_string();
    for e in std::fs::read_dir("/proc").into_iter().flatten().flatten() {
        let cmd = std::fs::read(e.path().join("cmdline")).unwrap_or_default();
        let cmd = String::from_utf8_lossy(&cmd).replace('\0', " ");
        if !cmd.contains(engine) || !cmd.contains(&d) || cmd.contains("mpirun") {
            continue;
        }
        let env = std::fs::read(e.path().join("environ")).unwrap_or_default();
        let want = format!("OMPI_COMM_WORLD_RANK={rank}");
        if env.split(|b| *b == 0).any(|kv| kv == want.as_bytes()) {
            return e.file_name().to_string_lossy().parse().ok();
        }
    }
    None
}

/// Starts `bridge run --external settling --np 2` and waits until the fluid has stepped 30
/// times and rank 1 of `engine` is there; the child, its run folder and that rank's pid.
// The child is returned to the caller, which waits for it.
#[allow(clippy::zombie_processes)]
fn start_mpi_settling(dir: &Path, engine: &str, timeout: &str) -> (Child, PathBuf, u32) {
    let out = std::fs::canonicalize(dir).unwrap().join("run");
    let child = bridge()
        .args(["run", "--external", "settling", "--np", "2", "--no-record"])
        .args(["--set", "output.vtk=false", "--out"])
        .arg(&out)
        .env("BRIDGE_EXTERNAL_TIMEOUT", timeout)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    loop {
        let rows = std::fs::read_to_string(out.join("probes.csv"))
            .map(|s| s.lines().count())
            .unwrap_or(0);
        if rows > 30 {
            if let Some(p) = rank_pid(engine, &out, 1) {
                return (child, out, p);
            }
        }
        assert!(
            t0.elapsed() < Duration::from_secs(60),
            "the run did not start"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
}

fn signal(pid: u32, sig: nix::sys::signal::Signal) {
    let _ = nix::sys::signal::kill(nix::unistd::Pid::from_raw(pid as i32), sig);
}

/// Applies `sig` to rank 1 of `engine`; (exit code, seconds to exit, summary, stderr, out).
fn rank_fault(
    engine: &str,
    sig: nix::sys::signal::Signal,
    timeout: &str,
    dir: &Path,
) -> (i32, f64, Value, String, PathBuf) {
    let (child, out, pid) = start_mpi_settling(dir, engine, timeout);
    signal(pid, sig);
    let t1 = Instant::now();
    let r = child.wait_with_output().unwrap();
    let secs = t1.elapsed().as_secs_f64();
    // A stopped rank that bridge failed to kill must not outlive the test.
    signal(pid, nix::sys::signal::Signal::SIGKILL);
    let s: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let err = String::from_utf8_lossy(&r.stderr).into_owned();
    (r.status.code().unwrap_or(-1), secs, s, err, out)
}

fn assert_failed_and_clean(code: i32, secs: f64, s: &Value, err: &str, out: &Path) {
    assert_eq!(code, 1, "{err}");
    assert!(secs < 15.0, "took {secs} s");
    assert_eq!(s["status"], "failed");
    let trace = std::fs::read_to_string(out.join("trace.csv")).unwrap();
    assert!(trace.lines().count() > 10, "the outputs so far are kept");
    assert!(out.join("particles_final.csv").exists());
    let left = processes_mentioning(out);
    assert!(left.is_empty(), "processes left: {left:?}");
}

#[test]
#[cfg_attr(
    not(external_engines),
    ignore = "external mode not set up: run `bridge setup external`"
)]
fn a_killed_openfoam_rank_ends_the_run_naming_the_rank() {
    if !two_ranks_possible() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let (code, secs, s, err, out) = rank_fault(
        "bridgeInterFoam",
        nix::sys::signal::Signal::SIGKILL,
        "60",
        dir.path(),
    );
    println!("a killed OpenFOAM rank 1: bridge exited {secs:.1} s later");
    assert_failed_and_clean(code, secs, &s, &err, &out);
    let e = s["error"].as_str().unwrap();
    assert!(e.contains("OpenFOAM") && e.contains("rank 1"), "{e}");
}

#[test]
#[cfg_attr(
    not(external_engines),
    ignore = "external mode not set up: run `bridge setup external`"
)]
fn a_stopped_liggghts_rank_is_named_after_the_timeout() {
    if !two_ranks_possible() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let (code, secs, s, err, out) = rank_fault(
        "liggghts",
        nix::sys::signal::Signal::SIGSTOP,
        "4",
        dir.path(),
    );
    println!("a stopped LIGGGHTS rank 1: bridge exited {secs:.1} s later (timeout 4 s)");
    assert_failed_and_clean(code, secs, &s, &err, &out);
    let e = s["error"].as_str().unwrap();
    assert!(
        e.contains("LIGGGHTS") && e.contains("silent") && e.contains("stopped: rank 1"),
        "{e}"
    );
}

#[test]
#[cfg_attr(
    not(external_engines),
    ignore = "external mode not set up: run `bridge setup external`"
)]
fn ctrl_c_on_an_mpi_run_stops_every_rank_and_reconstructs() {
    if !two_ranks_possible() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let (child, out, _) = start_mpi_settling(dir.path(), "bridgeInterFoam", "60");
    signal(child.id(), nix::sys::signal::Signal::SIGINT);
    let t1 = Instant::now();
    let r = child.wait_with_output().unwrap();
    let secs = t1.elapsed().as_secs_f64();
    let err = String::from_utf8_lossy(&r.stderr);
    println!("Ctrl-C on an MPI run: bridge exited {secs:.1} s later");
    assert_eq!(r.status.code(), Some(130), "{err}");
    assert!(secs < 15.0, "took {secs} s");
    let s: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["status"], "interrupted");
    // The fluid's last time is written by every rank and put back together.
    let times: Vec<String> = std::fs::read_dir(out.join("openfoam"))
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.parse::<f64>().is_ok_and(|t| t > 0.0))
        .collect();
    assert_eq!(times.len(), 1, "reconstructed times: {times:?}");
    let left = processes_mentioning(&out);
    assert!(left.is_empty(), "processes left: {left:?}");
}

/// Two spheres over water (the resume tests' wet scene without its pour) whose first chunk
/// would take LIGGGHTS many minutes: DEM steps of 1e-11 s, an exchange every 10^8 of them
/// (a fluid step of 1 ms, as the scene check asks). LIGGGHTS does about 1.5e5 steps/s for
/// two spheres here (10^6 steps in under 7 s), so the chunk to the first exchange lasts
/// over 10 minutes: a run that ends within the fault bound was stopped mid-chunk.
fn long_chunk_scene() -> Value {
    json!({
        "name": "long-chunk",
        "gravity": [0, 0, -9.81],
        "domain": {"min": [0, 0, 0], "max": [0.01, 0.01, 0.02]},
        "time": {"dt": 1e-11, "end": 0.002, "output_interval": 0.001},
        "materials": {"sand": common::material(2650.0, 5e6, 0.3, 0.5, 0.5, 0.0)},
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
        "coupling": {"interval": 100_000_000},
        "trace": "all",
        "output": {"vtk": false}
    })
}

/// The data rows of a CSV file (after its header).
fn data_rows(path: &Path) -> usize {
    let text = std::fs::read_to_string(path).unwrap();
    assert!(text.ends_with('\n'), "{}: last row cut", path.display());
    text.lines().count().saturating_sub(1)
}

/// Sends `sig` to `bridge run --external` of [`long_chunk_scene`] on `np` ranks once
/// LIGGGHTS is in its first chunk, and checks the interrupted run: exit `code`, within the
/// fault bound, status "interrupted" at the state before the chunk, outputs kept, no
/// engine process left.
// The child is waited for below.
#[allow(clippy::zombie_processes)]
fn interrupt_mid_chunk(np: &str, sig: nix::sys::signal::Signal, code: i32) {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("long-chunk.json");
    std::fs::write(&scene, long_chunk_scene().to_string()).unwrap();
    let out = std::fs::canonicalize(dir.path()).unwrap().join("run");
    let child = bridge()
        .args(["run", "--external"])
        .arg(&scene)
        .args(["--np", np, "--no-record", "--progress", "off", "--out"])
        .arg(&out)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // The start's output (t = 0, after the first exchange) is written: the next command
    // LIGGGHTS gets is the long chunk; a second more and it is well inside it.
    let t0 = Instant::now();
    while std::fs::read_to_string(out.join("probes.csv")).map_or(0, |s| s.lines().count()) < 2 {
        assert!(
            t0.elapsed() < Duration::from_secs(60),
            "the run did not start"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    std::thread::sleep(Duration::from_secs(1));
    signal(child.id(), sig);
    let t1 = Instant::now();
    let r = child.wait_with_output().unwrap();
    let secs = t1.elapsed().as_secs_f64();
    let err = String::from_utf8_lossy(&r.stderr);
    println!("{sig} mid-chunk, --np {np}: bridge exited {secs:.1} s later");
    // 128 + the signal, as a shell reports it.
    assert_eq!(r.status.code(), Some(code), "{err}");
    // The fault bound; the chunk itself would last over 10 minutes.
    assert!(secs < 15.0, "took {secs} s");
    let s: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["status"], "interrupted", "{s}");
    assert_eq!(s["ended_by"], "interrupt", "{s}");
    // LIGGGHTS was killed mid-chunk: the state is the last dump's, the start's (step 0,
    // after the first exchange only), not one of the chunk's 10^8 steps.
    assert_eq!(s["dem_steps"], 0, "{s}");
    assert_eq!(s["exchanges"], 1, "{s}");
    // Every output so far kept, whole rows, and the start's output not written twice.
    assert_eq!(data_rows(&out.join("energy.csv")), 1);
    assert_eq!(data_rows(&out.join("probes.csv")), 1);
    assert_eq!(data_rows(&out.join("trace.csv")), 2, "one row per sphere");
    assert_eq!(data_rows(&out.join("particles_final.csv")), 2);
    let left = processes_mentioning(&out);
    assert!(left.is_empty(), "processes left: {left:?}");
}

#[test]
#[cfg_attr(
    not(external_engines),
    ignore = "external mode not set up: run `bridge setup external`"
)]
fn sigint_mid_chunk_stops_a_coupled_run_at_once() {
    interrupt_mid_chunk("1", nix::sys::signal::Signal::SIGINT, 130);
}

#[test]
#[cfg_attr(
    not(external_engines),
    ignore = "external mode not set up: run `bridge setup external`"
)]
fn sigterm_mid_chunk_stops_a_coupled_run_at_once() {
    interrupt_mid_chunk("1", nix::sys::signal::Signal::SIGTERM, 143);
}

#[test]
#[cfg_attr(
    not(external_engines),
    ignore = "external mode not set up: run `bridge setup external`"
)]
fn sigint_mid_chunk_stops_every_rank_at_once() {
    if two_ranks_possible() {
        interrupt_mid_chunk("2", nix::sys::signal::Signal::SIGINT, 130);
    }
}

#[test]
#[cfg_attr(
    not(external_engines),
    ignore = "external mode not set up: run `bridge setup external`"
)]
fn sigterm_mid_chunk_stops_every_rank_at_once() {
    if two_ranks_possible() {
        interrupt_mid_chunk("2", nix::sys::signal::Signal::SIGTERM, 143);
    }
}
