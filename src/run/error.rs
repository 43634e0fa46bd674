//! Why a run failed. The message is what `bridge run` prints and summary.json keeps.

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// An output could not be written (disk full, folder removed, permissions).
    #[error("writing outputs in {}: {source}", dir.display())]
    Output {
        dir: PathBuf,
        source: std::io::Error,
    },
    /// LIGGGHTS or OpenFOAM failed, hung or could not be started; the message names the
    /// engine (and the rank) and quotes its log.
    #[error(transparent)]
    Engine(#[from] super::external::EngineError),
    /// The run became unstable: a non-finite value or a growing energy, with where.
    #[error("{0}")]
    Unstable(String),
    /// The scene asks for something the mode cannot do.
    #[error("{0}")]
    Unsupported(String),
}

impl RunError {
    /// An I/O error writing into the run folder `dir`.
    pub fn output(dir: &std::path::Path) -> impl Fn(std::io::Error) -> RunError + '_ {
        move |source| RunError::Output {
            dir: dir.to_path_buf(),
            source,
        }
    }
}

/// Why a run folder cannot be used, known before the run starts.
#[derive(Debug, thiserror::Error)]
pub enum OutDirError {
    #[error(
        "{} already holds a run (summary.json); choose another --out or pass --overwrite",
        .0.display()
    )]
    HoldsRun(PathBuf),
    #[error("cannot create {}: {source}", dir.display())]
    Create {
        dir: PathBuf,
        source: std::io::Error,
    },
    #[error("cannot write into {}: {source}; give a writable --out", dir.display())]
    NotWritable {
        dir: PathBuf,
        source: std::io::Error,
    },
}
