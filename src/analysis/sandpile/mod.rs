//! The sandpile analyses of Zhao & Shan (2013), section 4 (Table 2, Figs. 6-10), on a final
//! packing: `bridge analyze sandpile RUN_DIR`. They read only `particles_final.csv`,
//! `contacts_final.csv` and `scene.json` ([`input`]), so any run folder works, from either
//! mode or written by hand. Definitions and formulas: docs/sandpile.md and each module:
//! - [`pile`]: which particles are on the panel, and the panel's frame;
//! - [`repose_angle`]: surface points, the two line fits, H_a and H (Fig. 6);
//! - [`base_pressure`]: the ring pressures, dip, peak and relative dip (Fig. 7), normalised
//!   by the unit weight of [`unit_weight`] (which also checks the static balance);
//! - [`laguerre`] (on [`polyhedron`]) and [`void_ratio`]: radical cells and local void
//!   ratios (Figs. 8a, 9); [`gamma_fit`]: their Gamma fit (Fig. 8);
//! - [`satake_1982_fabric`]: the fabric tensor and its anisotropy; the force network (Fig. 10);
//! - [`plots`], [`slice_plots`] and [`table`]: the SVG figures and the Table-2-shaped
//!   Markdown.

pub mod base_pressure;
pub mod gamma_fit;
pub mod input;
pub mod laguerre;
pub mod pile;
pub mod plots;
pub mod polyhedron;
mod report;
pub mod repose_angle;
pub mod satake_1982_fabric;
pub mod slice_plots;
pub mod table;
pub mod unit_weight;
pub mod void_ratio;

use std::path::Path;

pub use report::{Figures, SandpileReport};
pub use unit_weight::Case;

/// An analysis error: the file (or field) at fault and why.
#[derive(Clone, Debug, PartialEq)]
pub struct Error {
    pub source: String,
    pub reason: String,
}

impl Error {
    pub fn new(source: &str, reason: impl Into<String>) -> Error {
        Error {
            source: source.to_string(),
            reason: reason.into(),
        }
    }
}

impl std::fmt::Display for Error {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.source, self.reason)
    }
}

impl std::error::Error for Error {}

/// Choices a user may change; the defaults are the documented definitions.
#[derive(Clone, Debug, Default)]
pub struct Options {
    /// Width of the base pressure rings in mean diameters (default: the larger of two
    /// diameters and a tenth of the ring region, see [`base_pressure::ring_width`]).
    pub ring_width_diameters: Option<f64>,
}

/// Analyses the run folder (numbers only).
pub fn analyze(run_dir: &Path) -> Result<SandpileReport, Error> {
    report::compute(run_dir, &Options::default()).map(|(r, _)| r)
}

/// Analyses the run folder and writes sandpile.json, sandpile.md and the figures into `out`.
pub fn analyze_and_write(
    run_dir: &Path,
    out: &Path,
    opts: &Options,
) -> Result<SandpileReport, Error> {
    let (rep, figs) = report::compute(run_dir, opts)?;
    report::write(out, &rep, &figs)?;
    Ok(rep)
}

/// The file names the analysis writes.
pub const OUTPUTS: [&str; 7] = [
    "sandpile.json",
    "sandpile.md",
    "fig6_repose_angle.svg",
    "fig7_base_pressure.svg",
    "fig8_void_ratio_distribution.svg",
    "fig9_void_ratio_map.svg",
    "fig10_force_network.svg",
];
