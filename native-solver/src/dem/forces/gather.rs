//! Pass 2 of the force evaluation: the pairs in which a particle is the second one, its
//! wall contacts, and the optional closing half kick (see the parent module).

use super::kernel::{kernel, share, Contact, History};
use super::pairs::View;
use super::{ForceBuffers, ForceContext, PairSlot, WallSlot};
use crate::dem::contact::ContactLaw;
use crate::dem::neighbours::Lists;
use crate::dem::parallel::{self, Csr, Slices};
use crate::dem::particles::Particles;
use crate::dem::rolling::RollingLaw;
use crate::dem::walls::Wall;
use crate::math::Vec3;

/// What one piece of pass 2 writes: per particle, per wall candidate, then the touching
/// flags of its pairs as second particle (cleared as they are read).
type Out<'a> = (
    (
        (Slices<'a, Vec3>, Slices<'a, Vec3>),
        (Slices<'a, u32>, (Slices<'a, Vec3>, Slices<'a, Vec3>)),
    ),
    (
        (
            (Csr<'a, u8>, Csr<'a, Vec3>),
            (Csr<'a, WallSlot>, Option<Csr<'a, Vec3>>),
        ),
        Csr<'a, u8>,
    ),
);

fn csr<'a, T>(row: &'a [u32], data: &'a mut [T]) -> Csr<'a, T> {
    Csr {
        start: 0,
        end: row.len() - 1,
        row,
        data,
    }
}

fn slices<T>(data: &mut [T]) -> Slices<'_, T> {
    Slices { start: 0, data }
}

/// Pairs of a particle (as the second one) looked at together.
const SEGMENT: usize = 64;

/// The wall candidates of one piece.
struct WallRows<'a> {
    touching: Csr<'a, u8>,
    shear: Csr<'a, Vec3>,
    slots: Csr<'a, WallSlot>,
    roll: Option<Csr<'a, Vec3>>,
}

pub(super) fn finish<L: ContactLaw, R: RollingLaw>(
    ctx: &ForceContext<L, R>,
    p: &mut Particles,
    l: &mut Lists,
    out: &mut ForceBuffers,
    kick: bool,
) {
    let Particles {
        pos,
        vel,
        omega,
        force,
        torque,
        radius,
        mass,
        inv_mass,
        inv_inertia,
        material,
        contacts,
        ..
    } = p;
    let view = View {
        pos,
        vel: &[],
        omega: &[],
        radius,
        mass,
        inv_inertia,
        material,
        contacts,
        uniform: None,
    };
    let col = &l.col[..];
    let (slots, wall, wrow) = (&out.pairs[..], &l.wall[..], &l.wall_row[..]);
    let roll = (!l.wall_roll.is_empty()).then(|| csr(wrow, &mut l.wall_roll));
    let piece: Out = (
        (
            (slices(force), slices(torque)),
            (slices(&mut out.contacts), (slices(vel), slices(omega))),
        ),
        (
            (
                (
                    csr(wrow, &mut l.wall_touching),
                    csr(wrow, &mut l.wall_shear),
                ),
                (csr(wrow, &mut out.walls), roll),
            ),
            csr(col, &mut out.on),
        ),
    );
    let shared = Shared {
        ctx: *ctx,
        view,
        col_second: &l.col_second,
        slots,
        wall,
        wall_particle: &l.wall_particle,
        inv_mass,
        inv_inertia,
        half_dt: 0.5 * ctx.dt,
        kick,
    };
    parallel::for_each(piece, &|piece: Out| shared.piece(piece));
}

/// What every piece of pass 2 reads; copied into each, so the loops hold it in registers.
struct Shared<'a, L, R> {
    ctx: ForceContext<'a, L, R>,
    view: View<'a>,
    /// The second particle of each place in the columns (`Lists::col_second`).
    col_second: &'a [u32],
    /// In column order (see `ForceBuffers::pairs`).
    slots: &'a [PairSlot],
    wall: &'a [u16],
    wall_particle: &'a [u32],
    inv_mass: &'a [f64],
    inv_inertia: &'a [f64],
    half_dt: f64,
    kick: bool,
}

