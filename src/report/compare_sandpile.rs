//! `bridge compare` of two sandpile runs (native against external, say): the Table 2
//! quantities of both folders' sandpile.json (analysed here when a folder has none but its
//! scene has a panel), their difference with the combined sampling error, the issue's
//! cross-code criteria (repose angles within 2°, final particle numbers within 3 %), and both
//! base pressure profiles in one figure.

use std::path::Path;

use serde_json::Value;

use super::compare::{diff, Diff, Plot};
use super::plot::{self, Series, Style};
use super::{fmt, ReportError, RunDir};

/// (sandpile.json key, its error's key or "").
pub const QUANTITIES: [(&str, &str); 8] = [
    ("repose_angle_deg", "repose_angle_err_deg"),
    ("final_particles", ""),
    ("apex_height", "apex_height_err"),
    ("dip_stress", "dip_stress_err"),
    ("peak_stress", "peak_stress_err"),
    ("relative_pressure_dip", "relative_pressure_dip_err"),
    ("average_void_ratio", ""),
    ("fabric_anisotropy", ""),
];

/// The repose angles agree within this (degrees).
pub const REPOSE_WITHIN_DEG: f64 = 2.0;
/// The final particle numbers agree within this fraction of their mean.
pub const FINAL_WITHIN: f64 = 0.03;

/// A run's sandpile.json, or its analysis now; None for a run that is not a sandpile.
pub fn report_of(dir: &Path) -> Option<Result<Value, ReportError>> {
    let path = dir.join("sandpile.json");
    if let Ok(t) = std::fs::read_to_string(&path) {
        return Some(serde_json::from_str(&t).map_err(|source| ReportError::Json { path, source }));
    }
    let scene: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("scene.json")).ok()?).ok()?;
    let has_disc = scene["walls"]
        .as_array()
        .is_some_and(|w| w.iter().any(|w| w["type"] == "disc"));
    if !has_disc {
        return None;
    }
    Some(
        crate::analysis::sandpile::analyze(dir)
            .map_err(|e| ReportError::Missing(format!("{}: {e}", dir.display())))
            .map(|r| serde_json::to_value(r).expect("a sandpile report serialises")),
    )
}

fn num(v: &Value, k: &str) -> f64 {
    v[k].as_f64().unwrap_or(f64::NAN)
}

/// A table: its title, its header and its rows.
pub type Table = (String, Vec<String>, Vec<Vec<String>>);

/// The sandpile part of a comparison: the diffs, the table and the figures.
pub type SandpileComparison = (Vec<Diff>, Table, Vec<Plot>);

/// What `bridge compare` adds for two sandpile runs: the diffs (`sandpile.*`), a table and
/// the profiles' figure, the runs named `la` and `lb`. None when either run is not a
/// sandpile.
pub fn compare(
    a: &RunDir,
    b: &RunDir,
    la: &str,
    lb: &str,
) -> Option<Result<SandpileComparison, ReportError>> {
    let (ra, rb) = (report_of(&a.dir)?, report_of(&b.dir)?);
    let (ra, rb) = match (ra, rb) {
        (Ok(x), Ok(y)) => (x, y),
        (Err(e), _) | (_, Err(e)) => return Some(Err(e)),
    };
    let mut diffs = Vec::new();
    let mut rows = Vec::new();
    for (k, e) in QUANTITIES {
        let (x, y) = (num(&ra, k), num(&rb, k));
        let err = if e.is_empty() {
            f64::NAN
        } else {
            num(&ra, e).hypot(num(&rb, e))
        };
        diffs.extend(diff(
            &format!("sandpile.{k}"),
            "scalar",
            &[(f64::NAN, x, y)],
        ));
        let criterion = criterion(k, x, y, err);
        rows.push(vec![
            k.to_string(),
            fmt(x),
            fmt(y),
            fmt(x - y),
            if err.is_finite() {
                fmt(err)
            } else {
                "-".into()
            },
            criterion,
        ]);
    }
    let head: Vec<String> = [
        "quantity".to_string(),
        la.to_string(),
        lb.to_string(),
        format!("({la}) − ({lb})"),
        "combined error".to_string(),
        "criterion".to_string(),
    ]
    .to_vec();
    let table = (
        "Sandpile (Table 2 quantities, sandpile.json)".to_string(),
        head,
        rows,
    );
    Some(Ok((
        diffs,
        table,
        profiles(&ra, &rb, la, lb).into_iter().collect(),
    )))
}

/// The cross-code criterion of one quantity, with its outcome: the repose angle within
/// REPOSE_WITHIN_DEG, the particles left within FINAL_WITHIN of their mean, the others
/// within 2 combined errors.
fn criterion(k: &str, x: f64, y: f64, err: f64) -> String {
    match k {
        "repose_angle_deg" => {
            let ok = (x - y).abs() <= REPOSE_WITHIN_DEG;
            format!(
                "Δ within ±{REPOSE_WITHIN_DEG}°: {}",
                if ok { "ok" } else { "FAIL" }
            )
        }
        "final_particles" => {
            let signed = (x - y) / (0.5 * (x + y));
            let rel = signed.abs();
            format!(
                "Δ/mean = {:.1} % within ±{} %: {}",
                100.0 * signed,
                100.0 * FINAL_WITHIN,
                if rel <= FINAL_WITHIN { "ok" } else { "FAIL" }
            )
        }
        _ if err.is_finite() => {
            let within = (x - y).abs() <= 2.0 * err;
            format!(
                "{} 2 combined errors",
                if within { "within" } else { "beyond" }
            )
        }
        _ => String::new(),
    }
}

fn profiles(a: &Value, b: &Value, la: &str, lb: &str) -> Option<Plot> {
    let series = |v: &Value, name: &str, style| -> Option<Series> {
        let radius = num(&v["panel"], "radius");
        let points = v["base_pressure"]["rings"]
            .as_array()?
            .iter()
            .map(|r| {
                let mid = 0.5 * (num(r, "r_inner") + num(r, "r_outer"));
                (mid / radius, num(r, "normalised"))
            })
            .collect();
        Some(Series {
            name: name.into(),
            points,
            style,
            colour: None,
        })
    };
    let s = [series(a, la, Style::Line)?, series(b, lb, Style::Dashed)?];
    let title = format!("Base pressure: {la} (line) and {lb} (dashed)");
    let svg = plot::lines(&title, "r / R (panel radius)", "σ / (γ H_a)", &s).ok()?;
    Some(("sandpile_base_pressure".into(), title, svg))
}
