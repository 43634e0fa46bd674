//! `bridge sweep SCENE --vary PATH=v1,v2 [--vary ...] [--set PATH=VALUE]... [--mode M]
//! [--reference analytic|finest] [--jobs N] --out DIR`

use std::path::PathBuf;

use clap::{Args, ValueEnum};

use crate::report::sweep::{self, Reference, SweepMode, SweepOptions, Vary};

/// `--mode`: the command line's names of [`SweepMode`] (clap stays in cli/).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ModeArg {
    Native,
    External,
    Both,
}

impl From<ModeArg> for SweepMode {
    fn from(m: ModeArg) -> Self {
        match m {
            ModeArg::Native => SweepMode::Native,
            ModeArg::External => SweepMode::External,
            ModeArg::Both => SweepMode::Both,
        }
    }
}

/// `--reference`: the command line's names of [`Reference`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ReferenceArg {
    Analytic,
    Finest,
    /// Sandpiles: the Table 2 quantities against the stiffest run.
    Stiffest,
}

impl From<ReferenceArg> for Reference {
    fn from(r: ReferenceArg) -> Self {
        match r {
            ReferenceArg::Analytic => Reference::Analytic,
            ReferenceArg::Finest => Reference::Finest,
            ReferenceArg::Stiffest => Reference::Stiffest,
        }
    }
}

#[derive(Args, Debug)]
pub struct SweepArgs {
    /// A scene file or built-in name.
    pub scene: String,
    /// A scene path and its values, e.g. coupling.interval=10,50 (repeatable: the grid is
    /// every combination). Values are read as with --set; commas inside [...] stay.
    #[arg(long = "vary", value_name = "PATH=V1,V2,...", required = true)]
    pub vary: Vec<Vary>,
    /// A fixed override for every run (repeatable).
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub sets: Vec<String>,
    /// Which mode runs the grid.
    #[arg(long, value_enum, default_value = "native")]
    pub mode: ModeArg,
    /// What the error is measured against.
    #[arg(long, value_enum, default_value = "analytic")]
    pub reference: ReferenceArg,
    /// Runs at a time (each gets cores / N solver threads; timings are cleanest with 1).
    #[arg(long, default_value_t = 1)]
    pub jobs: usize,
    /// Record every run (run.mcap); the consolidation isochrones of the report need it.
    #[arg(long)]
    pub record: bool,
    /// Reuse the grid points whose run folder under DIR/runs already holds a completed run
    /// (their wall time is the one measured then).
    #[arg(long)]
    pub resume: bool,
    /// Where sweep.csv, sweep.json, report.html, report.md and runs/ go.
    #[arg(long)]
    pub out: PathBuf,
}

pub fn main(a: SweepArgs) -> i32 {
    let o = SweepOptions {
        scene: a.scene,
        vary: a.vary,
        sets: a.sets,
        mode: a.mode.into(),
        reference: a.reference.into(),
        jobs: a.jobs,
        out: a.out,
        record: a.record,
        resume: a.resume,
    };
    match sweep::sweep(&o) {
        Ok(points) => {
            let front: Vec<&str> = points
                .iter()
                .filter(|p| p.pareto)
                .map(|p| p.label.as_str())
                .collect();
            let failed = points.iter().filter(|p| p.status == "failed").count();
            let invalid = points.iter().filter(|p| p.status == "invalid").count();
            println!(
                "{} runs ({failed} failed, {invalid} invalid settings skipped); Pareto-optimal: {} -> {}",
                points.len(),
                front.join("; "),
                o.out.join("report.html").display()
            );
            i32::from(failed > 0)
        }
        Err(e) => {
            eprintln!("error: sweep: {e}");
            1
        }
    }
}
