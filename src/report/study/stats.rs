//! Seed averages of a study's runs, with errors.
//!
//! Each quantity of a case is the mean over its seeds. Its error is the larger of two:
//! - the sampling error of the mean, √(Σ σ_i²) / n, from each run's own error σ_i (the ring
//!   pressures' contact statistics, the repose fit, σ_e / √N_cells for the void ratio, the
//!   isotropic floor 7.5 / √N_c for the anisotropy);
//! - the seed scatter, s / √n (n ≥ 2 seeds).
//!
//! The base pressure is averaged ring by ring over the seeds (the notes on small piles:
//! average over azimuth and seeds) and the dip, the peak and the relative dip are taken from
//! that mean profile, as the analysis takes them from one run's profile; their error is the
//! larger of the propagated ring errors and the seeds' scatter of the single-run values.

use serde::Serialize;
use serde_json::Value;

use super::RunRecord;
use crate::scene::builtin::Column;

/// A mean with its error (NaN when it has none: one run and no own error).
#[derive(Clone, Copy, Debug, Default, Serialize, PartialEq)]
pub struct Estimate {
    pub mean: f64,
    pub err: f64,
    pub n: usize,
}

impl Estimate {
    /// From (value, own error) pairs; non-finite values are left out.
    pub fn of(samples: &[(f64, f64)]) -> Estimate {
        let v: Vec<(f64, f64)> = samples
            .iter()
            .copied()
            .filter(|s| s.0.is_finite())
            .collect();
        let n = v.len();
        if n == 0 {
            return Estimate {
                mean: f64::NAN,
                err: f64::NAN,
                n,
            };
        }
        let nf = n as f64;
        let mean = v.iter().map(|s| s.0).sum::<f64>() / nf;
        let own = if v.iter().all(|s| s.1.is_finite()) {
            v.iter().map(|s| s.1 * s.1).sum::<f64>().sqrt() / nf
        } else {
            f64::NAN
        };
        let scatter = if n >= 2 {
            let var = v.iter().map(|s| (s.0 - mean).powi(2)).sum::<f64>() / (nf - 1.0);
            (var / nf).sqrt()
        } else {
            f64::NAN
        };
        Estimate {
            mean,
            err: own.max(scatter),
            n,
        }
    }
}

/// One case (mode and column) over its seeds.
#[derive(Clone, Debug, Serialize)]
pub struct CaseSummary {
    #[serde(skip)]
    pub column: Column,
    pub case: String,
    pub mode: String,
    /// Runs analysed / runs planned.
    pub analysed: usize,
    pub planned: usize,
    pub repose_angle_deg: Estimate,
    pub final_particles: Estimate,
    pub dip_stress: Estimate,
    pub peak_stress: Estimate,
    pub relative_pressure_dip: Estimate,
    pub average_void_ratio: Estimate,
    pub fabric_anisotropy: Estimate,
    pub gamma_shape: Estimate,
    /// Median over the seeds of the Kolmogorov-Smirnov p-value of the Gamma fit, and the
    /// mean KS statistic D.
    pub gamma_ks_p_median: f64,
    pub gamma_ks_d: Estimate,
    pub static_balance: Estimate,
    pub wall_seconds: Estimate,
    pub simulated_time: Estimate,
    /// The seed-mean profile: (r_mid / R, normalised pressure, error).
    pub profile: Vec<(f64, f64, f64)>,
}

fn num(v: &Value, path: &[&str]) -> f64 {
    let mut x = v;
    for p in path {
        x = &x[*p];
    }
    x.as_f64().unwrap_or(f64::NAN)
}

/// The seed-mean ring profile of reports whose rings match; None when they do not.
fn mean_profile(reports: &[&Value]) -> Option<Vec<(f64, f64, f64)>> {
    let rings: Vec<&Vec<Value>> = reports
        .iter()
        .filter_map(|r| r["base_pressure"]["rings"].as_array())
        .collect();
    let first = rings.first()?;
    if rings.len() != reports.len() || rings.iter().any(|r| r.len() != first.len()) {
        return None;
    }
    let radius = num(reports[0], &["panel", "radius"]);
    let n = rings.len() as f64;
    Some(
        (0..first.len())
            .map(|k| {
                let mid = 0.5 * (num(&first[k], &["r_inner"]) + num(&first[k], &["r_outer"]));
                let mean = rings
                    .iter()
                    .map(|r| num(&r[k], &["normalised"]))
                    .sum::<f64>()
                    / n;
                let e2 = rings
                    .iter()
                    .map(|r| num(&r[k], &["normalised_err"]).powi(2))
                    .sum::<f64>();
                (mid / radius, mean, e2.sqrt() / n)
            })
            .collect(),
    )
}