impl<L: ContactLaw, R: RollingLaw> Shared<'_, L, R> {
    /// Pass 2 over one piece: each particle's pairs as the second one, its walls and the
    /// closing half kick.
    fn piece(&self, piece: Out) {
        let Shared {
            ctx,
            view,
            col_second,
            slots,
            wall,
            wall_particle,
            inv_mass,
            inv_inertia,
            half_dt: h,
            kick,
        } = *self;
        let (((f, t), (c, (v, w))), (((wt, ws), (wslots, wroll)), on)) = piece;
        let mut wr = WallRows {
            touching: wt,
            shear: ws,
            slots: wslots,
            roll: wroll,
        };
        // The pairs as second particle, in one loop over the piece's columns (see
        // `Lists::first`): the touching ones are noted first, with no branch on their flag
        // (a coin to the branch predictor), and the flags cleared for the next pass 1
        // (which sets those of the touching pairs only); then their slots are summed onto
        // their particles, in column order, so each particle's terms in ascending pair
        // index as before.
        let mut touched = [0u32; SEGMENT];
        let base = on.base();
        let mut p = base;
        for flags in on.data.chunks_mut(SEGMENT) {
            let (seg, mut m) = (flags.len(), 0);
            for (q, flag) in (p..p + seg).zip(flags) {
                touched[m] = q as u32;
                m += (*flag != 0) as usize;
                *flag = 0;
            }
            p += seg;
            for &q in &touched[..m] {
                let (s, o) = (
                    &slots[q as usize],
                    col_second[q as usize] as usize - f.start,
                );
                f.data[o] -= s.force;
                t.data[o] += s.torque_j;
                c.data[o] += (s.overlap > 0.0) as u32;
            }
        }
        // Then the walls, in one loop over the piece's candidates, and the kick.
        let mut rows = ParticleRows { f, t, c, v, w };
        let walls = WallSide {
            view: &view,
            wall,
            particle: wall_particle,
        };
        walls.add(&ctx, &mut wr, &mut rows);
        if kick {
            let ParticleRows { f, t, v, w, .. } = rows;
            for (k, i) in (f.start..f.start + f.data.len()).enumerate() {
                v.data[k] += (h * inv_mass[i]) * f.data[k];
                w.data[k] += (h * inv_inertia[i]) * t.data[k];
            }
        }
    }
}

// Copied out in each piece (the references and numbers only).
impl<L, R> Clone for Shared<'_, L, R> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<L, R> Copy for Shared<'_, L, R> {}

/// A piece's per-particle sums (force, torque, contacts) and velocities.
struct ParticleRows<'a> {
    f: Slices<'a, Vec3>,
    t: Slices<'a, Vec3>,
    c: Slices<'a, u32>,
    v: Slices<'a, Vec3>,
    w: Slices<'a, Vec3>,
}

/// The particles' side of their wall contacts.
struct WallSide<'a> {
    view: &'a View<'a>,
    wall: &'a [u16],
    /// The particle of each candidate (`Lists::wall_particle`).
    particle: &'a [u32],
}

impl WallSide<'_> {
    /// Adds the wall contacts of the piece's candidates to their particles' sums (each
    /// particle's in candidate order, after its pairs).
    #[inline(always)]
    fn add<L: ContactLaw, R: RollingLaw>(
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
            let mut h = History::default();
            if live {
                h.shear = wr.shear.data[q];
                if let Some(r) = &wr.roll {
                    h.roll = r.data[q];
                }
            }
            let wall = &ctx.walls[self.wall[k] as usize];
            let motion = (rows.v.data[o], rows.w.data[o]);
            let pf = match self.contact(ctx, wall, i, motion) {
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

    /// The contact of particle i with `wall`, if they touch.
    #[inline(always)]
    fn contact<'c, L, R>(
        &self,
        ctx: &'c ForceContext<L, R>,
        wall: &Wall,
        i: usize,
        (vel, omega): (Vec3, Vec3),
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
            params: ctx.table.get(v.material[i], wall.material),
        })
    }
}
