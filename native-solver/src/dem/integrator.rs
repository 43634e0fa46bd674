//! Velocity Verlet (symplectic, second order), as LIGGGHTS `fix nve/sphere`:
//! half kick with the forces of the last step, drift, new forces, half kick.

use super::particles::Particles;
use crate::math::Vec3;

#[cfg(feature = "parallel")]
use rayon::prelude::*;

/// v += dt/2 F/m, w += dt/2 T/I, x += dt v.
pub fn kick_drift(p: &mut Particles, dt: f64) {
    let h = 0.5 * dt;
    let Particles {
        pos,
        vel,
        omega,
        force,
        torque,
        inv_mass,
        inv_inertia,
        ..
    } = p;
    #[cfg(feature = "parallel")]
    {
        pos.par_iter_mut()
            .zip(vel.par_iter_mut())
            .zip(omega.par_iter_mut())
            .zip(force.par_iter())
            .zip(torque.par_iter())
            .zip(inv_mass.par_iter().zip(inv_inertia.par_iter()))
            .with_min_len(2048)
            .for_each(|(((((x, v), w), f), t), (im, ii))| {
                *v += (h * im) * f;
                *w += (h * ii) * t;
                *x += dt * *v;
            });
    }
    #[cfg(not(feature = "parallel"))]
    for (((((x, v), w), f), t), (im, ii)) in pos
        .iter_mut()
        .zip(vel.iter_mut())
        .zip(omega.iter_mut())
        .zip(force.iter())
        .zip(torque.iter())
        .zip(inv_mass.iter().zip(inv_inertia.iter()))
    {
        *v += (h * im) * f;
        *w += (h * ii) * t;
        *x += dt * *v;
    }
}

/// v += dt/2 F/m, w += dt/2 T/I with the new forces.
pub fn kick(p: &mut Particles, dt: f64) {
    let h = 0.5 * dt;
    let Particles {
        vel,
        omega,
        force,
        torque,
        inv_mass,
        inv_inertia,
        ..
    } = p;
    #[cfg(feature = "parallel")]
    {
        vel.par_iter_mut()
            .zip(omega.par_iter_mut())
            .zip(force.par_iter())
            .zip(torque.par_iter())
            .zip(inv_mass.par_iter().zip(inv_inertia.par_iter()))
            .with_min_len(2048)
            .for_each(|((((v, w), f), t), (im, ii))| {
                *v += (h * im) * f;
                *w += (h * ii) * t;
            });
    }
    #[cfg(not(feature = "parallel"))]
    for ((((v, w), f), t), (im, ii)) in vel
        .iter_mut()
        .zip(omega.iter_mut())
        .zip(force.iter())
        .zip(torque.iter())
        .zip(inv_mass.iter().zip(inv_inertia.iter()))
    {
        *v += (h * im) * f;
        *w += (h * ii) * t;
    }
}

/// The half kicks with a semi-implicit drag beta (u_f - v): each half kick solves
/// v' = v + dt/2 (F + beta (u_f - v')) / m for v', stable for any beta dt / m.
/// `drift`: also x += dt v' (the first half of the step).
pub fn kick_drag(p: &mut Particles, dt: f64, drift: bool) {
    let h = 0.5 * dt;
    let Particles {
        pos,
        vel,
        omega,
        force,
        torque,
        inv_mass,
        inv_inertia,
        drag_beta,
        drag_u,
        ..
    } = p;
    let one = |k: usize, x: &mut Vec3, v: &mut Vec3, w: &mut Vec3| {
        let hb = h * inv_mass[k];
        let beta = drag_beta[k];
        *v = (*v + hb * (force[k] + beta * drag_u[k])) / (1.0 + hb * beta);
        *w += (h * inv_inertia[k]) * torque[k];
        if drift {
            *x += dt * *v;
        }
    };
    for k in 0..pos.len() {
        one(k, &mut pos[k], &mut vel[k], &mut omega[k]);
    }
}
