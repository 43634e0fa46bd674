//! `bridge run --external`: LIGGGHTS, and with a fluid bridgeInterFoam, as an [`Engine`] of
//! the run skeleton. The stock `liggghts` binary is driven over its stdin ([`Driver`]) with
//! an input generated from the scene ([`input`]): `run N pre no post no` up to the next
//! output or exchange, `write_dump` for the state ([`dump`]: one file sorted by id on one
//! rank, a file per rank joined by id on several). With a fluid, the exchange of
//! [`FluidSide`] follows every chunk that ends on a coupling step (so an output
//! at such a step shows the fluid after that exchange). Checkpoints and resume go through the
//! engines' own restart files ([`restart`]). A chunk and its exchange are one async fn
//! that selects over both engines, their deadlines and the signals (child module `step`);
//! chunks also end at the events of a pour, which bridge places itself
//! ([`super::placement`]). Starting a resumed run is the child module `resume`. About 470
//! lines, over the project's ~400: one struct's state and the [`Engine`] methods that read
//! it.

mod resume;
mod step;

use std::path::{Path, PathBuf};

use serde_json::{json, Map, Value};

use native_solver::cfd::grid::Grid;
use native_solver::coupling::exchange::ParticleForces;
use native_solver::pipeline::ContactRecord;

use super::driver::{runtime, Driver, OnSignal};
use super::dump::Atoms;
use super::exchange::{coupling_section, FluidSide};
use super::input::{self, Input};
use super::mpi::Ranks;
use super::openfoam::{self, FoamDriver, FoamSetup};
use super::placement::Placement;
use super::restart::{self, FluidSaved, Saved};
use crate::output::fluid::totals_of_cells;
use crate::output::frame::{EnergyRow, ExchangeFrame, ExchangeScalars, FluidFrame, Frame};
use crate::run::checkpoint;
use crate::run::engine::{Advance, Counts, Engine, ExchangeSink};
use crate::run::error::RunError;
use crate::run::{interrupted, Mode};
use crate::scene::format::*;
use crate::scene::solver::{build_fluid, material_names};
use crate::scene::v3;

pub struct ExternalEngine {
    scene: Scene,
    exe: PathBuf,
    foam_setup: Option<FoamSetup>,
    names: Vec<String>,
    /// Density per material index.
    density: Vec<f64>,
    inp: Option<Input>,
    work: PathBuf,
    lg: Option<Driver>,
    atoms: Atoms,
    /// Dumps written so far.
    chunk: u64,
    fluid: Option<FluidSide>,
    exchanges: u64,
    seconds_liggghts: f64,
    /// The pour's inserted count as LIGGGHTS reports it (asked at the end).
    lig_inserted: Option<u64>,
    /// An engine failed: its state can no longer be asked for.
    failed: bool,
    /// MPI ranks of each engine.
    ranks: Ranks,
    /// The run folder (canonical), once started.
    out: PathBuf,
    /// The ids the forces of the last exchange belong to.
    handed_ids: Vec<u64>,
    /// The forces of the exchange before the last, with their ids.
    before: (ParticleForces, Vec<u64>),
    /// The checkpoint state of [`Engine::write_restart`], for [`Engine::save`].
    saved: Option<Saved>,
    /// The checkpoint [`Engine::start`] continues.
    resume: Option<Saved>,
    /// The pour, placed by bridge ([`super::placement`]).
    placement: Option<Placement>,
}

impl ExternalEngine {
    /// The engine for a validated scene: LIGGGHTS `exe`, and OpenFOAM's `foam` set-up for a
    /// scene with a fluid.
    pub fn new(scene: &Scene, exe: &Path, foam: Option<FoamSetup>) -> Self {
        let names = material_names(scene);
        let density = names.iter().map(|n| scene.materials[n].density).collect();
        Self {
            scene: scene.clone(),
            exe: exe.to_path_buf(),
            foam_setup: foam,
            names,
            density,
            inp: None,
            work: PathBuf::new(),
            lg: None,
            atoms: Atoms::default(),
            chunk: 0,
            fluid: build_fluid(scene).map(FluidSide::new),
            exchanges: 0,
            seconds_liggghts: 0.0,
            lig_inserted: None,
            failed: false,
            ranks: Ranks::default(),
            out: PathBuf::new(),
            handed_ids: Vec::new(),
            before: Default::default(),
            saved: None,
            resume: None,
            placement: None,
        }
    }

    /// The engine on `ranks` MPI ranks (the default: one each, no mpirun).
    pub fn with_ranks(mut self, ranks: Ranks) -> Self {
        self.ranks = ranks;
        self
    }

