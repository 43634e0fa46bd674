//! The coupled pipeline: the DEM, and when the scene has a fluid, the fluid and the
//! exchange every `coupling.interval` DEM steps (the way CFDEMcoupling runs LIGGGHTS and
//! OpenFOAM). A dry scene runs the DEM alone: no fluid state, no void fraction, no
//! exchange.
//!
//! An exchange at DEM time t_k (before the DEM step that leaves t_k):
//! 1. the void fraction and weights from the particles at t_k;
//! 2. the particle forces from the fluid as it is (time t_{k-1});
//! 3. the fluid advances from t_{k-1} to t_k, its void fraction going from the previous
//!    exchange's to this one's, with the cell sources of these forces (no fluid step at
//!    the first exchange: the fluid starts at the particles' void fraction);
//! 4. the particles get the forces for the next interval: explicit drag, the forces of 2
//!    (exactly what the fluid received); semi-implicit drag, the coefficient and the fluid
//!    velocity at t_k, applied implicitly by the integrator.

use std::time::Instant;

use super::{initialise as dem_initialise, set_fluid_forces, step as dem_step, DemModel, DemState};
use crate::cfd::{self, FluidModel, FluidState};
use crate::coupling::exchange::{self, Balance, NativeFluid, ParticleForces, ParticleView};
use crate::coupling::void_fraction::{self, VoidFraction};
use crate::coupling::{CouplingModel, DragModel, DragTreatment};
use crate::math::Vec3;

/// The fluid side of a scene.
#[derive(Clone, Debug)]
pub struct FluidCoupling {
    pub fluid: FluidModel,
    pub coupling: CouplingModel,
    /// Water below this height at the start (two-phase).
    pub water_level: Option<f64>,
}

#[derive(Clone, Debug)]
pub struct CoupledModel {
    pub dem: DemModel,
    pub fluid: Option<FluidCoupling>,
}

impl CoupledModel {
    pub fn new(mut dem: DemModel, fluid: Option<FluidCoupling>) -> Self {
        dem.implicit_drag = fluid.as_ref().is_some_and(|f| {
            f.coupling.treatment == DragTreatment::SemiImplicit
                && f.coupling.drag != DragModel::None
        });
        Self { dem, fluid }
    }

    /// Fluid step (s).
    pub fn fluid_dt(&self) -> Option<f64> {
        self.fluid
            .as_ref()
            .map(|f| f.coupling.interval as f64 * self.dem.dt)
    }

    pub fn modules(&self) -> Vec<String> {
        let mut m = self.dem.modules();
        if let Some(f) = &self.fluid {
            m.extend(f.fluid.modules());
            m.extend(f.coupling.modules());
        }
        m
    }
}

/// Timings (s) of the parts of a coupled run.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Timings {
    pub dem: f64,
    pub fluid: f64,
    pub exchange: f64,
}

#[derive(Clone, Debug)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct CoupledState {
    pub dem: DemState,
    pub fluid: Option<FluidState>,
    /// The void fraction of the last exchange.
    pub void_fraction: Option<VoidFraction>,
    /// The forces handed to the particles at the last exchange, and their ids.
    pub forces: ParticleForces,
    pub force_ids: Vec<u64>,
    /// Balance of the last exchange and the worst relative error so far.
    pub balance: Balance,
    pub worst_balance_error: f64,
    pub exchanges: u64,
    pub timings: Timings,
    exchanged_at: Option<u64>,
}

impl CoupledState {
    pub fn new(model: &CoupledModel, dem: DemState) -> Self {
        let fluid = model
            .fluid
            .as_ref()
            .map(|f| FluidState::new(&f.fluid, f.water_level));
        Self {
            dem,
            fluid,
            void_fraction: None,
            forces: ParticleForces::default(),
            force_ids: Vec::new(),
            balance: Balance::default(),
            worst_balance_error: 0.0,
            exchanges: 0,
            timings: Timings::default(),
            exchanged_at: None,
        }
    }
}

/// Brings the state to the start of stepping (lists, forces, first exchange).
pub fn initialise(model: &CoupledModel, state: &mut CoupledState) {
    dem_initialise(&model.dem, &mut state.dem);
    if model.fluid.is_some() && state.exchanged_at != Some(state.dem.steps) {
        exchange_now(model, state);
    }
}

/// One DEM step, preceded by an exchange when one is due.
pub fn step(model: &CoupledModel, state: &mut CoupledState) {
    exchange_if_due(model, state);
    dem_only(model, state);
}

/// The exchange of this step, if one is due (every `coupling.interval` steps, once); true
/// when it took place. [`step`] is this followed by [`dem_only`].
pub fn exchange_if_due(model: &CoupledModel, state: &mut CoupledState) -> bool {
    let Some(f) = &model.fluid else { return false };
    if state.dem.steps.is_multiple_of(f.coupling.interval.max(1))
        && state.exchanged_at != Some(state.dem.steps)
    {
        dem_initialise(&model.dem, &mut state.dem);
        exchange_now(model, state);
        return true;
    }
    false
}

