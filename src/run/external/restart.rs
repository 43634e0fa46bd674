//! Checkpoints of an external run from the engines' own restart files (docs/howto/resume.md).
//!
//! At a checkpoint of step S (checkpoint folder `RUN/checkpoint`):
//! - LIGGGHTS writes `write_restart` into `S.liggghts` (a temporary name, then renamed):
//!   atoms, contact histories (fix contacthistory and the walls' history/property fixes),
//!   the insertion fixes' counts, schedule and random streams, the size templates' streams;
//! - bridgeInterFoam is stopped (`stop` writes the fields of its current time, ascii at 17
//!   significant digits, which round-trip every double), that time folder is copied into
//!   `S.openfoam` (U, p_rgh, alpha.water, phi, the coupling fields), and the solver is
//!   started again from it (`startFrom latestTime`), so the run goes on from what a resumed
//!   run will read;
//! - bridge's own exchange bookkeeping goes into the checkpoint payload ([`Saved`]): the
//!   fields OpenFOAM handed back last, the void fractions, the forces handed to LIGGGHTS at
//!   the last exchange with the ids they belong to, the counters and timings.
//!
//! On resume the generated input reads `read_restart S.liggghts` in place of the data file,
//! with every wall, fix and compute declared again after it as LIGGGHTS requires. The pour's
//! count at the checkpoint is kept as a constant: bridge places a scene's pour itself
//! (run/external/placement.rs), its random stream restored from the payload, so the
//! resumed run places the particles the straight run would; a LIGGGHTS insertion fix (only
//! `bridge bench pile` writes one) that was complete is left out, as LIGGGHTS 3.8 would
//! refuse its `start` step as past (fix_insert.cpp). OpenFOAM starts
//! from the saved time folder, with the last void fraction as its old-time level.
//!
//! On MPI ranks (`--np`, `--np-dem`, `--np-cfd`) the same, with two additions:
//! - LIGGGHTS' `write_restart` (one file: rank 0 gathers every rank's atoms) starts with
//!   `lmp->init()`, the fixes' `pre_exchange` (fix contacthistory moves the contact
//!   histories from the neighbour list into per-atom arrays) and `comm->exchange()` +
//!   `borders()` (write_restart.cpp): on several ranks the atoms that left their
//!   sub-domain since the last rebuild move to their new rank, the local atoms are
//!   compacted and the ghosts rebuilt, so the neighbour lists index other atoms than they
//!   were built for, and the forces (not carried by an exchange) no longer belong to their
//!   atoms. `run N pre no` skips setup altogether (run.cpp: only `output->setup`), so the
//!   next chunk integrated with both. Hence `run 0 post no` after write_restart on ranks:
//!   its setup reneighbours, restores the histories from the per-atom arrays (fix
//!   contacthistory skips its own `pre_exchange` there, the flag being reset) and computes
//!   the forces of the checkpoint step again. That is not bit for bit: the straight run
//!   goes on with the forces of step S as computed during it (the coupling force of the
//!   set before the last exchange, at the half-step velocity), the checkpointed one with
//!   those of setup (the last exchange's set, at the velocity of step S). Measured on two spheres settling through water on 2 ranks: 2.4e-9 m after 4000
//!   steps and 4 checkpoints (tests/resume/external/ranks.rs). One serial rank moves no
//!   atom and keeps its lists, so serial runs go on without it, bit for bit as before.
//! - a decomposed bridgeInterFoam writes its time into each `processorN/TIME`; `stop`
//!   reconstructs it into `TIME` as well (reconstructPar -latestTime). Both are saved:
//!   `S.openfoam` holds the reconstructed fields and, under `processorN/`, each rank's own
//!   files, which a resume on the same count of fluid ranks puts back as they were (exact:
//!   the files the solver wrote, 17 digits). A resume on another count decomposes the
//!   reconstructed time afresh (decomposePar -fields -time TIME): the cell fields are the
//!   same doubles, the face fluxes on the new processor boundaries are the owner side's.
//!
//! The ranks of the run are in [`Saved`]: `bridge resume` runs on them unless told others.

use std::path::{Path, PathBuf};

