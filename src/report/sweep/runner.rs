//! Running the grid points: each a child `bridge run` of the same binary, `jobs` at a time,
//! and `--resume`'s test of a folder that already holds a run.

use std::path::Path;
use std::process::Command;

use serde_json::Value;

use super::super::ReportError;
use super::{Point, SweepOptions};

/// Whether `--resume` can keep the run in `dir`: a completed run of the same scene and
/// settings. A folder with no run (or one cut off) is run again; a summary.json that does
/// not parse, or a completed run of another scene, is an error: `--resume` would otherwise
/// mix foreign results into the sweep.
pub(super) fn resumable(dir: &Path, expected: Option<&Value>) -> Result<bool, ReportError> {
    let path = dir.join("summary.json");
    let Ok(text) = std::fs::read_to_string(&path) else {
        return Ok(false);
    };
    let summary: Value = serde_json::from_str(&text).map_err(|e| {
        ReportError::Sweep(format!(
            "--resume: {} is not a bridge summary ({e}); remove {} to run that point again",
            path.display(),
            dir.display()
        ))
    })?;
    if summary["status"] != "completed" {
        return Ok(false);
    }
    let scene = std::fs::read_to_string(dir.join("scene.json"))
        .ok()
        .and_then(|t| serde_json::from_str::<Value>(&t).ok());
    if scene.as_ref() != expected {
        return Err(ReportError::Sweep(format!(
            "--resume: {} holds a completed run of another scene or other settings (its scene.json differs from this grid point's); remove it, or give another --out",
            dir.display()
        )));
    }
    Ok(true)
}

/// Runs one grid point as a child `bridge run`: its exit code and stderr.
fn run_point(
    exe: &Path,
    o: &SweepOptions,
    settings: &[(String, String)],
    external: bool,
    dir: &Path,
    threads: usize,
) -> (i32, String) {
    let mut cmd = Command::new(exe);
    cmd.arg("--threads")
        .arg(threads.to_string())
        .arg("run")
        .arg(&o.scene)
        .arg(if external { "--external" } else { "--native" })
        .arg(if o.record { "--record" } else { "--no-record" })
        .arg("--overwrite")
        .args(["--progress", "off"])
        .arg("--out")
        .arg(dir)
        .args(["--set", "output.vtk=false"]);
    for s in &o.sets {
        cmd.args(["--set", s]);
    }
    for (p, v) in settings {
        cmd.arg("--set").arg(format!("{p}={v}"));
    }
    super::super::jobs::exit_and_stderr(&mut cmd, exe)
}

/// External mode: one run first; if it cannot run the scene, say so and stop.
pub(super) fn first_external(
    exe: &Path,
    o: &SweepOptions,
    points: &mut [Point],
    threads: usize,
) -> Result<(), ReportError> {
    let Some(p) = points
        .iter_mut()
        .find(|p| p.mode == "external" && p.status == "pending")
    else {
        return Ok(());
    };
    let (code, err) = run_point(exe, o, &p.settings, true, &p.dir, threads);
    if code != 0 {
        return Err(ReportError::Sweep(format!(
            "external mode cannot run {} yet (`bridge run --external` failed): {}",
            o.scene,
            err.lines().last().unwrap_or("")
        )));
    }
    p.status = "ran".into();
    Ok(())
}

/// The pending points, `jobs` at a time; each ends "ran" or "failed" with the last line of
/// its stderr.
pub(super) fn run_pending(exe: &Path, o: &SweepOptions, points: &mut [Point], threads: usize) {
    super::super::jobs::run_pending(points, o.jobs, |p| {
        let (code, err) = run_point(exe, o, &p.settings, p.mode == "external", &p.dir, threads);
        let word = if code == 0 { "done" } else { "FAILED" };
        eprintln!("sweep: {} {word}", p.label);
        (code, err)
    });
}

impl super::super::jobs::ChildRun for Point {
    fn status(&self) -> &str {
        &self.status
    }
    fn status_and_error(&mut self) -> (&mut String, &mut Option<String>) {
        (&mut self.status, &mut self.error_message)
    }
}
