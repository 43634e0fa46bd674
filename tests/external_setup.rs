//! Whether this test build runs the tests that need the external engines.
//!
//! build.rs sets `cfg(external_liggghts)` (liggghts on PATH) and `cfg(external_engines)`
//! (`bridge setup --check` passes) when it runs; the tests that need them are marked
//! `ignore` otherwise, so `cargo test`'s summary counts them as ignored, never as passed.
//! This test always runs: it fails when `BRIDGE_REQUIRE_EXTERNAL=1` (as `.ci/run` sets) and
//! the engine tests are ignored, and when the engines are there now but the build did not
//! see them (a stale build would ignore tests that could run).

mod common;

use common::bridge;

fn on_path(exe: &str) -> bool {
    std::env::var_os("PATH")
        .map(|p| std::env::split_paths(&p).any(|d| d.join(exe).is_file()))
        .unwrap_or(false)
}

#[test]
fn the_external_tests_run_when_the_engines_are_there_or_required() {
    let built_liggghts = cfg!(external_liggghts);
    let built_engines = cfg!(external_engines);
    let check = bridge().args(["setup", "--check"]).output().unwrap();
    let said = String::from_utf8_lossy(&check.stdout);
    let engines_now = check.status.success() && on_path("liggghts");
    let rebuild = "rebuild the tests so that build.rs looks again: `touch build.rs`";
    assert!(
        built_liggghts || !on_path("liggghts"),
        "liggghts is on PATH but this test build did not find it (the dry external tests \
         are ignored): {rebuild}"
    );
    assert!(
        built_engines || !engines_now,
        "external mode is set up but this test build did not find it (the external tests are \
         ignored): {rebuild}"
    );
    // Last, so that a stale build is reported as such first.
    if std::env::var("BRIDGE_REQUIRE_EXTERNAL").as_deref() == Ok("1") {
        assert!(
            built_liggghts && built_engines,
            "BRIDGE_REQUIRE_EXTERNAL=1 but this test build found external mode not set up, \
             so the external tests are ignored: run `bridge setup external`. \
             `bridge setup --check` says now:\n{said}"
        );
    }
    assert!(
        !built_engines || engines_now,
        "this test build found external mode set up, but `bridge setup --check` fails now \
         (the external tests will fail): {said}"
    );
}