    /// The fluid coupling of a scene with a fluid.
    pub fn fluid(&self) -> Option<&native_solver::pipeline::coupled::FluidCoupling> {
        self.fluid.as_ref().map(|f| &f.fc)
    }

    /// Sends `commands` and reads the dump they end with into the state (a `block_on` of
    /// [`Self::chunk`], deaf to signals: starting and resuming).
    fn run_chunk(&mut self, commands: &str) -> Result<(), RunError> {
        runtime()?.block_on(self.chunk(commands, OnSignal::Deaf))
    }

    /// The LIGGGHTS working folder: input, data file, meshes, and the coupling atomfiles.
    fn write_inputs(&mut self, out: &Path) -> Result<(), RunError> {
        let io = RunError::output(out);
        let inp = input::build(&self.scene).map_err(|e| RunError::Unsupported(e.to_string()))?;
        self.names = inp.names.clone();
        self.density = self
            .names
            .iter()
            .map(|n| self.scene.materials[n].density)
            .collect();
        self.placement = Placement::of(&self.scene, &self.names);
        self.out = std::fs::canonicalize(out).map_err(&io)?;
        self.work = self.out.join("liggghts");
        std::fs::create_dir_all(&self.work).map_err(&io)?;
        let mut script = inp.script.clone();
        let (lo, hi) = (self.scene.domain.min, self.scene.domain.max);
        if let Some(p) = super::mpi::liggghts_processors(self.ranks.dem, lo, hi) {
            // Before the box exists (read_data creates it).
            script = script.replacen("read_data ", &format!("{p}read_data "), 1);
        }
        if let Some(f) = &self.fluid {
            // The atomfiles are appended to: start them afresh (an overwritten run folder).
            let _ = std::fs::remove_dir_all(self.work.join("coupling"));
            std::fs::create_dir_all(self.work.join("coupling")).map_err(&io)?;
            script.push_str(&coupling_section());
            let ids: Vec<u64> = self.scene.particles.iter().map(|p| p.id).collect();
            let zeros = vec![0.0; ids.len()];
            super::exchange::append_sets(&self.work, &ids, [&zeros; 7]).map_err(&io)?;
            let _ = f;
        }
        std::fs::write(self.work.join("in.liggghts"), script).map_err(&io)?;
        std::fs::write(self.work.join("particles.data"), &inp.data).map_err(&io)?;
        for (f, stl) in &inp.meshes {
            std::fs::write(self.work.join(f), stl).map_err(&io)?;
        }
        self.inp = Some(inp);
        Ok(())
    }

    /// OpenFOAM's case, meshed, and the solver started at the particles' void fraction.
    fn start_fluid(&mut self, out: &Path) -> Result<(), RunError> {
        let (Some(f), Some(setup)) = (&mut self.fluid, &self.foam_setup) else {
            return Ok(());
        };
        let io = RunError::output(out);
        let dir = std::fs::canonicalize(out).map_err(&io)?;
        let case = dir.join("openfoam");
        std::fs::create_dir_all(&case).map_err(&io)?;
        openfoam::make_case(setup, &self.scene, &f.fc, &case)?;
        let cfd = self.ranks.cfd;
        if cfd > 1 {
            openfoam::decompose(setup, &case, f.fc.fluid.grid.n, cfd)?;
        }
        let (_, eps0) = f.void_fractions(&self.atoms);
        f.foam = Some(FoamDriver::start(
            setup,
            &case,
            &dir.join("openfoam.log"),
            &eps0,
            cfd,
            self.ranks.hostfile.as_deref(),
        )?);
        Ok(())
    }

    /// The exchange of the current step, then LIGGGHTS takes the new forces (`next`); a
    /// `block_on` of [`Self::exchange_now`], deaf to signals (starting and resuming).
    fn exchange(&mut self, sink: &mut dyn ExchangeSink) -> Result<(), RunError> {
        runtime()?.block_on(self.exchange_now(sink, OnSignal::Deaf))
    }

    fn publish(&self, sink: &mut dyn ExchangeSink) -> Result<(), RunError> {
        let (Some(f), needs) = (&self.fluid, sink.needs()) else {
            return Ok(());
        };
        let Some(vf) = &f.last_vf else { return Ok(()) };
        if !needs.frames {
            return Ok(());
        }
        let view = self.atoms.view();
        let totals = totals_of_cells(&f.fc.fluid, &f.fields, &f.fluid_eps, vf.floored);
        let ke = EnergyRow::of_spheres(&view, &self.density, &v3(&self.scene.gravity)).kinetic();
        let frame = ExchangeFrame {
            time: self.atoms.time,
            step: self.atoms.steps,
            exchange: self.exchanges,
            particles: view,
            forces: &f.handed,
            force_ids: &self.atoms.id,
            semi_implicit: f.fc.coupling.treatment
                == native_solver::coupling::DragTreatment::SemiImplicit,
            void_fraction: vf,
            method: f.fc.coupling.void_fraction.name(),
            scalars: ExchangeScalars {
                particle_kinetic_energy: ke,
                fluid_kinetic_energy: totals.kinetic_energy,
                water_volume: totals.water_volume,
                balance_error: f.balance.map(|b| b.relative_error()),
                seconds_dem: self.seconds_liggghts,
                seconds_fluid: f.seconds_openfoam,
                seconds_exchange: f.seconds_exchange,
                ..Default::default()
            },
            fluid: needs.fields.then_some(FluidFrame {
                grid: &f.fc.fluid.grid,
                cells: Some((&f.fields, &f.fluid_eps)),
                totals,
            }),
        };
        sink.exchange(&frame)
    }

