//! `bridge check`'s wall-time estimate and pour check.
//!
//! The estimate comes from timed probes of the scene itself in the mode asked for: short runs
//! of n = 50, 200, 800, ... DEM steps (with the outputs `bridge run` writes by default, in a
//! scratch folder) until one
//! takes at least [`PROBE_SECONDS`] or reaches `time.end`. The cost of a step is the slope
//! between the last two probes, so the start-up (the engines' launch, the first neighbour
//! list) is measured apart and counted once. External mode probes the external engines
//! themselves (LIGGGHTS and bridgeInterFoam), not the native solver. A pour scene's
//! particle count grows during the run; the DEM's cost grows with it, so the step cost is
//! scaled by the mean particle count of the whole run over that of the last probe (an
//! upper bound for a fluid-dominated scene, whose cost hardly depends on the count).
//! The probes share the machine with whatever else runs: on a loaded machine the figure
//! moves with the load (on this project's 2 cores under a load of 10, the same scene gave
//! 9 to 22 s).

use std::time::Instant;

use crate::output::record::{FieldsEvery, RecordOptions};
use crate::output::summary::Status;
use crate::run::{self, Engines, ProgressMode, RunOptions};
use crate::scene::format::{Pour, RegionSpec, Scene};

/// A probe long enough to time: seconds of wall time.
pub const PROBE_SECONDS: f64 = 2.0;
/// A run predicted to take longer than this (s) is a warning.
pub const LONG_RUN: f64 = 86_400.0;
/// Random sequential placement of equal spheres jams at a volume fraction of about 0.38
/// (Torquato, Uche & Stillinger, Phys. Rev. E 74, 2006); placement with a bounded number of
/// tries slows well before. An insertion event asking for more than this fraction of its
/// region is a warning.
pub const POUR_FILL_LIMIT: f64 = 0.3;

/// What the probes measured and what they predict.
pub struct Estimate {
    pub probe_steps: u64,
    pub probe_wall: f64,
    /// Wall time of one DEM step (s), with the fluid steps and exchanges it carries.
    pub per_step: f64,
    pub start_up: f64,
    pub total_steps: u64,
    /// Mean particles over the run / over the last probe (1 without a pour).
    pub count_scale: f64,
    /// Seconds for the whole run.
    pub predicted: f64,
    /// Seconds the probes took in all.
    pub probing: f64,
}

