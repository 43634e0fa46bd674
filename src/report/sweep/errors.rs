//! The error of each grid point against the sweep's reference, and the Pareto front of cost
//! against error.

use serde_json::Value;

use super::super::{ReportError, RunDir};
use super::Point;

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

/// `--reference analytic`: each completed run's analytic error, and its `analytic.*`
/// quantities (with the free-fluid terminal velocity for settling).
pub(super) fn analytic(points: &mut [Point], runs: &[Option<RunDir>]) {
    for (p, r) in points.iter_mut().zip(runs) {
        let (Some(r), "ran") = (r, p.status.as_str()) else {
            continue;
        };
        match analytic_error(&r.summary) {
            Ok(e) => p.error = e,
            Err(e) => p.error_message = Some(e.to_string()),
        }
        if let Some(e) = free_fluid_error(r) {
            p.analytic
                .push(("free_fluid_terminal_velocity".into(), e.0, e.1, e.2));
        }
        if let Ok((diffs, _)) = super::super::compare::analytic(r) {
            p.analytic.extend(
                diffs
                    .into_iter()
                    .map(|d| (d.quantity, d.max_abs, d.rms_abs, d.max_rel)),
            );
        }
    }
}

/// `--reference finest`: the largest `rms_rel` of the trace quantities against the most
/// expensive completed run.
pub(super) fn finest(points: &mut [Point], runs: &[Option<RunDir>]) -> Result<(), ReportError> {
    let finest = (0..points.len())
        .filter(|&k| points[k].status == "ran" && runs[k].is_some())
        .max_by(|&a, &b| points[a].wall_seconds.total_cmp(&points[b].wall_seconds))
        .ok_or_else(|| ReportError::Sweep("no run completed".into()))?;
    let fr = runs[finest].as_ref().expect("filtered on is_some");
    for (p, r) in points.iter_mut().zip(runs) {
        let (Some(r), "ran") = (r, p.status.as_str()) else {
            continue;
        };
        let (diffs, _) = super::super::compare::runs(r, fr);
        p.error = diffs
            .iter()
            .filter(|d| d.quantity.starts_with("trace."))
            .map(|d| d.rms_rel)
            .fold(0.0, f64::max);
    }
    Ok(())
}
