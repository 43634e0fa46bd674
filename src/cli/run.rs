//! `bridge run [--native | --external] [SCENE] [--out DIR] [--set PATH=VALUE]...`

use std::io::IsTerminal;
use std::path::PathBuf;

use clap::Args;

use crate::output::record::{FieldsEvery, RecordOptions};
use crate::output::summary::Status;
use crate::run::{self, external, Mode, ProgressMode, RunOptions};
use crate::scene::{self, builtin};

#[derive(Args, Debug)]
pub struct RunArgs {
    /// The built-in solver (default).
    #[arg(long, conflicts_with = "external")]
    pub native: bool,
    /// LIGGGHTS and OpenFOAM, orchestrated by bridge.
    #[arg(long)]
    pub external: bool,
    /// A scene file, or the name of a built-in scene (`bridge scenes`).
    pub scene: Option<String>,
    /// Run folder (default: a new folder under runs/).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Override a scene field by its dotted path, e.g. --set time.end=0.1 (repeatable).
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub sets: Vec<String>,
    /// Reuse an --out folder that already holds a run.
    #[arg(long)]
    pub overwrite: bool,
    /// Record the run into run.mcap (the default; docs/recording.md).
    #[arg(long, overrides_with = "no_record")]
    pub record: bool,
    /// Do not write run.mcap.
    #[arg(long, overrides_with = "record")]
    pub no_record: bool,
    /// When run.mcap holds the fluid fields.
    #[arg(long, value_enum, default_value = "output", value_name = "WHEN")]
    pub record_fields: Fields,
    /// External mode on MPI: LIGGGHTS and bridgeInterFoam on N ranks each (mpirun,
    /// decomposePar); `bridge setup --check` says the largest N of this machine.
    #[arg(long, value_name = "N", requires = "external", value_parser = clap::value_parser!(u32).range(1..))]
    pub np: Option<u32>,
    /// LIGGGHTS' ranks (overrides --np for the particles).
    #[arg(long, value_name = "N", requires = "external", value_parser = clap::value_parser!(u32).range(1..))]
    pub np_dem: Option<u32>,
    /// bridgeInterFoam's ranks (overrides --np for the fluid).
    #[arg(long, value_name = "M", requires = "external", value_parser = clap::value_parser!(u32).range(1..))]
    pub np_cfd: Option<u32>,
    /// Hosts for mpirun (Open MPI host file); the run folder must be on a file system that
    /// every host shares (docs/cluster.md).
    #[arg(long, value_name = "FILE", requires = "external")]
    pub hostfile: Option<PathBuf>,
    /// Progress on stderr: a bar on a terminal, a line every few seconds otherwise (auto).
    #[arg(long, value_enum, default_value = "auto", value_name = "HOW")]
    pub progress: Progress,
    /// Write a checkpoint every N DEM steps (`1000`) or seconds of wall time (`30s`), for
    /// `bridge resume` (the scene's `checkpoint`; one is always written at Ctrl-C, except by
    /// an external run stopped while an engine works: the last one stands).
    #[arg(long, value_name = "N|Ss")]
    pub checkpoint_every: Option<String>,
}

/// `--progress`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Progress {
    /// A bar when stderr is a terminal, plain lines every few seconds when it is not.
    Auto,
    /// A bar.
    Bar,
    /// Plain lines every few seconds.
    Lines,
    /// Nothing.
    Off,
}

impl Progress {
    pub fn mode(self) -> ProgressMode {
        match self {
            Progress::Auto if std::io::stderr().is_terminal() => ProgressMode::Bar,
            Progress::Auto | Progress::Lines => ProgressMode::Lines,
            Progress::Bar => ProgressMode::Bar,
            Progress::Off => ProgressMode::Off,
        }
    }
}

/// `--record-fields`: when the recording holds the fluid's cell fields.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Fields {
    /// At every output (the VTK frames' times).
    Output,
    /// At every exchange (large: cells x exchanges).
    Exchange,
    /// Never.
    None,
}

impl From<Fields> for FieldsEvery {
    fn from(f: Fields) -> Self {
        match f {
            Fields::Output => FieldsEvery::Output,
            Fields::Exchange => FieldsEvery::Exchange,
            Fields::None => FieldsEvery::None,
        }
    }
}

