//! The fluid: the locally averaged Navier-Stokes equations of the paper (Eqs. 2-3) on a
//! uniform staggered grid, one phase or air and water (VOF).
//!
//! Per fluid step of length dt (split into sub-steps when the Courant number or the explicit
//! viscous term asks for it, at most [`MAX_SUBSTEPS`]):
//! 1. [`momentum`]: a predictor without the pressure gradient, advection upwind and
//!    explicit, viscosity explicit, the particle drag implicit (coefficient K, CFDEM's Ksl);
//! 2. [`pressure`]: the projection onto the locally averaged continuity equation
//!    d(eps)/dt + div(eps U) = 0 (Eq. 2 with incompressible phases), solved by conjugate
//!    gradients with a geometric multigrid (or DIC) preconditioner;
//! 3. [`vof`]: the water fraction transported by d(eps alpha)/dt + div(eps U alpha) = 0
//!    with a bounded, conservative flux-corrected scheme.
//!
//! Pressure `p` is the full pressure with p = 0 on open faces at the top; `p_rgh` is
//! p - rho g.(x - x_top), the pressure less the hydrostatic part of the local density.
//!
//! Open faces follow interFoam's usual open set: `totalPressure` (p_rgh = 0 where the
//! fluid leaves, -1/2 rho u_n^2 where it enters), `pressureInletOutletVelocity`
//! and `inletOutlet` for the water fraction: [`open_boundary`].
//! [`FluidState::water_outflow`] sums the water that crossed them.
//!
//! This file holds the model, the state and the sub-stepped `advance` that ties the stages
//! (momentum, projection, VOF, open boundaries) together; each stage is its own module, and
//! the staggered grid's face geometry that they share is `faces`.

// Loops over the three axes index several per-axis arrays at once.
#![allow(clippy::needless_range_loop)]

mod faces;
pub mod grid;
pub mod momentum;
pub mod multigrid;
pub mod open_boundary;
pub mod par;
pub mod pressure;
pub mod projection;
mod sides;
pub mod vof;

use crate::math::Vec3;
pub(crate) use faces::{face_cells, face_coords, face_mean, inner_faces, InnerFaces};
use grid::{Boundaries, Boundary, Grid};
use open_boundary::boundary_outflow;
pub use pressure::PressureSolver;
use pressure::SolveStats;

/// One fluid phase.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Phase {
    /// kg/m^3.
    pub density: f64,
    /// Dynamic viscosity, Pa s.
    pub viscosity: f64,
}

/// What the scene fixed for the fluid.
#[derive(Clone, Debug, PartialEq)]
pub struct FluidModel {
    pub grid: Grid,
    /// The phase at alpha = 1.
    pub water: Option<Phase>,
    /// The phase at alpha = 0.
    pub air: Option<Phase>,
    pub boundaries: Boundaries,
    pub gravity: Vec3,
    /// Relative residual of the pressure solve.
    pub tolerance: f64,
    /// Preconditioner of the pressure solve's conjugate gradients.
    pub pressure_solver: PressureSolver,
    /// Largest Courant number of a sub-step.
    pub max_courant: f64,
    /// Interface compression of the water fraction (0: central, 1: downwind, limited).
    pub compression: f64,
    /// Reference point of the hydrostatic pressure (the top of the domain).
    pub x_top: Vec3,
}

impl FluidModel {
    pub fn two_phase(&self) -> bool {
        self.water.is_some() && self.air.is_some()
    }

    /// The single phase of a one-phase fluid, or the water.
    fn only(&self) -> Phase {
        self.water.or(self.air).expect("a fluid has a phase")
    }

    /// Mixture density and viscosity of a water fraction.
    #[inline]
    pub fn mixture(&self, alpha: f64) -> (f64, f64) {
        match (self.water, self.air) {
            (Some(w), Some(a)) => (
                alpha * w.density + (1.0 - alpha) * a.density,
                alpha * w.viscosity + (1.0 - alpha) * a.viscosity,
            ),
            _ => {
                let p = self.only();
                (p.density, p.viscosity)
            }
        }
    }

