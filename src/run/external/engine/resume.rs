//! An external run resumed from a checkpoint: LIGGGHTS from its restart file, bridgeInterFoam
//! from the saved time folder (the files themselves: [`super::restart`]). A child of
//! [`super`], so that it reads the engine's private state.

use std::path::Path;

use super::restart::{self, Restored, Saved};
use super::ExternalEngine;
use crate::run::checkpoint::{self, file::companion};
use crate::run::error::RunError;
use crate::run::external::error::{Engine as ErrEngine, EngineError, RestartError};
use crate::run::external::exchange::COUPLING_VARS;
use crate::run::external::openfoam::{self, FoamDriver};

impl ExternalEngine {
    /// bridgeInterFoam stopped (it writes its current time folder) and started again from
    /// that folder, whose name is returned: the state a resumed run reads.
    pub(super) fn restart_fluid(&mut self) -> Result<String, RunError> {
        let (Some(f), Some(setup)) = (&mut self.fluid, &self.foam_setup) else {
            return Err(RunError::Engine(EngineError::NotRunning(
                ErrEngine::OpenFoam,
            )));
        };
        if let Some(foam) = f.foam.take() {
            foam.finish()?;
        }
        let case = self.out.join("openfoam");
        let name = restart::latest_time(&case)?;
        restart::start_from(&case, &name)?;
        let log = self.out.join("openfoam.log");
        restart::keep_log(&log);
        let hosts = self.ranks.hostfile.as_deref();
        let foam = FoamDriver::start(setup, &case, &log, &f.fluid_eps, self.ranks.cfd, hosts);
        f.foam = Some(foam.inspect_err(|_| self.failed = true)?);
        Ok(name)
    }

    /// [`Engine::start`] of a resumed run: LIGGGHTS from its restart file, OpenFOAM from
    /// the saved time folder, the exchange bookkeeping from the payload; no exchange.
    pub(super) fn start_resumed(&mut self, out: &Path, s: Saved) -> Result<(), RunError> {
        self.write_inputs(out)?;
        let ck = checkpoint::file::dir(&self.out);
        let file = companion(&ck, s.step, restart::LIGGGHTS);
        if !file.is_file() {
            return Err(RunError::Unsupported(format!(
                "the checkpoint of step {} lacks its LIGGGHTS restart file {}",
                s.step,
                file.display()
            )));
        }
        self.resumed_script(out, &s, &file)?;
        let on_exchange = self.resumed_coupling(out, &s)?;
        restart::keep_log(&self.out.join("liggghts.log"));
        let next = match (on_exchange, &self.fluid) {
            (true, Some(_)) => format!("\nnext {}", COUPLING_VARS.join(" ")),
            _ => String::new(),
        };
        self.start_liggghts(&format!("include in.liggghts\nrun 0{next}"))?;
        if self.atoms.steps != s.step {
            return Err(RunError::Engine(
                RestartError::StepMismatch {
                    restart: self.atoms.steps,
                    checkpoint: s.step,
                }
                .into(),
            ));
        }
        (self.exchanges, self.chunk) = (s.exchanges, self.chunk.max(s.chunk));
        self.seconds_liggghts += s.seconds_liggghts;
        self.resumed_fluid(&s, &ck)
    }

    /// The LIGGGHTS input of a resume: `read_restart` of the checkpoint's file in place of
    /// the data file, and the pour's count from the checkpoint (its progress restored).
    fn resumed_script(&mut self, out: &Path, s: &Saved, file: &Path) -> Result<(), RunError> {
        let count = self.scene.pour.as_ref().map(|p| p.count as u64);
        let complete = s.inserted.filter(|&n| count.is_some_and(|c| n >= c));
        // A pour bridge places: its count set from the checkpoint, its progress restored.
        let complete = match (&mut self.placement, &s.pour) {
            (Some(p), Some(state)) => {
                p.restore(state.clone());
                s.inserted
            }
            _ => complete,
        };
        let inp = self.inp.as_ref().expect("inputs written");
        let io = RunError::output(out);
        let script_path = self.work.join("in.liggghts");
        let script = std::fs::read_to_string(&script_path).map_err(&io)?;
        let script = restart::restart_script(&script, &inp.pour, file, complete)?;
        std::fs::write(&script_path, script).map_err(&io)?;
        Ok(())
    }

    /// bridge's coupling state at the checkpoint, and the atomfiles LIGGGHTS reads at its
    /// first step; true when the checkpoint is on an exchange step.
    fn resumed_coupling(&mut self, out: &Path, s: &Saved) -> Result<bool, RunError> {
        let io = RunError::output(out);
        // On an exchange step LIGGGHTS computed that step's forces with the sets of the
        // exchange before: the atomfiles start there, and `next` takes the last one.
        let on_exchange = self.interval().is_some_and(|k| s.step.is_multiple_of(k));
        if let (Some(f), Some(fs)) = (&mut self.fluid, &s.fluid) {
            fs.apply(f)?;
            let coupling = self.work.join("coupling");
            std::fs::remove_dir_all(&coupling).map_err(&io)?;
            std::fs::create_dir_all(&coupling).map_err(&io)?;
            if on_exchange {
                f.handed = fs.before.clone();
                f.write_forces(&fs.before_ids, &self.work).map_err(&io)?;
                f.handed = fs.handed.clone();
            }
            f.write_forces(&fs.handed_ids, &self.work).map_err(&io)?;
            self.handed_ids.clone_from(&fs.handed_ids);
            self.before = (fs.before.clone(), fs.before_ids.clone());
        }
        Ok(on_exchange)
    }

    /// bridgeInterFoam started from the checkpoint's time folder (decomposed again on ranks).
    fn resumed_fluid(&mut self, s: &Saved, ck: &Path) -> Result<(), RunError> {
        let io = RunError::output(&self.out);
        let (Some(f), Some(fs), Some(setup)) = (&mut self.fluid, &s.fluid, &self.foam_setup) else {
            return Ok(());
        };
        let case = self.out.join("openfoam");
        std::fs::create_dir_all(&case).map_err(&io)?;
        openfoam::make_case(setup, &self.scene, &f.fc, &case)?;
        let cfd = self.ranks.cfd;
        if cfd > 1 {
            openfoam::decompose(setup, &case, f.fc.fluid.grid.n, cfd)?;
        }
        let name = &fs.time_name;
        if restart::restore_time_folder(&case, ck, s.step, name, cfd)? == Restored::Decompose {
            openfoam::decompose_time(setup, &case, name)?;
        }
        let log = self.out.join("openfoam.log");
        restart::keep_log(&log);
        let hosts = self.ranks.hostfile.as_deref();
        f.foam = Some(FoamDriver::start(
            setup,
            &case,
            &log,
            &f.fluid_eps,
            cfd,
            hosts,
        )?);
        Ok(())
    }
}
