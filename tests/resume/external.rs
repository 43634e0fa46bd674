//! `bridge resume` of external runs: LIGGGHTS restarted from its `write_restart` file and
//! bridgeInterFoam from the time folder saved with the checkpoint, against the same scene
//! run straight through (docs/howto/resume.md, "External runs").
//!
//! The same on MPI ranks (`--np 2`, against the straight 2-rank run) is in [`ranks`].
//!
//! These need `bridge setup external`. They are ignored (and counted so in the summary)
//! when build.rs found external mode not set up; tests/external_setup.rs fails then if
//! `BRIDGE_REQUIRE_EXTERNAL=1`.

mod ranks;

use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::time::{Duration, Instant};

use super::support::{self, checkpoint_steps, resume, with_checkpoints, write_scene};
use crate::common::*;
use serde_json::{json, Value};

/// Dry: the native resume tests' 60 spheres poured into a box (Hertz, friction, EPSD
/// rolling), complete by step 5000 of 10,000, so the checkpoint of step 7000 is taken on a
/// bed in contact with the floor; no trace and no VTK.
fn dry_scene() -> Value {
    let mut s = support::dry_scene();
    s["name"] = json!("resume-external-dry");
    s["time"]["end"] = json!(0.2);
    untraced(s)
}

/// Coupled: the native resume tests' two spheres settling through water under air (5x5x10
/// two-phase grid, an exchange every 10 DEM steps, 500 fluid steps), with a probe, without
/// their pour; no trace and no VTK.
fn wet_scene() -> Value {
    let mut s = support::wet_scene();
    s["name"] = json!("resume-external-wet");
    s["time"]["end"] = json!(0.05);
    s.as_object_mut().unwrap().remove("pour");
    untraced(s)
}

/// The scene without its `trace` and `output` settings (their defaults).
fn untraced(mut s: Value) -> Value {
    let o = s.as_object_mut().unwrap();
    o.remove("trace");
    o.remove("output");
    s
}

/// `bridge run --external` of `scene` into `dir/name`, with the `extra` arguments.
fn external(dir: &Path, name: &str, scene: &Value, extra: &[&str]) -> std::process::Command {
    let file = write_scene(dir, &format!("{name}.json"), scene);
    let mut c = bridge();
    c.args(["run", "--external"])
        .arg(&file)
        .arg("--out")
        .arg(dir.join(name))
        .args(["--no-record", "--progress", "off"])
        .args(extra);
    c
}

fn straight(dir: &Path, name: &str, scene: &Value) -> PathBuf {
    straight_with(dir, name, scene, &[])
}

fn straight_with(dir: &Path, name: &str, scene: &Value, extra: &[&str]) -> PathBuf {
    let o = external(dir, name, scene, extra).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    dir.join(name)
}

/// A checkpointed run stopped with `signal` once the checkpoint of step `after` is written.
fn stopped(dir: &Path, scene: &Value, signal: &str, after: u64) -> PathBuf {
    stopped_with(dir, scene, signal, after, &[])
}

fn stopped_with(dir: &Path, scene: &Value, signal: &str, after: u64, extra: &[&str]) -> PathBuf {
    let name = format!("stopped-{signal}");
    let out = dir.join(&name);
    let cmd = external(dir, &name, &with_checkpoints(scene), extra);
    let ckpt = out.join(format!("checkpoint/{after:012}.ckpt"));
    stop_once(cmd, signal, || ckpt.exists());
    out
}

/// Runs `cmd` and sends it `signal` once `ready`; fails if it ends first.
fn stop_once(mut cmd: std::process::Command, signal: &str, ready: impl Fn() -> bool) {
    let mut child = cmd
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while !ready() {
        assert!(t0.elapsed() < Duration::from_secs(300), "no checkpoint");
        assert!(child.try_wait().unwrap().is_none(), "the run ended early");
        std::thread::sleep(Duration::from_millis(5));
    }
    std::process::Command::new("kill")
        .arg(format!("-{signal}"))
        .arg(child.id().to_string())
        .status()
        .unwrap();
    child.wait().unwrap();
}

fn summary(d: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap()).unwrap()
}

/// A column of a CSV file, as text.
fn column(c: &Csv, name: &str) -> Vec<String> {
    let k = c.col(name);
    c.rows.iter().map(|r| r[k].clone()).collect()
}

