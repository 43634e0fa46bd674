//! `bridge study sandpile`: the paper's eight sandpile cases (Table 2: dry or wet,
//! monosized or polydisperse, rolling friction 0 or 0.1), each for every seed and mode, as
//! child `bridge run`s of the built-in variants ([`crate::scene::builtin`]), analysed
//! (sandpile.json) and reported beside the paper's Table 2 with its four findings checked
//! ([`findings`]) on the seed averages of [`stats`]; [`write`] writes report.md,
//! report.html, the figures and study.json.
//!
//! Runs go `jobs` at a time (each with cores / jobs solver threads). With `resume`, a run
//! folder that already holds a completed run is kept (and analysed if it has no
//! sandpile.json yet), so an interrupted study goes on where it stopped.

pub mod findings;
pub mod stats;
pub mod write;

use std::path::{Path, PathBuf};
use std::process::Command;

use serde::Serialize;
use serde_json::Value;

use crate::report::sweep::SweepMode;
use crate::report::{ArgError, ReportError};
use crate::scene::builtin::Column;

pub struct StudyOptions {
    /// `sandpile-small` rather than `sandpile`.
    pub small: bool,
    pub mode: SweepMode,
    pub seeds: Vec<u64>,
    pub cases: Vec<Column>,
    /// Overrides for every run (after the variant's own).
    pub sets: Vec<String>,
    pub jobs: usize,
    pub resume: bool,
    /// Run nothing; report what `resume` keeps.
    pub report_only: bool,
    pub out: PathBuf,
}

impl StudyOptions {
    pub fn base(&self) -> &'static str {
        if self.small {
            "sandpile-small"
        } else {
            "sandpile"
        }
    }

    pub fn modes(&self) -> Vec<&'static str> {
        match self.mode {
            SweepMode::Native => vec!["native"],
            SweepMode::External => vec!["external"],
            SweepMode::Both => vec!["native", "external"],
        }
    }
}

/// One run of the study.
#[derive(Clone, Debug, Serialize)]
pub struct RunRecord {
    #[serde(skip)]
    pub column: Column,
    pub case: String,
    pub scene: String,
    pub mode: String,
    pub seed: u64,
    pub dir: PathBuf,
    /// "pending" (not run), "ran", "kept" (resumed), "failed".
    pub status: String,
    pub error_message: Option<String>,
    pub wall_seconds: f64,
    pub simulated_time: f64,
    pub ended_by: Option<String>,
    /// sandpile.json, when the analysis gave one.
    #[serde(skip)]
    pub sandpile: Option<Value>,
}

/// Every (mode, case, seed) of the study, in the paper's column order.
pub fn plan(o: &StudyOptions) -> Vec<RunRecord> {
    let mut v = Vec::new();
    for mode in o.modes() {
        for c in &o.cases {
            for &seed in &o.seeds {
                let case = c.suffix();
                v.push(RunRecord {
                    column: *c,
                    scene: format!("{}-{case}", o.base()),
                    dir: o.out.join("runs").join(format!("{mode}-{case}-s{seed}")),
                    case,
                    mode: mode.into(),
                    seed,
                    status: "pending".into(),
                    error_message: None,
                    wall_seconds: f64::NAN,
                    simulated_time: f64::NAN,
                    ended_by: None,
                    sandpile: None,
                });
            }
        }
    }
    v
}

fn completed(dir: &Path) -> bool {
    read_json(&dir.join("summary.json")).is_some_and(|s| s["status"] == "completed")
}

fn read_json(p: &Path) -> Option<Value> {
    serde_json::from_str(&std::fs::read_to_string(p).ok()?).ok()
}

/// One run as a child `bridge run` of the variant, with the seed and the study's overrides.
fn run_child(exe: &Path, r: &RunRecord, sets: &[String], threads: usize) -> (i32, String) {
    let mut cmd = Command::new(exe);
    cmd.arg("--threads")
        .arg(threads.to_string())
        .arg("run")
        .arg(&r.scene)
        .arg(format!("--{}", r.mode))
        .args(["--no-record", "--overwrite", "--out"])
        .arg(&r.dir)
        .args(["--set", "output.vtk=false", "--set"])
        .arg(format!("pour.seed={}", r.seed));
    for s in sets {
        cmd.args(["--set", s]);
    }
    super::jobs::exit_and_stderr(&mut cmd, exe)
}

