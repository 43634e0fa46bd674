//! Resume with what a run's observers carry across a checkpoint besides its files: a stop
//! criterion and an analysis; and resume from checkpoints the wall clock scheduled. The
//! reference, as in main.rs, is the straight run of the same scene (tolerance zero: the
//! solver is deterministic, so any difference is state a resume lost).

use crate::common::*;
use crate::support::*;
use serde_json::{json, Value};

/// The built-in `drop` (a 1 mm sphere falls 44.5 mm onto the floor and bounces, e = 0.3)
/// with its impact analysis and a stop once its kinetic energy is below 1e-12 J (1 mm/s).
/// Free fall reaches the floor at t = sqrt(2 * 0.0445 / 9.81) = 0.095 s; the bounces die
/// out within about 0.08 s more (each flight 0.3 times the one before, 2 v / g), so the
/// criterion stops the run before time.end = 0.3 s (at 0.168 s, measured).
fn drop_with_stop() -> Value {
    let o = bridge().args(["scenes", "show", "drop"]).output().unwrap();
    let mut s: Value = serde_json::from_slice(&o.stdout).unwrap();
    s["stop"] = json!({"kinetic_energy_below": 1e-12, "region": "all", "min_time": 0.15});
    s
}

fn summary(dir: &std::path::Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

#[test]
fn a_run_with_a_stop_and_an_analysis_interrupted_mid_bounce_ends_as_the_straight_run() {
    let d = tempfile::tempdir().unwrap();
    let scene = drop_with_stop();
    let reference = straight(d.path(), &scene);
    let sa = summary(&reference);
    assert_eq!(sa["ended_by"], "stop.kinetic_energy_below", "{sa}");
    let stopped_at = sa["simulated_time"].as_f64().unwrap();
    // Stopped after step 10000's checkpoint (t = 0.10 s): the sphere has hit the floor
    // (0.095 s) and is in its first rebound, so the analysis has seen the impact and not
    // the rebound apex, and the stop criterion not yet been checked (min_time 0.15 s). The
    // interruption must come before the stop (0.168 s), or the resume would test nothing.
    let out = stopped(d.path(), &scene, "INT", false, 10_000);
    let at = summary(&out)["simulated_time"].as_f64().unwrap();
    assert!(at < stopped_at, "interrupted at {at} s, after the stop");
    resume(&out);
    // stop.csv, trace.csv, energy.csv and the impact and stop metrics: same_outputs
    // compares every file and every metric but the timings.
    same_outputs(&reference, &out);
    assert!(out.join("stop.csv").is_file(), "no stop.csv");
    let sb = summary(&out);
    assert_eq!(sb["ended_by"], sa["ended_by"]);
    for k in [
        "impact_velocity",
        "restitution",
        "rebound_apex",
        "stop_kinetic_energy",
    ] {
        assert!(sb["metrics"][k].is_number(), "no {k}: {sb}");
    }
}

#[test]
fn wall_time_checkpoints_are_written_during_a_run_and_resuming_from_one_is_exact() {
    let d = tempfile::tempdir().unwrap();
    let scene = dry_scene();
    let reference = straight(d.path(), &scene);
    let file = write_scene(d.path(), "wall.json", &scene);
    let out = d.path().join("wall");
    let mut cmd = bridge();
    cmd.args(["--threads", "1", "run"])
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .args([
            "--no-record",
            "--progress",
            "off",
            "--checkpoint-every",
            "0.01s",
        ]);
    // Killed once two checkpoints are on disk: the scene asks for none by steps, so the
    // wall clock scheduled both, while the run was going (stop_when checks it had not ended).
    // 0.01 s: due at every look at the clock (every 256 steps) on any machine, so two are on
    // disk within the first thousand of the 25,000 steps even where the whole run takes
    // under half a second (0.2 s let an idle machine finish first).
    stop_when(cmd, &out, "KILL", |o| checkpoint_steps(o).len() >= 2);
    let steps = checkpoint_steps(&out);
    // The clock is looked at every 256 steps and at each output (every 500 steps).
    for s in &steps {
        assert!(
            s % 256 == 0 || s % 500 == 0,
            "checkpoint at step {s}: {steps:?}"
        );
    }
    resume(&out);
    same_outputs(&reference, &out);
}
