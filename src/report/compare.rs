//! `bridge compare`: two runs of a scene aligned in time, or one run against the scene's
//! analytical solution.
//!
//! Every quantity is a list of aligned samples (x, a, b): x is the time (s) or Tv, a the value
//! in the first run, b in the second run or the analytical solution (the second run is
//! interpolated linearly at the first run's times; samples outside its time range are left
//! out). Per quantity: `max_abs` = max |a - b|, `rms_abs` = sqrt(mean (a - b)^2), and relative
//! to the quantity's scale, the largest |a| or |b| over the samples:
//! `max_rel` = max_abs / scale, `rms_rel` = rms_abs / scale; `at` is the x of the largest
//! difference. Quantities: `trace.ID.{x,y,z,vx,vy,vz}` for the particle ids both traced,
//! `probe.NAME.{ux,uy,uz,p,p_rgh,alpha,voidfraction}` for common probes, `metric.NAME` for the
//! numeric metrics of both summaries (timings left out), and with `--analytic`
//! `analytic.*` (see [`analytic`]).

use std::collections::BTreeMap;
use std::path::Path;

use serde::Serialize;
use serde_json::{json, Value};

use super::plot::{self, Series, Style};
use super::{fmt, glob, interpolate, ArgError, Report, ReportError, RunDir};
use crate::analysis::terzaghi;
use crate::output::record::reader::{Message, ReadError, Recording};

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

