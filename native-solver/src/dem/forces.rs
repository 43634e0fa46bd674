//! Contact force evaluation.
//!
//! Two phases, so that results never depend on the number of threads:
//! 1. every listed pair (and particle-wall pair) computes its force and torques into its
//!    own slot and updates its own history (parallel over pairs);
//! 2. every particle sums the slots of its pairs in a fixed order (parallel over
//!    particles).

use super::contact::ContactLaw;
use super::material::PairTable;
use super::neighbours::{History, NeighbourList};
use super::particles::Particles;
use super::rolling::{RollingInput, RollingLaw};
use super::walls::Wall;
use crate::math::Vec3;

#[cfg(feature = "parallel")]
use rayon::prelude::*;

/// Force on the first particle of a pair and the torques on both.
#[derive(Clone, Copy, Debug, Default)]
pub struct PairForce {
    pub force: Vec3,
    pub torque_i: Vec3,
    pub torque_j: Vec3,
    /// Normal force magnitude (N); 0 when not in contact.
    pub fn_mag: f64,
    /// Overlap (m); <= 0 when not in contact.
    pub overlap: f64,
}

/// Per-pair results of the last force evaluation (kept for outputs and energy).
#[derive(Clone, Debug, Default)]
pub struct ForceBuffers {
    pub pairs: Vec<PairForce>,
    pub walls: Vec<PairForce>,
}

/// Geometry and kinematics of one contact, as the kernel needs them.
struct Contact<'a> {
    n: Vec3,
    delta: f64,
    r_eff: f64,
    m_eff: f64,
    arm_i: f64,
    arm_j: f64,
    rel_vel: Vec3,
    w_i: Vec3,
    w_j: Vec3,
    inv_inertia_sum: f64,
    share: f64,
    params: &'a super::material::PairParams,
}

#[inline(always)]
fn kernel<L: ContactLaw, R: RollingLaw>(
    law: &L,
    rolling: &R,
    c: &Contact,
    h: &mut History,
    dt: f64,
) -> PairForce {
    let k = law.coefficients(c.params, c.delta, c.r_eff, c.m_eff);
    let n = c.n;
    let vn = c.rel_vel.dot(&n);
    let w_sum = c.arm_i * c.w_i + c.arm_j * c.w_j;
    let vt = c.rel_vel - vn * n - w_sum.cross(&n);
    let fn_mag = k.kn * c.delta - k.gamma_n * vn;

    // Tangential displacement, kept in the current tangent plane.
    let mut s = h.shear + dt * vt;
    s -= s.dot(&n) * n;
    let fs = k.kt * s.norm();
    let fc = c.params.friction * fn_mag.abs();
    let ft = if fs > fc {
        // Sliding: Coulomb limit, the spring stretched no further than the limit.
        s *= if fs > 0.0 { fc / fs } else { 0.0 };
        -k.kt * s
    } else {
        -k.kt * s - k.gamma_t * vt
    };
    h.shear = s;

    let nxft = n.cross(&ft);
    let mut torque_i = -c.arm_i * nxft;
    let mut torque_j = -c.arm_j * nxft;

    let w_rel = c.w_i - c.w_j;
    let w_roll = w_rel - w_rel.dot(&n) * n;
    let input = RollingInput {
        mu_r: c.params.rolling_friction,
        damping_ratio: c.params.rolling_viscous_damping,
        fn_mag: fn_mag.abs(),
        kn: k.kn,
        r_roll: c.r_eff,
        w_roll,
        inv_inertia_sum: c.inv_inertia_sum,
        share: c.share,
        dt,
    };
    let m_roll = rolling.torque(&input, &n, &mut h.roll);
    torque_i += m_roll;
    torque_j -= m_roll;

    PairForce {
        force: fn_mag * n + ft,
        torque_i,
        torque_j,
        fn_mag,
        overlap: c.delta,
    }
}

/// Everything the force loops read.
pub struct ForceContext<'a, L, R> {
    pub law: &'a L,
    pub rolling: &'a R,
    pub table: &'a PairTable,
    pub walls: &'a [Wall],
    pub dt: f64,
}

fn pair_force<L: ContactLaw, R: RollingLaw>(
    ctx: &ForceContext<L, R>,
    p: &Particles,
    (i, j): (u32, u32),
    h: &mut History,
) -> PairForce {
    let (i, j) = (i as usize, j as usize);
    let d = p.pos[i] - p.pos[j];
    let r_sum = p.radius[i] + p.radius[j];
    let dist2 = d.norm_squared();
    if dist2 >= r_sum * r_sum {
        *h = History::default();
        return PairForce::default();
    }
    let dist = dist2.sqrt();
    let (ri, rj) = (p.radius[i], p.radius[j]);
    let (mi, mj) = (p.mass[i], p.mass[j]);
    let c = Contact {
        n: d / dist,
        delta: r_sum - dist,
        r_eff: ri * rj / r_sum,
        m_eff: mi * mj / (mi + mj),
        arm_i: ri,
        arm_j: rj,
        rel_vel: p.vel[i] - p.vel[j],
        w_i: p.omega[i],
        w_j: p.omega[j],
        inv_inertia_sum: p.inv_inertia[i] + p.inv_inertia[j],
        share: 1.0 / p.contacts[i].max(p.contacts[j]).max(1) as f64,
        params: ctx.table.get(p.material[i], p.material[j]),
    };
    kernel(ctx.law, ctx.rolling, &c, h, ctx.dt)
}