/// Dip, peak and relative dip (with errors) of a profile, as the analysis defines them.
pub fn dip_of(profile: &[(f64, f64, f64)]) -> Option<[(f64, f64); 3]> {
    let &(_, dip, se_dip) = profile.first()?;
    let &(_, peak, se_peak) = profile
        .iter()
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .expect("non-empty");
    let rel = if peak > dip {
        let e = ((se_dip / peak).powi(2) + (dip * se_peak / (peak * peak)).powi(2)).sqrt();
        ((peak - dip) / peak, e)
    } else {
        (0.0, se_dip / dip)
    };
    Some([(dip, se_dip), (peak, se_peak), rel])
}

/// The larger error of a profile figure and of the seeds' scatter of the run values.
fn widen(from_profile: (f64, f64), runs: Estimate) -> Estimate {
    Estimate {
        mean: from_profile.0,
        err: from_profile.1.max(if runs.n >= 2 { runs.err } else { 0.0 }),
        n: runs.n,
    }
}

pub fn summarise(runs: &[RunRecord], mode: &str, column: Column) -> CaseSummary {
    let mine: Vec<&RunRecord> = runs
        .iter()
        .filter(|r| r.mode == mode && r.column == column)
        .collect();
    let reports: Vec<&Value> = mine.iter().filter_map(|r| r.sandpile.as_ref()).collect();
    let est = |v: &dyn Fn(&Value) -> (f64, f64)| {
        Estimate::of(&reports.iter().map(|r| v(r)).collect::<Vec<_>>())
    };
    let plain = |k: &'static str| move |r: &Value| (num(r, &[k]), f64::NAN);
    let with_err = |k: &'static str, e: &'static str| move |r: &Value| (num(r, &[k]), num(r, &[e]));
    let dip = est(&with_err("dip_stress", "dip_stress_err"));
    let peak = est(&with_err("peak_stress", "peak_stress_err"));
    let rel = est(&with_err(
        "relative_pressure_dip",
        "relative_pressure_dip_err",
    ));
    let profile = mean_profile(&reports).unwrap_or_default();
    let (dip, peak, rel) = match dip_of(&profile) {
        Some([d, p, r]) if reports.len() > 1 => (widen(d, dip), widen(p, peak), widen(r, rel)),
        _ => (dip, peak, rel),
    };
    let mut ks_p: Vec<f64> = reports
        .iter()
        .map(|r| num(r, &["gamma_fit", "ks_p_value"]))
        .filter(|p| p.is_finite())
        .collect();
    ks_p.sort_by(f64::total_cmp);
    let median = match ks_p.len() {
        0 => f64::NAN,
        n if n % 2 == 1 => ks_p[n / 2],
        n => 0.5 * (ks_p[n / 2 - 1] + ks_p[n / 2]),
    };
    let fabric_floor = |r: &Value| {
        let f = &r["fabric"];
        let set = if f["counted"].is_object() {
            "counted"
        } else {
            "pile"
        };
        num(f, &[set, "isotropic_floor"])
    };
    let void_err = |r: &Value| {
        num(r, &["void_ratio", "std_local"]) / num(r, &["void_ratio", "counted"]).sqrt()
    };
    let record = |f: &dyn Fn(&RunRecord) -> f64| {
        Estimate::of(
            &mine
                .iter()
                .filter(|r| r.sandpile.is_some())
                .map(|r| (f(r), f64::NAN))
                .collect::<Vec<_>>(),
        )
    };
    CaseSummary {
        column,
        case: column.suffix(),
        mode: mode.into(),
        analysed: reports.len(),
        planned: mine.len(),
        repose_angle_deg: est(&with_err("repose_angle_deg", "repose_angle_err_deg")),
        final_particles: est(&plain("final_particles")),
        dip_stress: dip,
        peak_stress: peak,
        relative_pressure_dip: rel,
        average_void_ratio: est(&|r| (num(r, &["average_void_ratio"]), void_err(r))),
        fabric_anisotropy: est(&|r| (num(r, &["fabric_anisotropy"]), fabric_floor(r))),
        gamma_shape: est(&with_err("gamma_shape", "gamma_shape_err")),
        gamma_ks_p_median: median,
        gamma_ks_d: est(&|r| (num(r, &["gamma_fit", "ks_statistic"]), f64::NAN)),
        static_balance: est(&|r| (num(r, &["static_balance", "ratio"]), f64::NAN)),
        wall_seconds: record(&|r| r.wall_seconds),
        simulated_time: record(&|r| r.simulated_time),
        profile,
    }
}
