//! `bridge analyze sandpile RUN_DIR [--out DIR] [--ring-width D]`: the paper's sandpile
//! analyses on a final packing (docs/sandpile.md).

use std::path::PathBuf;

use clap::{Args, Subcommand};

use crate::analysis::sandpile::{self, Options};

#[derive(Args, Debug)]
pub struct AnalyzeArgs {
    #[command(subcommand)]
    pub what: AnalyzeWhat,
}

#[derive(Subcommand, Debug)]
pub enum AnalyzeWhat {
    /// Repose angle, base pressure dip, Voronoi void ratio and fabric of a sandpile
    /// (sandpile.json, sandpile.md and the figures of the paper's Figs. 6-10).
    Sandpile(SandpileArgs),
}

#[derive(Args, Debug)]
pub struct SandpileArgs {
    /// A run folder holding particles_final.csv, contacts_final.csv and scene.json.
    pub run_dir: PathBuf,
    /// Where the outputs go (default: the run folder).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Width of the base pressure rings in mean particle diameters (default: the larger of
    /// 2 and a tenth of the panel).
    #[arg(long, value_name = "DIAMETERS")]
    pub ring_width: Option<f64>,
}

pub fn main(a: AnalyzeArgs) -> i32 {
    match a.what {
        AnalyzeWhat::Sandpile(s) => sandpile_main(s),
    }
}

fn sandpile_main(a: SandpileArgs) -> i32 {
    if let Some(w) = a.ring_width {
        if !(w > 0.0 && w.is_finite()) {
            eprintln!("error: --ring-width must be a positive number of diameters, not {w}");
            return 2;
        }
    }
    let out = a.out.clone().unwrap_or_else(|| a.run_dir.clone());
    let opts = Options {
        ring_width_diameters: a.ring_width,
    };
    let t0 = std::time::Instant::now();
    match sandpile::analyze_and_write(&a.run_dir, &out, &opts) {
        Ok(r) => {
            println!(
                "{} particles in the pile: repose angle {:.1} ± {:.1}°, H_a {:.2} mm, dip {:.3} ± {:.3}, peak {:.3} ± {:.3}, relative dip {:.1} ± {:.1}%, e {:.3}, Gamma k {:.2}, anisotropy {:.4}; static balance {:.4} ({:.2} s) -> {}",
                r.final_particles,
                r.repose_angle_deg,
                r.repose_angle_err_deg,
                r.apex_height * 1e3,
                r.dip_stress,
                r.dip_stress_err,
                r.peak_stress,
                r.peak_stress_err,
                100.0 * r.relative_pressure_dip,
                100.0 * r.relative_pressure_dip_err,
                r.average_void_ratio,
                r.gamma_shape,
                r.fabric_anisotropy,
                r.static_balance.ratio,
                t0.elapsed().as_secs_f64(),
                out.join("sandpile.json").display()
            );
            0
        }
        Err(e) => {
            eprintln!("error: analyze sandpile {}: {e}", a.run_dir.display());
            1
        }
    }
}