/// Why the ranks asked for cannot be had.
#[derive(Debug, thiserror::Error)]
pub(super) enum RanksError {
    #[error("--hostfile {}: {source}", path.display())]
    Hostfile {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error(
        "--np above 1 needs mpirun (Open MPI: apt-get install openmpi-bin); \
         `bridge setup --check` reports it"
    )]
    NoMpirun,
}

/// The ranks of `--np`, `--np-dem`, `--np-cfd` and `--hostfile`; Err when MPI is asked
/// for and `mpirun` or the host file is missing.
pub(super) fn ranks(
    np: &Option<u32>,
    dem: &Option<u32>,
    cfd: &Option<u32>,
    hostfile: &Option<PathBuf>,
) -> Result<external::mpi::Ranks, RanksError> {
    let n = np.unwrap_or(1) as usize;
    let r = external::mpi::Ranks {
        dem: dem.map_or(n, |d| d as usize),
        cfd: cfd.map_or(n, |c| c as usize),
        hostfile: match hostfile {
            Some(h) => Some(
                std::fs::canonicalize(h).map_err(|source| RanksError::Hostfile {
                    path: h.clone(),
                    source,
                })?,
            ),
            None => None,
        },
    };
    if (r.dem > 1 || r.cfd > 1) && external::mpi::find_mpirun().is_none() {
        return Err(RanksError::NoMpirun);
    }
    Ok(r)
}

pub fn main(a: RunArgs) -> i32 {
    let mode = if a.external {
        Mode::External
    } else {
        Mode::Native
    };
    let arg = a.scene.unwrap_or_else(|| builtin::DEFAULT.to_string());
    let (mut scene, source) = match scene::prepare(&arg, &a.sets) {
        Ok(s) => s,
        Err(e) => {
            eprint!("error: {e}");
            return 1;
        }
    };
    let checkpoints = match &a.checkpoint_every {
        Some(f) => run::checkpoint::apply_flag(&mut scene, f),
        None => run::checkpoint::validate(&scene),
    };
    if let Err(e) = checkpoints {
        eprintln!("error: {e}");
        return 1;
    }
    if mode == Mode::External {
        if let Err(e) = external::accepts::check(&scene) {
            eprint!("error: {e}");
            return 1;
        }
    }
    let exe = if mode == Mode::External {
        match external::liggghts_or_hint() {
            Ok(exe) => Some(exe),
            Err(hint) => {
                eprintln!("error: --external: {hint}");
                return 1;
            }
        }
    } else {
        None
    };
    let foam = if mode == Mode::External && scene.fluid.is_some() {
        match external::openfoam::find_setup() {
            Some(f) => Some(f),
            None => {
                eprintln!("error: --external: {}", external::openfoam::INSTALL_HINT);
                return 1;
            }
        }
    } else {
        None
    };
    let out = a.out.unwrap_or_else(|| run::default_out_dir(&arg));
    if let Err(e) = run::prepare_out_dir(&out, a.overwrite) {
        eprintln!("error: {e}");
        return 1;
    }
    run::catch_signals();
    let opts = RunOptions {
        out: out.clone(),
        progress: a.progress.mode(),
    };
    let record = (!a.no_record).then_some(RecordOptions {
        fields: a.record_fields.into(),
    });
    let ranks = match ranks(&a.np, &a.np_dem, &a.np_cfd, &a.hostfile) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            return 1;
        }
    };
    let engines = exe.map(|liggghts| run::Engines {
        liggghts,
        openfoam: foam,
        ranks,
    });
    let summary = run::run(&scene, &source, &opts, engines.as_ref(), record);
    exit(&summary, &scene, &out)
}

/// Prints how a run ended; its exit status.
pub fn exit(
    summary: &crate::output::summary::Summary,
    scene: &scene::Scene,
    out: &std::path::Path,
) -> i32 {
    match summary.status {
        Status::Completed => {
            print!("{}", super::run_summary::text(summary, scene, out));
            0
        }
        Status::Interrupted => {
            eprintln!(
                "{}: interrupted at t = {:.4} s; outputs so far are in {}",
                summary.scene,
                summary.simulated_time,
                out.display()
            );
            run::interrupted_exit_code()
        }
        _ => {
            eprintln!(
                "error: {}: run failed: {}; outputs so far are in {}",
                summary.scene,
                summary.error.as_deref().unwrap_or("unknown error"),
                out.display()
            );
            1
        }
    }
}
