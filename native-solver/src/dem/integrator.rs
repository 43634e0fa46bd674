//! Velocity Verlet (symplectic, second order), as LIGGGHTS `fix nve/sphere`:
//! half kick with the forces of the last step, drift, new forces, half kick.
//!
//! The drift also tells whether the neighbour lists still hold (no particle moved more
//! than half the skin since their build) and whether a particle left the domain, so that
//! no other pass over the positions is needed in a step. The closing half kick is usually
//! taken by the force evaluation itself (`forces::evaluate` with `kick`); [`kick`] is the
//! same for steps with loads added after the contact forces.

use super::neighbours::NeighbourList;
use super::parallel::{self, Slices};
use super::particles::Particles;
use crate::math::{Aabb, Vec3};

/// What the drift found.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Drift {
    /// Some particle moved more than half the skin since the lists were built (or the
    /// lists were built for other particles).
    pub moved_too_far: bool,
    /// Some particle is outside the domain.
    pub outside: bool,
}

impl Drift {
    fn or(self, o: Drift) -> Drift {
        Drift {
            moved_too_far: self.moved_too_far || o.moved_too_far,
            outside: self.outside || o.outside,
        }
    }
}

type DriftPiece<'a> = ((Slices<'a, Vec3>, Slices<'a, Vec3>), Slices<'a, Vec3>);

/// v += dt/2 F/m, w += dt/2 T/I, x += dt v; checks the lists `nl` and the `domain`.
pub fn kick_drift(p: &mut Particles, dt: f64, nl: &NeighbourList, domain: &Aabb) -> Drift {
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
    let stale = !nl.built_for(pos.len());
    let (force, torque, inv_mass, inv_inertia) =
        (&force[..], &torque[..], &inv_mass[..], &inv_inertia[..]);
    let piece = (
        (
            Slices {
                start: 0,
                data: pos.as_mut_slice(),
            },
            Slices {
                start: 0,
                data: vel.as_mut_slice(),
            },
        ),
        Slices {
            start: 0,
            data: omega.as_mut_slice(),
        },
    );
    parallel::run(
        piece,
        &|((x, v), w): DriftPiece| {
            // Local slices of the piece: no bounds checks, no reloads in the loop.
            let r = x.start..x.start + x.data.len();
            let (f, t) = (&force[r.clone()], &torque[r.clone()]);
            let (im, ii) = (&inv_mass[r.clone()], &inv_inertia[r]);
            let moving = x
                .data
                .iter_mut()
                .zip(v.data.iter_mut())
                .zip(w.data.iter_mut());
            for (((x, v), w), ((f, t), (im, ii))) in
                moving.zip(f.iter().zip(t).zip(im.iter().zip(ii)))
            {
                *v += (h * im) * f;
                *w += (h * ii) * t;
                *x += dt * *v;
            }
            Drift {
                moved_too_far: stale || nl.moved_too_far(x.data, x.start),
                // Every particle looked at (no early exit: the loop vectorises).
                outside: x
                    .data
                    .iter()
                    .fold(false, |out, p| out | !domain.contains(p)),
            }
        },
        &Drift::or,
    )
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
    let piece = (
        Slices {
            start: 0,
            data: vel.as_mut_slice(),
        },
        Slices {
            start: 0,
            data: omega.as_mut_slice(),
        },
    );
    parallel::for_each(piece, &|(v, w): (Slices<Vec3>, Slices<Vec3>)| {
        for k in 0..v.data.len() {
            let i = v.start + k;
            v.data[k] += (h * inv_mass[i]) * force[i];
            w.data[k] += (h * inv_inertia[i]) * torque[i];
        }
    });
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