/// The largest distance between a particle's final positions in two runs (the same ids).
fn largest_position_difference(a: &Path, b: &Path) -> f64 {
    let (a, b) = (
        Csv::read(&a.join("particles_final.csv")),
        Csv::read(&b.join("particles_final.csv")),
    );
    assert_eq!(column(&a, "id"), column(&b, "id"), "not the same particles");
    let mut d: f64 = 0.0;
    for c in ["x", "y", "z"] {
        for k in 0..a.rows.len() {
            d = d.max((a.f(k, c) - b.f(k, c)).abs());
        }
    }
    d
}

/// The CSV `name` of the resumed run has the straight run's rows: the same times in the
/// same order, none missing or repeated.
fn same_rows(a: &Path, b: &Path, name: &str) {
    let (a, b) = (Csv::read(&a.join(name)), Csv::read(&b.join(name)));
    assert_eq!(a.header, b.header, "{name}");
    let t = a.header[0].clone();
    assert_eq!(column(&a, &t), column(&b, &t), "{name}: rows differ");
}

/// The resumed run took the straight run's steps, exchanges and particles.
fn same_counts(reference: &Path, out: &Path) {
    let (a, b) = (summary(reference), summary(out));
    for k in [
        "dem_steps",
        "cfd_steps",
        "exchanges",
        "particles",
        "removed",
    ] {
        assert_eq!(a[k], b[k], "{k}");
    }
}

#[test]
#[cfg_attr(
    not(external_engines),
    ignore = "external mode not set up: run `bridge setup external`"
)]
fn a_coupled_run_killed_and_resumed_ends_within_the_engines_tolerance() {
    let d = tempfile::tempdir().unwrap();
    let reference = straight(d.path(), "straight", &wet_scene());
    // Checkpoints themselves restart bridgeInterFoam from its time folder: a run that
    // writes them ends bit for bit as one that does not (17-digit ascii fields
    // round-trip every double; measured: 0 difference in particles and probes).
    let ticked = straight(d.path(), "ticked", &with_checkpoints(&wet_scene()));
    assert_eq!(largest_position_difference(&reference, &ticked), 0.0);
    let out = stopped(d.path(), &wet_scene(), "KILL", 3000);
    assert_eq!(summary(&out)["status"], "running");
    resume(&out);
    assert_eq!(summary(&out)["status"], "completed");
    for f in ["energy.csv", "probes.csv", "fluid.csv"] {
        same_rows(&reference, &out, f);
    }
    // Measured 6.4e-11 m after 2000 steps (2.1e-9 m before the restarted LIGGGHTS
    // computed the checkpoint step's forces with the exchange before's set, as the straight
    // run did). 1e-8 m is 1e-5 of the diameter, 150x the measured: a resume that lost
    // the fluid state (velocity, void fraction) moves the spheres by millimetres.
    let dx = largest_position_difference(&reference, &out);
    assert!(dx < 1e-8, "final positions differ by {dx:e} m");
    same_counts(&reference, &out);
}

#[test]
#[cfg_attr(
    not(external_engines),
    ignore = "external mode not set up: run `bridge setup external`"
)]
fn a_dry_pour_interrupted_after_it_is_complete_resumes_without_inserting_again() {
    let d = tempfile::tempdir().unwrap();
    let reference = straight(d.path(), "straight", &dry_scene());
    let out = stopped(d.path(), &dry_scene(), "INT", 7000);
    assert_eq!(summary(&out)["status"], "interrupted");
    resume(&out);
    let s = summary(&out);
    assert_eq!(s["status"], "completed");
    // The pour counts: 60 inserted, none again after the restart (LIGGGHTS would refuse
    // the finished insertion fix, or with it pending insert a second time).
    assert_eq!(s["metrics"]["inserted"], 60);
    assert_eq!(s["particles"], summary(&reference)["particles"]);
    same_rows(&reference, &out, "energy.csv");
    // Measured 7.0e-4 m over the 3000 steps after the restart, the same as LIGGGHTS'
    // own read_restart of this input without bridge: the particles resting on the floor
    // get a different first step (1.8e-4 m/s on 3 of 60; LIGGGHTS 3.8 does not carry the
    // primitive walls' tangential history exactly), which the bed's contacts spread. The
    // counts above catch a pour inserted again; 3 mm (1.5 diameters, 4x the measured)
    // bounds how far the resumed bed may settle from the straight one.
    let dx = largest_position_difference(&reference, &out);
    assert!(dx < 3e-3, "final positions differ by {dx:e} m");
}

