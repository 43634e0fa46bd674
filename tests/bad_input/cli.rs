//! The command line and the output folder: `--set` paths that do not exist, output folders
//! that cannot be made or written (checked before the run), a disk that fills during the
//! run (a clean stop with what fits), external settings refused before the engines start.

use std::path::Path;

use serde_json::json;

use super::*;

pub fn cases(dir: &Path) -> Vec<FileCase> {
    let scene = write(dir, "good.json", &good().to_string());
    let a_file = write(dir, "a-file", "");
    let o = |n: &str| s(&dir.join(n));
    let v = args;
    let run = |file: &Path, extra: &[&str]| {
        let mut a = v(&["run", &s(file), "--out", &o("o-run")]);
        a.extend(v(extra));
        a
    };
    vec![
        (
            "--set of a key that does not exist",
            run(&scene, &["--set", "time.dtt=1e-5"]),
            &["time.dtt", "did you mean 'dt'"],
        ),
        (
            "--set into a material that does not exist",
            run(&scene, &["--set", "materials.gravel.density=2650"]),
            &[
                "materials.gravel",
                "no material 'gravel'",
                "(materials: 'sand')",
            ],
        ),
        (
            "--set of a particle index past the end",
            run(&scene, &["--set", "particles.7.diameter=0.001"]),
            &["particles", "7"],
        ),
        (
            "--set with no value",
            run(&scene, &["--set", "time.dt"]),
            &["--set", "PATH=VALUE"],
        ),
        (
            "--out under a file",
            v(&["run", &s(&scene), "--out", &format!("{}/out", s(&a_file))]),
            &["cannot create", "a-file"],
        ),
        (
            "--out in a read-only file system",
            v(&["run", &s(&scene), "--out", "/proc/bridge-out"]),
            &["cannot create", "/proc/bridge-out"],
        ),
        (
            "external mode refuses a fluid step over the Courant limit before the engines start",
            run(
                &write(
                    dir,
                    "courant.json",
                    &with(wet(), "coupling.interval", json!(1000)).to_string(),
                ),
                &["--external"],
            ),
            &[
                "coupling.interval",
                "external mode",
                "Courant",
                "largest safe interval is",
            ],
        ),
        (
            "external mode refuses a pour that starts after t = 0 before the engines start",
            run(
                &write(
                    dir,
                    "late-pour.json",
                    &with(
                        good(),
                        "pour",
                        json!({
                            "region": {"type": "box", "min": [0.002, 0.002, 0.035], "max": [0.018, 0.018, 0.045]},
                            "count": 8, "rate": 200, "interval": 0.01, "diameter": 0.001,
                            "material": "sand", "velocity": [0, 0, 0], "seed": 3, "start": 0.005
                        }),
                    )
                    .to_string(),
                ),
                &["--external"],
            ),
            &["pour.start", "external mode", "set pour.start = 0", "--native"],
        ),
    ]
}

#[test]
fn bad_arguments_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let cases = cases(dir.path());
    refuse_commands(dir.path(), &cases);
    assert!(!dir.path().join("o-run").join("summary.json").exists());
}

/// A disk that fills during the run, simulated: energy.csv is a link to /dev/full (every
/// write to it fails with ENOSPC, as on a full disk; a tmpfs of a few kilobytes would need
/// root). The run stops at the first output it cannot write, exit 1, naming the file and
/// the reason; the summary says "failed" and what was written before stays.
#[test]
fn a_full_disk_during_the_run_stops_cleanly() {
    if !Path::new("/dev/full").exists() {
        println!("skipped: no /dev/full on this machine");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let scene = write(dir.path(), "good.json", &good().to_string());
    let out = dir.path().join("out");
    std::fs::create_dir_all(&out).unwrap();
    std::os::unix::fs::symlink("/dev/full", out.join("energy.csv")).unwrap();
    let r = bridge_in(dir.path(), &args(&["run", &s(&scene), "--out", &s(&out)]));
    let problems = assert_refused(
        "a full disk",
        &r,
        &["energy.csv", "No space left on device"],
    );
    assert!(problems.is_empty(), "{}", problems.join("\n"));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["status"], json!("failed"), "{summary}");
    let error = summary["error"].as_str().unwrap_or("");
    assert!(error.contains("No space left on device"), "{error}");
    // What fits is kept: the scene and the other outputs of the start.
    for f in ["scene.json", "trace.csv", "particles_final.csv"] {
        assert!(out.join(f).exists(), "{f} missing");
    }
}
