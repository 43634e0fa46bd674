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
//! with every wall, fix, compute and the pour declared again after it as LIGGGHTS requires;
//! a pour that was complete at the checkpoint is left out (LIGGGHTS 3.8 would refuse its
//! `start` step as past, fix_insert.cpp) and its count kept as a constant. OpenFOAM starts
//! from the saved time folder, with the last void fraction as its old-time level.
//!
//! Serial engines only: a decomposed OpenFOAM case would need its processor folders, and
//! LIGGGHTS on MPI ranks redistributes atoms in `write_restart`, which a `run ... pre no`
//! after it does not expect.

use std::path::{Path, PathBuf};

use native_solver::coupling::exchange::{CellFields, ParticleForces};
use native_solver::coupling::void_fraction::VoidFraction;
use native_solver::Vec3;
use serde::{Deserialize, Serialize};

use super::driver::Driver;
use super::error::RestartError;
use super::exchange::FluidSide;
use crate::run::checkpoint::file::companion;
use crate::run::error::RunError;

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

fn io(path: &Path) -> impl Fn(std::io::Error) -> RunError + '_ {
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

/// LIGGGHTS' `write_restart` into the checkpoint folder `dir` as `STEP.liggghts`.
pub fn write_liggghts(lg: &mut Driver, dir: &Path, step: u64) -> Result<(), RunError> {
    let tmp = dir.join(format!(".writing.{step}.liggghts"));
    lg.command(
        &format!("write_restart \"{}\"", tmp.display()),
        "@bridge restart written",
    )?;
    let to = companion(dir, step, LIGGGHTS);
    std::fs::rename(&tmp, &to).map_err(io(&to))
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
            "# the pour was complete at the checkpoint: {n} inserted (LIGGGHTS refuses a finished insertion fix declared again after read_restart)\nvariable {} equal {n}",
            super::counts::INSERTED
        );
        if !s.contains(pour) {
            return Err(RunError::Engine(RestartError::NoPour.into()));
        }
        s = s.replacen(pour, &constant, 1);
    }
    Ok(s)
}

/// The case's time folders (numeric names), by time.
fn times(case: &Path) -> Vec<(f64, String)> {
    let mut t: Vec<(f64, String)> = std::fs::read_dir(case)
        .into_iter()
        .flatten()
        .flatten()
        .filter(|e| e.path().is_dir())
        .filter_map(|e| {
            let n = e.file_name().to_string_lossy().to_string();
            n.parse::<f64>().ok().map(|v| (v, n))
        })
        .collect();
    t.sort_by(|a, b| a.0.total_cmp(&b.0));
    t
}

/// The newest time folder of the case.
pub fn latest_time(case: &Path) -> Result<String, RunError> {
    times(case)
        .pop()
        .map(|t| t.1)
        .ok_or_else(|| RunError::Engine(RestartError::NoTimeFolder(case.to_path_buf()).into()))
}

fn copy_dir(from: &Path, to: &Path) -> std::io::Result<()> {
    std::fs::create_dir_all(to)?;
    for e in std::fs::read_dir(from)? {
        let e = e?;
        let (p, q) = (e.path(), to.join(e.file_name()));
        if p.is_dir() {
            copy_dir(&p, &q)?;
        } else {
            std::fs::copy(&p, &q)?;
        }
    }
    Ok(())
}

/// Copies the case's time folder `name` into the checkpoint folder as `STEP.openfoam`.
pub fn save_time_folder(case: &Path, dir: &Path, step: u64, name: &str) -> Result<(), RunError> {
    let tmp = dir.join(format!(".writing.{step}.openfoam"));
    let to = companion(dir, step, OPENFOAM);
    let _ = std::fs::remove_dir_all(&tmp);
    copy_dir(&case.join(name), &tmp).map_err(io(&tmp))?;
    let _ = std::fs::remove_dir_all(&to);
    std::fs::rename(&tmp, &to).map_err(io(&to))
}

/// Leaves in the case only the time folders "0" and `keep`, and makes the solver start from
/// the latest (`keep`). The coupling inputs the solver reads from its exchange files at
/// every step (Ksl, Us, fExp: not written to time folders) come from "0".
pub fn start_from(case: &Path, keep: &str) -> Result<(), RunError> {
    for (_, n) in times(case) {
        if n != "0" && n != keep {
            let p = case.join(&n);
            std::fs::remove_dir_all(&p).map_err(io(&p))?;
        }
    }
    let (initial, kept) = (case.join("0"), case.join(keep));
    for e in std::fs::read_dir(&initial).map_err(io(&initial))?.flatten() {
        let to = kept.join(e.file_name());
        if e.path().is_file() && !to.exists() {
            std::fs::copy(e.path(), &to).map_err(io(&to))?;
        }
    }
    let dict = case.join("system/controlDict");
    let text = std::fs::read_to_string(&dict).map_err(io(&dict))?;
    let text: Vec<String> = text
        .lines()
        .map(|l| {
            if l.trim_start().starts_with("startFrom") {
                "startFrom       latestTime;".to_string()
            } else {
                l.to_string()
            }
        })
        .collect();
    std::fs::write(&dict, text.join("\n") + "\n").map_err(io(&dict))
}

/// Puts the checkpoint's time folder back into the case as `name` and starts from it.
pub fn restore_time_folder(case: &Path, dir: &Path, step: u64, name: &str) -> Result<(), RunError> {
    let from = companion(dir, step, OPENFOAM);
    if !from.is_dir() {
        return Err(RunError::Unsupported(format!(
            "the checkpoint of step {step} lacks its OpenFOAM time folder {}",
            from.display()
        )));
    }
    let to = case.join(name);
    let _ = std::fs::remove_dir_all(&to);
    copy_dir(&from, &to).map_err(io(&to))?;
    start_from(case, name)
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

    #[test]
    fn the_case_keeps_the_initial_and_the_restored_time_only() {
        let d = tempfile::tempdir().unwrap();
        let case = d.path().join("case");
        for t in ["0", "0.001", "0.0125", "0.02"] {
            std::fs::create_dir_all(case.join(t).join("uniform")).unwrap();
            std::fs::write(case.join(t).join("U"), t).unwrap();
        }
        std::fs::create_dir_all(case.join("system")).unwrap();
        std::fs::write(
            case.join("system/controlDict"),
            "application x;\nstartFrom       startTime;\nstartTime 0;\n",
        )
        .unwrap();
        assert_eq!(latest_time(&case).unwrap(), "0.02");
        let ck = d.path().join("checkpoint");
        std::fs::create_dir_all(&ck).unwrap();
        save_time_folder(&case, &ck, 500, "0.0125").unwrap();
        restore_time_folder(&case, &ck, 500, "0.0125").unwrap();
        let left: Vec<String> = times(&case).into_iter().map(|t| t.1).collect();
        assert_eq!(left, ["0", "0.0125"]);
        // A field only "0" has comes along (Ksl, Us, fExp in a real case).
        std::fs::write(case.join("0/Ksl"), "ksl").unwrap();
        start_from(&case, "0.0125").unwrap();
        assert_eq!(
            std::fs::read_to_string(case.join("0.0125/Ksl")).unwrap(),
            "ksl"
        );
        assert_eq!(
            std::fs::read_to_string(case.join("0.0125/U")).unwrap(),
            "0.0125"
        );
        let dict = std::fs::read_to_string(case.join("system/controlDict")).unwrap();
        assert!(dict.contains("startFrom       latestTime;\nstartTime 0;"));
        assert!(restore_time_folder(&case, &ck, 600, "0.02").is_err());
    }
}
