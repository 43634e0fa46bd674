//! `bridge sweep --reference stiffest`: the error of a sandpile run is measured on its
//! Table 2 quantities (sandpile.json) against the stiffest run of the grid that shares its
//! other settings: the largest Young's modulus of the pour's material, among the runs whose
//! varied settings agree once the stiffness, the time step and the coupling interval are left
//! out. So a grid of moduli x particle counts gives each count its own reference.
//!
//! Error = the largest relative difference of the quantities with a scale of their own
//! (repose angle, final particle number, peak stress, average void ratio). The relative dip
//! (near zero when there is no dip) and the anisotropy (near its noise floor on small piles)
//! are shown with their differences and errors but left out of the error.

use serde_json::Value;

use super::sweep::Point;
use super::{fmt, RunDir};

/// (sandpile.json key, its error's key, in the error).
pub const QUANTITIES: [(&str, &str, bool); 7] = [
    ("repose_angle_deg", "repose_angle_err_deg", true),
    ("final_particles", "", true),
    ("dip_stress", "dip_stress_err", false),
    ("peak_stress", "peak_stress_err", true),
    ("relative_pressure_dip", "relative_pressure_dip_err", false),
    ("average_void_ratio", "", true),
    ("fabric_anisotropy", "", false),
];

pub const DEFINITION: &str = "the largest relative difference of the repose angle, the final particle number, the peak stress and the average void ratio (sandpile.json) from the stiffest run (largest Young's modulus) with the same other settings";

/// Paths that change with the stiffness and so are not part of a run's group.
fn stiffness_path(p: &str) -> bool {
    p.contains("youngs_modulus") || p == "time.dt" || p == "coupling.interval"
}

fn group(p: &Point) -> Vec<(String, String)> {
    p.settings
        .iter()
        .filter(|(k, _)| !stiffness_path(k))
        .cloned()
        .collect()
}

/// The Young's modulus of the pour's material (or the first particle's).
pub fn stiffness(scene: &Value) -> f64 {
    let mat = scene["pour"]["material"]
        .as_str()
        .or_else(|| scene["particles"][0]["material"].as_str())
        .unwrap_or("");
    scene["materials"][mat]["youngs_modulus"]
        .as_f64()
        .unwrap_or(f64::NAN)
}

fn sandpile(p: &Point) -> Option<Value> {
    serde_json::from_str(&std::fs::read_to_string(p.dir.join("sandpile.json")).ok()?).ok()
}

fn q(v: &Value, k: &str) -> f64 {
    v[k].as_f64().unwrap_or(f64::NAN)
}

/// Sets each ran point's error and its per-quantity differences (`analytic` rows:
/// quantity, |difference|, the reference's value, relative difference).
pub fn errors(points: &mut [Point], runs: &[Option<RunDir>]) {
    let data: Vec<Option<(Value, f64)>> = points
        .iter()
        .zip(runs)
        .map(|(p, r)| {
            let r = r.as_ref().filter(|_| p.status == "ran")?;
            Some((sandpile(p)?, stiffness(&r.scene)))
        })
        .collect();
    for k in 0..points.len() {
        let Some((mine, _)) = &data[k] else {
            if points[k].status == "ran" {
                points[k].error_message = Some(
                    "no sandpile.json: the scene needs \"analysis\": {\"type\": \"sandpile\"}"
                        .into(),
                );
            }
            continue;
        };
        let g = group(&points[k]);
        let reference = (0..points.len())
            .filter(|&j| data[j].is_some() && group(&points[j]) == g)
            .max_by(|&a, &b| {
                let (ea, eb) = (data[a].as_ref().unwrap().1, data[b].as_ref().unwrap().1);
                ea.total_cmp(&eb)
                    .then(points[a].wall_seconds.total_cmp(&points[b].wall_seconds))
            });
        let Some(r) = reference else { continue };
        let theirs = &data[r].as_ref().expect("some").0;
        let mut err: f64 = 0.0;
        for (name, _, counted) in QUANTITIES {
            let (a, b) = (q(mine, name), q(theirs, name));
            let rel = ((a - b) / b).abs();
            if counted && rel.is_finite() {
                err = err.max(rel);
            }
            points[k]
                .analytic
                .push((format!("sandpile.{name}"), (a - b).abs(), b, rel));
        }
        points[k].error = err;
    }
}

/// The table of every run's quantities (value ± its own error) and error.
pub fn table(points: &[Point]) -> (String, Vec<String>, Vec<Vec<String>>) {
    let mut head = vec!["setting".to_string(), "wall time (s)".into()];
    head.extend(QUANTITIES.iter().map(|q| q.0.to_string()));
    head.push("error".into());
    let rows = points
        .iter()
        .map(|p| {
            let mut r = vec![p.label.clone(), fmt(p.wall_seconds)];
            let s = sandpile(p);
            for (name, e, _) in QUANTITIES {
                r.push(match &s {
                    None => "-".into(),
                    Some(v) if e.is_empty() => fmt(q(v, name)),
                    Some(v) => format!("{} ± {}", fmt(q(v, name)), fmt(q(v, e))),
                });
            }
            r.push(fmt(p.error));
            r
        })
        .collect();
    (
        "Table 2 quantities of every run (± the run's own sampling error)".into(),
        head,
        rows,
    )
}
