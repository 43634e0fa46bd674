//! One run against the analytical solution of its scene's analysis (`bridge compare RUN
//! --analytic`): the quantities `analytic.*` and the paper's figures, one file per analysis.

use std::collections::BTreeMap;

use super::super::{ReportError, RunDir};
use super::{diff, Diff, Plot};

mod consolidation;
mod isochrones;
mod settling;

/// One particle's rows of trace.csv: each field's (time, value) samples.
type Trace = BTreeMap<String, Vec<(f64, f64)>>;

/// The quantities and figures of one comparison, in the order the report shows them.
#[derive(Default)]
struct Out {
    diffs: Vec<Diff>,
    plots: Vec<Plot>,
}

impl Out {
    /// `analytic.NAME`: the run's metric `sim` against its metric `reference`, where both are
    /// in summary.json.
    fn scalar(&mut self, a: &RunDir, name: &str, sim: &str, reference: &str) {
        if let (Some(x), Some(y)) = (a.metric(sim), a.metric(reference)) {
            self.diffs.extend(diff(
                &format!("analytic.{name}"),
                "scalar",
                &[(f64::NAN, x, y)],
            ));
        }
    }
}

/// The consolidation column of a run: its C_v, height, load time, time origin of Terzaghi's
/// solution (the load time plus the fitted shift) and surcharge.
#[derive(Clone, Copy)]
struct Column {
    cv: f64,
    h: f64,
    t_load: f64,
    t0: f64,
    p0: f64,
}

fn missing(m: &str) -> ReportError {
    ReportError::Missing(m.into())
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
    let mut out = Out::default();
    match an["type"].as_str() {
        Some("settling") => settling::compare(a, trace, &mut out)?,
        Some("consolidation") => consolidation::compare(a, id, trace, &mut out)?,
        Some("impact") => {
            // Free fall to the floor, the bounce with the pair's restitution, the apex.
            for (name, sim, reference) in [
                ("impact_velocity", "impact_velocity", "impact_velocity_reference"),
                ("restitution", "restitution", "restitution_reference"),
                ("rebound_apex", "rebound_apex", "rebound_apex_reference"),
            ] {
                out.scalar(a, name, sim, reference);
            }
        }
        _ => {
            return Err(missing(
                "the scene has no analysis with an analytical solution (impact, settling, consolidation)",
            ))
        }
    }
    Ok((out.diffs, out.plots))
}
