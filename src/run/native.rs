//! `bridge run --native`: the built-in solver as an [`Engine`] of the run skeleton.

use std::path::Path;

use serde_json::{json, Map, Value};

use native_solver::cfd::grid::Grid;
use native_solver::coupling::exchange::CellFields;
use native_solver::pipeline::coupled::{self, CoupledModel, CoupledState};
use native_solver::pipeline::{ContactRecord, DemState};

use super::engine::{Advance, Counts, Engine, ExchangeSink};
use super::error::RunError;
use super::watchdog::NativeWatch;
use super::{interrupted, Mode};
use crate::output::fluid::{native_cells, native_totals};
use crate::output::frame::{
    EnergyRow, ExchangeFrame, ExchangeScalars, FluidFrame, Frame, ParticlesView,
};
use crate::scene::solver::{build_fluid, build_model};
use crate::scene::Scene;

/// How often (in steps) a run looks at Ctrl-C between outputs.
const INTERRUPT_EVERY: u64 = 256;

/// Why [`steps_until_exchange`] returned.
enum Stop {
    /// An exchange was made: its frame is to be published.
    Exchanged,
    Reached,
    Interrupted,
}

/// DEM steps (and the fluid's exchanges) up to `target`, returning at each exchange made and
/// at Ctrl-C. Runs without the observers, so that it can run on a worker of the pool.
fn steps_until_exchange(model: &CoupledModel, state: &mut CoupledState, target: u64) -> Stop {
    while state.dem.steps < target {
        if coupled::exchange_if_due(model, state) {
            return Stop::Exchanged;
        }
        coupled::dem_only(model, state);
        let steps = state.dem.steps;
        if steps.is_multiple_of(INTERRUPT_EVERY) && steps < target && interrupted() {
            return Stop::Interrupted;
        }
    }
    Stop::Reached
}

pub struct NativeEngine {
    model: CoupledModel,
    state: CoupledState,
    names: Vec<String>,
    /// The fluid's cell-centred fields of the last frame.
    cells: Option<CellFields>,
    /// The fluid watchdog ([`super::watchdog`]), judging at every exchange.
    watch: Option<NativeWatch>,
    /// The state came from a checkpoint ([`Engine::restore`]).
    restored: bool,
}

impl NativeEngine {
    /// The engine for a validated scene.
    pub fn new(scene: &Scene) -> Self {
        let (dem, init, names) = build_model(scene);
        let model = CoupledModel::new(dem, build_fluid(scene));
        let state = CoupledState::new(&model, DemState::new(&model.dem, &init));
        Self {
            model,
            state,
            names,
            cells: None,
            watch: None,
            restored: false,
        }
    }

    pub fn model(&self) -> &CoupledModel {
        &self.model
    }

    pub fn state(&self) -> &CoupledState {
        &self.state
    }

    /// After an exchange: the watchdog judges it, then `sink` gets it.
    fn exchanged(&mut self, sink: &mut dyn ExchangeSink) -> Result<(), RunError> {
        if let Some(w) = &mut self.watch {
            w.after_step(&self.model, &self.state)?;
        }
        self.publish(sink)
    }