    pub fn modules(&self) -> Vec<String> {
        let mut m = vec![
            "fluid:locally_averaged_navier_stokes".to_string(),
            self.pressure_solver.module().to_string(),
        ];
        if self.two_phase() {
            m.push("vof:fct".into());
        }
        m
    }

    fn any_open(&self) -> bool {
        self.boundaries.contains(&Boundary::Open)
    }
}

/// Cell sources from the particles for one fluid step (all per unit volume).
#[derive(Clone, Debug, Default)]
pub struct Sources {
    /// Implicit drag coefficient K = sum_i w_ij beta_i / V_j (kg/m^3/s).
    pub k: Vec<f64>,
    /// sum_i w_ij beta_i U_p,i / V_j (N/m^3).
    pub k_up: Vec<Vec3>,
    /// Explicit force density on the particles, sum_i w_ij F_i / V_j (N/m^3): the fluid
    /// receives minus this.
    pub f_particles: Vec<Vec3>,
}

/// Diagnostics of the last fluid step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct StepStats {
    pub substeps: usize,
    pub courant: f64,
    pub pressure: SolveStats,
    pub pressure_iterations_total: usize,
    /// Water volume removed or added by clipping alpha to [0, 1] (m^3), should be round-off.
    pub alpha_clipped: f64,
    /// Largest |div(eps U) + d(eps)/dt| V after the projection (m^3/s).
    pub continuity_error: f64,
    /// Net water volume that left through open faces in this step (m^3; negative:
    /// entered); the fluid volume for one phase.
    pub water_outflow: f64,
}

/// Everything about the fluid that evolves.
#[derive(Clone, Debug)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct FluidState {
    /// Face velocities, component a on the faces normal to a.
    pub u: [Vec<f64>; 3],
    /// Pressure at cell centres (Pa).
    pub p: Vec<f64>,
    /// The pressure a sub-step earlier: the multigrid solve starts from the pressure
    /// extrapolated linearly in time, 2 p - p_previous (`extrapolated_guess`).
    pub p_previous: Vec<f64>,
    /// Water fraction (two-phase only).
    pub alpha: Option<Vec<f64>>,
    /// Void fraction the fluid is at (momentum, fluxes, drag).
    pub eps: Vec<f64>,
    /// Void fraction whose change drives continuity and water transport: the same as `eps`
    /// unless d(eps)/dt is left out (`coupling.void_fraction_ddt = false`).
    pub eps_volume: Vec<f64>,
    pub time: f64,
    pub steps: u64,
    pub last: StepStats,
    /// Net water volume that has left through open faces since the start (m^3; negative:
    /// more entered than left): `water_volume() + water_outflow` stays at its initial
    /// value (with d(eps)/dt in the continuity equation; to round-off and `alpha_clipped`).
    pub water_outflow: f64,
}

impl FluidState {
    /// Fluid at rest, water below `water_level` (z), hydrostatic pressure.
    pub fn new(model: &FluidModel, water_level: Option<f64>) -> Self {
        let g = &model.grid;
        let alpha = model.two_phase().then(|| {
            let level = water_level.unwrap_or(f64::INFINITY);
            (0..g.cells())
                .map(|c| {
                    let k = g.coords(c)[2];
                    let z0 = g.line(2, k);
                    ((level - z0) / g.h[2]).clamp(0.0, 1.0)
                })
                .collect()
        });
        let mut s = Self {
            u: [
                vec![0.0; g.faces(0)],
                vec![0.0; g.faces(1)],
                vec![0.0; g.faces(2)],
            ],
            p: vec![0.0; g.cells()],
            p_previous: Vec::new(),
            alpha,
            eps: vec![1.0; g.cells()],
            eps_volume: vec![1.0; g.cells()],
            time: 0.0,
            steps: 0,
            last: StepStats::default(),
            water_outflow: 0.0,
        };
        s.p = hydrostatic(model, &s);
        s.p_previous = s.p.clone();
        s
    }