    fn interval(&self) -> Option<u64> {
        self.fluid.as_ref().map(|f| f.fc.coupling.interval.max(1))
    }

    /// Has LIGGGHTS create what the pour owes at the current step, if an event is due.
    fn place_due(&mut self) -> Result<(), RunError> {
        match self
            .placement
            .as_mut()
            .and_then(|p| p.commands(&self.atoms))
        {
            Some(c) => self.run_chunk(&c),
            None => Ok(()),
        }
    }

    fn start_liggghts(&mut self, commands: &str) -> Result<(), RunError> {
        let log = self.out.join("liggghts.log");
        let hosts = self.ranks.hostfile.as_deref();
        let d = Driver::start(&self.exe, &self.work, &log, self.ranks.dem, hosts)?;
        self.lg = Some(d);
        self.run_chunk(commands)
    }
}

impl Engine for ExternalEngine {
    fn mode(&self) -> Mode {
        Mode::External
    }

    fn modules(&self) -> Vec<String> {
        let mut m = super::modules(&self.scene);
        if let Some(f) = &self.fluid {
            m.push("engine:openfoam:bridgeInterFoam".into());
            m.extend(f.fc.fluid.modules());
            m.extend(f.fc.coupling.modules());
        }
        m
    }

    fn threads(&self) -> usize {
        1
    }

    fn materials(&self) -> &[String] {
        &self.names
    }

    fn grid(&self) -> Option<&Grid> {
        self.fluid.as_ref().map(|f| &f.fc.fluid.grid)
    }

    fn start(&mut self, out: &Path, sink: &mut dyn ExchangeSink) -> Result<(), RunError> {
        if let Some(s) = self.resume.take() {
            return self.start_resumed(out, s);
        }
        self.write_inputs(out)?;
        // The pour's first particles before the first run (LIGGGHTS refuses a run of none).
        let first = self.placement.as_mut().and_then(|p| p.first(&self.scene));
        let first = first.unwrap_or_else(|| "run 0".into());
        self.start_liggghts(&format!("include in.liggghts\n{first}"))?;
        self.start_fluid(out)?;
        self.exchange(sink)
    }

    fn advance(&mut self, target: u64, sink: &mut dyn ExchangeSink) -> Result<Advance, RunError> {
        while self.atoms.steps < target {
            if interrupted() {
                return Ok(Advance::Interrupted);
            }
            self.place_due()?;
            let now = self.atoms.steps;
            let next = match self.interval() {
                Some(k) => ((now / k + 1) * k).min(target),
                None => target,
            };
            // Chunks end at the pour's events.
            let event = self.placement.as_ref().and_then(Placement::next_event);
            let next = event.filter(|&e| e > now).map_or(next, |e| next.min(e));
            if !self.exchange_step(next - now, sink)? {
                return Ok(Advance::Interrupted);
            }
        }
        Ok(Advance::Reached)
    }

