//! Consolidation (Fig. 3): the degree of consolidation and the excess pore pressure against
//! Terzaghi's solution.

use std::collections::BTreeMap;

use super::super::super::plot::{self, Series, Style};
use super::super::super::{interpolate, ReportError, RunDir};
use super::super::diff;
use super::{isochrones::isochrones, missing, Column, Out, Trace};
use crate::analysis::terzaghi;

/// `analytic.U`, `analytic.final_settlement`, `analytic.excess_pressure.PROBE` and the
/// isochrones; Fig. 3a and 3b.
pub(super) fn compare(
    a: &RunDir,
    id: u64,
    trace: &Trace,
    out: &mut Out,
) -> Result<(), ReportError> {
    let c = column(a, id)?;
    let z = trace
        .get("z")
        .ok_or_else(|| missing("trace.csv has no z"))?;
    let z0 = z
        .iter()
        .rfind(|s| s.0 <= c.t_load + 1e-12)
        .ok_or_else(|| missing("no sample before the load"))?
        .1;
    let z_end = z.last().map(|s| s.1).unwrap_or(z0);
    let settlement = z0 - z_end;
    let tv = |t: f64| c.cv * (t - c.t0) / (c.h * c.h);
    let u: Vec<(f64, f64, f64)> = z
        .iter()
        .filter(|s| s.0 >= c.t0 && tv(s.0) <= 2.0)
        .map(|s| (tv(s.0), (z0 - s.1) / settlement, terzaghi::degree(tv(s.0))))
        .collect();
    out.diffs.extend(diff("analytic.U", "Tv", &u));
    out.scalar(
        a,
        "final_settlement",
        "final_settlement",
        "settlement_reference",
    );
    let theory: Vec<(f64, f64)> = (0..=400)
        .map(|k| {
            let tv = 10f64.powf(-3.0 + 3.3 * k as f64 / 400.0);
            (tv, terzaghi::degree(tv))
        })
        .collect();
    degree_plot(&u, &theory, out)?;
    let series = probe_pressures(a, &c, &theory, out);
    isochrones(a, &c, out)?;
    if !series.is_empty() {
        let title = "Fig. 3b: excess pore pressure against Tv at the probes";
        out.plots.push((
            "fig3b_pore_pressure".into(),
            title.into(),
            plot::lines(title, "log10(Tv)", "excess p / p0", &series)?,
        ));
    }
    Ok(())
}

/// The column's C_v, height and time origin from summary.json, the load from the scene.
fn column(a: &RunDir, id: u64) -> Result<Column, ReportError> {
    let need = |k: &str| {
        a.metric(k).ok_or_else(|| {
            missing(&format!(
                "summary.json has no metric {k}: the consolidation analysis did not finish"
            ))
        })
    };
    let (cv, h, shift) = (need("cv")?, need("column_height")?, need("time_shift")?);
    let p0 = a.scene["analysis"]["surcharge"].as_f64().unwrap_or(1.0);
    let t_load = a.scene["loads"]
        .as_array()
        .and_then(|l| l.iter().find(|l| l["particle"].as_u64() == Some(id)))
        .and_then(|l| l["from"].as_f64())
        .ok_or_else(|| missing("the scene has no load on the analysed particle"))?;
    Ok(Column {
        cv,
        h,
        t_load,
        t0: t_load + shift,
        p0,
    })
}

/// (log10 x, y) of the points with x > 0.
fn log_x(v: &[(f64, f64)]) -> Vec<(f64, f64)> {
    v.iter()
        .filter(|p| p.0 > 0.0)
        .map(|p| (p.0.log10(), p.1))
        .collect()
}

/// Fig. 3a: U against log10(Tv), the run's and Terzaghi's.
fn degree_plot(
    u: &[(f64, f64, f64)],
    theory: &[(f64, f64)],
    out: &mut Out,
) -> Result<(), ReportError> {
    let sim: Vec<(f64, f64)> = u.iter().map(|p| (p.0, p.1)).collect();
    let title = "Fig. 3a: degree of consolidation against Tv";
    let series = [
        Series {
            name: "simulation".into(),
            points: log_x(&sim),
            style: Style::Points,
            colour: None,
        },
        Series {
            name: "Terzaghi".into(),
            points: log_x(theory),
            style: Style::Line,
            colour: None,
        },
    ];
    out.plots.push((
        "fig3a_consolidation".into(),
        title.into(),
        plot::lines(title, "log10(Tv)", "U", &series)?,
    ));
    Ok(())
}

/// `analytic.excess_pressure.PROBE` at each probe in the column, and Fig. 3b's series (the
/// run's and Terzaghi's at the probe's depth).
fn probe_pressures(a: &RunDir, c: &Column, theory: &[(f64, f64)], out: &mut Out) -> Vec<Series> {
    let probes: BTreeMap<String, f64> = a.scene["fluid"]["probes"]
        .as_array()
        .map(|ps| {
            ps.iter()
                .filter_map(|p| Some((p["name"].as_str()?.to_string(), p["position"][2].as_f64()?)))
                .collect()
        })
        .unwrap_or_default();
    let floor = a.scene["domain"]["min"][2].as_f64().unwrap_or(0.0);
    let tv = |t: f64| c.cv * (t - c.t0) / (c.h * c.h);
    let mut series = Vec::new();
    for (name, zp) in &probes {
        let depth = (c.h - (zp - floor)) / c.h;
        let Some(p) = a.probes.get(name).and_then(|f| f.get("p")) else {
            continue;
        };
        if !(0.0..=1.0).contains(&depth) {
            continue;
        }
        let Some(base) = interpolate(p, c.t_load) else {
            continue;
        };
        let pairs: Vec<(f64, f64, f64)> = p
            .iter()
            .filter(|s| s.0 >= c.t0 && tv(s.0) <= 2.0)
            .map(|s| {
                let t = tv(s.0);
                (t, (s.1 - base) / c.p0, terzaghi::pore_pressure(depth, t))
            })
            .collect();
        out.diffs.extend(diff(
            &format!("analytic.excess_pressure.{name}"),
            "Tv",
            &pairs,
        ));
        series.push(Series {
            name: format!("{name} (z/H = {:.2})", depth),
            points: log_x(&pairs.iter().map(|p| (p.0, p.1)).collect::<Vec<_>>()),
            style: Style::Points,
            colour: None,
        });
        let terzaghi: Vec<(f64, f64)> = theory
            .iter()
            .map(|&(tv, _)| (tv, terzaghi::pore_pressure(depth, tv)))
            .collect();
        series.push(Series {
            name: format!("{name}: Terzaghi"),
            points: log_x(&terzaghi),
            style: Style::Line,
            colour: None,
        });
    }
    series
}
