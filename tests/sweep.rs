//! `bridge sweep`: a 2 x 2 grid end to end, its errors, and the Pareto-optimal settings its
//! report names.

mod common;

use bridge::report::sweep::{grid, pareto_front, Vary};
use common::bridge;
use serde_json::Value;

#[test]
fn vary_values_and_pareto_front() {
    let v: Vary = "fluid.cells=[20,10,30],[10,5,15]".parse().unwrap();
    assert_eq!(v.path, "fluid.cells");
    assert_eq!(v.values, ["[20,10,30]", "[10,5,15]"]);
    let w: Vary = "coupling.interval=10,50,100".parse().unwrap();
    assert_eq!(grid(&[v, w]).len(), 6);
    assert!("nonsense".parse::<Vary>().is_err());
    // (cost, error): 0 and 2 are optimal; 1 is dominated by 0; 3 by 2; 4 failed.
    let pts = [
        (1.0, 0.5),
        (2.0, 0.6),
        (3.0, 0.1),
        (3.0, 0.2),
        (0.5, f64::NAN),
    ];
    assert_eq!(pareto_front(&pts), [0, 2]);
}

#[test]
fn two_by_two_consolidation_sweep() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sweep");
    let o = bridge()
        .args([
            "sweep",
            "consolidation",
            "--vary",
            "coupling.interval=10,20",
            "--vary",
            "coupling.void_fraction=divided,centre",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| header.iter().position(|h| *h == n).unwrap();
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 4);
    let mut pts = Vec::new();
    for r in &rows {
        assert_eq!(r[col("status")], "ran");
        // The error is the run's own terzaghi_rms, and the cost its wall time.
        let run = std::path::Path::new(r[col("run")]);
        let s: Value =
            serde_json::from_str(&std::fs::read_to_string(run.join("summary.json")).unwrap())
                .unwrap();
        let err: f64 = r[col("error")].parse().unwrap();
        let wall: f64 = r[col("wall_seconds")].parse().unwrap();
        assert_eq!(err, s["metrics"]["terzaghi_rms"].as_f64().unwrap());
        assert_eq!(wall, s["wall_seconds"].as_f64().unwrap());
        assert!(s["modules"]
            .as_array()
            .unwrap()
            .iter()
            .any(|m| m == &format!("void_fraction:{}", r[col("coupling.void_fraction")])));
        assert!(err > 0.0 && err < 0.2, "{err}");
        pts.push((wall, err));
    }
    // The front, worked out here from the table.
    let optimal: Vec<&str> = dominated_by_none(&pts)
        .into_iter()
        .map(|i| rows[i][col("label")])
        .collect();
    assert!(!optimal.is_empty());
    for (i, r) in rows.iter().enumerate() {
        assert_eq!(
            r[col("pareto")] == "true",
            optimal.contains(&rows[i][col("label")])
        );
    }
    report_names_the_front(&out, &optimal);
}

/// The points (cost, error) that no other point beats on both, worked out independently of
/// bridge's own front.
fn dominated_by_none(pts: &[(f64, f64)]) -> Vec<usize> {
    (0..pts.len())
        .filter(|&i| {
            !(0..pts.len()).any(|j| {
                j != i
                    && pts[j].0 <= pts[i].0
                    && pts[j].1 <= pts[i].1
                    && (pts[j].0 < pts[i].0 || pts[j].1 < pts[i].1)
            })
        })
        .collect()
}

/// report.md's verdict, sweep.json and the HTML report name exactly the `optimal` runs.
fn report_names_the_front(out: &std::path::Path, optimal: &[&str]) {
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    // The verdict: "- Pareto-optimal (2 of 4 runs): LABEL (native): error E in T s; ...".
    let line = md
        .lines()
        .find(|l| l.starts_with("- Pareto-optimal ("))
        .expect("the report's verdict names the front");
    let named: Vec<&str> = line
        .split_once("): ")
        .unwrap()
        .1
        .trim_end_matches('.')
        .split("; ")
        .map(|e| e.split(" (").next().unwrap())
        .collect();
    let mut a = named.clone();
    let mut b = optimal.to_vec();
    a.sort();
    b.sort();
    assert_eq!(a, b);
    let j: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("sweep.json")).unwrap()).unwrap();
    assert_eq!(j["pareto"].as_array().unwrap().len(), optimal.len());
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("<svg") && html.contains("Pareto"));
    assert!(out.join("pareto.svg").exists());
}

#[test]
fn external_mode_says_when_it_cannot_run_the_scene() {
    let dir = tempfile::tempdir().unwrap();
    let run = bridge()
        .args(["run", "consolidation", "--external", "--no-record", "--out"])
        .arg(dir.path().join("probe"))
        .args(["--set", "time.end=0.001"])
        .output()
        .unwrap();
    let o = bridge()
        .args([
            "sweep",
            "consolidation",
            "--vary",
            "coupling.interval=10",
            "--mode",
            "both",
            "--set",
            "time.end=0.001",
            "--out",
        ])
        .arg(dir.path().join("sweep"))
        .output()
        .unwrap();
    if run.status.success() {
        assert!(o.status.success());
    } else {
        assert_eq!(o.status.code(), Some(1));
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(e.contains("external mode cannot run consolidation"), "{e}");
    }
}
