//! Fig. 3b's isochrones: excess pore pressure against depth from the recorded fluid fields.

use super::super::super::plot::{self, Series, Style};
use super::super::super::{ReportError, RunDir};
use super::super::diff;
use super::{Column, Out};
use crate::analysis::terzaghi;
use crate::output::record::reader::{Message, ReadError, Recording};
use crate::output::record::GridInfo as Grid;

/// The times of Fig. 3b's isochrones.
const ISOCHRONES: [f64; 5] = [0.05, 0.1, 0.2, 0.5, 0.8];

/// Excess pore pressure against depth at the Tv of [`ISOCHRONES`] from the fluid fields of
/// run.mcap (when the run was recorded with its fields): `analytic.isochrone.Tv=X`, over the
/// cells of the centre column below the top of the particle column, against Terzaghi's
/// p(z, Tv) / p0 (axis z/H, depth below the drained top over the column height).
pub(super) fn isochrones(a: &RunDir, c: &Column, out: &mut Out) -> Result<(), ReportError> {
    let Column { cv, h, t0, p0, .. } = *c;
    let Some((g, base, best)) = pressure_fields(a, c)? else {
        return Ok(());
    };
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
        out.diffs
            .extend(diff(&format!("analytic.isochrone.Tv={tv}"), "z/H", &pairs));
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
        out.plots.push((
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

/// The nearest pressure field per isochrone.
type Nearest = Vec<Option<(f64, f64, Vec<f64>)>>;

/// From run.mcap (when recorded with its fields): the grid, the pressure at or before the
/// load, and the field nearest each isochrone's time as (time, |time - target|, p).
fn pressure_fields(
    a: &RunDir,
    c: &Column,
) -> Result<Option<(Grid, Vec<f64>, Nearest)>, ReportError> {
    let path = a.dir.join("run.mcap");
    if !path.exists() {
        return Ok(None);
    }
    let rec = Recording::open(&path).map_err(|e| ReportError::Recording(e.to_string()))?;
    let info = rec
        .info()
        .map_err(|e| ReportError::Recording(e.to_string()))?;
    let Some(g) = info.grid else { return Ok(None) };
    let targets: Vec<f64> = ISOCHRONES
        .iter()
        .map(|tv| c.t0 + tv * c.h * c.h / c.cv)
        .collect();
    let mut base: Option<Vec<f64>> = None;
    let mut best: Nearest = vec![None; targets.len()];
    rec.each(|m| -> Result<(), ReadError> {
        let Message::FluidFields(f) = m else {
            return Ok(());
        };
        if f.time <= c.t_load + 1e-12 {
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
    Ok(base.map(|b| (g, b, best)))
}