    /// Hands the exchange that just took place to `sink`.
    fn publish(&self, sink: &mut dyn ExchangeSink) -> Result<(), RunError> {
        let needs = sink.needs();
        let (Some(f), Some(fs), Some(vf)) = (
            &self.model.fluid,
            &self.state.fluid,
            &self.state.void_fraction,
        ) else {
            return Ok(());
        };
        if !needs.frames {
            return Ok(());
        }
        let s = &self.state;
        let l = &fs.last;
        let m = &f.fluid;
        let cells = needs.fields.then(|| native_cells(m, fs));
        let frame = ExchangeFrame {
            time: s.dem.time,
            step: s.dem.steps,
            exchange: s.exchanges,
            particles: ParticlesView::of(&s.dem.particles),
            forces: &s.forces,
            force_ids: &s.force_ids,
            semi_implicit: self.model.dem.implicit_drag,
            void_fraction: vf,
            method: f.coupling.void_fraction.name(),
            scalars: ExchangeScalars {
                pressure_iterations: Some(l.pressure.iterations),
                pressure_iterations_total: Some(l.pressure_iterations_total),
                pressure_residual: Some(l.pressure.relative_residual),
                substeps: Some(l.substeps),
                courant: Some(l.courant),
                continuity_error: Some(l.continuity_error),
                particle_kinetic_energy: s.dem.energy(&self.model.dem).kinetic(),
                fluid_kinetic_energy: Some(fs.kinetic_energy(m)),
                water_volume: fs.water_volume(m),
                water_outflow: Some(fs.water_outflow),
                balance_error: Some(s.balance.relative_error()),
                seconds_dem: s.timings.dem,
                seconds_fluid: s.timings.fluid,
                seconds_exchange: s.timings.exchange,
            },
            fluid: cells.as_ref().map(|c| FluidFrame {
                grid: &m.grid,
                cells: Some((c, &fs.eps)),
                totals: native_totals(m, fs, vf.floored),
            }),
        };
        sink.exchange(&frame)
    }
}

impl Engine for NativeEngine {
    fn mode(&self) -> Mode {
        Mode::Native
    }

    fn modules(&self) -> Vec<String> {
        self.model.modules()
    }

    fn threads(&self) -> usize {
        rayon::current_num_threads()
    }

    fn materials(&self) -> &[String] {
        &self.names
    }

    fn grid(&self) -> Option<&Grid> {
        self.model.fluid.as_ref().map(|f| &f.fluid.grid)
    }

    fn start(&mut self, _out: &Path, sink: &mut dyn ExchangeSink) -> Result<(), RunError> {
        if self.restored {
            // Nothing to initialise: the state goes on from the step it stopped at (an
            // exchange due at that step, not yet made, comes with the next advance).
            return Ok(());
        }
        coupled::initialise(&self.model, &mut self.state);
        self.watch = NativeWatch::new(&self.model, &self.state);
        self.exchanged(sink)
    }

    fn advance(&mut self, target: u64, sink: &mut dyn ExchangeSink) -> Result<Advance, RunError> {
        loop {
            let (model, state) = (&self.model, &mut self.state);
            let stop = if rayon::current_num_threads() > 1 {
                // On a worker of the pool: the solver's parallel passes then start and end
                // there, instead of each waking a worker from this thread and sleeping
                // until it is done (about 12 context switches per DEM step on two threads).
                rayon::scope(|_| steps_until_exchange(model, state, target))
            } else {
                steps_until_exchange(model, state, target)
            };
            match stop {
                Stop::Exchanged => self.exchanged(sink)?,
                Stop::Reached => return Ok(Advance::Reached),
                Stop::Interrupted => return Ok(Advance::Interrupted),
            }
        }
    }