use native_solver::coupling::exchange::{CellFields, ParticleForces};
use native_solver::coupling::void_fraction::VoidFraction;
use native_solver::Vec3;
use serde::{Deserialize, Serialize};

use super::driver::Driver;
use super::error::RestartError;
use super::exchange::FluidSide;
use super::mpi::Ranks;
use crate::run::checkpoint::file::companion;
use crate::run::error::RunError;

mod foam;
pub use foam::{latest_time, restore_time_folder, save_time_folder, start_from, Restored};

/// The companion names of a checkpoint: LIGGGHTS' restart file, OpenFOAM's time folder.
pub const LIGGGHTS: &str = "liggghts";
pub const OPENFOAM: &str = "openfoam";

/// The external engine's part of a checkpoint payload.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Saved {
    pub step: u64,
    pub exchanges: u64,
    pub chunk: u64,
    pub seconds_liggghts: f64,
    /// The pour's inserted count at the checkpoint (None without a pour).
    pub inserted: Option<u64>,
    pub fluid: Option<FluidSaved>,
    /// The progress of a pour bridge places (its random stream included).
    #[serde(default)]
    pub pour: Option<native_solver::dem::insertion::PourState>,
    /// The ranks of each engine (a checkpoint of before ranks were saved: serial).
    #[serde(default)]
    pub ranks: Ranks,
}

/// The coupling state between two exchanges (see [`FluidSide`]).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct FluidSaved {
    pub u: Vec<[f64; 3]>,
    pub p: Vec<f64>,
    pub p_rgh: Vec<f64>,
    pub alpha: Vec<f64>,
    pub fluid_eps: Vec<f64>,
    pub last_vf: Option<VoidFraction>,
    pub handed: ParticleForces,
    /// The ids the handed forces belong to (the particles of the last exchange).
    pub handed_ids: Vec<u64>,
    /// The forces of the exchange before, with their ids: at a checkpoint on an exchange
    /// step LIGGGHTS' forces of that step were computed with them.
    pub before: ParticleForces,
    pub before_ids: Vec<u64>,
    pub cfd_steps: u64,
    pub seconds_openfoam: f64,
    pub seconds_exchange: f64,
    /// The OpenFOAM time folder saved with the checkpoint (its name in the case).
    pub time_name: String,
}

impl FluidSaved {
    pub fn of(
        f: &FluidSide,
        handed_ids: &[u64],
        before: &(ParticleForces, Vec<u64>),
        time_name: String,
    ) -> Self {
        Self {
            u: f.fields.u.iter().map(|v| [v.x, v.y, v.z]).collect(),
            p: f.fields.p.clone(),
            p_rgh: f.fields.p_rgh.clone(),
            alpha: f.fields.alpha.clone(),
            fluid_eps: f.fluid_eps.clone(),
            last_vf: f.last_vf.clone(),
            handed: f.handed.clone(),
            handed_ids: handed_ids.to_vec(),
            before: before.0.clone(),
            before_ids: before.1.clone(),
            cfd_steps: f.cfd_steps,
            seconds_openfoam: f.seconds_openfoam,
            seconds_exchange: f.seconds_exchange,
            time_name,
        }
    }

    /// Puts the saved state into `f`; Err when it is not of `f`'s grid.
    pub fn apply(&self, f: &mut FluidSide) -> Result<(), RunError> {
        let n = f.fc.fluid.grid.cells();
        if [
            self.u.len(),
            self.p.len(),
            self.alpha.len(),
            self.fluid_eps.len(),
        ] != [n; 4]
        {
            return Err(RunError::Unsupported(format!(
                "the checkpoint's fluid has {} cells, the scene's grid {n}",
                self.p.len()
            )));
        }
        f.fields = CellFields {
            u: self.u.iter().map(|v| Vec3::new(v[0], v[1], v[2])).collect(),
            p: self.p.clone(),
            p_rgh: self.p_rgh.clone(),
            alpha: self.alpha.clone(),
        };
        f.fluid_eps = self.fluid_eps.clone();
        f.last_vf = self.last_vf.clone();
        f.handed = self.handed.clone();
        f.cfd_steps = self.cfd_steps;
        f.seconds_openfoam = self.seconds_openfoam;
        f.seconds_exchange = self.seconds_exchange;
        Ok(())
    }
}

