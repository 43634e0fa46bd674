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

use std::path::{Path, PathBuf};
use std::process::Command;

use serde::Serialize;
use serde_json::Value;

mod write;

use super::{ArgError, ReportError, RunDir};
use write::write;

#[derive(Clone, Debug, PartialEq, Eq, clap::ValueEnum, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SweepMode {
    Native,
    External,
    Both,
}

#[derive(Clone, Debug, PartialEq, Eq, clap::ValueEnum, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Reference {
    Analytic,
    Finest,
    /// Sandpiles: the Table 2 quantities against the stiffest run ([`super::sweep_sandpile`]).
    Stiffest,
}

/// `--vary PATH=v1,v2,...`: values split at the commas outside brackets, so
/// `fluid.cells=[20,10,30],[10,5,15]` has two values.
#[derive(Clone, Debug, Serialize)]
pub struct Vary {
    pub path: String,
    pub values: Vec<String>,
}

impl std::str::FromStr for Vary {
    type Err = ArgError;
    fn from_str(s: &str) -> Result<Self, ArgError> {
        let (path, list) = s
            .split_once('=')
            .ok_or_else(|| ArgError::NotPathValues(s.into()))?;
        let mut values = Vec::new();
        let (mut depth, mut cur) = (0i32, String::new());
        for c in list.chars() {
            match c {
                '[' | '{' => depth += 1,
                ']' | '}' => depth -= 1,
                _ => {}
            }
            if c == ',' && depth == 0 {
                values.push(std::mem::take(&mut cur));
            } else {
                cur.push(c);
            }
        }
        values.push(cur);
        let values: Vec<String> = values.into_iter().map(|v| v.trim().to_string()).collect();
        if path.trim().is_empty() || values.iter().any(|v| v.is_empty()) {
            return Err(ArgError::EmptyPathOrValue(s.into()));
        }
        let v = Vary {
            path: path.trim().into(),
            values,
        };
        for x in &v.values {
            v.assignments(x)?;
        }
        Ok(v)
    }
}

impl Vary {
    /// The paths this varies together: `a+b+c` links three paths, whose values are arrays
    /// `[va,vb,vc]` (e.g. a Young's modulus, the wall's, and the time step it allows).
    pub fn paths(&self) -> Vec<&str> {
        self.path.split('+').map(str::trim).collect()
    }