fn aligned(a: &[(f64, f64)], b: &[(f64, f64)]) -> Vec<(f64, f64, f64)> {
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
    let mut plots = Vec::new();
    let (la, lb) = ("A", "B");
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

/// Run A as a line and run B dashed, for one quantity.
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

/// One run against the analytical solution of its scene's analysis.
/// - settling: `analytic.z`, `analytic.vz` of the analysed particle against the lone-particle
///   trajectory of `reference.csv`; `analytic.terminal_velocity` and
///   `analytic.water_entry_time` against their reference values (plots: Fig. 2a, 2b);
/// - consolidation: `analytic.U` (degree of consolidation of the top particle's settlement
///   against Terzaghi's U(Tv), 0 <= Tv <= 2, with the run's C_v, column height and time
///   origin), `analytic.final_settlement` against n F / k_n, and
///   `analytic.excess_pressure.PROBE`, the excess pore pressure over the surcharge at each
///   probe in the column against Terzaghi's isochrones for 0.01 <= Tv <= 2 (the series
///   is discontinuous at Tv = 0) (plots: Fig. 3a, 3b);
/// - impact: `analytic.impact_velocity`, `analytic.restitution` and `analytic.rebound_apex`
///   against free fall, the pair's restitution and the apex it implies.
pub fn analytic(a: &RunDir) -> Result<(Vec<Diff>, Vec<Plot>), ReportError> {
    let missing = |m: &str| ReportError::Missing(m.into());
    let an = &a.scene["analysis"];
    let id = an["particle"].as_u64().ok_or_else(|| {
        missing(
            "the scene has no analysis: --analytic needs the settling or consolidation analysis",
        )
    })?;
    let trace = a
        .trace
        .get(&id)
        .ok_or_else(|| missing(&format!("particle {id} is not in trace.csv")))?;
    let mut diffs = Vec::new();
    let mut plots = Vec::new();
    let scalar = |diffs: &mut Vec<Diff>, name: &str, sim: &str, reference: &str| {
        if let (Some(x), Some(y)) = (a.metric(sim), a.metric(reference)) {
            diffs.extend(diff(
                &format!("analytic.{name}"),
                "scalar",
                &[(f64::NAN, x, y)],
            ));
        }
    };
    match an["type"].as_str() {
        Some("settling") => {
            let r = super::Table::read(&a.dir.join("reference.csv"))?;
            let col = |n: &str| {
                r.col(n)
                    .ok_or_else(|| missing(&format!("reference.csv has no {n}")))
            };
            let (ct, cz, cw) = (col("time")?, col("z")?, col("vz")?);
            let rz: Vec<(f64, f64)> = (0..r.rows.len())
                .map(|k| (r.num(k, ct), r.num(k, cz)))
                .collect();
            let rw: Vec<(f64, f64)> = (0..r.rows.len())
                .map(|k| (r.num(k, ct), r.num(k, cw)))
                .collect();
            for (field, reference) in [("z", &rz), ("vz", &rw)] {
                if let Some(s) = trace.get(field) {
                    diffs.extend(diff(
                        &format!("analytic.{field}"),
                        "time",
                        &aligned(s, reference),
                    ));
                }
            }
            scalar(
                &mut diffs,
                "terminal_velocity",
                "terminal_velocity",
                "terminal_velocity_reference",
            );
            scalar(
                &mut diffs,
                "water_entry_time",
                "water_entry_time",
                "water_entry_time_reference",
            );
            if let Some(s) = trace.get("vz") {
                let series = [
                    Series {
                        name: "simulation".into(),
                        points: s.clone(),
                        style: Style::Points,
                        colour: None,
                    },
                    Series {
                        name: "analytical (lone particle)".into(),
                        points: rw.clone(),
                        style: Style::Line,
                        colour: None,
                    },
                ];
                let title = "Fig. 2a: particle velocity against time";
                plots.push((
                    "fig2a_velocity".into(),
                    title.into(),
                    plot::lines(title, "t (s)", "vz (m/s)", &series)?,
                ));
            }
            let series: Vec<Series> = a
                .probes
                .iter()
                .filter_map(|(n, f)| {
                    f.get("uz").map(|p| Series {
                        name: n.clone(),
                        points: p.clone(),
                        style: Style::Line,
                        colour: None,
                    })
                })
                .collect();
            if !series.is_empty() {
                let title = "Fig. 2b: fluid velocity at the probes";
                plots.push((
                    "fig2b_probes".into(),
                    title.into(),
                    plot::lines(title, "t (s)", "uz (m/s)", &series)?,
                ));
            }
        }
        Some("consolidation") => {
            let need = |k: &str| {
                a.metric(k).ok_or_else(|| {
                    missing(&format!(
                        "summary.json has no metric {k}: the consolidation analysis did not finish"
                    ))
                })
            };
            let (cv, h, shift) = (need("cv")?, need("column_height")?, need("time_shift")?);
            let p0 = an["surcharge"].as_f64().unwrap_or(1.0);
            let t_load = a.scene["loads"]
                .as_array()
                .and_then(|l| l.iter().find(|l| l["particle"].as_u64() == Some(id)))
                .and_then(|l| l["from"].as_f64())
                .ok_or_else(|| missing("the scene has no load on the analysed particle"))?;
            let z = trace
                .get("z")
                .ok_or_else(|| missing("trace.csv has no z"))?;
            let z0 = z
                .iter()
                .rfind(|s| s.0 <= t_load + 1e-12)
                .ok_or_else(|| missing("no sample before the load"))?
                .1;
            let z_end = z.last().map(|s| s.1).unwrap_or(z0);
            let settlement = z0 - z_end;
            let t0 = t_load + shift;
            let tv = |t: f64| cv * (t - t0) / (h * h);
            let u: Vec<(f64, f64, f64)> = z
                .iter()
                .filter(|s| s.0 >= t0 && tv(s.0) <= 2.0)
                .map(|s| (tv(s.0), (z0 - s.1) / settlement, terzaghi::degree(tv(s.0))))
                .collect();
            diffs.extend(diff("analytic.U", "Tv", &u));
            scalar(
                &mut diffs,
                "final_settlement",
                "final_settlement",
                "settlement_reference",
            );
            let log_u = |v: &[(f64, f64)]| {
                v.iter()
                    .filter(|p| p.0 > 0.0)
                    .map(|p| (p.0.log10(), p.1))
                    .collect::<Vec<_>>()
            };
            let sim: Vec<(f64, f64)> = u.iter().map(|p| (p.0, p.1)).collect();
            let theory: Vec<(f64, f64)> = (0..=400)
                .map(|k| {
                    let tv = 10f64.powf(-3.0 + 3.3 * k as f64 / 400.0);
                    (tv, terzaghi::degree(tv))
                })
                .collect();
            let title = "Fig. 3a: degree of consolidation against Tv";
            plots.push((
                "fig3a_consolidation".into(),
                title.into(),
                plot::lines(
                    title,
                    "log10(Tv)",
                    "U",
                    &[
                        Series {
                            name: "simulation".into(),
                            points: log_u(&sim),
                            style: Style::Points,
                            colour: None,
                        },
                        Series {
                            name: "Terzaghi".into(),
                            points: log_u(&theory),
                            style: Style::Line,
                            colour: None,
                        },
                    ],
                )?,
            ));
            // Excess pore pressure at the probes (Fig. 3b).
            let probes: BTreeMap<String, f64> = a.scene["fluid"]["probes"]
                .as_array()
                .map(|ps| {
                    ps.iter()
                        .filter_map(|p| {
                            Some((p["name"].as_str()?.to_string(), p["position"][2].as_f64()?))
                        })
                        .collect()
                })
                .unwrap_or_default();
            let floor = a.scene["domain"]["min"][2].as_f64().unwrap_or(0.0);
            let mut series = Vec::new();
            for (name, zp) in &probes {
                let depth = (h - (zp - floor)) / h;
                let Some(p) = a.probes.get(name).and_then(|f| f.get("p")) else {
                    continue;
                };
                if !(0.0..=1.0).contains(&depth) {
                    continue;
                }
                let Some(base) = interpolate(p, t_load) else {
                    continue;
                };
                let pairs: Vec<(f64, f64, f64)> = p
                    .iter()
                    .filter(|s| s.0 >= t0 && tv(s.0) <= 2.0)
                    .map(|s| {
                        (
                            tv(s.0),
                            (s.1 - base) / p0,
                            terzaghi::pore_pressure(depth, tv(s.0)),
                        )
                    })
                    .collect();
                diffs.extend(diff(
                    &format!("analytic.excess_pressure.{name}"),
                    "Tv",
                    &pairs,
                ));
                series.push(Series {
                    name: format!("{name} (z/H = {:.2})", depth),
                    points: log_u(&pairs.iter().map(|p| (p.0, p.1)).collect::<Vec<_>>()),
                    style: Style::Points,
                    colour: None,
                });
                series.push(Series {
                    name: format!("{name}: Terzaghi"),
                    points: log_u(
                        &theory
                            .iter()
                            .map(|&(tv, _)| (tv, terzaghi::pore_pressure(depth, tv)))
                            .collect::<Vec<_>>(),
                    ),
                    style: Style::Line,
                    colour: None,
                });
            }
            isochrones(a, &mut diffs, &mut plots, cv, h, t_load, t0, p0)?;
            if !series.is_empty() {
                let title = "Fig. 3b: excess pore pressure against Tv at the probes";
                plots.push((
                    "fig3b_pore_pressure".into(),
                    title.into(),
                    plot::lines(title, "log10(Tv)", "excess p / p0", &series)?,
                ));
            }
        }
        Some("impact") => {
            // Free fall to the floor, the bounce with the pair's restitution, the apex.
            for (name, sim, reference) in [
                ("impact_velocity", "impact_velocity", "impact_velocity_reference"),
                ("restitution", "restitution", "restitution_reference"),
                ("rebound_apex", "rebound_apex", "rebound_apex_reference"),
            ] {
                scalar(&mut diffs, name, sim, reference);
            }
        }
        _ => {
            return Err(missing(
                "the scene has no analysis with an analytical solution (impact, settling, consolidation)",
            ))
        }
    }
    Ok((diffs, plots))
}

/// The times of Fig. 3b's isochrones.
pub const ISOCHRONES: [f64; 5] = [0.05, 0.1, 0.2, 0.5, 0.8];

/// Excess pore pressure against depth at the Tv of [`ISOCHRONES`] from the fluid fields of
/// run.mcap (when the run was recorded with its fields): `analytic.isochrone.Tv=X`, over the
/// cells of the centre column below the top of the particle column, against Terzaghi's
/// p(z, Tv) / p0 (axis z/H, depth below the drained top over the column height).
#[allow(clippy::too_many_arguments)]
fn isochrones(
    a: &RunDir,
    diffs: &mut Vec<Diff>,
    plots: &mut Vec<Plot>,
    cv: f64,
    h: f64,
    t_load: f64,
    t0: f64,
    p0: f64,
) -> Result<(), ReportError> {
    let path = a.dir.join("run.mcap");
    if !path.exists() {
        return Ok(());
    }
    let rec = Recording::open(&path).map_err(|e| ReportError::Recording(e.to_string()))?;
    let info = rec
        .info()
        .map_err(|e| ReportError::Recording(e.to_string()))?;
    let Some(g) = info.grid else { return Ok(()) };
    let targets: Vec<f64> = ISOCHRONES.iter().map(|tv| t0 + tv * h * h / cv).collect();
    // The field message nearest each target time, and the last one at or before the load.
    let mut base: Option<Vec<f64>> = None;
    let mut best: Vec<Option<(f64, f64, Vec<f64>)>> = vec![None; targets.len()];
    rec.each(|m| -> Result<(), ReadError> {
        let Message::FluidFields(f) = m else {
            return Ok(());
        };
        if f.time <= t_load + 1e-12 {
            base = Some(f.p.clone());
        }
        for (k, &t) in targets.iter().enumerate() {
            if best[k].as_ref().is_none_or(|b| (f.time - t).abs() < b.1) {
                best[k] = Some((f.time, (f.time - t).abs(), f.p.clone()));
            }
        }
        Ok(())
    })
    .map_err(|e| ReportError::Recording(e.to_string()))?;
    let Some(base) = base else { return Ok(()) };
    let (i, j) = (g.n[0] / 2, g.n[1] / 2);
    let cells: Vec<(usize, f64)> = (0..g.n[2])
        .filter_map(|k| {
            let zc = (k as f64 + 0.5) * g.h[2];
            let c = i + g.n[0] * (j + g.n[1] * k);
            (zc <= h).then_some((c, (h - zc) / h))
        })
        .collect();
    let mut series = Vec::new();
    for (k, tv) in ISOCHRONES.iter().enumerate() {
        let Some((t, _, p)) = &best[k] else { continue };
        let tv_here = cv * (t - t0) / (h * h);
        let pairs: Vec<(f64, f64, f64)> = cells
            .iter()
            .map(|&(c, depth)| {
                (
                    depth,
                    (p[c] - base[c]) / p0,
                    terzaghi::pore_pressure(depth, tv_here),
                )
            })
            .collect();
        diffs.extend(diff(&format!("analytic.isochrone.Tv={tv}"), "z/H", &pairs));
        series.push(Series {
            name: format!("Tv = {tv}"),
            points: pairs.iter().map(|q| (q.1, 1.0 - q.0)).collect(),
            style: Style::Points,
            colour: Some(k),
        });
        series.push(Series {
            name: format!("Terzaghi, Tv = {tv}"),
            points: (0..=100)
                .map(|n| {
                    let d = n as f64 / 100.0;
                    (terzaghi::pore_pressure(d, tv_here), 1.0 - d)
                })
                .collect(),
            style: Style::Line,
            colour: Some(k),
        });
    }
    if !series.is_empty() {
        let title = "Fig. 3b: excess pore pressure isochrones";
        plots.push((
            "fig3b_isochrones".into(),
            title.into(),
            plot::lines(
                title,
                "excess p / p0",
                "height above the floor / H",
                &series,
            )?,
        ));
    }
    Ok(())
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

/// Runs the comparison and writes report.html, report.md and comparison.json into `out`.
pub fn compare(
    a: &Path,
    b: Option<&Path>,
    tolerances: &[Tolerance],
    out: &Path,
) -> Result<Comparison, ReportError> {
    let ra = RunDir::open(a)?;
    let rb = b.map(RunDir::open).transpose()?;
    let (mut diffs, mut plots) = match &rb {
        Some(rb) => runs(&ra, rb),
        None => analytic(&ra)?,
    };
    let mut sandpile_table = None;
    if let Some(r) = rb
        .as_ref()
        .and_then(|rb| super::compare_sandpile::compare(&ra, rb))
    {
        let (d, t, p) = r.map_err(ReportError::Missing)?;
        diffs.extend(d);
        plots.extend(p);
        sandpile_table = Some(t);
    }
    if diffs.is_empty() {
        return Err(ReportError::Missing(
            "nothing to compare: no common traced particles, probes or metrics".into(),
        ));
    }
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
    let mut intro = vec![
        format!("A: {}", a.display()),
        format!("B: {label_b}"),
        "Differences a - b per quantity; relative ones are over the largest |a| or |b| of the quantity. `at` is the time (s), Tv or depth z/H of the largest difference.".to_string(),
    ];
    intro.extend(warnings);
    let mut tables = Vec::new();
    if !checks.is_empty() {
        tables.push((
            format!("Tolerances: {}", if passed { "passed" } else { "FAILED" }),
            [
                "quantity",
                "allowed max_rel",
                "worst quantity",
                "max_rel",
                "result",
            ]
            .map(String::from)
            .to_vec(),
            checks
                .iter()
                .map(|c| {
                    vec![
                        c.quantity.clone(),
                        fmt(c.max_rel_allowed),
                        c.worst_quantity.clone(),
                        fmt(c.worst_max_rel),
                        if c.passed { "ok".into() } else { "FAIL".into() },
                    ]
                })
                .collect(),
        ));
    }
    tables.extend(sandpile_table);
    tables.push((
        "Quantities".into(),
        [
            "quantity", "samples", "max abs", "rms abs", "max rel", "rms rel", "at", "a at", "b at",
        ]
        .map(String::from)
        .to_vec(),
        diffs
            .iter()
            .map(|d| {
                vec![
                    d.quantity.clone(),
                    d.samples.to_string(),
                    fmt(d.max_abs),
                    fmt(d.rms_abs),
                    fmt(d.max_rel),
                    fmt(d.rms_rel),
                    d.at.filter(|_| d.max_abs > 0.0).map_or("-".into(), |x| {
                        let unit = match d.axis.as_str() {
                            "Tv" => "(Tv)",
                            "z/H" => "(z/H)",
                            _ => "s",
                        };
                        format!("{} {unit}", fmt(x))
                    }),
                    fmt(d.a_at),
                    fmt(d.b_at),
                ]
            })
            .collect(),
    ));
    Report {
        title: format!("bridge compare: {}", ra.name()),
        intro,
        tables,
        plots,
    }
    .write(out)
    .map_err(|e| ReportError::io(format!("writing the report in {}", out.display()), e))?;
    Ok(Comparison {
        json,
        passed,
        diffs,
    })
}
