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
}

/// `threads`: the global --threads, if given.
pub fn main(a: ResumeArgs, threads: Option<usize>) -> i32 {
    let dir = a.run_dir;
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
            match run::external::engines(&scene, Default::default()) {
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