/// The DEM step alone, timed.
pub fn dem_only(model: &CoupledModel, state: &mut CoupledState) {
    let t = Instant::now();
    dem_step(&model.dem, &mut state.dem);
    state.timings.dem += t.elapsed().as_secs_f64();
}

fn exchange_now(model: &CoupledModel, state: &mut CoupledState) {
    let f = model.fluid.as_ref().expect("a coupled scene");
    let t0 = Instant::now();
    // 1-2: the void fraction and the forces of the fluid as it is.
    let p = &state.dem.particles;
    let vf = void_fraction::compute(
        f.coupling.void_fraction,
        &f.fluid.grid,
        &p.pos,
        &p.radius,
        f.coupling.void_fraction_min,
    );
    let before = forces_now(f, state, &vf);
    let fluid_eps = void_fraction::fluid_field(
        f.coupling.void_fraction,
        f.coupling.two_way,
        &f.fluid.grid,
        &p.pos,
        &p.radius,
        f.coupling.void_fraction_min,
        &vf,
    );
    state.timings.exchange += t0.elapsed().as_secs_f64();
    // 3: the fluid step.
    advance_fluid(model, f, state, &vf, &before, fluid_eps);
    // 4: the forces for the next interval.
    let t2 = Instant::now();
    let handed = match f.coupling.treatment {
        DragTreatment::Explicit => before,
        DragTreatment::SemiImplicit => forces_now(f, state, &vf),
    };
    hand_to_particles(model, state, handed);
    state.void_fraction = Some(vf);
    state.exchanges += 1;
    state.exchanged_at = Some(state.dem.steps);
    state.timings.exchange += t2.elapsed().as_secs_f64();
}

/// The particles' fluid forces from the fluid as it is now.
fn forces_now(f: &FluidCoupling, state: &CoupledState, vf: &VoidFraction) -> ParticleForces {
    let p = &state.dem.particles;
    let view = ParticleView {
        pos: &p.pos,
        vel: &p.vel,
        radius: &p.radius,
    };
    let fluid = NativeFluid {
        state: state.fluid.as_ref().expect("fluid state"),
        grid: &f.fluid.grid,
    };
    exchange::particle_forces(&f.coupling, &f.fluid, &fluid, vf, &view)
}

/// Step 3: the fluid from the previous exchange to this one with the cell sources of
/// `before` (at the first exchange only the void fraction is set).
fn advance_fluid(
    model: &CoupledModel,
    f: &FluidCoupling,
    state: &mut CoupledState,
    vf: &VoidFraction,
    before: &ParticleForces,
    fluid_eps: Vec<f64>,
) {
    let fluid_state = state.fluid.as_mut().expect("fluid state");
    if state.exchanges == 0 {
        fluid_state.eps_volume = fluid_eps.clone();
        fluid_state.eps = fluid_eps;
        return;
    }
    let t1 = Instant::now();
    let p = &state.dem.particles;
    let sources = exchange::cell_sources(&f.coupling, &f.fluid, vf, before, &p.vel);
    if f.coupling.two_way {
        let nf = NativeFluid {
            state: fluid_state,
            grid: &f.fluid.grid,
        };
        state.balance = exchange::balance(&f.fluid, &nf, &sources, before);
        state.worst_balance_error = state
            .worst_balance_error
            .max(state.balance.relative_error());
    }
    let dt = f.coupling.interval as f64 * model.dem.dt;
    if !f.coupling.ddt_void_fraction {
        fluid_state.eps_volume.copy_from_slice(&fluid_eps);
    }
    cfd::advance(&f.fluid, fluid_state, &fluid_eps, &sources, dt);
    state.timings.fluid += t1.elapsed().as_secs_f64();
}

/// Step 4: the forces the particles carry until the next exchange (semi-implicit drag:
/// buoyancy as a force, the drag as its coefficient and fluid velocity).
fn hand_to_particles(model: &CoupledModel, state: &mut CoupledState, handed: ParticleForces) {
    let semi = model.dem.implicit_drag;
    let fluid_force: Vec<Vec3> = (0..handed.beta.len())
        .map(|k| {
            if semi {
                handed.buoyancy[k]
            } else {
                handed.buoyancy[k] + handed.drag[k]
            }
        })
        .collect();
    state.force_ids = state.dem.particles.id.clone();
    let parts = &mut state.dem.particles;
    if semi {
        parts.drag_beta.copy_from_slice(&handed.beta);
        parts.drag_u.copy_from_slice(&handed.u_fluid);
    }
    set_fluid_forces(&mut state.dem, &fluid_force);
    state.forces = handed;
}