fn io_error(path: &Path) -> impl Fn(std::io::Error) -> RunError + '_ {
    move |source| {
        RunError::Engine(
            RestartError::File {
                path: path.to_path_buf(),
                source,
            }
            .into(),
        )
    }
}

/// LIGGGHTS' `write_restart` into the checkpoint folder `dir` as `STEP.liggghts`; on more
/// than one rank (`ranks`) followed by `run 0 post no` (the module doc says why).
pub fn write_liggghts(
    lg: &mut Driver,
    dir: &Path,
    step: u64,
    ranks: usize,
) -> Result<(), RunError> {
    let tmp = dir.join(format!(".writing.{step}.liggghts"));
    let reneighbour = match ranks > 1 {
        true => "\nrun 0 post no",
        false => "",
    };
    lg.command(
        &format!("write_restart \"{}\"{reneighbour}", tmp.display()),
        "@bridge restart written",
    )?;
    let to = companion(dir, step, LIGGGHTS);
    std::fs::rename(&tmp, &to).map_err(io_error(&to))
}

/// The ranks of the run a checkpoint's engine payload `state` was written by (None: not
/// an external run's payload).
pub fn saved_ranks(state: &[u8]) -> Option<Ranks> {
    crate::run::checkpoint::from_bytes::<Saved>(state)
        .ok()
        .map(|s| s.ranks)
}

/// The input of a resumed run: `script` (as generated) reading `restart` in place of the
/// data file, and without the pour (`pour`, its text in the script) when `complete` gives
/// the count it inserted.
pub fn restart_script(
    script: &str,
    pour: &str,
    restart: &Path,
    complete: Option<u64>,
) -> Result<String, RunError> {
    const DATA: &str = "read_data particles.data";
    if !script.contains(DATA) {
        return Err(RunError::Engine(RestartError::NoDataLine(DATA).into()));
    }
    let mut s = script.replacen(DATA, &format!("read_restart \"{}\"", restart.display()), 1);
    if let Some(n) = complete {
        let constant = format!(
            "# the pour's count at the checkpoint: {n} inserted (bridge places the rest; no insertion fix is declared again after read_restart)\nvariable {} equal {n}",
            super::counts::INSERTED
        );
        if !s.contains(pour) {
            return Err(RunError::Engine(RestartError::NoPour.into()));
        }
        s = s.replacen(pour, &constant, 1);
    }
    Ok(s)
}

/// Keeps what an engine logged so far: appends `log` to `NAME.earlier.log` before a
/// restarted engine writes `log` afresh.
pub fn keep_log(log: &Path) {
    let Ok(text) = std::fs::read(log) else {
        return;
    };
    let earlier: PathBuf = log.with_extension("earlier.log");
    if let Ok(mut f) = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(earlier)
    {
        use std::io::Write;
        let _ = f.write_all(&text);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_resumed_input_reads_the_restart_and_drops_a_complete_pour() {
        let script = "units si\nread_data particles.data\nneighbor 1e-3 bin\nregion pour block 0 1 0 1 0 1\nfix ins0 all insert\nvariable bridge_inserted equal f_ins0[1]\nthermo 1000\n";
        let pour = "region pour block 0 1 0 1 0 1\nfix ins0 all insert\nvariable bridge_inserted equal f_ins0[1]";
        let r = Path::new("/run/checkpoint/000000001000.liggghts");
        let going = restart_script(script, pour, r, None).unwrap();
        assert!(going.contains("read_restart \"/run/checkpoint/000000001000.liggghts\"\n"));
        assert!(!going.contains("read_data") && going.contains("fix ins0"));
        let done = restart_script(script, pour, r, Some(60)).unwrap();
        assert!(!done.contains("fix ins0") && !done.contains("region pour"));
        assert!(done.contains("variable bridge_inserted equal 60\nthermo 1000\n"));
        assert!(restart_script("units si\n", pour, r, None).is_err());
    }
}
