//! A scene with `"analysis": {"type": "sandpile"}` is analysed when its run ends: the run
//! folder then holds `particles_final.csv`, `contacts_final.csv` and `scene.json`, which is
//! all `bridge analyze sandpile` reads, so this is that command run on the folder
//! (sandpile.json, sandpile.md and the figures of docs/sandpile.md) with the Table 2
//! headline figures copied into summary.json's metrics.
//!
//! A pile the analysis cannot measure (nothing on the panel yet, a layer too thin for a
//! fit) does not fail the run: summary.json's `sandpile_error` says why, and
//! `bridge analyze sandpile` can be run again later.

use std::path::Path;

use serde_json::{json, Value};

use super::engine::{Control, Observer};
use super::error::RunError;
use crate::analysis::sandpile::{self, SandpileReport};
use crate::output::frame::Frame;
use crate::output::summary::Summary;

pub struct SandpileEnd;

/// The Table 2 figures of a report, as summary.json metrics (the names of sandpile.json).
pub fn headline(r: &SandpileReport) -> Vec<(&'static str, Value)> {
    vec![
        ("repose_angle_deg", json!(r.repose_angle_deg)),
        ("repose_angle_err_deg", json!(r.repose_angle_err_deg)),
        ("apex_height", json!(r.apex_height)),
        ("flat_top_height", json!(r.flat_top_height)),
        ("dip_stress", json!(r.dip_stress)),
        ("dip_stress_err", json!(r.dip_stress_err)),
        ("peak_stress", json!(r.peak_stress)),
        ("peak_stress_err", json!(r.peak_stress_err)),
        ("relative_pressure_dip", json!(r.relative_pressure_dip)),
        (
            "relative_pressure_dip_err",
            json!(r.relative_pressure_dip_err),
        ),
        ("average_void_ratio", json!(r.average_void_ratio)),
        ("gamma_shape", json!(r.gamma_shape)),
        ("gamma_scale", json!(r.gamma_scale)),
        ("fabric_anisotropy", json!(r.fabric_anisotropy)),
        ("final_particles", json!(r.final_particles)),
        ("static_balance", json!(r.static_balance.ratio)),
    ]
}

impl Observer for SandpileEnd {
    fn output(&mut self, _f: &Frame) -> Result<Control, RunError> {
        Ok(Control::Continue)
    }

    fn finish(&mut self, s: &mut Summary, out: &Path) -> Result<(), RunError> {
        let opts = sandpile::Options::default();
        match sandpile::analyze_and_write(out, out, &opts) {
            Ok(r) => {
                for (k, v) in headline(&r) {
                    s.metrics.insert(k.into(), v);
                }
            }
            Err(e) => {
                s.metrics
                    .insert("sandpile_error".into(), json!(e.to_string()));
            }
        }
        Ok(())
    }
}
