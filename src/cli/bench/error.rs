//! Why a benchmark could not run. The message is what `bridge bench` prints after `error:`.

use std::path::PathBuf;
use std::process::ExitStatus;

use crate::scene::SceneErrors;

#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    /// A bench case is not a valid scene (a bench bug, or a bad built-in scene).
    #[error("{0}")]
    Scene(#[from] SceneErrors),
    /// A bench case's JSON does not parse into a scene.
    #[error("{0}")]
    Json(#[from] serde_json::Error),
    /// A file or folder of a bench case could not be read or written.
    #[error("{}: {source}", path.display())]
    File {
        path: PathBuf,
        source: std::io::Error,
    },
    /// A temporary folder could not be made.
    #[error("{0}")]
    Temp(std::io::Error),
    /// The thread pool of a native run could not start.
    #[error("cannot start {threads} threads: {source}")]
    Threads {
        threads: usize,
        source: rayon::ThreadPoolBuildError,
    },
    /// A scene or template that cannot go to LIGGGHTS as it is.
    #[error(transparent)]
    ExternalScene(#[from] crate::run::external::error::SceneError),
    /// The scene cannot go to LIGGGHTS as an input.
    #[error(transparent)]
    Input(#[from] crate::run::external::input::InputError),
    /// An engine of external mode failed (the message names it and quotes its log).
    #[error(transparent)]
    External(#[from] crate::run::external::EngineError),
    #[error("mpirun not found (apt-get install openmpi-bin)")]
    NoMpirun,
    /// LIGGGHTS (or mpirun) could not be started.
    #[error("cannot start {}: {source}", exe.display())]
    Start {
        exe: PathBuf,
        source: std::io::Error,
    },
    /// LIGGGHTS printed an ERROR line.
    #[error("LIGGGHTS: {line} (see {})", dir.display())]
    Liggghts { line: String, dir: PathBuf },
    /// LIGGGHTS ended without the loop time of the timed run.
    #[error("LIGGGHTS gave no loop time for the timed run (exit {status}); last lines:\n{tail}")]
    NoLoopTime { status: ExitStatus, tail: String },
    /// A case lacks what the bench needs (a fluid, a field in a written file).
    #[error("{0}")]
    Missing(&'static str),
}

impl BenchError {
    /// An I/O error on `path`.
    pub fn file(path: impl Into<PathBuf>) -> impl FnOnce(std::io::Error) -> BenchError {
        let path = path.into();
        move |source| BenchError::File { path, source }
    }
}
