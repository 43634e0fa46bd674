//! `bridge compare`: two runs of a scene aligned in time, or one run against the scene's
//! analytical solution.
//!
//! Every quantity is a list of aligned samples (x, a, b): x is the time (s) or Tv, a the value
//! in the first run, b in the second run or the analytical solution (the second run is
//! interpolated linearly at the first run's times; samples outside its time range are left
//! out). Per quantity: `max_abs` = max |a - b|, `rms_abs` = sqrt(mean (a - b)^2), and relative
//! to the quantity's scale, the largest |a| or |b| over the samples (shared by a velocity's
//! three components, and by the pressures of all probes: [`scales`]):
//! `max_rel` = max_abs / scale, `rms_rel` = rms_abs / scale; `at` is the x of the largest
//! difference. Quantities: `trace.ID.{x,y,z,vx,vy,vz}` for the particle ids both traced,
//! `probe.NAME.{ux,uy,uz,p,p_rgh,alpha,voidfraction}` for common probes, `metric.NAME` for the
//! numeric metrics of both summaries (timings left out), and with `--analytic`
//! `analytic.*` (see [`analytic`]).
//!
//! About 420 lines: the quantity matching (`runs`, `aligned`, `diff`), the tolerances and the
//! report's assembly belong together; the analytic comparison and the verdict are modules.

use std::path::Path;

use serde::Serialize;
use serde_json::{json, Value};

mod analytic;
mod scales;
mod verdict;

pub use analytic::analytic;

use super::plot::{self, Series, Style};
use super::{glob, interpolate, ArgError, Report, ReportError, RunDir};

/// A plot: file stem, title, SVG text.
pub type Plot = (String, String, String);

#[derive(Clone, Debug, Serialize)]
pub struct Diff {
    pub quantity: String,
    /// "time", "Tv" or "scalar".
    pub axis: String,
    pub samples: usize,
    pub max_abs: f64,
    pub rms_abs: f64,
    pub max_rel: f64,
    pub rms_rel: f64,
    pub scale: f64,
    /// Where the largest difference is (None for scalars).
    pub at: Option<f64>,
    pub a_at: f64,
    pub b_at: f64,
}

pub fn diff(quantity: &str, axis: &str, pairs: &[(f64, f64, f64)]) -> Option<Diff> {
    let pairs: Vec<&(f64, f64, f64)> = pairs
        .iter()
        .filter(|p| p.1.is_finite() && p.2.is_finite())
        .collect();
    if pairs.is_empty() {
        return None;
    }
    let mut worst = pairs[0];
    let mut max_abs: f64 = -1.0;
    let mut sum = 0.0;
    for p in &pairs {
        let d = (p.1 - p.2).abs();
        sum += d * d;
        if d > max_abs {
            max_abs = d;
            worst = p;
        }
    }
    let rms_abs = (sum / pairs.len() as f64).sqrt();
    let scale = pairs
        .iter()
        .map(|p| p.1.abs().max(p.2.abs()))
        .fold(0.0, f64::max);
    let rel = |x: f64| {
        if x == 0.0 {
            0.0
        } else if scale > 0.0 {
            x / scale
        } else {
            f64::INFINITY
        }
    };
    Some(Diff {
        quantity: quantity.into(),
        axis: axis.into(),
        samples: pairs.len(),
        max_abs,
        rms_abs,
        max_rel: rel(max_abs),
        rms_rel: rel(rms_abs),
        scale,
        at: (axis != "scalar").then_some(worst.0),
        a_at: worst.1,
        b_at: worst.2,
    })
}

pub(super) fn aligned(a: &[(f64, f64)], b: &[(f64, f64)]) -> Vec<(f64, f64, f64)> {
    a.iter()
        .filter_map(|&(t, v)| interpolate(b, t).map(|w| (t, v, w)))
        .collect()
}

/// A tolerance `QUANTITY=REL` (QUANTITY may hold `*`), checked against max_rel.
#[derive(Clone, Debug, Serialize)]
pub struct Tolerance {
    pub quantity: String,
    pub max_rel: f64,
}

impl std::str::FromStr for Tolerance {
    type Err = ArgError;
    fn from_str(s: &str) -> Result<Self, ArgError> {
        let (q, v) = s
            .split_once('=')
            .ok_or_else(|| ArgError::NotQuantityRel(s.into()))?;
        let max_rel: f64 = v
            .trim()
            .parse()
            .map_err(|_| ArgError::NotANumber(v.into()))?;
        if max_rel.is_nan() || max_rel < 0.0 {
            return Err(ArgError::NegativeTolerance(v.into()));
        }
        Ok(Tolerance {
            quantity: q.trim().into(),
            max_rel,
        })
    }
}

#[derive(Clone, Debug, Serialize)]
pub struct ToleranceResult {
    pub quantity: String,
    pub max_rel_allowed: f64,
    pub worst_quantity: String,
    pub worst_max_rel: f64,
    pub passed: bool,
}

