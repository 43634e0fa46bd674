//! Pass 2's wall contacts: one loop over a piece's candidates (each candidate's particle
//! from `Lists::wall_particle`), adding to the particles' sums in candidate order, after
//! their pairs (see the parent module).
//!
//! When every particle-wall contact has the same material pair (one material for the
//! particles, and every wall's pair with it alike), the touching candidates go through the
//! contact kernel in batches, as pass 1's pairs do ([`super::batch`]): their columns filled
//! as the candidates are tested, the kernel run over the batch's lanes, then histories,
//! slots and sums written back in candidate order. Each lane makes the same IEEE
//! operations as the one-at-a-time path ([`WallSide::add`], kept for the other scenes),
//! and each particle's sum takes the same terms in the same order: the same bits.

use super::batch::{self, Batch, CAP};
use super::kernel::{kernel, share, Contact, History};
use super::pairs::{all_equal, View};
use super::{ForceContext, WallSlot};
use crate::dem::contact::ContactLaw;
use crate::dem::material::PairParams;
use crate::dem::parallel::{Csr, Slices};
use crate::dem::rolling::RollingLaw;
use crate::dem::walls::Wall;
use crate::math::Vec3;

/// The wall candidates of one piece.
pub(super) struct WallRows<'a> {
    pub touching: Csr<'a, u8>,
    pub shear: Csr<'a, Vec3>,
    pub slots: Csr<'a, WallSlot>,
    pub roll: Option<Csr<'a, Vec3>>,
}

/// A piece's per-particle sums (force, torque, contacts) and velocities.
pub(super) struct ParticleRows<'a> {
    pub f: Slices<'a, Vec3>,
    pub t: Slices<'a, Vec3>,
    pub c: Slices<'a, u32>,
    pub v: Slices<'a, Vec3>,
    pub w: Slices<'a, Vec3>,
}

/// The particles' side of their wall contacts.
pub(super) struct WallSide<'a> {
    pub view: &'a View<'a>,
    pub wall: &'a [u16],
    /// The particle of each candidate (`Lists::wall_particle`).
    pub particle: &'a [u32],
}

/// The one material pair of every particle-wall contact, if there is one (the particles
/// all of one material, `material` its index per particle, and every wall's pair with it
/// alike).
pub(super) fn one_pair<'a, L, R>(
    ctx: &ForceContext<'a, L, R>,
    material: &[u16],
) -> Option<&'a PairParams> {
    let m = all_equal(material)?;
    let first = ctx.table.get(m, ctx.walls.first()?.material);
    ctx.walls
        .iter()
        .all(|w| ctx.table.get(m, w.material) == first)
        .then_some(first)
}

