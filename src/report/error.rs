//! Errors of `bridge compare` and `bridge sweep`. Each message names the file, the argument
//! or the quantity, and the reason.

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// A file or folder that could not be read or written: what was tried, and why.
    #[error("{what}: {source}")]
    Io {
        what: String,
        #[source]
        source: std::io::Error,
    },
    /// A folder without a readable summary.json or scene.json.
    #[error("{} is not a run folder: {source}", dir.display())]
    NotARunFolder {
        dir: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A JSON file that does not parse.
    #[error("{}: {source} (cut off, or not written by bridge: give a run folder that `bridge run` wrote)", path.display())]
    Json {
        path: PathBuf,
        #[source]
        source: serde_json::Error,
    },
    /// A CSV file that does not parse.
    #[error("{}: {source}", path.display())]
    Csv {
        path: PathBuf,
        #[source]
        source: csv::Error,
    },
    /// An output, column or metric that the report needs and the run lacks.
    #[error("{0}")]
    Missing(String),
    /// A `--tolerance` pattern that matches no quantity: a usage error (exit status 2).
    #[error("--tolerance {0}: no quantity matches (see comparison.json)")]
    NoQuantityMatches(String),
    /// A recording (run.mcap) that cannot be read.
    #[error("{0}")]
    Recording(String),
    /// plotters failed to draw a plot.
    #[error("plot: {0}")]
    Plot(String),
    /// The sweep cannot go on: an empty or wholly invalid grid, or a mode that cannot run
    /// the scene.
    #[error("{0}")]
    Sweep(String),
    /// The study cannot start: nothing to run.
    #[error("{0}")]
    Study(String),
    /// A scene of the sweep or study that does not prepare (a bad --set, say).
    #[error("{scene}: {message}")]
    Scene { scene: String, message: String },
}

impl ReportError {
    pub fn io(what: impl Into<String>, source: std::io::Error) -> Self {
        ReportError::Io {
            what: what.into(),
            source,
        }
    }
}

/// A `--tolerance QUANTITY=REL` or `--vary PATH=v1,v2` argument that does not parse.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ArgError {
    #[error("'{0}' is not QUANTITY=REL")]
    NotQuantityRel(String),
    #[error("'{0}' is not a number")]
    NotANumber(String),
    #[error("tolerance {0} must be >= 0")]
    NegativeTolerance(String),
    #[error("'{0}' is not PATH=v1,v2,...")]
    NotPathValues(String),
    #[error("'{0}': an empty path or value")]
    EmptyPathOrValue(String),
    /// Linked paths (`a+b=[va,vb],...`) with a value that is not an array of one value per path.
    #[error("{path}: the linked paths need each value as an array of {n} values, got '{value}'")]
    LinkedValue {
        path: String,
        n: usize,
        value: String,
    },
    /// `--cases` naming a column the study does not have.
    #[error("unknown case '{case}' (known: all, {known})")]
    UnknownCase { case: String, known: String },
}
