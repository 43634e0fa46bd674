//! `bridge compare RUN_A RUN_B | RUN --analytic [--tolerance QUANTITY=REL]... --out DIR`

use std::path::PathBuf;

use clap::Args;

use crate::report::compare::{self, Tolerance};
use crate::report::ReportError;

#[derive(Args, Debug)]
pub struct CompareArgs {
    /// Run folders: two to compare with each other, or one with --analytic.
    #[arg(required = true, num_args = 1..=2)]
    pub runs: Vec<PathBuf>,
    /// Compare the run with its scene's analytical solution.
    #[arg(long)]
    pub analytic: bool,
    /// Fail (exit 1) when the max relative difference of a quantity exceeds REL; QUANTITY
    /// may hold `*` and `?` (e.g. 'trace.*.z=1e-3'). Repeatable.
    #[arg(long = "tolerance", value_name = "QUANTITY=REL")]
    pub tolerances: Vec<Tolerance>,
    /// Where report.html, report.md and comparison.json go.
    #[arg(long)]
    pub out: PathBuf,
}

pub fn main(a: CompareArgs) -> i32 {
    let b = match (a.analytic, a.runs.len()) {
        (true, 1) => None,
        (false, 2) => Some(a.runs[1].as_path()),
        (true, _) => {
            eprintln!("error: --analytic compares one run with its analytical solution: give one run folder");
            return 2;
        }
        (false, _) => {
            eprintln!("error: give two run folders, or one with --analytic");
            return 2;
        }
    };
    match compare::compare(&a.runs[0], b, &a.tolerances, &a.out) {
        Ok(c) => {
            // As the report's verdict: the curves and analytical figures, not the metrics
            // (often near zero in both runs, where a relative difference says little).
            let worst = c
                .diffs
                .iter()
                .filter(|d| !d.quantity.starts_with("metric."))
                .max_by(|x, y| x.max_rel.total_cmp(&y.max_rel))
                .map(|d| {
                    format!(
                        "largest relative difference {:.3e} ({})",
                        d.max_rel, d.quantity
                    )
                })
                .unwrap_or_default();
            println!(
                "{} quantities compared, {worst} -> {}",
                c.diffs.len(),
                a.out.join("report.html").display()
            );
            if c.passed {
                0
            } else {
                eprintln!(
                    "error: a tolerance was exceeded (see {})",
                    a.out.join("report.md").display()
                );
                1
            }
        }
        Err(e) => {
            eprintln!("error: compare: {e}");
            if matches!(e, ReportError::NoQuantityMatches(_)) {
                2
            } else {
                1
            }
        }
    }
}
