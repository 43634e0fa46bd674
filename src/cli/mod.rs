//! The command line. Exit status: 0 success, 1 a failed run or an invalid scene, 2 a usage
//! error (clap's own exit code for bad arguments).

pub mod analyze;
pub mod bench;
pub mod bench_fluid;
pub mod check;
pub mod check_estimate;
pub mod compare;
mod malloc;
pub mod replay;
pub mod resume;
pub mod run;
pub mod run_summary;
pub mod scenes;
pub mod setup;
pub mod study;
pub mod sweep;

use clap::{Parser, Subcommand};

#[derive(Parser, Debug)]
#[command(
    name = "bridge",
    version,
    about = "Coupled CFD-DEM for geomechanics: sand settling into water, consolidation, sandpiles under water"
)]
pub struct Cli {
    /// Worker threads for the native solver (default: all cores). Results do not depend on it.
    #[arg(long, global = true)]
    pub threads: Option<usize>,
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Run a scene (a file or a built-in name; the default scene when none is given).
    Run(run::RunArgs),
    /// Continue an interrupted or killed native run from its last checkpoint.
    Resume(resume::ResumeArgs),
    /// Validate a scene and print what governs its stability.
    Check(check::CheckArgs),
    /// List the built-in scenes, or print one as JSON (`bridge scenes show NAME`).
    Scenes(scenes::ScenesArgs),
    /// Benchmarks of the native solver (particle-steps per second).
    Bench(bench::BenchArgs),
    /// Install and build what external mode needs (`bridge setup external`), or check it.
    Setup(setup::SetupArgs),
    /// Regenerate a run's CSV and VTK outputs from its recording (run.mcap).
    Replay(replay::ReplayArgs),
    /// Compare two runs of a scene, or a run with its analytical solution (report.html).
    Compare(compare::CompareArgs),
    /// Run a grid of settings and plot error against cost (Pareto front).
    Sweep(sweep::SweepArgs),
    /// Analyse a run's final state (`bridge analyze sandpile RUN_DIR`).
    Analyze(analyze::AnalyzeArgs),
    /// Run the paper's sandpile cases and report them beside its Table 2
    /// (`bridge study sandpile --small --out DIR`).
    Study(study::StudyArgs),
}

pub fn main() -> i32 {
    malloc::keep_freed_memory();
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() { 2 } else { 0 };
        }
    };
    if let Some(n) = cli.threads {
        if n == 0 {
            eprintln!("error: --threads must be at least 1");
            return 2;
        }
        if let Err(e) = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
        {
            eprintln!("error: cannot set up {n} threads: {e}");
            return 1;
        }
    }
    match cli.command {
        Command::Run(a) => run::main(a),
        Command::Resume(a) => resume::main(a, cli.threads),
        Command::Check(a) => check::main(a),
        Command::Scenes(a) => scenes::main(a),
        Command::Bench(a) => bench::main(a),
        Command::Setup(a) => setup::main(a),
        Command::Replay(a) => replay::main(a),
        Command::Compare(a) => compare::main(a),
        Command::Sweep(a) => sweep::main(a),
        Command::Analyze(a) => analyze::main(a),
        Command::Study(a) => study::main(a),
    }
}
