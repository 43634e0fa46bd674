//! `bridge setup external`: installs LIGGGHTS and OpenFOAM from Debian's packages, fetches
//! OpenFOAM's headers and wmake from Debian's source package of the same version (through a
//! private source list; the system's apt setup is left untouched) and builds the coupled
//! solver bridgeInterFoam into the cache (`$BRIDGE_CACHE`, default ~/.cache/bridge).
//! Idempotent: a second call finds everything and returns in well under a second.
//! `bridge setup --check` reports what is found and what is missing, and installs nothing,
//! then what `--np` needs: mpirun, OpenFOAM's decomposePar and reconstructPar, and the
//! largest N this machine runs (Open MPI's slots: the processor cores).
//!
//! The script and the solver sources are built into the binary (from
//! openfoam-case-templates/), so `bridge setup` works from any folder.

use std::path::PathBuf;
use std::process::Command;

use clap::{Args, ValueEnum};

use crate::run::external::openfoam::{cache_dir, SETUP_FILES};

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum What {
    /// LIGGGHTS, OpenFOAM and the coupled solver bridgeInterFoam.
    External,
}

#[derive(Args, Debug)]
pub struct SetupArgs {
    /// What to set up.
    pub what: Option<What>,
    /// Report what is found and what is missing; install nothing (exit 1 if anything is missing).
    #[arg(long)]
    pub check: bool,
}

/// A file of the cache that could not be written.
#[derive(Debug, thiserror::Error)]
#[error("{}: {source}", path.display())]
struct UnpackError {
    path: PathBuf,
    source: std::io::Error,
}

/// Writes the embedded setup script and solver sources into the cache; returns the script.
fn unpack() -> Result<PathBuf, UnpackError> {
    let dir = cache_dir().join("bridge-sources");
    let err = |path: &std::path::Path| {
        let path = path.to_path_buf();
        move |source| UnpackError { path, source }
    };
    for (path, text) in SETUP_FILES {
        let p = dir.join(path);
        std::fs::create_dir_all(p.parent().expect("a folder")).map_err(err(&dir))?;
        // Rewrite only on change, so the script's source stamp stays meaningful.
        if std::fs::read_to_string(&p).ok().as_deref() != Some(*text) {
            std::fs::write(&p, text).map_err(err(&p))?;
        }
    }
    Ok(dir.join("setup/setup-openfoam.sh"))
}

/// The MPI part of `--check`: informational, serial external runs do not need it.
fn report_mpi() {
    use crate::run::external::{liggghts::find_on_path, mpi};
    let found = |p: Option<PathBuf>| p.map_or("MISSING".to_string(), |p| p.display().to_string());
    let mpirun = mpi::find_mpirun();
    let version = mpirun
        .as_ref()
        .and_then(|m| Command::new(m).arg("--version").output().ok())
        .map(|o| {
            String::from_utf8_lossy(&o.stdout)
                .lines()
                .next()
                .unwrap_or("")
                .to_string()
        })
        .unwrap_or_default();
    eprintln!("MPI (for --np N; serial runs do not need it):");
    eprintln!("  mpirun:         {} {version}", found(mpirun.clone()));
    eprintln!("  decomposePar:   {}", found(find_on_path("decomposePar")));
    eprintln!(
        "  reconstructPar: {}",
        found(find_on_path("reconstructPar"))
    );
    if mpirun.is_some() {
        eprintln!(
            "  largest --np here: {} (Open MPI's slots = processor cores; more ranks need \
             --hostfile, docs/cluster.md)",
            mpi::largest_local_np()
        );
    }
}

pub fn main(a: SetupArgs) -> i32 {
    if a.what.is_none() && !a.check {
        eprintln!("error: say what to set up: `bridge setup external` (or `bridge setup --check`)");
        return 2;
    }
    let script = match unpack() {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: bridge setup: {e}");
            return 1;
        }
    };
    let mut cmd = Command::new("bash");
    cmd.arg(&script);
    if a.check {
        cmd.arg("--check");
    }
    let status = cmd.status();
    if a.check {
        report_mpi();
    }
    match status {
        Ok(s) if s.success() => {
            if !a.check {
                println!("external mode is ready: bridge run --external SCENE");
            }
            0
        }
        Ok(s) => {
            if a.check {
                eprintln!("missing parts: run `bridge setup external` to install them");
            } else {
                eprintln!("error: bridge setup external failed ({s}); its messages are above");
            }
            1
        }
        Err(e) => {
            eprintln!("error: cannot run bash for {}: {e}", script.display());
            1
        }
    }
}