    pub fn alpha_at(&self, c: usize) -> f64 {
        self.alpha.as_ref().map_or(1.0, |a| a[c])
    }

    pub fn density(&self, model: &FluidModel, c: usize) -> f64 {
        model.mixture(self.alpha_at(c)).0
    }

    /// Velocity at a cell centre: the mean of the two faces along each axis.
    pub fn cell_velocity(&self, grid: &Grid, c: usize) -> Vec3 {
        self.velocity_at(grid, grid.coords(c))
    }

    /// [`Self::cell_velocity`] of every cell, in cell order (the coordinates from the rows).
    pub fn cell_velocities(&self, grid: &Grid) -> Vec<Vec3> {
        par::collect_grid(grid.n, |_, x| self.velocity_at(grid, x))
    }

    /// The velocity of the cell at lattice coordinates `x`.
    #[inline]
    fn velocity_at(&self, grid: &Grid, x: [usize; 3]) -> Vec3 {
        let mut v = Vec3::zeros();
        for a in 0..3 {
            let mut f = x;
            let lo = self.u[a][grid.fidx(a, f)];
            f[a] += 1;
            v[a] = 0.5 * (lo + self.u[a][grid.fidx(a, f)]);
        }
        v
    }

    /// p_rgh of a cell: p - rho g.(x - x_top).
    pub fn p_rgh(&self, model: &FluidModel, c: usize) -> f64 {
        let x = model.grid.centre(model.grid.coords(c));
        self.p[c] - self.density(model, c) * model.gravity.dot(&(x - model.x_top))
    }

    /// Water volume sum eps alpha V (m^3); the fluid volume for one phase.
    pub fn water_volume(&self, model: &FluidModel) -> f64 {
        let v = model.grid.cell_volume();
        (0..self.eps_volume.len())
            .map(|c| self.eps_volume[c] * self.alpha_at(c) * v)
            .sum()
    }

    /// Kinetic energy of the fluid, sum 1/2 eps rho |U|^2 V (J).
    pub fn kinetic_energy(&self, model: &FluidModel) -> f64 {
        let v = model.grid.cell_volume();
        let mut e = 0.0;
        self.each_velocity(&model.grid, |c, u| {
            e += 0.5 * self.eps[c] * self.density(model, c) * u.norm_squared() * v;
        });
        e
    }

    /// The largest cell speed.
    pub fn max_speed(&self, model: &FluidModel) -> f64 {
        self.fastest_cell(&model.grid).1
    }

    /// The cell of the largest speed (the first of them) and that speed; (0, 0) at rest.
    pub fn fastest_cell(&self, grid: &Grid) -> (usize, f64) {
        let mut best = (0, 0.0);
        self.each_velocity(grid, |c, u| {
            let s = u.norm();
            if s > best.1 {
                best = (c, s);
            }
        });
        best
    }

    /// f(cell, [`Self::cell_velocity`]) for every cell in cell order, on this thread and
    /// without an array of the velocities: each x-row's faces read as slices.
    fn each_velocity(&self, grid: &Grid, mut f: impl FnMut(usize, Vec3)) {
        let n = grid.n;
        let [ux, uy, uz] = [&self.u[0][..], &self.u[1][..], &self.u[2][..]];
        for k in 0..n[2] {
            for j in 0..n[1] {
                let c0 = n[0] * (j + n[1] * k);
                let x0 = (n[0] + 1) * (j + n[1] * k);
                let y0 = n[0] * (j + (n[1] + 1) * k);
                let (sy, sz) = (n[0], n[0] * n[1]);
                fn row(u: &[f64], at: usize, len: usize) -> &[f64] {
                    &u[at..at + len]
                }
                let xs = row(ux, x0, n[0] + 1);
                let (ys, yn) = (row(uy, y0, n[0]), row(uy, y0 + sy, n[0]));
                let (zb, zt) = (row(uz, c0, n[0]), row(uz, c0 + sz, n[0]));
                for i in 0..n[0] {
                    let v = Vec3::new(
                        0.5 * (xs[i] + xs[i + 1]),
                        0.5 * (ys[i] + yn[i]),
                        0.5 * (zb[i] + zt[i]),
                    );
                    f(c0 + i, v);
                }
            }
        }
    }
}