    fn frame(&mut self) -> Frame<'_> {
        let (m, s) = (&self.model, &self.state);
        self.cells = match (&m.fluid, &s.fluid) {
            (Some(f), Some(fs)) => Some(native_cells(&f.fluid, fs)),
            _ => None,
        };
        let floored = s.void_fraction.as_ref().map_or(0, |v| v.floored);
        let fluid = match (&m.fluid, &s.fluid, &self.cells) {
            (Some(f), Some(fs), Some(cells)) => Some(FluidFrame {
                grid: &f.fluid.grid,
                cells: Some((cells, &fs.eps)),
                totals: native_totals(&f.fluid, fs, floored),
            }),
            _ => None,
        };
        Frame {
            time: s.dem.time,
            step: s.dem.steps,
            particles: ParticlesView::of(&s.dem.particles),
            energy: Some(EnergyRow::from(s.dem.energy(&m.dem))),
            fluid,
            beta: &s.forces.beta,
            void_fraction: s.void_fraction.as_ref().map(|v| v.eps.as_slice()),
        }
    }

    fn counts(&self) -> Counts {
        let s = &self.state;
        Counts {
            time: s.dem.time,
            steps: s.dem.steps,
            cfd_steps: s.fluid.as_ref().map_or(0, |f| f.steps),
            exchanges: s.exchanges,
            particles: s.dem.particles.len(),
            removed: s.dem.removed,
            inserted: s.dem.pour.as_ref().map(|p| p.inserted as u64),
        }
    }

    fn contacts(&mut self) -> Result<Option<Vec<ContactRecord>>, RunError> {
        Ok(Some(self.state.dem.contacts(&self.model.dem)))
    }

    fn metrics(&mut self, m: &mut Map<String, Value>) {
        dem_metrics(&self.model, &self.state, m);
        fluid_metrics(&self.model, &self.state, m);
    }

    fn close(&mut self) {}

    fn save(&self) -> Option<Vec<u8>> {
        Some(crate::run::checkpoint::to_bytes(&(
            &self.state,
            &self.watch,
        )))
    }

    fn restore(&mut self, state: &[u8]) -> Result<(), RunError> {
        let (s, w): (CoupledState, Option<NativeWatch>) = crate::run::checkpoint::from_bytes(state)
            .map_err(|e| {
                RunError::Unsupported(format!("the checkpoint's solver state does not read: {e}"))
            })?;
        if s.fluid.is_some() != self.state.fluid.is_some() {
            return Err(RunError::Unsupported(
                "the checkpoint's solver state does not fit the scene in scene.json".into(),
            ));
        }
        self.state = s;
        self.watch = w;
        self.restored = true;
        Ok(())
    }
}

fn dem_metrics(model: &CoupledModel, state: &CoupledState, m: &mut Map<String, Value>) {
    let (model, state) = (&model.dem, &state.dem);
    let p = &state.particles;
    let contacts = state.contacts(model);
    let pp = contacts.iter().filter(|c| c.j.is_some()).count();
    let mut max_overlap_ratio: f64 = 0.0;
    let l = &state.neighbours.lists;
    for (k, i, j) in l.pairs() {
        let Some(f) = state.forces.pair(l, k) else {
            continue;
        };
        if l.touching[k] != 0 && f.overlap > 0.0 {
            let r = p.radius[i].min(p.radius[j]);
            max_overlap_ratio = max_overlap_ratio.max(f.overlap / r);
        }
    }
    for (k, i, _) in l.wall_pairs() {
        let f = &state.forces.walls[k];
        if l.wall_touching[k] != 0 && f.overlap > 0.0 {
            max_overlap_ratio = max_overlap_ratio.max(f.overlap / p.radius[i]);
        }
    }
    m.insert("max_overlap_ratio".into(), json!(max_overlap_ratio));
    m.insert("particle_contacts".into(), json!(pp));
    m.insert("wall_contacts".into(), json!(contacts.len() - pp));
    let z = if p.is_empty() {
        0.0
    } else {
        2.0 * pp as f64 / p.len() as f64
    };
    m.insert("coordination_number".into(), json!(z));
    m.insert("neighbour_builds".into(), json!(state.neighbours.builds));
}

fn fluid_metrics(model: &CoupledModel, state: &CoupledState, m: &mut Map<String, Value>) {
    let (Some(f), Some(fs)) = (&model.fluid, &state.fluid) else {
        return;
    };
    m.insert("fluid_dt".into(), json!(model.fluid_dt()));
    m.insert("water_volume".into(), json!(fs.water_volume(&f.fluid)));
    m.insert("water_outflow".into(), json!(fs.water_outflow));
    m.insert("water_outflow".into(), json!(fs.water_outflow));
    m.insert("fluid_max_speed".into(), json!(fs.max_speed(&f.fluid)));
    m.insert(
        "exchange_balance_error".into(),
        json!(state.worst_balance_error),
    );
    m.insert(
        "last_pressure_iterations".into(),
        json!(fs.last.pressure.iterations),
    );
    m.insert("seconds_dem".into(), json!(state.timings.dem));
    m.insert("seconds_fluid".into(), json!(state.timings.fluid));
    m.insert("seconds_exchange".into(), json!(state.timings.exchange));
}
