//! What the outputs see of a run at one time, whichever engine produced it: a [`Frame`] at
//! every output, an [`ExchangeFrame`] at every exchange of a coupled run. The native solver,
//! LIGGGHTS with OpenFOAM, and `bridge replay` (rebuilding them from a recording) all hand
//! the writers the same frames, so each output format is written in one place.
//!
//! A quantity an engine does not measure is `None` and is written as an empty CSV field or
//! left out of a recorded message, never as a zero.

use native_solver::cfd::grid::Grid;
use native_solver::coupling::exchange::{CellFields, ParticleForces};
use native_solver::coupling::void_fraction::VoidFraction;
use native_solver::dem::particles::Particles;
use native_solver::Vec3;

/// The particles, struct of arrays; index k is one particle in every slice.
#[derive(Clone, Copy, Debug)]
pub struct ParticlesView<'a> {
    pub id: &'a [u64],
    pub pos: &'a [Vec3],
    pub vel: &'a [Vec3],
    pub omega: &'a [Vec3],
    pub radius: &'a [f64],
    /// Material index (the run's material order).
    pub material: &'a [u16],
    /// Total force on each particle (N), when the engine reports it.
    pub force: Option<&'a [Vec3]>,
}

impl<'a> ParticlesView<'a> {
    /// A view of native particles (with their forces).
    pub fn of(p: &'a Particles) -> Self {
        Self {
            id: &p.id,
            pos: &p.pos,
            vel: &p.vel,
            omega: &p.omega,
            radius: &p.radius,
            material: &p.material,
            force: Some(&p.force),
        }
    }

    pub fn len(&self) -> usize {
        self.id.len()
    }

    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }

    /// Indices in ascending id order.
    pub fn by_id(&self) -> Vec<usize> {
        let mut order: Vec<usize> = (0..self.len()).collect();
        order.sort_by_key(|&k| self.id[k]);
        order
    }
}

/// The energy budget (J); `elastic` (and so the total) only where the engine reports the
/// contact springs.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EnergyRow {
    pub translational: f64,
    pub rotational: f64,
    pub gravitational: f64,
    pub elastic: Option<f64>,
}

impl EnergyRow {
    pub fn kinetic(&self) -> f64 {
        self.translational + self.rotational
    }

    pub fn total(&self) -> Option<f64> {
        self.elastic
            .map(|e| self.translational + self.rotational + self.gravitational + e)
    }

    /// The kinetic and gravitational energy of solid spheres of the given densities
    /// (material order), with -m g . x zero at the origin: what bridge computes itself for
    /// an engine that does not report energies.
    pub fn of_spheres(p: &ParticlesView, density: &[f64], gravity: &Vec3) -> Self {
        let mut e = Self::default();
        for k in 0..p.len() {
            let r = p.radius[k];
            let m = density[p.material[k] as usize] * 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
            e.translational += 0.5 * m * p.vel[k].norm_squared();
            e.rotational += 0.5 * 0.4 * m * r * r * p.omega[k].norm_squared();
            e.gravitational -= m * gravity.dot(&p.pos[k]);
        }
        e
    }
}

impl From<native_solver::dem::energy::Energy> for EnergyRow {
    fn from(e: native_solver::dem::energy::Energy) -> Self {
        Self {
            translational: e.translational,
            rotational: e.rotational,
            gravitational: e.gravitational,
            elastic: Some(e.elastic),
        }
    }
}

/// Fluid totals and solver figures at one time (fluid.csv, /output/fluid).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FluidTotals {
    /// Sum of void fraction x water fraction x cell volume (m^3).
    pub water_volume: f64,
    pub kinetic_energy: Option<f64>,
    pub max_speed: f64,
    pub courant: Option<f64>,
    pub substeps: Option<usize>,
    pub pressure_iterations: Option<usize>,
    pub pressure_residual: Option<f64>,
    pub continuity_error: Option<f64>,
    pub alpha_clipped: Option<f64>,
    pub floored_cells: usize,
    /// Net water volume that has left through open faces since the start (m^3).
    pub water_outflow: Option<f64>,
}

/// The fluid at one time: the totals, and the cell-centred fields with the fluid's void
/// fraction (absent only in a replay of a recording made without fields).
#[derive(Clone, Copy, Debug)]
pub struct FluidFrame<'a> {
    pub grid: &'a Grid,
    pub cells: Option<(&'a CellFields, &'a [f64])>,
    pub totals: FluidTotals,
}

/// The run at one output time.
#[derive(Clone, Copy, Debug)]
pub struct Frame<'a> {
    pub time: f64,
    pub step: u64,
    pub particles: ParticlesView<'a>,
    pub energy: Option<EnergyRow>,
    pub fluid: Option<FluidFrame<'a>>,
    /// Drag coefficients of the last exchange (any order; empty in a dry run).
    pub beta: &'a [f64],
    /// The particle-side void fraction of the last exchange (the one the drag used).
    pub void_fraction: Option<&'a [f64]>,
}

/// Solver figures of one exchange; `None` where the engine does not report them.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ExchangeScalars {
    pub pressure_iterations: Option<usize>,
    pub pressure_iterations_total: Option<usize>,
    pub pressure_residual: Option<f64>,
    pub substeps: Option<usize>,
    pub courant: Option<f64>,
    pub continuity_error: Option<f64>,
    pub particle_kinetic_energy: f64,
    pub fluid_kinetic_energy: Option<f64>,
    pub water_volume: f64,
    /// Net water volume out through open faces since the start (m^3).
    pub water_outflow: Option<f64>,
    pub balance_error: Option<f64>,
    /// Seconds spent so far in the particle engine, the fluid engine and the exchange.
    pub seconds_dem: f64,
    pub seconds_fluid: f64,
    pub seconds_exchange: f64,
}

/// One exchange of a coupled run: the particles as the exchange saw them, the forces
/// handed to them, the void fraction handed to the fluid, and the fluid after its step.
#[derive(Clone, Copy, Debug)]
pub struct ExchangeFrame<'a> {
    pub time: f64,
    pub step: u64,
    /// 1 for the first exchange.
    pub exchange: u64,
    pub particles: ParticlesView<'a>,
    pub forces: &'a ParticleForces,
    /// The particle ids of `forces`, in its order.
    pub force_ids: &'a [u64],
    pub semi_implicit: bool,
    pub void_fraction: &'a VoidFraction,
    pub method: &'static str,
    pub scalars: ExchangeScalars,
    /// The fluid after its step, when an observer asked for the fields of every exchange.
    pub fluid: Option<FluidFrame<'a>>,
}

/// Which particles go to trace.csv: `None` every particle (by id), else the listed ids that
/// are present, in the listed order. The one place this is decided.
pub fn traced(p: &ParticlesView, ids: Option<&[u64]>) -> Vec<usize> {
    match ids {
        None => p.by_id(),
        Some(ids) => {
            let index: std::collections::HashMap<u64, usize> =
                p.id.iter().enumerate().map(|(k, &id)| (id, k)).collect();
            ids.iter().filter_map(|id| index.get(id).copied()).collect()
        }
    }
}