fn wall_force<L: ContactLaw, R: RollingLaw>(
    ctx: &ForceContext<L, R>,
    p: &Particles,
    (i, w): (u32, u16),
    h: &mut History,
) -> PairForce {
    let i = i as usize;
    let wall = &ctx.walls[w as usize];
    let ri = p.radius[i];
    let Some((dist, n)) = wall.distance(&p.pos[i], ri) else {
        *h = History::default();
        return PairForce::default();
    };
    if dist >= ri {
        *h = History::default();
        return PairForce::default();
    }
    let c = Contact {
        n,
        delta: ri - dist,
        r_eff: ri,
        m_eff: p.mass[i],
        arm_i: ri,
        arm_j: 0.0,
        rel_vel: p.vel[i],
        w_i: p.omega[i],
        w_j: Vec3::zeros(),
        inv_inertia_sum: p.inv_inertia[i],
        share: 1.0 / p.contacts[i].max(1) as f64,
        params: ctx.table.get(p.material[i], wall.material),
    };
    kernel(ctx.law, ctx.rolling, &c, h, ctx.dt)
}

/// Phase 1: forces of every listed pair and wall pair, histories updated.
pub fn evaluate_pairs<L: ContactLaw, R: RollingLaw>(
    ctx: &ForceContext<L, R>,
    particles: &Particles,
    nl: &mut NeighbourList,
    out: &mut ForceBuffers,
) {
    out.pairs.resize(nl.pairs.len(), PairForce::default());
    out.walls.resize(nl.wall_pairs.len(), PairForce::default());
    #[cfg(feature = "parallel")]
    {
        out.pairs
            .par_iter_mut()
            .zip(nl.history.par_iter_mut())
            .zip(nl.pairs.par_iter())
            .with_min_len(2048)
            .for_each(|((o, h), &ij)| *o = pair_force(ctx, particles, ij, h));
        out.walls
            .par_iter_mut()
            .zip(nl.wall_history.par_iter_mut())
            .zip(nl.wall_pairs.par_iter())
            .with_min_len(2048)
            .for_each(|((o, h), &iw)| *o = wall_force(ctx, particles, iw, h));
    }
    #[cfg(not(feature = "parallel"))]
    {
        for ((o, h), &ij) in out.pairs.iter_mut().zip(&mut nl.history).zip(&nl.pairs) {
            *o = pair_force(ctx, particles, ij, h);
        }
        for ((o, h), &iw) in out
            .walls
            .iter_mut()
            .zip(&mut nl.wall_history)
            .zip(&nl.wall_pairs)
        {
            *o = wall_force(ctx, particles, iw, h);
        }
    }
}

/// Phase 2: per particle, the sum of its pair slots (fixed order) plus `body_force(i)`.
/// Also counts each particle's active contacts into `contacts`.
pub fn gather(
    nl: &NeighbourList,
    buf: &ForceBuffers,
    force: &mut [Vec3],
    torque: &mut [Vec3],
    contacts: &mut [u32],
    body_force: impl Fn(usize) -> Vec3 + Sync,
) {
    let one = |i: usize, f: &mut Vec3, t: &mut Vec3, c: &mut u32| {
        let mut fi = body_force(i);
        let mut ti = Vec3::zeros();
        let mut n = 0;
        for pf in &buf.pairs[nl.i_start[i] as usize..nl.i_start[i + 1] as usize] {
            fi += pf.force;
            ti += pf.torque_i;
            n += (pf.overlap > 0.0) as u32;
        }
        for &k in &nl.j_pairs[nl.j_start[i] as usize..nl.j_start[i + 1] as usize] {
            let pf = &buf.pairs[k as usize];
            fi -= pf.force;
            ti += pf.torque_j;
            n += (pf.overlap > 0.0) as u32;
        }
        for pf in &buf.walls[nl.w_start[i] as usize..nl.w_start[i + 1] as usize] {
            fi += pf.force;
            ti += pf.torque_i;
            n += (pf.overlap > 0.0) as u32;
        }
        *f = fi;
        *t = ti;
        *c = n;
    };
    #[cfg(feature = "parallel")]
    force
        .par_iter_mut()
        .zip(torque.par_iter_mut())
        .zip(contacts.par_iter_mut())
        .enumerate()
        .with_min_len(1024)
        .for_each(|(i, ((f, t), c))| one(i, f, t, c));
    #[cfg(not(feature = "parallel"))]
    for (i, ((f, t), c)) in force
        .iter_mut()
        .zip(torque.iter_mut())
        .zip(contacts.iter_mut())
        .enumerate()
    {
        one(i, f, t, c);
    }
}

impl ForceBuffers {
    /// Bytes allocated by the buffers.
    pub fn memory_bytes(&self) -> usize {
        super::particles::vec_bytes(&self.pairs) + super::particles::vec_bytes(&self.walls)
    }
}
