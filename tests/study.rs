//! `bridge study sandpile` on a tiny grid: two Table 2 cases (dry monosized, rolling
//! friction 0 and 0.1) of sandpile-small shrunk to 500 spheres on a 10 mm panel (about 5 s a
//! run here), one seed. The report has the Table 2 table beside the paper's values and the
//! findings section with every finding's comparisons; `--resume` keeps the runs.

mod common;

use common::bridge;
use serde_json::Value;

const SHRINK: [&str; 5] = [
    "pour.count=500",
    "walls.1.radius=0.01",
    "walls.2.radius=0.01",
    "time.end=0.8",
    "stop.min_time=0.3",
];

fn study(out: &std::path::Path, resume: bool) -> std::process::Output {
    let mut c = bridge();
    c.args([
        "study",
        "sandpile",
        "--small",
        "--cases",
        "dry-mono-mr0,dry-mono-mr01",
        "--seeds",
        "1",
        "--out",
    ])
    .arg(out);
    for s in SHRINK {
        c.args(["--set", s]);
    }
    if resume {
        c.arg("--resume");
    }
    c.output().unwrap()
}

#[test]
fn a_tiny_study_writes_the_report_with_its_findings() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("study");
    let r = study(&out, false);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        md.contains("## Table 2, native: this study ± error [the paper]"),
        "{md}"
    );
    assert!(md.contains("## The paper's four findings, native"), "{md}");
    for finding in [
        "Water flattens the dip",
        "Rolling resistance raises the dip",
        "Polydispersity lowers the dip",
        "follows a Gamma distribution",
    ] {
        assert!(md.contains(finding), "{finding}");
    }
    // The paper's own values sit beside ours: its dry monosized repose angles.
    assert!(md.contains("[22.4]") && md.contains("[31.5]"), "{md}");
    assert!(out.join("report.html").is_file());
    let j: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("study.json")).unwrap()).unwrap();
    let runs = j["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 2);
    assert!(runs.iter().all(|r| r["status"] == "ran"));
    // The rolling-friction finding is checked on the pair that ran; the others say so.
    let f = &j["findings"][0]["findings"];
    let rolling = &f[1]["comparisons"][0];
    assert_ne!(rolling["verdict"], "missing", "{rolling}");
    assert!(rolling["value"].as_f64().unwrap().is_finite());
    assert!(rolling["err"].as_f64().unwrap() > 0.0);
    assert_eq!(f[0]["comparisons"][0]["verdict"], "missing");
    // Seed means of one seed are that seed's figures.
    let s = &j["summaries"][0];
    let one: Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("runs/native-dry-mono-mr0-s1/sandpile.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(s["repose_angle_deg"]["mean"], one["repose_angle_deg"]);

    // Resumed: nothing runs again (the runs' summaries are untouched).
    let summary = out.join("runs/native-dry-mono-mr0-s1/summary.json");
    let before = std::fs::read(&summary).unwrap();
    let r = study(&out, true);
    assert!(r.status.success());
    assert_eq!(std::fs::read(&summary).unwrap(), before);
    let j: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("study.json")).unwrap()).unwrap();
    assert!(j["runs"]
        .as_array()
        .unwrap()
        .iter()
        .all(|r| r["status"] == "kept"));

    // --report-only with a case that never ran: it is reported as not run, nothing runs.
    let mut c = bridge();
    c.args(["study", "sandpile", "--small", "--cases"])
        .arg("dry-mono-mr0,dry-mono-mr01,dry-poly-mr0")
        .args(["--seeds", "1", "--report-only", "--out"])
        .arg(&out);
    for s in SHRINK {
        c.args(["--set", s]);
    }
    let r = c.output().unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert!(String::from_utf8_lossy(&r.stdout).contains("1 not run"));
    assert!(!out.join("runs/native-dry-poly-mr0-s1").exists());
    let j: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("study.json")).unwrap()).unwrap();
    let status: Vec<&str> = j["runs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["status"].as_str().unwrap())
        .collect();
    assert_eq!(status, ["kept", "kept", "pending"]);
}

#[test]
fn bad_study_arguments_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let r = bridge()
        .args([
            "study",
            "sandpile",
            "--small",
            "--cases",
            "dry-mono-mr2",
            "--out",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    assert_eq!(r.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&r.stderr).contains("unknown case 'dry-mono-mr2'"));
    let r = bridge()
        .args([
            "study",
            "sandpile",
            "--small",
            "--set",
            "pour.count=-1",
            "--out",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    assert_eq!(r.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&r.stderr).contains("pour.count"));
}
