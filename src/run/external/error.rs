//! Why external mode failed: [`EngineError`], which `RunError::Engine` takes. Every message
//! names the engine and, for a failure of a running engine, what happened, the MPI rank
//! where mpirun or /proc says which, and the last lines of the engine's log.

use std::path::PathBuf;

/// The engines of external mode.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Engine {
    Liggghts,
    OpenFoam,
}

impl std::fmt::Display for Engine {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Engine::Liggghts => "LIGGGHTS",
            Engine::OpenFoam => "OpenFOAM (bridgeInterFoam)",
        })
    }
}

/// What a running engine did wrong.
#[derive(Debug, thiserror::Error)]
pub enum Fault {
    /// An `ERROR` line (LIGGGHTS) or an `error` answer (bridgeInterFoam), quoted.
    #[error("reported an error: {0}")]
    Reported(String),
    /// The process ended; its exit status as the OS gives it.
    #[error("exited unexpectedly ({0})")]
    Exited(String),
    #[error("exited while starting ({0})")]
    ExitedStarting(String),
    /// Silent for longer than the timeout, in seconds.
    #[error("was silent for {0:.0} s (timeout; set BRIDGE_EXTERNAL_TIMEOUT to change it) and was stopped")]
    Silent(f64),
    #[error("stopped taking commands ({0})")]
    StoppedTakingCommands(String),
    #[error("closed its answer pipe")]
    ClosedPipe,
    #[error("answered '{line}' to step {step}")]
    Answered { line: String, step: u64 },
    #[error("did not open its exchange pipe (timeout)")]
    NoPipe,
    #[error("opening to_foam: {0}")]
    OpenPipe(std::io::Error),
    #[error("is not running")]
    NotRunning,
}

/// A running engine failed and was stopped.
#[derive(Debug, thiserror::Error)]
#[error("{engine} {fault}{ranks}; last lines of {}:\n{tail}", log.display())]
pub struct Failure {
    pub engine: Engine,
    pub fault: Fault,
    /// The rank that failed, where known: a stopped rank (/proc), or the one mpirun named.
    pub rank: Option<u32>,
    /// What mpirun or /proc said about the ranks ("; stopped: rank 1 (pid 42)", " (mpirun
    /// noticed that process rank 1 ...)"), empty when nothing.
    pub ranks: String,
    pub log: PathBuf,
    /// The last lines of `log` (or of the screen when the log is empty).
    pub tail: String,
}

/// Why an engine could not be set up, started or talked to.
#[derive(Debug, thiserror::Error)]
pub enum EngineError {
    #[error(transparent)]
    Failed(Box<Failure>),
    /// An external checkpoint that could not be written or read back.
    #[error(transparent)]
    Restart(#[from] RestartError),
    /// The engine is not installed: how to install it.
    #[error("{0}")]
    Missing(&'static str),
    #[error("cannot start {engine} ({}): {source}", exe.display())]
    Spawn {
        engine: Engine,
        exe: PathBuf,
        source: std::io::Error,
    },
    #[error("{0} is not running")]
    NotRunning(Engine),
    /// SIGINT or SIGTERM came while the engine worked: it was killed, its state since the
    /// last exchange lost (the run ends "interrupted", not failed).
    #[error("{0} was stopped by an interruption (SIGINT or SIGTERM) while it worked")]
    Interrupted(Engine),
    #[error("cannot start the engine driver's runtime: {0}")]
    Runtime(std::io::Error),
    /// A file of the exchange or the case could not be read or written.
    #[error("{}: {source}", path.display())]
    File {
        path: PathBuf,
        source: std::io::Error,
    },
    /// Writing a set of exchange files (`what` names them).
    #[error("writing the {what}: {source}")]
    Write {
        what: &'static str,
        source: std::io::Error,
    },
    #[error("mkfifo {}: {source}", path.display())]
    Fifo {
        path: PathBuf,
        source: nix::errno::Errno,
    },
    #[error("opening from_foam: {0}")]
    AnswerPipe(std::io::Error),
    /// A raw float64 field of the wrong size.
    #[error("{} has {got} bytes, expected {expected}", path.display())]
    FieldSize {
        path: PathBuf,
        got: usize,
        expected: usize,
    },
    #[error("dump {}: {reason}", path.display())]
    Dump { path: PathBuf, reason: DumpError },
    /// decomposePar's cellProcAddressing of one rank.
    #[error("{}: {reason}", path.display())]
    Addressing {
        path: PathBuf,
        reason: AddressingError,
    },
    #[error("decomposePar gave cell {0} to no rank")]
    Unassigned(usize),
    #[error("OpenFOAM template {path}: placeholder @{name}@ has no value")]
    Placeholder { path: &'static str, name: String },
    #[error("cannot run OpenFOAM's {tool}: {source}")]
    ToolSpawn {
        tool: String,
        source: std::io::Error,
    },
    #[error("OpenFOAM's {tool} failed ({status}); last lines of {}:\n{tail}", log.display())]
    Tool {
        tool: String,
        status: std::process::ExitStatus,
        log: PathBuf,
        tail: String,
    },
    /// LIGGGHTS did not print what it was asked for (`what`), with what it printed.
    #[error("LIGGGHTS did not print {what}: {lines:?}")]
    NoAnswer {
        what: &'static str,
        lines: Vec<String>,
    },
}

impl From<Failure> for EngineError {
    fn from(f: Failure) -> Self {
        EngineError::Failed(Box::new(f))
    }
}

impl EngineError {
    /// `File` for an I/O error on `path`.
    pub fn file(path: &std::path::Path) -> impl Fn(std::io::Error) -> EngineError + '_ {
        move |source| EngineError::File {
            path: path.to_path_buf(),
            source,
        }
    }

    /// The engine, where the error concerns a running one.
    pub fn engine(&self) -> Option<Engine> {
        match self {
            EngineError::Failed(f) => Some(f.engine),
            EngineError::Spawn { engine, .. } | EngineError::NotRunning(engine) => Some(*engine),
            _ => None,
        }
    }

    /// The MPI rank that failed, where known.
    pub fn rank(&self) -> Option<u32> {
        match self {
            EngineError::Failed(f) => f.rank,
            _ => None,
        }
    }
}

/// A scene that external mode cannot hand to LIGGGHTS as it is (refused before either
/// engine starts, with the field named).
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    #[error(
        "walls[{0}]: the plane does not cross the domain: remove it or move it into the domain"
    )]
    PlaneOutside(usize),
    #[error("walls[{wall}] ({kind}): its mesh for LIGGGHTS would need {triangles} triangles (at most {max}): the wall is too long for its radius")]
    TooManyTriangles {
        wall: usize,
        kind: &'static str,
        triangles: usize,
        max: usize,
    },
    #[error("walls[{wall}] ({kind}): reaches {axis} from {from:e} to {to:e} m, outside the domain ({lo:e} to {hi:e} m): external mode sends it to LIGGGHTS as a mesh, which must lie inside the domain; shorten the wall or enlarge the domain")]
    MeshOutside {
        wall: usize,
        kind: &'static str,
        axis: &'static str,
        from: f64,
        to: f64,
        lo: f64,
        hi: f64,
    },
    #[error("walls[{wall}] ({kind}): its mesh for LIGGGHTS has a triangle with an angle under {min_deg} degree, which LIGGGHTS rejects (a very long thin wall or a plane grazing a corner of the domain)")]
    ThinTriangle {
        wall: usize,
        kind: &'static str,
        min_deg: f64,
    },
    #[error("pour.region: external mode supports cylinders along x, y or z only")]
    PourAxis,
    #[error("pour.start: external mode starts a pour at t = 0 only (LIGGGHTS 3.8 will not run a step with no atoms before a later first event); set pour.start = 0, or run with --native")]
    PourStart,
    #[error("template has no placeholder {0}")]
    UnusedKey(String),
    #[error("template placeholder left unfilled: {0}")]
    Unfilled(String),
}