    fn frame(&mut self) -> Frame<'_> {
        let view = self.atoms.view();
        let energy = EnergyRow::of_spheres(&view, &self.density, &v3(&self.scene.gravity));
        let fluid = self.fluid.as_ref().map(|f| {
            let floored = f.last_vf.as_ref().map_or(0, |v| v.floored);
            FluidFrame {
                grid: &f.fc.fluid.grid,
                cells: Some((&f.fields, &f.fluid_eps)),
                totals: totals_of_cells(&f.fc.fluid, &f.fields, &f.fluid_eps, floored),
            }
        });
        Frame {
            time: self.atoms.time,
            step: self.atoms.steps,
            particles: view,
            energy: Some(energy),
            fluid,
            beta: self
                .fluid
                .as_ref()
                .map_or(&[], |f| f.handed.beta.as_slice()),
            void_fraction: self
                .fluid
                .as_ref()
                .and_then(|f| f.last_vf.as_ref())
                .map(|v| v.eps.as_slice()),
        }
    }

    fn counts(&self) -> Counts {
        let (removed, inserted) = super::counts::tally(&self.scene, &self.atoms, self.lig_inserted);
        Counts {
            time: self.atoms.time,
            steps: self.atoms.steps,
            cfd_steps: self.fluid.as_ref().map_or(0, |f| f.cfd_steps),
            exchanges: self.exchanges,
            particles: self.atoms.len(),
            removed,
            inserted,
        }
    }

    fn contacts(&mut self) -> Result<Option<Vec<ContactRecord>>, RunError> {
        let (Some(lg), Some(inp), false) = (&mut self.lg, &self.inp, self.failed) else {
            return Ok(None);
        };
        let c = super::contacts::final_contacts(lg, &self.work, &self.scene, inp, &self.atoms)?;
        self.lig_inserted = super::counts::inserted(lg, &self.scene)?;
        Ok(Some(c))
    }

    fn metrics(&mut self, m: &mut Map<String, Value>) {
        m.insert("seconds_liggghts".into(), json!(self.seconds_liggghts));
        m.insert("ranks_liggghts".into(), json!(self.ranks.dem));
        let Some(f) = &self.fluid else { return };
        m.insert("ranks_openfoam".into(), json!(self.ranks.cfd));
        let files = f.foam.as_ref().map_or(0.0, |d| d.seconds_files);
        m.insert("seconds_exchange_files".into(), json!(files));
        let floored = f.last_vf.as_ref().map_or(0, |v| v.floored);
        let t = totals_of_cells(&f.fc.fluid, &f.fields, &f.fluid_eps, floored);
        m.insert("water_volume".into(), json!(t.water_volume));
        m.insert("fluid_max_speed".into(), json!(t.max_speed));
        m.insert(
            "fluid_dt".into(),
            json!(f.fc.coupling.interval as f64 * self.scene.time.dt),
        );
        if f.balance.is_some() {
            m.insert(
                "exchange_balance_error".into(),
                json!(f.worst_balance_error),
            );
        }
        m.insert("seconds_openfoam".into(), json!(f.seconds_openfoam));
        m.insert("seconds_exchange".into(), json!(f.seconds_exchange));
    }

    fn write_restart(&mut self, dir: &Path) -> Result<(), RunError> {
        self.saved = None;
        let Some(lg) = self.lg.as_mut().filter(|_| !self.failed) else {
            return Ok(());
        };
        // LIGGGHTS works in its own folder: the path must not be relative.
        let dir = &std::fs::canonicalize(dir).map_err(RunError::output(dir))?;
        let step = self.atoms.steps;
        restart::write_liggghts(lg, dir, step, self.ranks.dem)?;
        let inserted = super::counts::inserted(lg, &self.scene)?;
        let fluid = match self.fluid.is_some() {
            true => {
                let name = self.restart_fluid()?;
                restart::save_time_folder(&self.out.join("openfoam"), dir, step, &name)?;
                let f = self.fluid.as_ref().expect("a fluid");
                Some(FluidSaved::of(f, &self.handed_ids, &self.before, name))
            }
            false => None,
        };
        self.saved = Some(Saved {
            step,
            exchanges: self.exchanges,
            chunk: self.chunk,
            seconds_liggghts: self.seconds_liggghts,
            inserted,
            fluid,
            pour: self.placement.as_ref().map(|p| p.state().clone()),
            ranks: self.ranks.clone(),
        });
        Ok(())
    }

    fn no_checkpoints(&self) -> String {
        "external mode could not write this checkpoint (an engine had failed, or an \
         interruption stopped one mid-chunk: the last checkpoint stands)"
            .into()
    }

    fn save(&self) -> Option<Vec<u8>> {
        let s = self.saved.as_ref().filter(|s| s.step == self.atoms.steps)?;
        Some(checkpoint::to_bytes(s))
    }

    fn restore(&mut self, state: &[u8]) -> Result<(), RunError> {
        let s: Saved = checkpoint::from_bytes(state).map_err(|e| {
            RunError::Unsupported(format!(
                "the checkpoint's external state does not read: {e}"
            ))
        })?;
        if s.fluid.is_some() != self.fluid.is_some() {
            return Err(RunError::Unsupported(
                "the checkpoint's engine state does not fit the scene in scene.json".into(),
            ));
        }
        self.resume = Some(s);
        Ok(())
    }

    fn close(&mut self) {
        if let Some(lg) = self.lg.take() {
            lg.finish();
        }
        if let Some(foam) = self.fluid.as_mut().and_then(|f| f.foam.take()) {
            if let Err(e) = foam.finish() {
                eprintln!("warning: the decomposed OpenFOAM case was not reconstructed: {e}");
            }
        }
    }
}