/// Reads a finished run's summary and sandpile.json, analysing the folder when the run did
/// not (a scene without the sandpile analysis, or a folder from an older run).
pub fn collect(r: &mut RunRecord) {
    if r.status == "pending" {
        // Not run (--report-only): nothing to read.
        return;
    }
    let Some(s) = read_json(&r.dir.join("summary.json")) else {
        r.status = "failed".into();
        r.error_message.get_or_insert("no summary.json".into());
        return;
    };
    r.wall_seconds = s["wall_seconds"].as_f64().unwrap_or(f64::NAN);
    r.simulated_time = s["simulated_time"].as_f64().unwrap_or(f64::NAN);
    r.ended_by = s["ended_by"].as_str().map(String::from);
    if s["status"] != "completed" {
        r.status = "failed".into();
        r.error_message = s["error"].as_str().map(String::from);
        return;
    }
    let path = r.dir.join("sandpile.json");
    if !path.exists() {
        let opts = crate::analysis::sandpile::Options::default();
        if let Err(e) = crate::analysis::sandpile::analyze_and_write(&r.dir, &r.dir, &opts) {
            r.error_message = Some(format!("analysis: {e}"));
        }
    }
    r.sandpile = read_json(&path);
    if r.sandpile.is_none() && r.error_message.is_none() {
        r.error_message = s["metrics"]["sandpile_error"].as_str().map(String::from);
    }
}

/// Runs (or resumes) the study and writes its report; returns the runs.
pub fn study(o: &StudyOptions) -> Result<Vec<RunRecord>, ReportError> {
    if o.cases.is_empty() || o.seeds.is_empty() {
        return Err(ReportError::Study(
            "nothing to run: give at least one case and one seed".into(),
        ));
    }
    let mut runs = plan(o);
    // Every scene is checked before anything runs: a bad --set fails at once.
    for r in &runs {
        let mut sets = o.sets.clone();
        sets.push(format!("pour.seed={}", r.seed));
        crate::scene::prepare(&r.scene, &sets).map_err(|e| ReportError::Scene {
            scene: r.scene.clone(),
            message: e.to_string().trim().to_string(),
        })?;
    }
    if o.resume {
        for r in runs.iter_mut().filter(|r| completed(&r.dir)) {
            r.status = "kept".into();
        }
    }
    if !o.report_only {
        run_pending(o, &mut runs)?;
    }
    for r in runs.iter_mut() {
        collect(r);
    }
    write::write(o, &runs)
        .map_err(|e| ReportError::io(format!("writing the report in {}", o.out.display()), e))?;
    Ok(runs)
}

/// The pending runs, `o.jobs` at a time, each a child `bridge run`.
fn run_pending(o: &StudyOptions, runs: &mut [RunRecord]) -> Result<(), ReportError> {
    let exe =
        std::env::current_exe().map_err(|e| ReportError::io("cannot find the bridge binary", e))?;
    let threads = super::jobs::threads_per_job(o.jobs);
    super::jobs::run_pending(runs, o.jobs, |r| {
        let (code, err) = run_child(&exe, r, &o.sets, threads);
        let word = if code == 0 { "done" } else { "FAILED" };
        eprintln!("study: {} {} seed {} {word}", r.mode, r.case, r.seed);
        (code, err)
    });
    Ok(())
}

impl super::jobs::ChildRun for RunRecord {
    fn status(&self) -> &str {
        &self.status
    }
    fn status_and_error(&mut self) -> (&mut String, &mut Option<String>) {
        (&mut self.status, &mut self.error_message)
    }
}

/// `dry-mono-mr0,wet-poly-mr01` (or `all`) to columns.
pub fn parse_cases(s: &str) -> Result<Vec<Column>, ArgError> {
    if s.trim() == "all" {
        return Ok(Column::ALL.to_vec());
    }
    s.split(',')
        .map(|x| {
            let x = x.trim();
            Column::ALL
                .iter()
                .copied()
                .find(|c| c.suffix() == x)
                .ok_or_else(|| {
                    let known: Vec<String> = Column::ALL.iter().map(Column::suffix).collect();
                    ArgError::UnknownCase {
                        case: x.into(),
                        known: known.join(", "),
                    }
                })
        })
        .collect()
}
