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
type KickPiece<'a> = (Slices<'a, Vec3>, Slices<'a, Vec3>);

/// v += dt/2 F/m, w += dt/2 T/I, x += dt v; checks the lists `nl` and the `domain`.
pub fn kick_drift(p: &mut Particles, dt: f64, nl: &NeighbourList, domain: &Aabb) -> Drift {
    drift(p, dt, nl, domain, false)
}

/// [`kick_drift`] with the half kick of [`kick_drag`].
pub fn kick_drag_drift(p: &mut Particles, dt: f64, nl: &NeighbourList, domain: &Aabb) -> Drift {
    drift(p, dt, nl, domain, true)
}

/// v += dt/2 F/m, w += dt/2 T/I with the new forces.
pub fn kick(p: &mut Particles, dt: f64) {
    closing_kick(p, dt, false);
}

/// The half kicks with a semi-implicit drag beta (u_f - v): each half kick solves
/// v' = v + dt/2 (F + beta (u_f - v')) / m for v', stable for any beta dt / m. This is the
/// closing one, with the new forces; [`kick_drag_drift`] the opening one and the drift.
pub fn kick_drag(p: &mut Particles, dt: f64) {
    closing_kick(p, dt, true);
}

fn drift(p: &mut Particles, dt: f64, nl: &NeighbourList, domain: &Aabb, drag: bool) -> Drift {
    let stale = !nl.built_for(p.pos.len());
    let (kick, (v, w), x) = Kick::of(p, dt, drag);
    let step = Step {
        kick,
        dt,
        nl,
        domain,
        stale,
    };
    parallel::run(
        ((x, v), w),
        &|piece: DriftPiece| step.drift(piece),
        &Drift::or,
    )
}

fn closing_kick(p: &mut Particles, dt: f64, drag: bool) {
    let (kick, piece, _) = Kick::of(p, dt, drag);
    parallel::for_each(piece, &|piece: KickPiece| kick.piece(piece));
}

/// What a half kick reads.
struct Kick<'a> {
    /// dt / 2.
    h: f64,
    force: &'a [Vec3],
    torque: &'a [Vec3],
    inv_mass: &'a [f64],
    inv_inertia: &'a [f64],
    /// The semi-implicit drag's beta and fluid velocity per particle, if it has one.
    drag: Option<(&'a [f64], &'a [Vec3])>,
}

impl<'a> Kick<'a> {
    /// The kick of `p`'s forces, and its velocities and positions as pieces.
    fn of(p: &'a mut Particles, dt: f64, drag: bool) -> (Self, KickPiece<'a>, Slices<'a, Vec3>) {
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
        let kick = Kick {
            h: 0.5 * dt,
            force,
            torque,
            inv_mass,
            inv_inertia,
            drag: drag.then_some((&drag_beta[..], &drag_u[..])),
        };
        let whole = Slices::whole;
        (kick, (whole(vel), whole(omega)), whole(pos))
    }

    crate::simd::widest! {
        /// The half kick of one piece, with the widest vectors the processor has.
        fn piece = piece_any / piece_avx512 / piece_avx2 (&self, piece: KickPiece)
    }

    #[inline(always)]
    fn piece_any(&self, (v, w): KickPiece) {
        let h = self.h;
        let r = v.start..v.start + v.data.len();
        let moving = v.data.iter_mut().zip(w.data.iter_mut());
        let rows = self.rows(r.clone());
        match self.drag {
            None => half_kick(h, moving, rows),
            Some((beta, u)) => {
                let drag = beta[r.clone()].iter().zip(&u[r]);
                for (((v, w), ((f, t), (im, ii))), (beta, u)) in moving.zip(rows).zip(drag) {
                    *v = implicit(*v, f, h * im, *beta, u);
                    *w += (h * ii) * t;
                }
            }
        }
    }

    /// Force, torque, 1 / mass and 1 / inertia of the particles `r` (local slices of a
    /// piece: no bounds checks, no reloads in the loop).
    #[inline(always)]
    fn rows(
        &self,
        r: std::ops::Range<usize>,
    ) -> impl Iterator<Item = ((&'a Vec3, &'a Vec3), (&'a f64, &'a f64))> {
        let (f, t) = (&self.force[r.clone()], &self.torque[r.clone()]);
        let (im, ii) = (&self.inv_mass[r.clone()], &self.inv_inertia[r]);
        f.iter().zip(t).zip(im.iter().zip(ii))
    }
}

