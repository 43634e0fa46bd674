//! `bridge study sandpile [--small] [--mode native|external|both] [--seeds 1,2,3]
//! [--cases all|dry-mono-mr0,...] [--set PATH=VALUE]... [--jobs N] [--resume | --report-only] --out DIR`

use std::path::PathBuf;

use clap::{Args, ValueEnum};

use super::sweep::ModeArg;
use crate::report::study::{self, StudyOptions};

#[derive(Clone, Debug, PartialEq, Eq, ValueEnum)]
pub enum StudyKind {
    /// The paper's eight sandpiles (Table 2).
    Sandpile,
}

#[derive(Args, Debug)]
pub struct StudyArgs {
    pub kind: StudyKind,
    /// The built-in sandpile-small (minutes a case) rather than sandpile (days a case).
    #[arg(long)]
    pub small: bool,
    /// Which mode runs the cases.
    #[arg(long, value_enum, default_value = "native")]
    pub mode: ModeArg,
    /// Pour seeds, comma-separated: each case runs once per seed.
    #[arg(long, default_value = "1", value_delimiter = ',')]
    pub seeds: Vec<u64>,
    /// The Table 2 columns to run: all, or a list like dry-mono-mr0,wet-mono-mr0.
    #[arg(long, default_value = "all")]
    pub cases: String,
    /// An override for every run (repeatable), after the case's own.
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub sets: Vec<String>,
    /// Runs at a time (each gets cores / N solver threads).
    #[arg(long, default_value_t = 1)]
    pub jobs: usize,
    /// Keep the runs whose folder under DIR/runs already holds a completed run.
    #[arg(long)]
    pub resume: bool,
    /// Run nothing: report the completed runs already under DIR/runs (the others show as not
    /// run), e.g. to write the report of a study stopped part-way.
    #[arg(long, conflicts_with = "resume")]
    pub report_only: bool,
    /// Where report.md, report.html, study.json, the figures and runs/ go.
    #[arg(long)]
    pub out: PathBuf,
}

pub fn main(a: StudyArgs) -> i32 {
    let StudyKind::Sandpile = a.kind;
    let cases = match study::parse_cases(&a.cases) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("error: --cases: {e}");
            return 2;
        }
    };
    let o = StudyOptions {
        small: a.small,
        mode: a.mode.into(),
        seeds: a.seeds,
        cases,
        sets: a.sets,
        jobs: a.jobs,
        resume: a.resume || a.report_only,
        report_only: a.report_only,
        out: a.out,
    };
    match study::study(&o) {
        Ok(runs) => {
            let not_run = runs.iter().filter(|r| r.status == "pending").count();
            let failed = runs
                .iter()
                .filter(|r| r.status != "pending" && r.sandpile.is_none())
                .count();
            println!(
                "{} runs ({failed} without an analysis, {not_run} not run) -> {}",
                runs.len(),
                o.out.join("report.html").display()
            );
            i32::from(failed > 0)
        }
        Err(e) => {
            eprintln!("error: study: {e}");
            1
        }
    }
}
