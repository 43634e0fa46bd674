//! Settling (Fig. 2): the particle's trajectory against the lone-particle reference.

use super::super::super::plot::{self, Series, Style};
use super::super::super::{ReportError, RunDir, Table};
use super::super::{aligned, diff};
use super::Trace;
use super::{missing, Out};

/// `analytic.z`, `analytic.vz` against reference.csv, the terminal velocity and water entry
/// time against theirs; Fig. 2a (the particle's velocity) and 2b (the probes).
pub(super) fn compare(a: &RunDir, trace: &Trace, out: &mut Out) -> Result<(), ReportError> {
    let r = Table::read(&a.dir.join("reference.csv"))?;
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
            out.diffs.extend(diff(
                &format!("analytic.{field}"),
                "time",
                &aligned(s, reference),
            ));
        }
    }
    out.scalar(
        a,
        "terminal_velocity",
        "terminal_velocity",
        "terminal_velocity_reference",
    );
    out.scalar(
        a,
        "water_entry_time",
        "water_entry_time",
        "water_entry_time_reference",
    );
    if let Some(s) = trace.get("vz") {
        velocity_plot(s, &rw, out)?;
    }
    probes_plot(a, out)
}

/// Fig. 2a: the particle's velocity against the lone particle's.
fn velocity_plot(s: &[(f64, f64)], rw: &[(f64, f64)], out: &mut Out) -> Result<(), ReportError> {
    let series = [
        Series {
            name: "simulation".into(),
            points: s.to_vec(),
            style: Style::Points,
            colour: None,
        },
        Series {
            name: "analytical (lone particle)".into(),
            points: rw.to_vec(),
            style: Style::Line,
            colour: None,
        },
    ];
    let title = "Fig. 2a: particle velocity against time";
    out.plots.push((
        "fig2a_velocity".into(),
        title.into(),
        plot::lines(title, "t (s)", "vz (m/s)", &series)?,
    ));
    Ok(())
}

/// Fig. 2b: the fluid's vertical velocity at the probes.
fn probes_plot(a: &RunDir, out: &mut Out) -> Result<(), ReportError> {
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
        out.plots.push((
            "fig2b_probes".into(),
            title.into(),
            plot::lines(title, "t (s)", "uz (m/s)", &series)?,
        ));
    }
    Ok(())
}
