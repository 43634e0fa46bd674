//! The Markdown table in the shape of the paper's Table 2 (Zhao & Shan 2013): one column per
//! analysed pile, and the paper's own columns for comparison.

use super::SandpileReport;

/// One column of the paper's Table 2.
#[derive(Clone, Copy, Debug)]
pub struct PaperColumn {
    pub polydisperse: bool,
    pub rolling_friction: f64,
    pub wet: bool,
    pub repose_angle_deg: f64,
    pub final_particles: usize,
    pub dip_stress: f64,
    pub peak_stress: f64,
    /// Per cent.
    pub relative_pressure_dip: f64,
    pub average_void_ratio: f64,
    pub fabric_anisotropy: f64,
}

impl PaperColumn {
    pub fn label(&self) -> String {
        format!(
            "paper: {}, μr = {}, {}",
            if self.polydisperse {
                "polydisperse"
            } else {
                "monosized"
            },
            self.rolling_friction,
            if self.wet { "wet" } else { "dry" }
        )
    }
}

const fn col(p: bool, mu_r: f64, wet: bool, v: [f64; 7]) -> PaperColumn {
    PaperColumn {
        polydisperse: p,
        rolling_friction: mu_r,
        wet,
        repose_angle_deg: v[0],
        final_particles: v[1] as usize,
        dip_stress: v[2],
        peak_stress: v[3],
        relative_pressure_dip: v[4],
        average_void_ratio: v[5],
        fabric_anisotropy: v[6],
    }
}

/// Table 2 of the paper, column by column (interparticle friction 0.7).
pub const PAPER_TABLE_2: [PaperColumn; 8] = [
    col(
        false,
        0.0,
        false,
        [22.4, 13348.0, 0.3865, 0.654, 40.90, 1.243, 0.2717],
    ),
    col(
        false,
        0.0,
        true,
        [20.6, 13138.0, 0.661, 0.724, 8.70, 1.27, 0.2368],
    ),
    col(
        false,
        0.1,
        false,
        [31.5, 11604.0, 0.345, 0.721, 52.15, 1.376, 0.4988],
    ),
    col(
        false,
        0.1,
        true,
        [22.6, 9476.0, 0.668, 0.776, 13.92, 1.397, 0.3919],
    ),
    col(
        true,
        0.0,
        false,
        [23.3, 14681.0, 0.572, 0.81, 34.18, 1.459, 0.0516],
    ),
    col(
        true,
        0.0,
        true,
        [20.6, 15000.0, 0.81, 0.93, 12.90, 1.481, 0.0839],
    ),
    col(
        true,
        0.1,
        false,
        [27.4, 14328.0, 0.63, 0.87, 27.59, 1.545, 0.1825],
    ),
    col(
        true,
        0.1,
        true,
        [26.0, 14989.0, 0.719, 0.878, 18.11, 1.571, 0.1853],
    ),
];

/// The paper's column for a pile of this kind, if its rolling friction is 0 or 0.1.
pub fn paper_column(polydisperse: bool, rolling_friction: f64, wet: bool) -> Option<PaperColumn> {
    PAPER_TABLE_2.iter().copied().find(|c| {
        c.polydisperse == polydisperse
            && c.wet == wet
            && (c.rolling_friction - rolling_friction).abs() < 1e-9
    })
}

fn pm(v: f64, e: f64, digits: usize) -> String {
    if e.is_finite() {
        format!("{v:.digits$} ± {e:.digits$}")
    } else {
        format!("{v:.digits$}")
    }
}

/// Rows of Table 2 for the given columns (name, report), then the paper's columns named.
pub fn markdown(columns: &[(String, &SandpileReport)], paper: &[PaperColumn]) -> String {
    let mut head = vec!["Sandpile characteristics".to_string()];
    head.extend(columns.iter().map(|c| c.0.clone()));
    head.extend(paper.iter().map(PaperColumn::label));
    let mut out = format!("| {} |\n|{}\n", head.join(" | "), "---|".repeat(head.len()));
    type Row<'a> = (
        &'a str,
        Box<dyn Fn(&SandpileReport) -> String>,
        Box<dyn Fn(&PaperColumn) -> String>,
    );
    let rows: Vec<Row> = vec![
        (
            "Repose angle φ (°)",
            Box::new(|r| pm(r.repose_angle_deg, r.repose_angle_err_deg, 1)),
            Box::new(|p| format!("{:.1}", p.repose_angle_deg)),
        ),
        (
            "Final particle number in the sandpile",
            Box::new(|r| r.final_particles.to_string()),
            Box::new(|p| p.final_particles.to_string()),
        ),
        (
            "Normalized dip stress",
            Box::new(|r| pm(r.dip_stress, r.dip_stress_err, 3)),
            Box::new(|p| format!("{}", p.dip_stress)),
        ),
        (
            "Normalized peak stress (by γ H_a)",
            Box::new(|r| pm(r.peak_stress, r.peak_stress_err, 3)),
            Box::new(|p| format!("{}", p.peak_stress)),
        ),
        (
            "Relative pressure dip (%)",
            Box::new(|r| {
                pm(
                    100.0 * r.relative_pressure_dip,
                    100.0 * r.relative_pressure_dip_err,
                    1,
                )
            }),
            Box::new(|p| format!("{:.2}", p.relative_pressure_dip)),
        ),
        (
            "Average void ratio",
            Box::new(|r| format!("{:.3}", r.average_void_ratio)),
            Box::new(|p| format!("{}", p.average_void_ratio)),
        ),
        (
            "Fabric anisotropy",
            Box::new(|r| format!("{:.4}", r.fabric_anisotropy)),
            Box::new(|p| format!("{}", p.fabric_anisotropy)),
        ),
    ];
    for (name, ours, theirs) in &rows {
        let mut cells = vec![name.to_string()];
        cells.extend(columns.iter().map(|c| ours(c.1)));
        cells.extend(paper.iter().map(theirs));
        out.push_str(&format!("| {} |\n", cells.join(" | ")));
    }
    out
}