/// Why the wall time was not estimated.
#[derive(Debug, thiserror::Error)]
pub enum EstimateError {
    #[error("a scratch folder for the probes: {0}")]
    Scratch(#[source] std::io::Error),
    #[error("{}: {source}", dir.display())]
    ProbeFolder {
        dir: std::path::PathBuf,
        source: std::io::Error,
    },
    #[error("the probe of {steps} steps failed: {reason}")]
    ProbeFailed { steps: u64, reason: String },
}

/// Probes `scene` (`engines`: external mode) and predicts the wall time of its run to
/// `time.end`.
pub fn estimate(
    scene: &Scene,
    source: &str,
    engines: Option<&Engines>,
) -> Result<Estimate, EstimateError> {
    let total = (scene.time.end / scene.time.dt).round().max(1.0) as u64;
    let dir = tempfile::tempdir().map_err(EstimateError::Scratch)?;
    let t0 = Instant::now();
    let mut prev: Option<(u64, f64)> = None;
    let mut n = total.min(50);
    loop {
        let w = probe(scene, source, engines, n, &dir.path().join(format!("p{n}")))?;
        let done = w >= PROBE_SECONDS || n >= total;
        if done {
            let per_step = match prev {
                Some((n0, w0)) if w > w0 => (w - w0) / (n - n0) as f64,
                _ => w / n as f64,
            };
            let start_up = (w - per_step * n as f64).max(0.0);
            let count_scale = match &scene.pour {
                Some(p) => {
                    let t_probe = n as f64 * scene.time.dt;
                    let init = scene.particles.len() as f64;
                    mean_count(init, p, scene.time.end) / mean_count(init, p, t_probe).max(1.0)
                }
                None => 1.0,
            };
            return Ok(Estimate {
                probe_steps: n,
                probe_wall: w,
                per_step,
                start_up,
                total_steps: total,
                count_scale,
                predicted: start_up + per_step * count_scale * total as f64,
                probing: t0.elapsed().as_secs_f64(),
            });
        }
        prev = Some((n, w));
        n = (n * 4).min(total);
    }
}

/// Wall seconds of a run of `scene` to step `n`.
fn probe(
    scene: &Scene,
    source: &str,
    engines: Option<&Engines>,
    n: u64,
    out: &std::path::Path,
) -> Result<f64, EstimateError> {
    let mut s = scene.clone();
    s.time.end = n as f64 * s.time.dt;
    std::fs::create_dir_all(out).map_err(|source| EstimateError::ProbeFolder {
        dir: out.to_path_buf(),
        source,
    })?;
    let opts = RunOptions {
        out: out.to_path_buf(),
        progress: ProgressMode::Off,
    };
    let t = Instant::now();
    // The outputs `bridge run` writes by default (VTK as the scene says, run.mcap with the
    // fields at outputs): on small scenes they take a large share of the time.
    let record = Some(RecordOptions {
        fields: FieldsEvery::Output,
    });
    let summary = run::run(&s, source, &opts, engines, record);
    let w = t.elapsed().as_secs_f64();
    match summary.status {
        Status::Completed => Ok(w),
        _ => Err(EstimateError::ProbeFailed {
            steps: n,
            reason: summary.error.unwrap_or_else(|| "interrupted".into()),
        }),
    }
}

/// The mean particle count over [0, t_end] of a run with `init` particles and pour `p`.
pub fn mean_count(init: f64, p: &Pour, t_end: f64) -> f64 {
    let k = 200;
    let count = p.count as f64;
    let at = |t: f64| init + (p.rate * (t - p.start)).clamp(0.0, count);
    (0..k)
        .map(|i| at((i as f64 + 0.5) / k as f64 * t_end))
        .sum::<f64>()
        / k as f64
}

/// "3.2 s", "4 min 10 s", "2.5 h", "3.1 days".
pub fn human(s: f64) -> String {
    if s < 60.0 {
        format!("{s:.1} s")
    } else if s < 3600.0 {
        format!(
            "{} min {:02} s",
            (s / 60.0).floor(),
            (s % 60.0).round() as u64 % 60
        )
    } else if s < LONG_RUN {
        format!("{:.1} h", s / 3600.0)
    } else {
        format!("{:.1} days", s / LONG_RUN)
    }
}

/// Warnings about a pour that cannot keep its rate in its region, or that the run ends
/// before it is done.
pub fn pour_warnings(scene: &Scene) -> Vec<String> {
    let Some(p) = &scene.pour else {
        return Vec::new();
    };
    let mut w = Vec::new();
    let d = p
        .diameter
        .or_else(|| median_diameter(p.size_distribution.as_deref()?))
        .unwrap_or(0.0);
    let region = match &p.region {
        RegionSpec::Box { min, max } => (0..3).map(|k| (max[k] - min[k]).max(0.0)).product(),
        RegionSpec::Cylinder { radius, height, .. } => {
            std::f64::consts::PI * radius * radius * height
        }
    };
    let per_event = (p.rate * p.interval).ceil().max(1.0);
    let asked = per_event * std::f64::consts::PI / 6.0 * d.powi(3);
    if region > 0.0 && asked > POUR_FILL_LIMIT * region {
        w.push(format!(
            "pour: each insertion event (every {} s at {} /s) places {per_event} particles of {:.3e} m ({:.3e} m^3) in a region of {:.3e} m^3: a volume fraction of {:.2}, above the {POUR_FILL_LIMIT} that random placement reaches (it jams near 0.38); the pour will fall behind its rate. Enlarge pour.region, or lower pour.rate or pour.interval",
            p.interval,
            p.rate,
            d,
            asked,
            region,
            asked / region
        ));
    }
    let needs = p.start + p.count as f64 / p.rate;
    if needs > scene.time.end {
        w.push(format!(
            "pour: {} particles at {} /s from t = {} s need until t = {needs:.4} s, after time.end = {} s: about {:.0} of them are poured",
            p.count,
            p.rate,
            p.start,
            scene.time.end,
            (p.rate * (scene.time.end - p.start)).clamp(0.0, p.count as f64)
        ));
    }
    w
}

/// The diameter at 50% passing of a cumulative curve, by linear interpolation.
fn median_diameter(points: &[[f64; 2]]) -> Option<f64> {
    let k = points.iter().position(|x| x[1] >= 0.5)?;
    if k == 0 {
        return Some(points[0][0]);
    }
    let (a, b) = (points[k - 1], points[k]);
    Some(a[0] + (b[0] - a[0]) * (0.5 - a[1]) / (b[1] - a[1]).max(1e-300))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_mean_count_of_a_pour_averages_its_ramp() {
        let p: Pour = serde_json::from_value(serde_json::json!({
            "region": {"type": "box", "min": [0, 0, 0], "max": [1, 1, 1]},
            "count": 100, "rate": 100.0, "material": "m", "diameter": 0.01
        }))
        .unwrap();
        // 0 to 100 over the first second (mean 50), then 100 for a second: 75, plus the 10
        // particles there from the start.
        assert!((mean_count(10.0, &p, 2.0) - 85.0).abs() < 1e-9);
    }

    #[test]
    fn human_durations_read_plainly() {
        assert_eq!(human(3.21), "3.2 s");
        assert_eq!(human(250.0), "4 min 10 s");
        assert_eq!(human(2.5 * 3600.0), "2.5 h");
        assert_eq!(human(3.0 * 86_400.0), "3.0 days");
    }

    #[test]
    fn the_median_of_a_curve_interpolates_at_half_passing() {
        // Halfway between (1 mm, 0.2) and (3 mm, 0.8): 0.5 is at 1 + 2 * 0.3 / 0.6 = 2 mm.
        let d = median_diameter(&[[1e-3, 0.2], [3e-3, 0.8], [4e-3, 1.0]]).unwrap();
        assert!((d - 2e-3).abs() < 1e-15, "{d}");
    }
}
