//! `bridge resume RUN_DIR`: continues a run from the newest whole checkpoint in its folder,
//! with the scene it stored (scene.json) and its thread count: a native run ends exactly as
//! it would have without stopping, an external one restarts LIGGGHTS and OpenFOAM from their
//! own restart files and ends within the engines' tolerances (docs/howto/resume.md).

use std::path::PathBuf;

use clap::Args;

use super::run::Progress;
use crate::run::{self, checkpoint, RunOptions};
use crate::scene;

#[derive(Args, Debug)]
pub struct ResumeArgs {
    /// The run folder (it holds scene.json and checkpoint/).
    pub run_dir: PathBuf,
    /// Progress on stderr, as for `bridge run`.
    #[arg(long, value_enum, default_value = "auto", value_name = "HOW")]
    pub progress: Progress,
    /// An external run on N MPI ranks per engine, as `bridge run --np` (default: the ranks
    /// the run had; LIGGGHTS redistributes its atoms, OpenFOAM's time is decomposed again).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
    pub np: Option<u32>,
    /// LIGGGHTS' ranks (overrides --np for the particles).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
    pub np_dem: Option<u32>,
    /// bridgeInterFoam's ranks (overrides --np for the fluid).
    #[arg(long, value_name = "M", value_parser = clap::value_parser!(u32).range(1..))]
    pub np_cfd: Option<u32>,
    /// Hosts for mpirun (default: the run's own host file).
    #[arg(long, value_name = "FILE")]
    pub hostfile: Option<PathBuf>,
}

/// The ranks of the resumed external run: those asked for, else the run's own (in the
/// checkpoint's engine state `state`).
fn ranks_of(
    a: &ResumeArgs,
    state: &[u8],
) -> Result<run::external::mpi::Ranks, super::run::RanksError> {
    let given = [a.np, a.np_dem, a.np_cfd].iter().any(Option::is_some) || a.hostfile.is_some();
    if !given {
        return Ok(run::external::restart::saved_ranks(state).unwrap_or_default());
    }
    super::run::ranks(&a.np, &a.np_dem, &a.np_cfd, &a.hostfile)
}

/// `threads`: the global --threads, if given.
pub fn main(a: ResumeArgs, threads: Option<usize>) -> i32 {
    let dir = a.run_dir.clone();
    let ck = match checkpoint::load(&dir) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("error: {e}");
            return 1;
        }
    };
    let scene_file = dir.join("scene.json");
    let (scene, _) = match scene::prepare(&scene_file.to_string_lossy(), &[]) {
        Ok(s) => s,
        Err(e) => {
            eprint!("error: {}: {e}", scene_file.display());
            return 1;
        }
    };
    let engines = match ck.mode.as_str() {
        m if m == run::Mode::Native.name() => None,
        m if m == run::Mode::External.name() => {
            let ranks = match ranks_of(&a, &ck.engine) {
                Ok(r) => r,
                Err(e) => {
                    eprintln!("error: {e}");
                    return 1;
                }
            };
            match run::external::engines(&scene, ranks) {
                Ok(e) => Some(e),
                Err(e) => {
                    eprintln!("error: {}: an external run: {e}", dir.display());
                    return 1;
                }
            }
        }
        m => {
            eprintln!(
                "error: {}: a checkpoint of mode `{m}`, which this bridge does not know",
                dir.display()
            );
            return 1;
        }
    };
    match threads {
        Some(n) if n != ck.threads => eprintln!(
            "warning: the run used {} threads, this resume {n}",
            ck.threads
        ),
        Some(_) => {}
        None => {
            if let Err(e) = rayon::ThreadPoolBuilder::new()
                .num_threads(ck.threads)
                .build_global()
            {
                eprintln!("error: cannot set up {} threads: {e}", ck.threads);
                return 1;
            }
        }
    }
    eprintln!(
        "{}: resuming at step {} (t = {} s)",
        scene.name, ck.step, ck.time
    );
    run::catch_signals();
    let opts = RunOptions {
        out: dir.clone(),
        progress: a.progress.mode(),
    };
    let summary = run::resume(&scene, &opts, ck, engines.as_ref());
    super::run::exit(&summary, &scene, &dir)
}
