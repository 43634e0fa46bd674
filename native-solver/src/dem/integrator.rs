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
    let step = Step {
        h,
        dt,
        force,
        torque,
        inv_mass,
        inv_inertia,
        nl,
        domain,
        stale,
    };
    parallel::run(piece, &|piece: DriftPiece| step.drift(piece), &Drift::or)
}

/// What the drift of a piece reads.
struct Step<'a> {
    h: f64,
    dt: f64,
    force: &'a [Vec3],
    torque: &'a [Vec3],
    inv_mass: &'a [f64],
    inv_inertia: &'a [f64],
    nl: &'a NeighbourList,
    domain: &'a Aabb,
    stale: bool,
}

impl Step<'_> {
    crate::simd::widest! {
        /// The drift of one piece, with the widest vectors the processor has.
        fn drift = drift_any / drift_avx512 / drift_avx2 (&self, piece: DriftPiece) -> Drift
    }

    #[inline(always)]
    fn drift_any(&self, ((x, v), w): DriftPiece) -> Drift {
        let (h, dt) = (self.h, self.dt);
        // Local slices of the piece: no bounds checks, no reloads in the loop.
        let r = x.start..x.start + x.data.len();
        let (f, t) = (&self.force[r.clone()], &self.torque[r.clone()]);
        let (im, ii) = (&self.inv_mass[r.clone()], &self.inv_inertia[r]);
        let moving = x
            .data
            .iter_mut()
            .zip(v.data.iter_mut())
            .zip(w.data.iter_mut());
        for (((x, v), w), ((f, t), (im, ii))) in moving.zip(f.iter().zip(t).zip(im.iter().zip(ii)))
        {
            *v += (h * im) * f;
            *w += (h * ii) * t;
            *x += dt * *v;
        }
        let domain = self.domain;
        Drift {
            moved_too_far: self.stale || self.nl.moved_too_far(x.data, x.start),
            // Every particle looked at (no early exit: the loop vectorises).
            outside: x
                .data
                .iter()
                .fold(false, |out, p| out | !domain.contains(p)),
        }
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Numbers with every bit of the mantissa in use, from a fixed sequence.
    fn numbers(n: usize, seed: u64) -> Vec<f64> {
        let mut s = seed;
        (0..n)
            .map(|_| {
                s = s
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
            })
            .collect()
    }

    fn vectors(n: usize, seed: u64, scale: f64) -> Vec<Vec3> {
        let v = numbers(3 * n, seed);
        (0..n)
            .map(|i| scale * Vec3::new(v[3 * i], v[3 * i + 1], v[3 * i + 2]))
            .collect()
    }

    #[test]
    fn the_drift_on_the_widest_vectors_is_the_baseline_drift_to_the_bit() {
        // 1001 particles: every vector width leaves a remainder.
        let n = 1001;
        let (force, torque) = (vectors(n, 1, 1e-3), vectors(n, 2, 1e-7));
        let inv_mass: Vec<f64> = numbers(n, 3).iter().map(|x| 1e5 * (1.0 + x)).collect();
        let inv_inertia: Vec<f64> = numbers(n, 4).iter().map(|x| 1e11 * (1.0 + x)).collect();
        let nl = NeighbourList::new(5e-4, false);
        // A box that some particles are outside of.
        let domain = Aabb::new(Vec3::repeat(-0.02), Vec3::repeat(0.02));
        let step = Step {
            h: 0.5e-5,
            dt: 1e-5,
            force: &force,
            torque: &torque,
            inv_mass: &inv_mass,
            inv_inertia: &inv_inertia,
            nl: &nl,
            domain: &domain,
            stale: true,
        };
        let start = (vectors(n, 5, 0.05), vectors(n, 6, 0.5), vectors(n, 7, 50.0));
        let drifted = |widest: bool| {
            let (mut x, mut v, mut w) = start.clone();
            let piece = (
                (
                    Slices {
                        start: 0,
                        data: x.as_mut_slice(),
                    },
                    Slices {
                        start: 0,
                        data: v.as_mut_slice(),
                    },
                ),
                Slices {
                    start: 0,
                    data: w.as_mut_slice(),
                },
            );
            let found = if widest {
                step.drift(piece)
            } else {
                step.drift_any(piece)
            };
            (found, x, v, w)
        };
        let bits = |v: &[Vec3]| -> Vec<u64> {
            v.iter()
                .flat_map(|p| p.iter().map(|c| c.to_bits()))
                .collect()
        };
        let (a, b) = (drifted(true), drifted(false));
        assert_eq!(a.0, b.0);
        assert!(a.0.outside, "the box leaves some particles outside");
        assert_eq!(bits(&a.1), bits(&b.1));
        assert_eq!(bits(&a.2), bits(&b.2));
        assert_eq!(bits(&a.3), bits(&b.3));
        // The drift moved them: the comparison is not of unchanged arrays.
        assert_ne!(bits(&a.1), bits(&start.0));
    }
}
