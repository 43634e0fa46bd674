//! `bridge bench sandpile` on the real dry sandpile scene, with stages a few milliseconds
//! into the pour (seconds to run): the particle-steps it counts against a hand count of the
//! pour, the projection's sum over the whole run against a hand sum, the stages' cache, the
//! thread counts' end states, and bad options.

mod common;

use std::path::Path;
use std::process::Output;

use common::bridge;
use serde_json::Value;

fn bench(cache: &Path, extra: &[&str]) -> Output {
    let mut c = bridge();
    c.args(["bench", "sandpile", "--scenes", "sandpile-dry-mono-mr0"])
        .arg("--cache")
        .arg(cache)
        .args(extra);
    c.output().expect("bridge runs")
}

fn run_json(cache: &Path, json: &Path) -> (Value, String) {
    let out = bench(
        cache,
        &[
            "--prepare-to",
            "0.005,0.012",
            "--segment",
            "0.01",
            "--threads",
            "1,2",
            "--json",
            json.to_str().unwrap(),
        ],
    );
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "bench failed: {stderr}");
    let text = std::fs::read_to_string(json).expect("the JSON report");
    let v: Value = serde_json::from_str(&text).expect("the report parses");
    (v[0].clone(), stderr)
}

fn hashes(scene: &Value) -> Vec<String> {
    let stages = scene["stages"].as_array().unwrap();
    stages
        .iter()
        .flat_map(|s| s["segments"].as_array().unwrap().iter())
        .map(|g| g["state_hash"].as_str().unwrap().to_string())
        .collect()
}

#[test]
fn segments_count_the_particles_the_pour_put_in_and_the_projection_sums_the_run() {
    let dir = tempfile::tempdir().unwrap();
    let (cache, json) = (dir.path().join("cache"), dir.path().join("r.json"));
    let (scene, _) = run_json(&cache, &json);
    // The pour: 2500/s in events every 0.01 s (20,000 steps of 5e-7 s); owed at t:
    // floor(2500 t) + 1, so 1 sphere from step 0, 26 from step 20,000, 51 from 40,000.
    // Stage 0.005 s = step 10,000, 20,000 steps: 9,999 x 1 + 10,001 x 26 = 270,025.
    // Stage 0.012 s = step 24,000: 15,999 x 26 + 4,001 x 51 = 620,025. Exact (integers).
    let stages = scene["stages"].as_array().unwrap();
    let expected = [(10_000, 1, 26, 270_025.0), (24_000, 26, 51, 620_025.0)];
    assert_eq!(stages.len(), 2);
    for (s, (step, before, after, ps)) in stages.iter().zip(expected) {
        assert_eq!(s["step"], step);
        assert_eq!(s["schedule_particle_steps"], ps);
        assert_eq!(s["threads_agree"], true);
        for g in s["segments"].as_array().unwrap() {
            assert_eq!(g["steps"], 20_000);
            assert_eq!(g["particles_before"], before);
            assert_eq!(g["particles_after"], after);
            assert_eq!(g["particle_steps"], ps, "threads {}", g["threads"]);
            assert!(g["dem_seconds"].as_f64().unwrap() > 0.0);
        }
    }
    // One end state, whatever the thread count.
    let h = hashes(&scene);
    assert!(h[0] == h[1] && h[2] == h[3], "{h:?}");
    // The run to min_time (7 s, 1.4e7 steps), by hand: event j (step 20,000 j) brings N to
    // 25 j + 1 for j < 600, and to 15,000 from j = 600 (step 1.2e7):
    // 20,000 x sum_{j<600} (25 j + 1) - 1 (step 0 is not a step of the run)
    // + 2,000,001 x 15,000 = 119,862,014,999. Tolerance: rounding in 2500 t delays a
    // single sphere by one event at some of the 600 events, at most 600 x 20,000 = 1.2e7.
    let projections = scene["projections"].as_array().unwrap();
    let to_min = projections
        .iter()
        .find(|p| p["until"] == "stop.min_time" && p["threads"] == 1 && p["growth"] == "Flat")
        .unwrap();
    let ps = to_min["projection"]["particle_steps"].as_f64().unwrap();
    assert!((ps - 119_862_014_999.0).abs() <= 1.2e7, "{ps}");
    assert_eq!(to_min["projection"]["steps"], 14_000_000);
    // Flat: every particle-step costs between the two stages' measured costs (the cost is
    // interpolated between them and held beyond), so the DEM hours lie in that band.
    let cost = |k: usize| {
        let g = &stages[k]["segments"][0];
        g["dem_seconds"].as_f64().unwrap() / g["particle_steps"].as_f64().unwrap()
    };
    let (lo, hi) = (cost(0).min(cost(1)), cost(0).max(cost(1)));
    let dem = to_min["projection"]["dem"].as_f64().unwrap();
    assert!(dem >= lo * ps * (1.0 - 1e-12) && dem <= hi * ps * (1.0 + 1e-12));

    // Again from the cache: the same stages, so the same end states.
    let (again, stderr) = run_json(&cache, &json);
    assert_eq!(stderr.matches("cached in").count(), 2, "{stderr}");
    assert_eq!(hashes(&again), h);
}

#[test]
fn bad_options_are_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let cases: [(&[&str], &str); 4] = [
        (&["--prepare-to", "20"], "--prepare-to"),
        (&["--prepare-to=-1"], "--prepare-to"),
        (&["--segment", "0"], "--segment"),
        (&["--threads", "0"], "--threads"),
    ];
    for (args, field) in cases {
        let out = bench(dir.path(), args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        // 1: refused by the bench; 2: by the command line parser (--threads is also the
        // global flag, which checks its range itself). Never 101, a panic.
        let code = out.status.code();
        assert!(matches!(code, Some(1 | 2)), "{args:?}: {code:?} {stderr}");
        assert!(stderr.contains(field), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    }
}
