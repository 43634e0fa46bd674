//! `bridge compare`: zero difference between identical runs, a known difference between runs
//! that differ by a known amount, tolerance exit codes, and the analytic comparison of the
//! consolidation column against Terzaghi.

mod common;

use std::path::{Path, PathBuf};

use common::bridge;
use serde_json::Value;

fn run(dir: &Path, name: &str, scene: &str, sets: &[&str]) -> PathBuf {
    let out = dir.join(name);
    let mut cmd = bridge();
    cmd.args([
        "run",
        scene,
        "--no-record",
        "--set",
        "output.vtk=false",
        "--out",
    ])
    .arg(&out);
    for s in sets {
        cmd.args(["--set", s]);
    }
    let o = cmd.output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    out
}

fn compare(args: &[&Path], extra: &[&str], out: &Path) -> (i32, Value) {
    let o = bridge()
        .arg("compare")
        .args(args)
        .args(extra)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap();
    let code = o.status.code().unwrap_or(-1);
    let json = std::fs::read_to_string(out.join("comparison.json"))
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok())
        .unwrap_or(Value::Null);
    (code, json)
}

fn quantity<'a>(c: &'a Value, name: &str) -> &'a Value {
    c["quantities"]
        .as_array()
        .unwrap()
        .iter()
        .find(|q| q["quantity"] == name)
        .unwrap_or_else(|| panic!("no quantity {name}"))
}

#[test]
fn identical_runs_differ_by_zero_and_known_offsets_are_reported() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // The dry drop: 0.05 s of free fall from 45 mm (12 mm fallen: no impact).
    let sets = ["time.end=0.05", "time.output_interval=0.001"];
    let a = run(d, "a", "drop", &sets);
    let a2 = run(d, "a2", "drop", &sets);
    let (code, c) = compare(&[&a, &a2], &["--tolerance", "trace.*=0"], &d.join("same"));
    assert_eq!(code, 0);
    let qs = c["quantities"].as_array().unwrap();
    assert!(qs.len() >= 6, "{qs:?}");
    for q in qs {
        assert_eq!(q["max_abs"], 0.0, "{q}");
        assert_eq!(q["rms_abs"], 0.0, "{q}");
    }
    assert_eq!(quantity(&c, "trace.1.z")["samples"], 51);
    for f in ["report.html", "report.md", "trace_1_z.svg"] {
        assert!(d.join("same").join(f).exists(), "{f}");
    }
    let html = std::fs::read_to_string(d.join("same/report.html")).unwrap();
    assert!(
        html.contains("<svg") && !html.contains("<img"),
        "plots inline"
    );

    // Dropped 5 mm lower: in free fall the height differs by 5 mm at every time and the
    // velocity not at all.
    let mut lower: Vec<&str> = sets.to_vec();
    lower.push("particles.0.position=[0.01,0.005,0.040]");
    let b = run(d, "b", "drop", &lower);
    let (code, c) = compare(&[&a, &b], &[], &d.join("offset"));
    assert_eq!(code, 0);
    let z = quantity(&c, "trace.1.z");
    let max_abs = z["max_abs"].as_f64().unwrap();
    let rms_abs = z["rms_abs"].as_f64().unwrap();
    assert!((max_abs - 0.005).abs() < 1e-12, "{z}");
    assert!((rms_abs - 0.005).abs() < 1e-12, "{z}");
    // Relative to the largest height, 45 mm at t = 0.
    assert!(
        (z["max_rel"].as_f64().unwrap() - 0.005 / 0.045).abs() < 1e-9,
        "{z}"
    );
    assert!(quantity(&c, "trace.1.vz")["max_abs"].as_f64().unwrap() < 1e-12);
    // The x position is untouched.
    assert_eq!(quantity(&c, "trace.1.x")["max_abs"], 0.0);

    // Tolerances: 0.111 relative passes 0.2, fails 0.05; a pattern matching nothing is a
    // usage error.
    let (code, c) = compare(&[&a, &b], &["--tolerance", "trace.1.z=0.2"], &d.join("t1"));
    assert_eq!(code, 0);
    assert_eq!(c["passed"], true);
    let (code, c) = compare(
        &[&a, &b],
        &[
            "--tolerance",
            "trace.1.vz=1e-9",
            "--tolerance",
            "trace.*.z=0.05",
        ],
        &d.join("t2"),
    );
    assert_eq!(code, 1);
    assert_eq!(c["passed"], false);
    assert_eq!(c["tolerances"][0]["passed"], true);
    assert_eq!(c["tolerances"][1]["passed"], false);
    assert!(std::fs::read_to_string(d.join("t2/report.md"))
        .unwrap()
        .contains("FAIL"));
    let (code, _) = compare(&[&a, &b], &["--tolerance", "nothing.*=1"], &d.join("t3"));
    assert_eq!(code, 2);
}

#[test]
fn consolidation_against_terzaghi() {
    let dir = tempfile::tempdir().unwrap();
    let run_dir = run(dir.path(), "c", "consolidation", &[]);
    let out = dir.path().join("cmp");
    let (code, c) = compare(&[&run_dir], &["--analytic"], &out);
    assert_eq!(code, 0);
    assert_eq!(c["mode"], "analytic");
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(run_dir.join("summary.json")).unwrap())
            .unwrap();
    // The RMS of U - U_Terzaghi over 0 <= Tv <= 2 is the analysis's terzaghi_rms, which it
    // computes from its own samples during the run.
    let u = quantity(&c, "analytic.U");
    let rms = summary["metrics"]["terzaghi_rms"].as_f64().unwrap();
    assert!(
        (u["rms_abs"].as_f64().unwrap() - rms).abs() < 1e-9,
        "{u} vs {rms}"
    );
    assert!(rms < 0.1, "the column follows Terzaghi: rms {rms}");
    assert_eq!(u["axis"], "Tv");
    // Settlement under 1e-4 N on 100 springs of 100 N/m in series: 1e-4 m.
    let s = quantity(&c, "analytic.final_settlement");
    assert!((s["b_at"].as_f64().unwrap() - 1e-4).abs() < 1e-12);
    assert!(s["max_rel"].as_f64().unwrap() < 1e-3, "{s}");
    for f in ["fig3a_consolidation.svg", "fig3b_pore_pressure.svg"] {
        assert!(out.join(f).exists(), "{f}");
    }
    // No recording: no isochrones.
    assert!(!c["quantities"]
        .as_array()
        .unwrap()
        .iter()
        .any(|q| q["quantity"].as_str().unwrap().contains("isochrone")));
    // Recorded (the fluid fields at every output): the isochrones over the 50 cells of the
    // column follow Terzaghi's to within 0.15 p0 at Tv = 0.8.
    let rec = dir.path().join("rec");
    let o = bridge()
        .args(["run", "consolidation", "--out"])
        .arg(&rec)
        .output()
        .unwrap();
    assert!(o.status.success());
    let (code, c) = compare(&[&rec], &["--analytic"], &dir.path().join("cmp_rec"));
    assert_eq!(code, 0);
    let iso = quantity(&c, "analytic.isochrone.Tv=0.8");
    assert_eq!(iso["samples"], 50);
    assert_eq!(iso["axis"], "z/H");
    assert!(iso["max_abs"].as_f64().unwrap() < 0.15, "{iso}");
    assert!(dir.path().join("cmp_rec/fig3b_isochrones.svg").exists());

    // A tolerance on U tighter than its error fails.
    let (code, _) = compare(
        &[&run_dir],
        &["--analytic", "--tolerance", "analytic.U=0.001"],
        &dir.path().join("cmp2"),
    );
    assert_eq!(code, 1);
}
