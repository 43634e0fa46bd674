//! `bridge sweep`: runs a grid of settings of one scene, measures each run's wall time and
//! its error against a reference, and marks the Pareto-optimal settings (no other run is
//! both as fast and as accurate, and better in one).
//!
//! Every grid point is a `bridge run` of its own (a child process of the same binary, with
//! `--set PATH=VALUE` for each varied path, `--no-record` and `output.vtk=false`, so the wall
//! time is the solver's, not the outputs'). Cost: the run's `wall_seconds` (summary.json).
//! Error:
//! - `--reference analytic` (default): settling, |terminal_velocity /
//!   terminal_velocity_reference - 1|; consolidation, `terzaghi_rms` (RMS of U - U_Terzaghi
//!   over 0 <= Tv <= 2);
//! - `--reference finest`: against the most expensive run of the grid (largest wall time),
//!   the largest `rms_rel` of the `trace.*` quantities of [`super::compare::runs`];
//! - `--reference stiffest` (sandpiles): the Table 2 quantities against the stiffest run with
//!   the same other settings ([`super::sweep_sandpile`]).
//!
//! `--vary a+b=[va,vb],[va2,vb2]` varies linked paths together (a modulus and the time step
//! it allows, a particle count and the panel that holds it).

use std::path::PathBuf;

use serde::Serialize;
use serde_json::Value;

mod errors;
mod runner;
mod vary;
mod write;

use super::{ReportError, RunDir};
pub use errors::pareto_front;
use vary::{dir_label, label_with, safe};
pub use vary::{followers, grid, Vary};
use write::write;

#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SweepMode {
    Native,
    External,
    Both,
}

#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Reference {
    Analytic,
    Finest,
    /// Sandpiles: the Table 2 quantities against the stiffest run ([`super::sweep_sandpile`]).
    Stiffest,
}

#[derive(Clone, Debug, Serialize)]
pub struct Point {
    pub label: String,
    pub mode: String,
    pub settings: Vec<(String, String)>,
    pub dir: PathBuf,
    pub status: String,
    pub error_message: Option<String>,
    pub wall_seconds: f64,
    pub error: f64,
    pub pareto: bool,
    pub metrics: Value,
    /// With `--reference analytic`: (quantity, max_abs, rms_abs, max_rel) of every
    /// `analytic.*` quantity of `bridge compare --analytic` on the run.
    pub analytic: Vec<(String, f64, f64, f64)>,
}

pub struct SweepOptions {
    pub scene: String,
    pub vary: Vec<Vary>,
    pub sets: Vec<String>,
    pub mode: SweepMode,
    pub reference: Reference,
    pub jobs: usize,
    pub out: PathBuf,
    /// Record every run (run.mcap with the fluid fields at outputs): the consolidation
    /// isochrones need it; the cost then includes the recording.
    pub record: bool,
    /// Keep the grid points whose run folder already holds a completed run (same label).
    pub resume: bool,
}

/// Runs the grid, measures each run and writes sweep.csv, sweep.json and the report.
pub fn sweep(o: &SweepOptions) -> Result<Vec<Point>, ReportError> {
    if o.vary.is_empty() {
        return Err(ReportError::Sweep(
            "nothing to sweep: give at least one --vary PATH=v1,v2".into(),
        ));
    }
    let g = grid(&o.vary);
    let checked = check_grid(o, &g);
    if checked.iter().all(|c| c.is_err()) {
        let first = checked[0].clone().err().unwrap_or_default();
        return Err(ReportError::Sweep(format!(
            "no valid scene in the grid: {first}"
        )));
    }
    let exe =
        std::env::current_exe().map_err(|e| ReportError::io("cannot find the bridge binary", e))?;
    let mut points = plan(o, &g, &checked);
    if o.resume {
        let n = g.len();
        for (k, p) in points.iter_mut().enumerate() {
            let expected = checked[k % n].as_ref().ok().and_then(Option::as_ref);
            if p.status == "pending" && runner::resumable(&p.dir, expected)? {
                p.status = "ran".into();
            }
        }
    }
    let threads = super::jobs::threads_per_job(o.jobs);
    runner::first_external(&exe, o, &mut points, threads)?;
    runner::run_pending(&exe, o, &mut points, threads);
    let runs = measure(&mut points);
    match o.reference {
        Reference::Analytic => errors::analytic(&mut points, &runs),
        Reference::Stiffest => super::sweep_sandpile::errors(&mut points, &runs),
        Reference::Finest => errors::finest(&mut points, &runs)?,
    }
    let costs: Vec<(f64, f64)> = points.iter().map(|p| (p.wall_seconds, p.error)).collect();
    for k in pareto_front(&costs) {
        points[k].pareto = true;
    }
    write(o, &points)?;
    Ok(points)
}

/// Each grid point's scene checked before anything runs: the scene.json its run will write
/// (`None` if it does not serialise), or why it is invalid (an unstable coupling interval
/// on fine cells, say): such points are reported and skipped.
fn check_grid(o: &SweepOptions, g: &[Vec<(String, String)>]) -> Vec<Result<Option<Value>, String>> {
    g.iter()
        .map(|settings| {
            // runner::run_point sets output.vtk=false first.
            let mut sets = vec!["output.vtk=false".to_string()];
            sets.extend(o.sets.iter().cloned());
            sets.extend(settings.iter().map(|(p, v)| format!("{p}={v}")));
            match crate::scene::prepare(&o.scene, &sets) {
                Ok((sc, _)) => Ok(serde_json::to_value(&sc).ok()),
                Err(e) => Err(e.to_string().trim().replace('\n', " ")),
            }
        })
        .collect()
}

/// One point per mode and grid point, in that order, pending or invalid.
fn plan(
    o: &SweepOptions,
    g: &[Vec<(String, String)>],
    checked: &[Result<Option<Value>, String>],
) -> Vec<Point> {
    let modes: &[&str] = match o.mode {
        SweepMode::Native => &["native"],
        SweepMode::External => &["external"],
        SweepMode::Both => &["native", "external"],
    };
    let follow = followers(&o.vary);
    let mut points = Vec::new();
    for &mode in modes {
        for (k, settings) in g.iter().enumerate() {
            let label = label_with(settings, &follow);
            let folder = dir_label(settings, &follow);
            let invalid = checked[k].clone().err();
            points.push(Point {
                label: if modes.len() > 1 {
                    format!("{mode} {label}")
                } else {
                    label.clone()
                },
                mode: mode.into(),
                settings: settings.clone(),
                dir: o
                    .out
                    .join("runs")
                    .join(format!("{mode}-{k:02}-{}", safe(&folder))),
                status: if invalid.is_some() {
                    "invalid"
                } else {
                    "pending"
                }
                .into(),
                error_message: invalid,
                wall_seconds: f64::NAN,
                error: f64::NAN,
                pareto: false,
                metrics: Value::Null,
                analytic: Vec::new(),
            });
        }
    }
    points
}

/// Each point's wall time and metrics from its run folder; a run that did not complete is
/// marked failed with its error.
fn measure(points: &mut [Point]) -> Vec<Option<RunDir>> {
    points
        .iter_mut()
        .map(|p| {
            if p.status == "invalid" {
                return None;
            }
            let r = RunDir::open(&p.dir).ok()?;
            p.wall_seconds = r.summary["wall_seconds"].as_f64().unwrap_or(f64::NAN);
            p.metrics = r.summary["metrics"].clone();
            if r.summary["status"] != "completed" {
                p.status = "failed".into();
                p.error_message = r.summary["error"].as_str().map(String::from);
            }
            Some(r)
        })
        .collect()
}