/// The explicit half kick v += h F / m, w += h T / I (h = dt / 2) of each particle of a
/// piece: its velocities and spins with its forces, torques, 1 / masses and 1 / inertias
/// (also the closing kick of the force evaluation's pass 2).
#[inline(always)]
pub(crate) fn half_kick<'a, 'b>(
    h: f64,
    moving: impl Iterator<Item = (&'a mut Vec3, &'a mut Vec3)>,
    rows: impl Iterator<Item = ((&'b Vec3, &'b Vec3), (&'b f64, &'b f64))>,
) {
    for ((v, w), ((f, t), (im, ii))) in moving.zip(rows) {
        *v += (h * im) * f;
        *w += (h * ii) * t;
    }
}

/// The semi-implicit half kick of a velocity: v' = v + hb (F + beta (u_f - v')), with hb =
/// dt / (2 m).
#[inline(always)]
fn implicit(v: Vec3, f: &Vec3, hb: f64, beta: f64, u: &Vec3) -> Vec3 {
    (v + hb * (f + beta * u)) / (1.0 + hb * beta)
}

/// What the drift of a piece reads.
struct Step<'a> {
    kick: Kick<'a>,
    dt: f64,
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
        let (h, dt) = (self.kick.h, self.dt);
        let r = x.start..x.start + x.data.len();
        let moving = x
            .data
            .iter_mut()
            .zip(v.data.iter_mut())
            .zip(w.data.iter_mut());
        let rows = self.kick.rows(r.clone());
        match self.kick.drag {
            None => {
                for (((x, v), w), ((f, t), (im, ii))) in moving.zip(rows) {
                    *v += (h * im) * f;
                    *w += (h * ii) * t;
                    *x += dt * *v;
                }
            }
            Some((beta, u)) => {
                let drag = beta[r.clone()].iter().zip(&u[r]);
                for ((((x, v), w), ((f, t), (im, ii))), (beta, u)) in moving.zip(rows).zip(drag) {
                    *v = implicit(*v, f, h * im, *beta, u);
                    *w += (h * ii) * t;
                    *x += dt * *v;
                }
            }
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

    fn bits(v: &[Vec3]) -> Vec<u64> {
        v.iter()
            .flat_map(|p| p.iter().map(|c| c.to_bits()))
            .collect()
    }

    #[test]
    fn the_kicks_and_drift_on_the_widest_vectors_are_the_baseline_ones_to_the_bit() {
        // 1001 particles: every vector width leaves a remainder.
        let n = 1001;
        let (force, torque) = (vectors(n, 1, 1e-3), vectors(n, 2, 1e-7));
        let inv_mass: Vec<f64> = numbers(n, 3).iter().map(|x| 1e5 * (1.0 + x)).collect();
        let inv_inertia: Vec<f64> = numbers(n, 4).iter().map(|x| 1e11 * (1.0 + x)).collect();
        let beta: Vec<f64> = numbers(n, 8).iter().map(|x| 1e-3 * (1.0 + x)).collect();
        let u = vectors(n, 9, 0.1);
        let nl = NeighbourList::new(5e-4, false);
        // A box that some particles are outside of.
        let domain = Aabb::new(Vec3::repeat(-0.02), Vec3::repeat(0.02));
        let start = (vectors(n, 5, 0.05), vectors(n, 6, 0.5), vectors(n, 7, 50.0));
        for drag in [None, Some((&beta[..], &u[..]))] {
            let kick = || Kick {
                h: 0.5e-5,
                force: &force,
                torque: &torque,
                inv_mass: &inv_mass,
                inv_inertia: &inv_inertia,
                drag,
            };
            let step = Step {
                kick: kick(),
                dt: 1e-5,
                nl: &nl,
                domain: &domain,
                stale: true,
            };
            let run = |widest: bool| {
                let (mut x, mut v, mut w) = start.clone();
                let piece = (
                    (Slices::whole(&mut x), Slices::whole(&mut v)),
                    Slices::whole(&mut w),
                );
                let found = if widest {
                    step.drift(piece)
                } else {
                    step.drift_any(piece)
                };
                // Then the closing kick.
                let piece = (Slices::whole(&mut v), Slices::whole(&mut w));
                if widest {
                    kick().piece(piece)
                } else {
                    kick().piece_any(piece)
                }
                (found, x, v, w)
            };
            let (a, b) = (run(true), run(false));
            assert_eq!(a.0, b.0);
            assert!(a.0.outside, "the box leaves some particles outside");
            assert_eq!(bits(&a.1), bits(&b.1));
            assert_eq!(bits(&a.2), bits(&b.2));
            assert_eq!(bits(&a.3), bits(&b.3));
            // They moved: the comparison is not of unchanged arrays.
            assert_ne!(bits(&a.1), bits(&start.0));
            assert_ne!(bits(&a.2), bits(&start.1));
        }
    }
}