/// Hydrostatic pressure for gravity along z with the reference at the top: integrated
/// face by face with the same face densities the momentum equation uses, so a fluid at
/// rest starts in discrete balance. Other gravity directions start from zero.
fn hydrostatic(model: &FluidModel, s: &FluidState) -> Vec<f64> {
    let g = &model.grid;
    let mut p = vec![0.0; g.cells()];
    let gz = model.gravity.z;
    if model.gravity.x != 0.0 || model.gravity.y != 0.0 {
        return p;
    }
    let n = g.n;
    for j in 0..n[1] {
        for i in 0..n[0] {
            let top = g.idx([i, j, n[2] - 1]);
            p[top] = -s.density(model, top) * gz * 0.5 * g.h[2];
            for k in (0..n[2] - 1).rev() {
                let c = g.idx([i, j, k]);
                let above = g.idx([i, j, k + 1]);
                let rho_f = 0.5 * (s.density(model, c) + s.density(model, above));
                p[c] = p[above] - rho_f * gz * g.h[2];
            }
        }
    }
    p
}

/// The most sub-steps one fluid step is split into (Courant and viscous limits).
pub const MAX_SUBSTEPS: usize = 1000;

/// Stability limit of the explicit viscous term: nu dt (1/hx^2 + 1/hy^2 + 1/hz^2).
pub const VISCOUS_LIMIT: f64 = 0.5;

/// Largest mu / rho of the phases: a mixture cell's (a mu_w + (1 - a) mu_a) /
/// (a rho_w + (1 - a) rho_a) lies between the two, so this bounds every cell's.
pub fn max_kinematic_viscosity(model: &FluidModel) -> f64 {
    [model.water, model.air]
        .iter()
        .flatten()
        .map(|p| p.viscosity / p.density)
        .fold(0.0, f64::max)
}

/// Advances the fluid by `dt` from void fraction `state.eps` to `eps_new` with the given
/// particle sources (empty vectors: no particles). The continuity source and the water
/// transport take `state.eps_volume` to `eps_new`: the same as `state.eps` unless the caller
/// set `eps_volume` to `eps_new` beforehand to leave d(eps)/dt out.
pub fn advance(
    model: &FluidModel,
    state: &mut FluidState,
    eps_new: &[f64],
    src: &Sources,
    dt: f64,
) {
    let g = &model.grid;
    // Viscosity is explicit: a sub-step needs nu h (1/hx^2 + 1/hy^2 + 1/hz^2) <= 1/2 too,
    // with nu the largest kinematic viscosity of the phases. Where that already holds for
    // the whole step this gives one sub-step, so only steps that the explicit term would
    // blow up are split.
    let inv_h2: f64 = g.h.iter().map(|x| 1.0 / (x * x)).sum();
    let nu_max = max_kinematic_viscosity(model);
    let eps_old = state.eps.clone();
    let vol_old = state.eps_volume.clone();
    let mut stats = StepStats::default();
    // The sub-steps left are chosen again after every sub-step, from the velocity the
    // fluid has then: a fluid that starts the step at rest and speeds up within it is
    // split further (a step that started with 4 viscous sub-steps of 0.04 s reached 4 m/s
    // in the first and lost 10% of its water, docs/extremes.md). With a steady velocity
    // this gives the same sub-steps as choosing them once at the start.
    let (mut t, mut done) = (0.0, 0usize);
    while done == 0 || (dt - t > 1e-12 * dt && done < MAX_SUBSTEPS) {
        let left = dt - t;
        let mut co = 0.0;
        for a in 0..3 {
            let umax = state.u[a].iter().fold(0.0f64, |m, x| m.max(x.abs()));
            co += umax * left / g.h[a];
        }
        let visc = nu_max * left * inv_h2;
        let n = ((co / model.max_courant).max(visc / VISCOUS_LIMIT).ceil() as usize)
            .clamp(1, MAX_SUBSTEPS - done);
        let h = left / n as f64;
        stats.courant = stats.courant.max(co / n as f64);
        t = if n == 1 { dt } else { t + h };
        let t1 = t / dt;
        let eps1: Vec<f64> = eps_old
            .iter()
            .zip(eps_new)
            .map(|(a, b)| a + (b - a) * t1)
            .collect();
        let ev1: Vec<f64> = vol_old
            .iter()
            .zip(eps_new)
            .map(|(a, b)| a + (b - a) * t1)
            .collect();
        substep(model, state, &eps1, &ev1, src, h, &mut stats);
        done += 1;
    }
    stats.substeps = done;
    state.time += dt;
    state.steps += 1;
    state.water_outflow += stats.water_outflow;
    state.last = stats;
}

