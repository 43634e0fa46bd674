//! The fluid numbers of a scene, for `bridge check` and the checks before a run:
//! - Courant number of the fluid step at the fastest expected speed (free fall over the
//!   domain plus the largest initial speed): the native fluid splits the step into
//!   sub-steps of at most `fluid.max_courant` (an error only beyond its 1000 sub-steps);
//!   external mode refuses above 1 (OpenFOAM runs the fixed step): `external_courant_error`;
//! - explicit viscosity of the native fluid: nu dt (1/hx^2 + 1/hy^2 + 1/hz^2) <= 1/2 per
//!   sub-step, the same sub-steps (interFoam's viscosity is implicit: no limit externally);
//! - particle relaxation time m / beta at the terminal speed in the densest phase against
//!   the fluid step: explicit drag needs dt_f <= tau_p (the held force overshoots beyond);
//!   semi-implicit drag is stable at any ratio;
//! - cell size over particle diameter and the void fraction a lone particle makes;
//! - how far the particles raise the free surface ([`super::free_surface`]).
//!
//! Every error names the field to change and gives the largest safe value.

use native_solver::cfd::{MAX_SUBSTEPS, VISCOUS_LIMIT};
use native_solver::coupling::drag::FluidAt;
use native_solver::coupling::single_particle::terminal_velocity;

use super::error::SceneError;
use super::format::*;

#[derive(Clone, Debug, Default)]
pub struct FluidReport {
    pub fluid_dt: f64,
    pub courant: f64,
    pub viscous_number: f64,
    /// Shortest particle relaxation time (s) and the terminal speed it was taken at.
    pub relaxation_time: f64,
    pub terminal_velocity: f64,
    pub cell_over_diameter: f64,
    /// Void fraction of a cell holding one particle wholly (centre method value).
    pub lone_particle_void_fraction: f64,
    /// Sub-steps the native fluid will take per fluid step at the expected speed.
    pub substeps: f64,
    /// Errors of the native mode (beyond what sub-steps cover).
    pub errors: Vec<SceneError>,
    /// The Courant limit of external mode (OpenFOAM's fixed step), where it is exceeded.
    pub external_courant_error: Option<SceneError>,
    pub warnings: Vec<String>,
}

pub fn drag_model(name: DragName) -> native_solver::coupling::DragModel {
    use native_solver::coupling::DragModel as D;
    match name {
        DragName::DiFelice => D::DiFelice,
        DragName::SchillerNaumann => D::SchillerNaumann,
        DragName::Stokes => D::Stokes,
        DragName::None => D::None,
    }
}

pub fn analyse(scene: &Scene, v_max: f64) -> Option<FluidReport> {
    let f = scene.fluid.as_ref()?;
    let cp = scene.coupling.clone().unwrap_or_default();
    let mut r = FluidReport {
        fluid_dt: cp.interval as f64 * scene.time.dt,
        ..Default::default()
    };
    let h: [f64; 3] = std::array::from_fn(|a| {
        (scene.domain.max[a] - scene.domain.min[a]) / f.cells[a].max(1) as f64
    });
    step_limits(&mut r, scene, f, v_max, &h);
    let d_max = drag_limits(&mut r, scene, f, &cp, &h);
    r.warnings.extend(super::free_surface::warnings(scene));
    let vc = h.iter().product::<f64>();
    if 1.0 - std::f64::consts::PI / 6.0 * d_max.powi(3) / vc < cp.void_fraction_min {
        r.warnings.push(format!(
            "one particle fills more of a cell than the void fraction floor {} allows: the floor will cap it",
            cp.void_fraction_min
        ));
    }
    Some(r)
}

/// The interval whose fluid step is at most `dt_f_max` (at least 1).
fn safe_interval(scene: &Scene, dt_f_max: f64) -> u64 {
    ((dt_f_max / scene.time.dt).floor() as u64).max(1)
}

