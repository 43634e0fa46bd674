//! `bridge check`'s wall-time estimate against the wall time of the run itself, the warning
//! for a run of more than a day, and the warning for a pour that cannot fit in its region.

mod common;
use common::*;

fn check(args: &[&str]) -> String {
    let o = bridge().arg("check").args(args).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// The number after `key` in `text` (e.g. "... {key}8.9 s ..." -> 8.9, in seconds).
fn seconds_after(text: &str, key: &str) -> f64 {
    let rest = &text[text
        .find(key)
        .unwrap_or_else(|| panic!("{key:?} in {text}"))
        + key.len()..];
    let mut words = rest.split_whitespace();
    let v: f64 = words.next().unwrap().parse().unwrap();
    match words.next().unwrap() {
        "s" => v,
        "min" => v * 60.0 + words.next().unwrap().parse::<f64>().unwrap(),
        "h" => v * 3600.0,
        "days" => v * 86_400.0,
        u => panic!("unit {u}"),
    }
}

#[test]
fn the_estimate_is_near_the_runs_own_wall_time() {
    // Settling on 2 mm cells, to 0.4 s: about a second of CPU. The probes stop at the first
    // that takes a second, so they cover part of the run.
    let sets = ["--set", "fluid.cells=[10,5,15]"];
    let text = check(&[&["settling"][..], &sets].concat());
    let predicted = seconds_after(&text, "default outputs): ");
    let dir = tempfile::tempdir().unwrap();
    let o = bridge()
        .args(["run", "settling", "--out"])
        .arg(dir.path().join("out"))
        .args(sets)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("out/summary.json")).unwrap(),
    )
    .unwrap();
    let actual = s["wall_seconds"].as_f64().unwrap();
    // A factor of 3 either way: the two are timed a few seconds apart on a machine whose
    // load (other builds, other tests in parallel) changes the speed by that much.
    let ratio = predicted / actual;
    assert!(
        (1.0 / 3.0..=3.0).contains(&ratio),
        "predicted {predicted} s, ran {actual} s\n{text}"
    );
}

#[test]
fn a_run_of_more_than_a_day_is_a_warning_with_the_figures() {
    // drop at dt = 1e-5 s to 1e7 s: 1e12 steps; at anything above 1e-7 s a step (the probe
    // measures about 3e-7 s) that is more than 1e5 s.
    let text = check(&["drop", "--set", "time.end=1e7"]);
    let w = text
        .lines()
        .find(|l| l.starts_with("warning: the run is predicted to take"))
        .unwrap_or_else(|| panic!("{text}"));
    assert!(
        w.contains("more than a day") && w.contains("1000000000000 steps"),
        "{w}"
    );
}

#[test]
fn a_pour_that_cannot_fit_in_its_region_is_a_warning_with_the_figures() {
    // hopper: every 0.02 s, 100000/s gives 2000 spheres of 2 mm (8.4e-6 m^3) for a region
    // of about 4.2e-6 m^3, a volume fraction of 2.
    let text = check(&["hopper", "--no-estimate", "--set", "pour.rate=100000"]);
    let w = text
        .lines()
        .find(|l| l.starts_with("warning: pour: each insertion event"))
        .unwrap_or_else(|| panic!("{text}"));
    assert!(
        w.contains("2000 particles") && w.contains("volume fraction of 2.00"),
        "{w}"
    );
    // The built-in hopper itself fits.
    let ok = check(&["hopper", "--no-estimate"]);
    assert!(!ok.contains("warning: pour:"), "{ok}");
}
