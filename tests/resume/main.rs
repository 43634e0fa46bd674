//! `bridge resume`: a native run killed (SIGKILL) or interrupted (SIGINT) and resumed from
//! its checkpoint ends in the same state, bit for bit, as one that never stopped and wrote
//! no checkpoints: the same final particles (positions, velocities), the same fluid fields
//! (the VTK frames), every CSV byte for byte, the same summary figures (timings aside).
//! The reference is the straight run of the same scene on the same thread count: the
//! solver is deterministic, so any difference at all is a resume that lost or changed
//! state (tolerance zero). A checkpoint cut half-way is skipped for the previous one.

#[path = "../common/mod.rs"]
mod common;
mod external;
mod segments;
mod stop_wall;
mod support;

use std::path::PathBuf;

use common::bridge;
use serde_json::Value;
use support::*;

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