pub struct Comparison {
    pub json: Value,
    pub passed: bool,
    pub diffs: Vec<Diff>,
}

/// Two runs of the same scene.
pub fn runs(a: &RunDir, b: &RunDir) -> (Vec<Diff>, Vec<Plot>) {
    let (la, lb) = verdict::run_names(a, b);
    runs_named(a, b, &la, &lb)
}

/// [`runs`] with the names the plots give the two runs.
pub fn runs_named(a: &RunDir, b: &RunDir, la: &str, lb: &str) -> (Vec<Diff>, Vec<Plot>) {
    let mut diffs = Vec::new();
    for (id, fa) in &a.trace {
        let Some(fb) = b.trace.get(id) else { continue };
        for (field, sa) in fa {
            if let Some(sb) = fb.get(field) {
                diffs.extend(diff(
                    &format!("trace.{id}.{field}"),
                    "time",
                    &aligned(sa, sb),
                ));
            }
        }
    }
    for (name, fa) in &a.probes {
        let Some(fb) = b.probes.get(name) else {
            continue;
        };
        for (field, sa) in fa {
            if let Some(sb) = fb.get(field) {
                diffs.extend(diff(
                    &format!("probe.{name}.{field}"),
                    "time",
                    &aligned(sa, sb),
                ));
            }
        }
    }
    if let (Some(ma), Some(mb)) = (
        a.summary["metrics"].as_object(),
        b.summary["metrics"].as_object(),
    ) {
        for (k, va) in ma {
            if k.starts_with("seconds_") {
                continue;
            }
            if let (Some(x), Some(y)) = (va.as_f64(), mb.get(k).and_then(Value::as_f64)) {
                diffs.extend(diff(&format!("metric.{k}"), "scalar", &[(f64::NAN, x, y)]));
            }
        }
    }
    scales::share(&mut diffs);
    let mut plots = Vec::new();
    for id in a.trace.keys().filter(|id| b.trace.contains_key(id)).take(3) {
        for (field, label) in [("z", "z (m)"), ("vz", "vz (m/s)")] {
            let (Some(sa), Some(sb)) = (a.trace[id].get(field), b.trace[id].get(field)) else {
                continue;
            };
            let series = pair(la, sa, lb, sb);
            let title = format!("particle {id}: {field} against time");
            if let Ok(svg) = plot::lines(&title, "t (s)", label, &series) {
                plots.push((format!("trace_{id}_{field}"), title, svg));
            }
        }
    }
    for name in a
        .probes
        .keys()
        .filter(|n| b.probes.contains_key(*n))
        .take(3)
    {
        let (Some(sa), Some(sb)) = (a.probes[name].get("uz"), b.probes[name].get("uz")) else {
            continue;
        };
        let series = pair(la, sa, lb, sb);
        let title = format!("fluid velocity uz at probe {name}");
        if let Ok(svg) = plot::lines(&title, "t (s)", "uz (m/s)", &series) {
            plots.push((format!("probe_{name}_uz"), title, svg));
        }
    }
    (diffs, plots)
}

/// The first run as a line and the second dashed, for one quantity.
fn pair(la: &str, sa: &[(f64, f64)], lb: &str, sb: &[(f64, f64)]) -> [Series; 2] {
    [
        Series {
            name: la.into(),
            points: sa.to_vec(),
            style: Style::Line,
            colour: None,
        },
        Series {
            name: lb.into(),
            points: sb.to_vec(),
            style: Style::Dashed,
            colour: None,
        },
    ]
}

/// Checks the tolerances; Err for a pattern that matches no quantity.
pub fn check(
    diffs: &[Diff],
    tolerances: &[Tolerance],
) -> Result<Vec<ToleranceResult>, ReportError> {
    tolerances
        .iter()
        .map(|t| {
            let matched: Vec<&Diff> = diffs
                .iter()
                .filter(|d| glob(&t.quantity, &d.quantity))
                .collect();
            let worst = matched
                .iter()
                .max_by(|a, b| a.max_rel.total_cmp(&b.max_rel))
                .ok_or_else(|| ReportError::NoQuantityMatches(t.quantity.clone()))?;
            Ok(ToleranceResult {
                quantity: t.quantity.clone(),
                max_rel_allowed: t.max_rel,
                worst_quantity: worst.quantity.clone(),
                worst_max_rel: worst.max_rel,
                passed: worst.max_rel <= t.max_rel,
            })
        })
        .collect()
}

/// The quantities and plots of a comparison, and the sandpile's Table 2 where both runs
/// are sandpiles.
struct Gathered {
    diffs: Vec<Diff>,
    plots: Vec<Plot>,
    sandpile_table: Option<ReportTable>,
}

/// A report table: its title, header and rows.
type ReportTable = (String, Vec<String>, Vec<Vec<String>>);

