//! Velocity Verlet (symplectic, second order), as LIGGGHTS `fix nve/sphere`:
//! half kick with the forces of the last step, drift, new forces, half kick.

use super::particles::Particles;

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
