//! One run against the analytical solution of its scene's analysis (`bridge compare RUN
//! --analytic`): the quantities `analytic.*` and the paper's figures.

use std::collections::BTreeMap;

use super::super::plot::{self, Series, Style};
use super::super::{interpolate, ReportError, RunDir};
use super::{aligned, diff, Diff, Plot};
use crate::analysis::terzaghi;
use crate::output::record::reader::{Message, ReadError, Recording};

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
            let r = super::super::Table::read(&a.dir.join("reference.csv"))?;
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