fn gather(ra: &RunDir, rb: Option<&RunDir>, la: &str, lb: &str) -> Result<Gathered, ReportError> {
    let (mut diffs, mut plots) = match rb {
        Some(rb) => runs_named(ra, rb, la, lb),
        None => analytic(ra)?,
    };
    let mut sandpile_table = None;
    if let Some(r) = rb.and_then(|rb| super::compare_sandpile::compare(ra, rb, la, lb)) {
        let (d, t, p) = r?;
        diffs.extend(d);
        plots.extend(p);
        sandpile_table = Some(t);
    }
    if diffs.is_empty() {
        return Err(ReportError::Missing(
            "nothing to compare: no common traced particles, probes or metrics".into(),
        ));
    }
    Ok(Gathered {
        diffs,
        plots,
        sandpile_table,
    })
}

/// Runs the comparison and writes report.html, report.md and comparison.json into `out`.
pub fn compare(
    a: &Path,
    b: Option<&Path>,
    tolerances: &[Tolerance],
    out: &Path,
) -> Result<Comparison, ReportError> {
    let ra = RunDir::open(a)?;
    let rb = b.map(RunDir::open).transpose()?;
    let (la, lb) = match &rb {
        Some(rb) => verdict::run_names(&ra, rb),
        None => (verdict::run_name(&ra), "analytical solution".to_string()),
    };
    let Gathered {
        diffs,
        plots,
        sandpile_table,
    } = gather(&ra, rb.as_ref(), &la, &lb)?;
    let checks = check(&diffs, tolerances)?;
    let passed = checks.iter().all(|c| c.passed);
    let label_b = b.map_or("analytical solution".to_string(), |p| {
        p.display().to_string()
    });
    let mut warnings = Vec::new();
    if let Some(rb) = &rb {
        if rb.name() != ra.name() {
            warnings.push(format!(
                "the runs are of different scenes: {} and {}",
                ra.name(),
                rb.name()
            ));
        }
    }
    let json = json!({
        "scene": ra.name(),
        "run_a": a.display().to_string(),
        "run_b": label_b,
        "name_a": la,
        "name_b": lb,
        "mode": if rb.is_some() { "runs" } else { "analytic" },
        "wall_seconds_a": ra.summary["wall_seconds"],
        "wall_seconds_b": rb.as_ref().map(|r| r.summary["wall_seconds"].clone()),
        "definitions": "max_abs = max |a-b|, rms_abs = sqrt(mean (a-b)^2), max_rel/rms_rel = the same over the largest |a| or |b|; at = time or Tv of the largest difference",
        "warnings": warnings,
        "quantities": diffs,
        "tolerances": checks,
        "passed": passed,
    });
    std::fs::create_dir_all(out)
        .map_err(|e| ReportError::io(format!("cannot create {}", out.display()), e))?;
    let text = serde_json::to_string_pretty(&json).expect("serialises");
    let path = out.join("comparison.json");
    crate::output::write_atomic(&path, text.as_bytes())
        .map_err(|e| ReportError::io(format!("writing {}", path.display()), e))?;
    let names = Names {
        scene: ra.name(),
        a: a.display().to_string(),
        b: rb.is_some().then_some(label_b),
        la,
        lb,
    };
    let parts = (diffs.as_slice(), plots, sandpile_table);
    write_report(&names, &checks, warnings, parts, out)?;
    Ok(Comparison {
        json,
        passed,
        diffs,
    })
}

/// Who is compared: the scene, run a's folder, run b's (none against the analytical
/// solution) and the names the report gives them.
struct Names {
    scene: String,
    a: String,
    b: Option<String>,
    la: String,
    lb: String,
}

/// report.html and report.md: the verdict, the introduction, the tables and the plots.
fn write_report(
    n: &Names,
    checks: &[ToleranceResult],
    warnings: Vec<String>,
    (diffs, plots, sandpile_table): (&[Diff], Vec<Plot>, Option<ReportTable>),
    out: &Path,
) -> Result<(), ReportError> {
    let (la, lb) = (&n.la, &n.lb);
    let mut intro = vec![
        format!("{la}: {}", n.a),
        format!("{lb}: {}", n.b.as_deref().unwrap_or("the scene's reference (see docs/reports.md)")),
        format!("Differences ({la}) - ({lb}) per quantity; relative ones are over the largest absolute value of the quantity in either (of the three components, for a velocity; of all probes, for a pressure). `at` is the time (s), Tv or depth z/H of the largest difference."),
    ];
    intro.extend(warnings);
    let title = if n.b.is_some() {
        format!("bridge compare: {} - {la} against {lb}", n.scene)
    } else {
        format!(
            "bridge compare: {} - {la} against its analytical solution",
            n.scene
        )
    };
    let mut tables = verdict::tables(checks, diffs, la, lb);
    // The sandpile's Table 2 quantities right after the tolerances.
    if let Some(sp) = sandpile_table {
        tables.insert(usize::from(!checks.is_empty()), sp);
    }
    Report {
        title,
        verdict: verdict::verdict(checks, diffs, la, lb),
        intro,
        tables,
        plots,
    }
    .write(out)
    .map_err(|e| ReportError::io(format!("writing the report in {}", out.display()), e))
}