impl WallSide<'_> {
    /// Adds the wall contacts of the piece's candidates to their particles' sums, one at a
    /// time.
    #[inline(always)]
    pub fn add<L: ContactLaw, R: RollingLaw>(
        &self,
        ctx: &ForceContext<L, R>,
        wr: &mut WallRows,
        rows: &mut ParticleRows,
    ) {
        let base = wr.touching.base();
        for q in 0..wr.touching.data.len() {
            let k = base + q;
            let i = self.particle[k] as usize;
            let o = i - rows.f.start;
            let live = wr.touching.data[q] != 0;
            let mut h = History::kept(&wr.shear, &wr.roll, q, live);
            let wall = &ctx.walls[self.wall[k] as usize];
            let motion = (rows.v.data[o], rows.w.data[o]);
            let params = ctx.table.get(self.view.material[i], wall.material);
            let pf = match self.contact(wall, i, motion, params) {
                Some(c) => {
                    let pf = kernel(ctx.law, ctx.rolling, &c, &mut h, ctx.dt);
                    wr.touching.data[q] = 1;
                    wr.shear.data[q] = h.shear;
                    if let Some(r) = &mut wr.roll {
                        r.data[q] = h.roll;
                    }
                    wr.slots.data[q] = WallSlot {
                        force: pf.force,
                        overlap: pf.overlap,
                    };
                    pf
                }
                None => {
                    wr.touching.data[q] = 0;
                    continue;
                }
            };
            rows.f.data[o] += pf.force;
            rows.t.data[o] += pf.torque_i;
            rows.c.data[o] += (pf.overlap > 0.0) as u32;
        }
    }

    /// The contact of particle i, moving at `(vel, omega)`, with `wall` (of material pair
    /// `params`), if they touch.
    #[inline(always)]
    fn contact<'c>(
        &self,
        wall: &Wall,
        i: usize,
        (vel, omega): (Vec3, Vec3),
        params: &'c PairParams,
    ) -> Option<Contact<'c>> {
        let v = self.view;
        let ri = v.radius[i];
        let (dist, n) = wall.distance_below(&v.pos[i], ri)?;
        Some(Contact {
            n,
            delta: ri - dist,
            r_eff: ri,
            m_eff: v.mass[i],
            arm_i: ri,
            arm_j: 0.0,
            rel_vel: vel,
            w_i: omega,
            w_j: Vec3::zeros(),
            inv_inertia_sum: v.inv_inertia[i],
            share: share(v.contacts[i]),
            params,
        })
    }

    /// As [`Self::add`], the kernel on batches of touching candidates whose contacts all
    /// have the material pair `params` (compiled into pass 2's piece, with its vectors).
    #[inline(always)]
    pub fn add_batched<L: ContactLaw, R: RollingLaw>(
        &self,
        ctx: &ForceContext<L, R>,
        params: &PairParams,
        (wr, rows): (&mut WallRows, &mut ParticleRows),
        b: &mut Batch,
    ) {
        let base = wr.touching.base();
        b.len = 0;
        for q in 0..wr.touching.data.len() {
            let k = base + q;
            let i = self.particle[k] as usize;
            let o = i - rows.f.start;
            let wall = &ctx.walls[self.wall[k] as usize];
            let motion = (rows.v.data[o], rows.w.data[o]);
            let Some(c) = self.contact(wall, i, motion, params) else {
                wr.touching.data[q] = 0;
                continue;
            };
            let live = wr.touching.data[q] != 0;
            let n = b.len.min(CAP - 1);
            b.pair[n] = q as u32;
            b.owner[n] = o as u32;
            // A wall's lane: the unit normal for the offset, the overlap for the radii.
            batch::set(&mut b.d, n, c.n);
            b.r_sum[n] = c.delta;
            b.r_eff[n] = c.r_eff;
            b.m_eff[n] = c.m_eff;
            b.arm_i[n] = c.arm_i;
            b.arm_j[n] = c.arm_j;
            batch::set(&mut b.rel_vel, n, c.rel_vel);
            batch::set(&mut b.w_i, n, c.w_i);
            batch::set(&mut b.w_j, n, c.w_j);
            b.inv_inertia_sum[n] = c.inv_inertia_sum;
            b.share[n] = c.share;
            let h = History::kept(&wr.shear, &wr.roll, q, live);
            batch::set(&mut b.shear, n, h.shear);
            batch::set(&mut b.roll, n, h.roll);
            b.len = n + 1;
            if b.len == CAP {
                flush(ctx, params, (wr, rows), b);
            }
        }
        flush(ctx, params, (wr, rows), b);
    }
}

/// The kernel on the batch's wall lanes, then histories, slots and sums written back in
/// candidate order.
#[inline(always)]
fn flush<L: ContactLaw, R: RollingLaw>(
    ctx: &ForceContext<L, R>,
    params: &PairParams,
    (wr, rows): (&mut WallRows, &mut ParticleRows),
    b: &mut Batch,
) {
    batch::compute(ctx.law, ctx.rolling, params, ctx.dt, b, |b, k| {
        (batch::get(&b.d, k), b.r_sum[k])
    });
    for k in 0..b.len.min(CAP) {
        let (q, o) = (b.pair[k] as usize, b.owner[k] as usize);
        wr.touching.data[q] = 1;
        wr.shear.data[q] = batch::get(&b.shear, k);
        if let Some(r) = &mut wr.roll {
            r.data[q] = batch::get(&b.roll, k);
        }
        let force = batch::get(&b.force, k);
        wr.slots.data[q] = WallSlot {
            force,
            overlap: b.overlap[k],
        };
        rows.f.data[o] += force;
        rows.t.data[o] += batch::get(&b.torque_i, k);
        rows.c.data[o] += (b.overlap[k] > 0.0) as u32;
    }
    b.len = 0;
}