/// A pour still inserting at the end, every sphere in free fall (a region 45-58 mm up, at
/// most 24 mm of fall in 60 ms, spheres placed clear of each other at one velocity): an
/// event every 1000 steps, 37 of 60 owed by step 6000.
fn falling_pour() -> Value {
    let mut s = dry_scene();
    s["name"] = json!("resume-external-mid-pour");
    s["domain"]["max"][2] = json!(0.06);
    s["time"]["end"] = json!(0.06);
    // The taller drop's impact speed needs the smaller step (bridge check).
    s["time"]["dt"] = json!(1e-5);
    s["pour"]["region"]["min"][2] = json!(0.045);
    s["pour"]["region"]["max"][2] = json!(0.058);
    s
}

#[test]
#[cfg_attr(
    not(external_liggghts),
    ignore = "liggghts is not on PATH: run `bridge setup external`"
)]
fn a_pour_interrupted_while_inserting_resumes_where_the_straight_run_places() {
    let d = tempfile::tempdir().unwrap();
    let reference = straight(d.path(), "straight", &falling_pour());
    // Stopped after the checkpoint of step 2000 (events 0, 1000 and 2000 done): the events
    // of steps 3000 to 6000 are placed by the resumed run, from bridge's stream as the
    // checkpoint kept it.
    let out = stopped(d.path(), &falling_pour(), "INT", 2000);
    assert_eq!(summary(&out)["status"], "interrupted");
    resume(&out);
    let s = summary(&out);
    assert_eq!(s["status"], "completed");
    // 600/s for 60 ms: floor(36) + 1 owed by the last event, or 36 where 600 t rounds
    // below 36; the pour is still inserting either way.
    let n = summary(&reference)["metrics"]["inserted"].as_u64().unwrap();
    assert!((36..=37).contains(&n), "{n} inserted");
    assert_eq!(s["metrics"]["inserted"], n);
    same_rows(&reference, &out, "energy.csv");
    // Without contacts the only difference is the restart's: LIGGGHTS' restart file keeps
    // the doubles, so the resumed spheres move as the straight run's to round-off; 1e-12 m
    // is 1e-9 of a diameter. A pour that lost its stream (LIGGGHTS' own insert/rate/region
    // after read_restart) places the 18 later spheres elsewhere in the 16 mm wide region.
    let dx = largest_position_difference(&reference, &out);
    println!("mid-pour resume against the straight run: {dx:e} m");
    assert!(dx < 1e-12, "final positions differ by {dx:e} m");
}

#[test]
#[cfg_attr(
    not(external_engines),
    ignore = "external mode not set up: run `bridge setup external`"
)]
fn wall_time_checkpoints_of_an_external_run_are_written_during_it_and_resume_it() {
    let d = tempfile::tempdir().unwrap();
    let reference = straight(d.path(), "straight", &wet_scene());
    // The scene asks for no checkpoint by steps: the wall clock schedules them. 0.01 s is
    // due at every look at the clock (every 256 steps), so two are on disk early in the
    // 5000 steps; stop_once fails if the run ended before.
    let out = d.path().join("wall");
    let cmd = external(
        d.path(),
        "wall",
        &wet_scene(),
        &["--checkpoint-every", "0.01s"],
    );
    stop_once(cmd, "KILL", || checkpoint_steps(&out).len() >= 2);
    let steps = checkpoint_steps(&out);
    // The clock is looked at every 256 steps and at each output (every 500 steps).
    for s in &steps {
        assert!(s % 256 == 0 || s % 500 == 0, "checkpoint at {s}: {steps:?}");
    }
    resume(&out);
    assert_eq!(summary(&out)["status"], "completed");
    for f in ["energy.csv", "probes.csv", "fluid.csv"] {
        same_rows(&reference, &out, f);
    }
    // The bound of the resume by steps above (1e-5 of the diameter): a checkpoint off an
    // exchange step (256 is not a multiple of 10) must carry the forces of the last
    // exchange, or the spheres move by their drag over the missed steps.
    let dx = largest_position_difference(&reference, &out);
    println!("resumed from a wall-time checkpoint: positions differ by {dx:e} m");
    assert!(dx < 1e-8, "final positions differ by {dx:e} m");
}