    /// The `--set` assignments of one value.
    pub fn assignments(&self, value: &str) -> Result<Vec<(String, String)>, ArgError> {
        let paths = self.paths();
        if paths.len() == 1 {
            return Ok(vec![(self.path.clone(), value.to_string())]);
        }
        let items = match serde_json::from_str::<Value>(value) {
            Ok(Value::Array(a)) if a.len() == paths.len() => a,
            _ => {
                return Err(ArgError::LinkedValue {
                    path: self.path.clone(),
                    n: paths.len(),
                    value: value.into(),
                })
            }
        };
        Ok(paths
            .iter()
            .zip(items)
            .map(|(p, x)| {
                let text = match x {
                    Value::String(s) => s,
                    other => other.to_string(),
                };
                (p.to_string(), text)
            })
            .collect())
    }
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

/// Every combination of the varied values, the first path slowest; a linked vary gives
/// all its paths' assignments at each of its values.
pub fn grid(vary: &[Vary]) -> Vec<Vec<(String, String)>> {
    let mut g: Vec<Vec<(String, String)>> = vec![Vec::new()];
    for v in vary {
        g = g
            .into_iter()
            .flat_map(|p| {
                v.values.iter().map(move |x| {
                    let mut q = p.clone();
                    q.extend(v.assignments(x).unwrap_or_default());
                    q
                })
            })
            .collect();
    }
    g
}

/// `path=value` of each varied setting (the first path of a linked vary stands for it).
fn label_with(settings: &[(String, String)], followers: &[&str]) -> String {
    settings
        .iter()
        .filter(|(p, _)| !followers.contains(&p.as_str()))
        .map(|(p, v)| format!("{}={v}", p.rsplit('.').next().unwrap_or(p)))
        .collect::<Vec<_>>()
        .join(" ")
}

/// The paths of linked varies after their first.
pub fn followers(vary: &[Vary]) -> Vec<&str> {
    vary.iter()
        .flat_map(|v| v.paths().into_iter().skip(1))
        .collect()
}

fn safe(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '.' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// The indices of the Pareto-optimal points among `(cost, error)` (finite ones only).
pub fn pareto_front(points: &[(f64, f64)]) -> Vec<usize> {
    (0..points.len())
        .filter(|&i| {
            let (ci, ei) = points[i];
            ci.is_finite()
                && ei.is_finite()
                && !points.iter().enumerate().any(|(j, &(cj, ej))| {
                    j != i
                        && cj.is_finite()
                        && ej.is_finite()
                        && cj <= ci
                        && ej <= ei
                        && (cj < ci || ej < ei)
                })
        })
        .collect()
}

/// Settling: the run's terminal velocity against the terminal velocity of the same drag law
/// in unbounded still water (void fraction 1), which depends on neither the cells nor the
/// void fraction method: (|v - v_free|, |v - v_free|, |v / v_free - 1|).
fn free_fluid_error(r: &RunDir) -> Option<(f64, f64, f64)> {
    use native_solver::coupling::drag::FluidAt;
    let v = r.metric("terminal_velocity")?;
    let scene = crate::scene::from_value(r.scene.clone()).ok()?;
    let id = r.scene["analysis"]["particle"].as_u64()?;
    (r.scene["analysis"]["type"] == "settling").then_some(())?;
    let p = scene.particles.iter().find(|p| p.id == id)?;
    let rho_p = scene.materials.get(&p.material)?.density;
    let f = crate::scene::solver::build_fluid(&scene)?;
    let w = f.fluid.water.or(f.fluid.air)?;
    let at = FluidAt {
        density: w.density,
        viscosity: w.viscosity,
        eps: 1.0,
    };
    let g = scene.gravity.iter().map(|x| x * x).sum::<f64>().sqrt();
    let ut = native_solver::coupling::single_particle::terminal_velocity(
        f.coupling.drag,
        &at,
        rho_p,
        p.diameter,
        g,
    );
    Some(((v - ut).abs(), (v - ut).abs(), (v / ut - 1.0).abs()))
}

fn analytic_error(summary: &Value) -> Result<f64, ReportError> {
    let m = &summary["metrics"];
    if let (Some(v), Some(r)) = (
        m["terminal_velocity"].as_f64(),
        m["terminal_velocity_reference"].as_f64(),
    ) {
        return Ok((v / r - 1.0).abs());
    }
    if let Some(r) = m["terzaghi_rms"].as_f64() {
        return Ok(r);
    }
    Err(ReportError::Missing("no analytic error in summary.json: the settling analysis gives one when the run and its reference both cross the steady window, consolidation when it finishes (or use --reference finest)".into()))
}

/// Runs one grid point as a child `bridge run`.
/// Whether `--resume` can keep the run in `dir`: a completed run of the same scene and
/// settings. A folder with no run (or one cut off) is run again; a summary.json that does
/// not parse, or a completed run of another scene, is an error: `--resume` would otherwise
/// mix foreign results into the sweep.
fn resumable(dir: &Path, expected: Option<&Value>) -> Result<bool, ReportError> {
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
    match cmd.output() {
        Ok(out) => (
            out.status.code().unwrap_or(-1),
            String::from_utf8_lossy(&out.stderr).trim().to_string(),
        ),
        Err(e) => (-1, format!("cannot start {}: {e}", exe.display())),
    }
}

pub fn sweep(o: &SweepOptions) -> Result<Vec<Point>, ReportError> {
    if o.vary.is_empty() {
        return Err(ReportError::Sweep(
            "nothing to sweep: give at least one --vary PATH=v1,v2".into(),
        ));
    }
    // Check every grid point's scene before running anything: the invalid ones (an
    // unstable coupling interval on fine cells, say) are reported and skipped.
    let g = grid(&o.vary);
    let mut invalid = Vec::new();
    // The scene.json each point's run writes (run_point sets output.vtk=false first).
    let mut expected: Vec<Option<Value>> = Vec::new();
    for settings in &g {
        let mut sets = vec!["output.vtk=false".to_string()];
        sets.extend(o.sets.iter().cloned());
        sets.extend(settings.iter().map(|(p, v)| format!("{p}={v}")));
        let prepared = crate::scene::prepare(&o.scene, &sets);
        expected.push(
            prepared
                .as_ref()
                .ok()
                .and_then(|(sc, _)| serde_json::to_value(sc).ok()),
        );
        invalid.push(
            prepared
                .err()
                .map(|e| e.to_string().trim().replace('\n', " ")),
        );
    }
    if invalid.iter().all(Option::is_some) {
        return Err(ReportError::Sweep(format!(
            "no valid scene in the grid: {}",
            invalid[0].clone().unwrap_or_default()
        )));
    }
    let exe =
        std::env::current_exe().map_err(|e| ReportError::io("cannot find the bridge binary", e))?;
    let modes: Vec<bool> = match o.mode {
        SweepMode::Native => vec![false],
        SweepMode::External => vec![true],
        SweepMode::Both => vec![false, true],
    };
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let jobs = o.jobs.max(1);
    let threads = (cores / jobs).max(1);
    let follow = followers(&o.vary);
    let label = |s: &[(String, String)]| label_with(s, &follow);
    let mut points: Vec<Point> = Vec::new();
    for &external in &modes {
        for (k, settings) in g.iter().enumerate() {
            let mode = if external { "external" } else { "native" };
            points.push(Point {
                label: if modes.len() > 1 {
                    format!("{mode} {}", label(settings))
                } else {
                    label(settings)
                },
                mode: mode.into(),
                settings: settings.clone(),
                dir: o
                    .out
                    .join("runs")
                    .join(format!("{mode}-{k:02}-{}", safe(&label(settings)))),
                status: if invalid[k].is_some() {
                    "invalid".into()
                } else {
                    "pending".into()
                },
                error_message: invalid[k].clone(),
                wall_seconds: f64::NAN,
                error: f64::NAN,
                pareto: false,
                metrics: Value::Null,
                analytic: Vec::new(),
            });
        }
    }
    if o.resume {
        let n = g.len();
        for (k, p) in points.iter_mut().enumerate() {
            if p.status == "pending" && resumable(&p.dir, expected[k % n].as_ref())? {
                p.status = "ran".into();
            }
        }
    }
    // External mode: one run first; if it cannot run the scene, say so and stop.
    if let Some(first) = points
        .iter()
        .position(|p| p.mode == "external" && p.status == "pending")
    {
        let p = &points[first];
        let (code, err) = run_point(&exe, o, &p.settings, true, &p.dir, threads);
        if code != 0 {
            return Err(ReportError::Sweep(format!(
                "external mode cannot run {} yet (`bridge run --external` failed): {}",
                o.scene,
                err.lines().last().unwrap_or("")
            )));
        }
        points[first].status = "ran".into();
    }
    // The rest, `jobs` at a time.
    let todo: Vec<usize> = (0..points.len())
        .filter(|&k| points[k].status == "pending")
        .collect();
    let results: std::sync::Mutex<Vec<(usize, i32, String)>> = Default::default();
    let next = std::sync::atomic::AtomicUsize::new(0);
    std::thread::scope(|s| {
        for _ in 0..jobs.min(todo.len().max(1)) {
            s.spawn(|| loop {
                let i = next.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
                let Some(&k) = todo.get(i) else { break };
                let p = &points[k];
                let (code, err) =
                    run_point(&exe, o, &p.settings, p.mode == "external", &p.dir, threads);
                eprintln!(
                    "sweep: {} {}",
                    p.label,
                    if code == 0 { "done" } else { "FAILED" }
                );
                results.lock().expect("lock").push((k, code, err));
            });
        }
    });
    for (k, code, err) in results.into_inner().expect("lock") {
        points[k].status = if code == 0 {
            "ran".into()
        } else {
            "failed".into()
        };
        if code != 0 {
            points[k].error_message = err.lines().last().map(String::from);
        }
    }
    // Cost and error.
    let mut runs: Vec<Option<RunDir>> = Vec::new();
    for p in points.iter_mut() {
        if p.status == "invalid" {
            runs.push(None);
            continue;
        }
        let r = RunDir::open(&p.dir).ok();
        if let Some(r) = &r {
            p.wall_seconds = r.summary["wall_seconds"].as_f64().unwrap_or(f64::NAN);
            p.metrics = r.summary["metrics"].clone();
            if r.summary["status"] != "completed" {
                p.status = "failed".into();
                p.error_message = r.summary["error"].as_str().map(String::from);
            }
        }
        runs.push(r);
    }
    match o.reference {
        Reference::Analytic => {
            for (p, r) in points.iter_mut().zip(&runs) {
                if let (Some(r), "ran") = (r, p.status.as_str()) {
                    match analytic_error(&r.summary) {
                        Ok(e) => p.error = e,
                        Err(e) => p.error_message = Some(e.to_string()),
                    }
                    if let Some(e) = free_fluid_error(r) {
                        p.analytic
                            .push(("free_fluid_terminal_velocity".into(), e.0, e.1, e.2));
                    }
                    if let Ok((diffs, _)) = super::compare::analytic(r) {
                        p.analytic.extend(
                            diffs
                                .into_iter()
                                .map(|d| (d.quantity, d.max_abs, d.rms_abs, d.max_rel)),
                        );
                    }
                }
            }
        }
        Reference::Stiffest => super::sweep_sandpile::errors(&mut points, &runs),
        Reference::Finest => {
            let finest = (0..points.len())
                .filter(|&k| points[k].status == "ran")
                .max_by(|&a, &b| points[a].wall_seconds.total_cmp(&points[b].wall_seconds))
                .ok_or_else(|| ReportError::Sweep("no run completed".into()))?;
            let fr = runs[finest].as_ref().expect("ran");
            for k in 0..points.len() {
                if points[k].status != "ran" {
                    continue;
                }
                let (diffs, _) = super::compare::runs(runs[k].as_ref().expect("ran"), fr);
                points[k].error = diffs
                    .iter()
                    .filter(|d| d.quantity.starts_with("trace."))
                    .map(|d| d.rms_rel)
                    .fold(0.0, f64::max);
            }
        }
    }
    let costs: Vec<(f64, f64)> = points.iter().map(|p| (p.wall_seconds, p.error)).collect();
    for k in pareto_front(&costs) {
        points[k].pareto = true;
    }
    write(o, &points)?;
    Ok(points)
}