fn substep(
    model: &FluidModel,
    state: &mut FluidState,
    eps1: &[f64],
    ev1: &[f64],
    src: &Sources,
    dt: f64,
    stats: &mut StepStats,
) {
    let cells = model.grid.cells();
    let (rho, mu): (Vec<f64>, Vec<f64>) =
        (0..cells).map(|c| model.mixture(state.alpha_at(c))).unzip();
    // 1. Predictor.
    let pred = momentum::predict(model, state, eps1, &rho, &mu, src, dt);
    // 2. Projection.
    let (mut op, mut b) = projection::assemble(model, state, eps1, ev1, &pred, &rho, dt);
    extrapolate_guess(state, model.pressure_solver);
    let solve = pressure::solve(
        &model.grid,
        &mut op,
        &mut b,
        &mut state.p,
        !model.any_open(),
        model.tolerance,
        cells.max(200) * 4,
        model.pressure_solver,
    );
    stats.pressure = solve;
    stats.pressure_iterations_total += solve.iterations;
    let u = projection::correct(model, state, pred, &rho);
    let (phi, cont) = projection::fluxes(&model.grid, state, eps1, ev1, &u, dt);
    stats.continuity_error = stats.continuity_error.max(cont);
    // 3. Water fraction, and what left through the open faces.
    if let Some(alpha) = &mut state.alpha {
        let moved = vof::transport(model, alpha, &state.eps_volume, ev1, &phi, dt);
        stats.alpha_clipped += moved.clipped;
        stats.water_outflow += moved.outflow;
    } else {
        stats.water_outflow += boundary_outflow(&model.grid, &phi) * dt;
    }
    state.u = u;
    state.eps.copy_from_slice(eps1);
    state.eps_volume.copy_from_slice(ev1);
}

/// Sets `state.p` to the initial guess of the pressure solve, the pressure extrapolated
/// linearly in time, 2 p - p_previous (left as p where p_previous is not of the grid),
/// and `state.p_previous` to p, in one pass and without a copy. Against starting from p:
/// 5.40 -> 4.71 conjugate gradient iterations a solve on the settling run (to 0.4 s); the
/// solution is the same to the solve's tolerance. PCG/DIC starts from p, as it always did:
/// it reproduces earlier versions to the bit (docs/scene-format.md).
fn extrapolate_guess(state: &mut FluidState, solver: PressureSolver) {
    let FluidState { p, p_previous, .. } = state;
    if solver == PressureSolver::Multigrid && p_previous.len() == p.len() {
        for (x, q) in p.iter_mut().zip(p_previous.iter_mut()) {
            let now = *x;
            *x = 2.0 * now - *q;
            *q = now;
        }
    } else {
        p_previous.clone_from(p);
    }
}