/// The Courant and viscous numbers of the fluid step, the native sub-steps they need (an
/// error beyond MAX_SUBSTEPS) and external mode's Courant limit.
fn step_limits(r: &mut FluidReport, scene: &Scene, f: &Fluid, v_max: f64, h: &[f64; 3]) {
    let dt_f = r.fluid_dt;
    let h_min = h.iter().cloned().fold(f64::INFINITY, f64::min);
    r.courant = v_max * dt_f / h_min;
    let nu_max = [f.phases.water, f.phases.air]
        .iter()
        .flatten()
        .map(|p| p.viscosity / p.density)
        .fold(0.0, f64::max);
    let inv_h2: f64 = h.iter().map(|x| 1.0 / (x * x)).sum();
    r.viscous_number = nu_max * dt_f * inv_h2;
    // The native fluid splits a step into sub-steps for both limits (cfd::advance), at
    // most MAX_SUBSTEPS; OpenFOAM runs the fixed step (external_errors).
    let cap = MAX_SUBSTEPS as f64;
    r.substeps = (r.courant / f.max_courant)
        .max(r.viscous_number / VISCOUS_LIMIT)
        .ceil()
        .max(1.0);
    if r.courant > cap * f.max_courant {
        r.errors.push(SceneError::new(
            "coupling.interval",
            format!(
                "the fluid step {dt_f:.3e} s gives a Courant number of {:.2} at {v_max:.3} m/s on {h_min:.3e} m cells, more than {MAX_SUBSTEPS} sub-steps of fluid.max_courant = {} can cover; the largest safe interval is {}",
                r.courant,
                f.max_courant,
                safe_interval(scene, cap * f.max_courant * h_min / v_max)
            ),
        ));
    }
    if r.viscous_number > cap * VISCOUS_LIMIT {
        r.errors.push(SceneError::new(
            "coupling.interval",
            format!(
                "the native fluid's viscosity is explicit: a sub-step needs nu dt (1/hx^2 + 1/hy^2 + 1/hz^2) <= {VISCOUS_LIMIT}, and the fluid step {dt_f:.3e} s gives {:.3e}, more than {MAX_SUBSTEPS} sub-steps can cover; the largest safe interval is {} (a fluid step of {:.3e} s), or use coarser cells",
                r.viscous_number,
                safe_interval(scene, cap * VISCOUS_LIMIT / (nu_max * inv_h2)),
                cap * VISCOUS_LIMIT / (nu_max * inv_h2)
            ),
        ));
    }
    if r.substeps > 1.0 && r.errors.is_empty() {
        r.warnings.push(format!(
            "the native fluid splits each {dt_f:.3e} s fluid step into about {} sub-steps (Courant number {:.2} against fluid.max_courant {}, viscous number {:.3} against {VISCOUS_LIMIT}); each costs a pressure solve. External mode refuses a Courant number above 1 (OpenFOAM runs the fixed step)",
            r.substeps, r.courant, f.max_courant, r.viscous_number
        ));
    }
    r.external_courant_error = (r.courant > 1.0).then(|| {
        SceneError::new(
            "coupling.interval",
            format!(
                "external mode: OpenFOAM runs the fluid step {dt_f:.3e} s unsplit, and it gives a Courant number of {:.2} at {v_max:.3} m/s on {h_min:.3e} m cells (at most 1); the largest safe interval is {} (the native mode sub-steps it)",
                r.courant,
                safe_interval(scene, h_min / v_max)
            ),
        )
    });
}

/// (diameter, density) of every particle and of the pour's smallest size.
fn sizes(scene: &Scene) -> Vec<(f64, f64)> {
    let mut sizes: Vec<(f64, f64)> = scene
        .particles
        .iter()
        .filter_map(|p| {
            scene
                .materials
                .get(&p.material)
                .map(|m| (p.diameter, m.density))
        })
        .collect();
    if let Some(p) = &scene.pour {
        if let Some(m) = scene.materials.get(&p.material) {
            sizes.push((p.smallest_diameter(), m.density));
        }
    }
    sizes
}

/// The shortest particle relaxation time in the densest phase (an error for explicit drag
/// at a longer fluid step), the void fraction of a lone particle and the cell size over the
/// largest diameter; returns the largest diameter.
fn drag_limits(r: &mut FluidReport, scene: &Scene, f: &Fluid, cp: &Coupling, h: &[f64; 3]) -> f64 {
    let dt_f = r.fluid_dt;
    // The densest phase gives the shortest relaxation time.
    let dense = [f.phases.water, f.phases.air]
        .iter()
        .flatten()
        .max_by(|a, b| a.density.total_cmp(&b.density))
        .copied();
    let vc = h.iter().product::<f64>();
    let g = scene.gravity.iter().map(|x| x * x).sum::<f64>().sqrt();
    let drag = drag_model(cp.drag);
    r.relaxation_time = f64::INFINITY;
    let mut d_max: f64 = 0.0;
    let mut eps_lone: f64 = 1.0;
    for (d, rho_p) in sizes(scene) {
        d_max = d_max.max(d);
        let vp = std::f64::consts::PI / 6.0 * d * d * d;
        let eps = (1.0 - vp / vc).max(cp.void_fraction_min);
        eps_lone = eps_lone.min(eps);
        let Some(ph) = dense else { continue };
        let at = FluidAt {
            density: ph.density,
            viscosity: ph.viscosity,
            eps,
        };
        let ut = terminal_velocity(drag, &at, rho_p, d, g);
        let beta = drag.beta(&at, d, if ut.is_finite() { ut } else { 0.0 });
        if beta > 0.0 {
            let tau = rho_p * vp / beta;
            if tau < r.relaxation_time {
                r.relaxation_time = tau;
                r.terminal_velocity = ut;
            }
        }
    }
    r.lone_particle_void_fraction = eps_lone;
    let h_min = h.iter().cloned().fold(f64::INFINITY, f64::min);
    r.cell_over_diameter = if d_max > 0.0 {
        h_min / d_max
    } else {
        f64::INFINITY
    };
    if cp.drag_treatment == DragTreatmentName::Explicit && dt_f > r.relaxation_time {
        r.errors.push(SceneError::new(
            "coupling.interval",
            format!(
                "explicit drag is unstable when the fluid step ({dt_f:.3e} s) exceeds the particle relaxation time m/beta ({:.3e} s); the largest safe interval is {}, or use \"drag_treatment\": \"semi_implicit\"",
                r.relaxation_time,
                safe_interval(scene, r.relaxation_time)
            ),
        ));
    }
    if r.cell_over_diameter < 1.0 {
        r.warnings.push(format!(
            "cells ({h_min:.3e} m) are smaller than the particles ({d_max:.3e} m): the unresolved method is outside its range; cells of 3 diameters or more are advised"
        ));
    }
    d_max
}