/// A LIGGGHTS dump bridge cannot read.
#[derive(Debug, thiserror::Error)]
pub enum DumpError {
    #[error("bad timestep")]
    Timestep,
    #[error("{source} in '{row}'")]
    Number {
        row: String,
        source: std::num::ParseFloatError,
    },
    #[error("bad row '{0}'")]
    Row(String),
    /// The per-rank files of one dump are at different steps.
    #[error("rank {rank}'s file is at step {step}, rank 0's at {first}")]
    Steps { rank: usize, step: u64, first: u64 },
}

/// An ASCII labelList bridge cannot read.
#[derive(Debug, thiserror::Error)]
pub enum AddressingError {
    #[error("FoamFile header not closed")]
    Header,
    #[error("no '(' (a binary labelList?)")]
    NoOpen,
    #[error("no count before '('")]
    NoCount,
    #[error("no ')'")]
    NoClose,
    #[error("a label that is not a number: {0}")]
    Label(std::num::ParseIntError),
    #[error("{got} labels, the count says {count}")]
    Count { got: usize, count: usize },
    #[error("cell {0} out of range or twice")]
    Cell(usize),
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failure_names_the_engine_the_rank_and_quotes_the_log() {
        let e: EngineError = Failure {
            engine: Engine::OpenFoam,
            fault: Fault::Exited("signal: 9 (SIGKILL)".into()),
            rank: Some(1),
            ranks: " (mpirun noticed that process rank 1 with PID 7 exited on signal 9)".into(),
            log: PathBuf::from("/run/openfoam.log"),
            tail: "Time = 0.01".into(),
        }
        .into();
        assert_eq!(
            e.to_string(),
            "OpenFOAM (bridgeInterFoam) exited unexpectedly (signal: 9 (SIGKILL)) (mpirun noticed \
             that process rank 1 with PID 7 exited on signal 9); last lines of /run/openfoam.log:\n\
             Time = 0.01"
        );
        assert_eq!((e.engine(), e.rank()), (Some(Engine::OpenFoam), Some(1)));
        let s = Fault::Silent(60.0).to_string();
        assert!(s.starts_with("was silent for 60 s"), "{s}");
    }
}

/// An external checkpoint (LIGGGHTS' restart file, OpenFOAM's time folder) that could not be
/// written or read back.
#[derive(Debug, thiserror::Error)]
pub enum RestartError {
    #[error("checkpoint: {}: {source}", path.display())]
    File {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("the LIGGGHTS input has no `{0}` to replace with read_restart")]
    NoDataLine(&'static str),
    #[error("the LIGGGHTS input does not hold the pour's commands")]
    NoPour,
    #[error("{}: no OpenFOAM time folder", .0.display())]
    NoTimeFolder(PathBuf),
    #[error("LIGGGHTS' restart file is at step {restart}, the checkpoint at {checkpoint}")]
    StepMismatch { restart: u64, checkpoint: u64 },
}
