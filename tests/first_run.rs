//! A new user's first run: `bridge run` without a scene runs the coupled settling benchmark
//! and ends with a plain summary (what ran, results against their references, outputs, next
//! commands), with progress lines on a stderr that is not a terminal.

mod common;
use common::*;

/// The default scene on 2 mm cells (2 diameters; the sweep's cheapest point, about 1 s of
/// CPU here against 15 s for the built-in 1 mm cells) with its default end time.
fn default_run_coarse(extra: &[&str]) -> Run {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let output = bridge()
        .arg("run")
        .arg("--out")
        .arg(&out)
        .args(["--set", "fluid.cells=[10,5,15]"])
        .args(extra)
        .output()
        .unwrap();
    Run { dir, output }
}

#[test]
fn the_default_run_is_the_coupled_settling_benchmark_with_a_plain_summary() {
    let r = default_run_coarse(&["--no-record"]);
    assert_eq!(r.code(), 0, "{}", r.stderr());
    let s = r.summary();
    assert_eq!(s["scene"], "settling");
    assert_eq!(s["status"], "completed");
    let modules: Vec<&str> = s["modules"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m.as_str().unwrap())
        .collect();
    for m in ["dem", "vof:fct", "drag:di_felice_1994", "two_way"] {
        assert!(modules.contains(&m), "module {m} missing: {modules:?}");
    }
    let text = String::from_utf8_lossy(&r.output.stdout).into_owned();
    for words in [
        "What ran:",
        "DEM: 1 particle",
        "air over water (VOF), 10 x 5 x 15 cells",
        "Di Felice (1994) drag",
        "Results against their references:",
        "water entry time",
        "terminal velocity",
        "bridge compare",
        "--analytic",
        "paraview",
    ] {
        assert!(text.contains(words), "{words:?} missing from:\n{text}");
    }
    // The printed error is summary.json's: terminal velocity / its reference - 1, to the
    // two decimals of a percentage printed.
    let m = &s["metrics"];
    let v = m["terminal_velocity"].as_f64().unwrap();
    let reference = m["terminal_velocity_reference"].as_f64().unwrap();
    let printed = format!("{:+.2}%", (v / reference - 1.0) * 100.0);
    let line = text
        .lines()
        .find(|l| l.contains("terminal velocity"))
        .unwrap();
    assert!(line.ends_with(&printed), "{line} should end with {printed}");
    // With --no-record there is no recording to open in Foxglove, and the summary says none.
    assert!(!text.contains("Foxglove"), "{text}");
}

#[test]
fn progress_goes_to_stderr_as_plain_lines_when_asked() {
    // Lines come every 5 s of wall time; a run of a few seconds may give none, so the test
    // asks for lines and checks that stdout stays the summary alone and stderr holds no bar
    // control characters.
    let r = default_run_coarse(&["--no-record", "--progress", "lines"]);
    assert_eq!(r.code(), 0, "{}", r.stderr());
    let err = r.stderr();
    assert!(!err.contains('\r') && !err.contains('\u{1b}'), "{err:?}");
    for l in err.lines() {
        assert!(l.starts_with("settling: t = "), "{l}");
        assert!(l.contains("steps/s"), "{l}");
    }
    let out = String::from_utf8_lossy(&r.output.stdout).into_owned();
    assert!(out.starts_with("settling (native): completed"), "{out}");
}
