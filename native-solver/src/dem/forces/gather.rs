//! Pass 2 of the force evaluation: the pairs in which a particle is the second one, its
//! wall contacts, and the optional closing half kick (see the parent module).

use super::batch;
use super::pairs::View;
use super::walls::{self, ParticleRows, WallRows, WallSide};
use super::{ForceBuffers, ForceContext, PairSlot, WallSlot};
use crate::dem::contact::ContactLaw;
use crate::dem::integrator::half_kick;
use crate::dem::material::PairParams;
use crate::dem::neighbours::Lists;
use crate::dem::parallel::{self, Csr, Slices};
use crate::dem::particles::Particles;
use crate::dem::rolling::RollingLaw;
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

/// Column places looked at together (their flags noted, then their slots summed).
const SEGMENT: usize = 64;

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
    let roll = (!l.wall_roll.is_empty()).then(|| Csr::whole(wrow, &mut l.wall_roll));
    let piece: Out = (
        (
            (Slices::whole(force), Slices::whole(torque)),
            (
                Slices::whole(&mut out.contacts),
                (Slices::whole(vel), Slices::whole(omega)),
            ),
        ),
        (
            (
                (
                    Csr::whole(wrow, &mut l.wall_touching),
                    Csr::whole(wrow, &mut l.wall_shear),
                ),
                (Csr::whole(wrow, &mut out.walls), roll),
            ),
            Csr::whole(col, &mut out.on),
        ),
    );
    let shared = Shared {
        ctx: *ctx,
        view,
        col_second: &l.col_second,
        slots,
        wall,
        wall_particle: &l.wall_particle,
        wall_params: walls::one_pair(ctx, material),
        inv_mass,
        inv_inertia,
        half_dt: 0.5 * ctx.dt,
        kick,
    };
    // The thread's batch is taken here, outside the vector versions of the piece: a
    // closure given to the thread-local is compiled on its own, for the baseline, and the
    // batched walls inside it ran on SSE2 (11% of `bench collapse` on one thread).
    parallel::for_each(piece, &|piece: Out| batch::with(|b| shared.piece(piece, b)));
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
    /// The one material pair of all wall contacts, if there is one: then they are batched.
    wall_params: Option<&'a PairParams>,
    inv_mass: &'a [f64],
    inv_inertia: &'a [f64],
    half_dt: f64,
    kick: bool,
}

impl<L: ContactLaw, R: RollingLaw> Shared<'_, L, R> {
    crate::simd::widest! {
        /// Pass 2 over one piece: each particle's pairs as the second one, its walls and
        /// the closing half kick, with the widest vectors the processor has.
        fn piece = piece_any / piece_avx512 / piece_avx2 (&self, piece: Out, b: &mut batch::Batch)
    }

    #[inline(always)]
    fn piece_any(&self, piece: Out, b: &mut batch::Batch) {
        let Shared {
            ctx,
            view,
            col_second,
            slots,
            wall,
            wall_particle,
            wall_params,
            inv_mass,
            inv_inertia,
            half_dt: h,
            kick,
        } = *self;
        let (((mut f, mut t), (mut c, (v, w))), (((wt, ws), (wslots, wroll)), on)) = piece;
        let mut wr = WallRows {
            touching: wt,
            shear: ws,
            slots: wslots,
            roll: wroll,
        };
        add_columns(on, slots, col_second, (&mut f, &mut t, &mut c));
        // Then the walls, in one loop over the piece's candidates, and the kick.
        let mut rows = ParticleRows { f, t, c, v, w };
        let walls = WallSide {
            view: &view,
            wall,
            particle: wall_particle,
        };
        match wall_params {
            Some(params) => walls.add_batched(&ctx, params, (&mut wr, &mut rows), b),
            None => walls.add(&ctx, &mut wr, &mut rows),
        }
        if kick {
            let ParticleRows { f, t, v, w, .. } = rows;
            let r = f.start..f.start + f.data.len();
            let (im, ii) = (&inv_mass[r.clone()], &inv_inertia[r]);
            let moving = v.data.iter_mut().zip(w.data.iter_mut());
            half_kick(
                h,
                moving,
                f.data.iter().zip(&*t.data).zip(im.iter().zip(ii)),
            );
        }
    }
}

/// The slots of a piece's pairs as second particle (`on`: the touching flags of its column
/// places) summed onto their particles, in one loop over the places (`Lists::col_second`):
/// the touching ones are noted first, with no branch on their flag (a coin to the branch
/// predictor), and the flags cleared for the next pass 1 (which sets those of the touching
/// pairs only); then their slots are summed onto their particles in column order, so each
/// particle's terms in ascending pair index.
#[inline(always)]
fn add_columns(
    on: Csr<u8>,
    slots: &[PairSlot],
    col_second: &[u32],
    (f, t, c): (&mut Slices<Vec3>, &mut Slices<Vec3>, &mut Slices<u32>),
) {
    let mut touched = [0u32; SEGMENT];
    let mut p = on.base();
    for flags in on.data.chunks_mut(SEGMENT) {
        let (seg, mut m) = (flags.len(), 0);
        for (q, flag) in (p..p + seg).zip(flags) {
            touched[m] = q as u32;
            m += (*flag != 0) as usize;
            *flag = 0;
        }
        p += seg;
        for &q in &touched[..m] {
            let (s, o) = (&slots[q as usize], col_second[q as usize] as usize);
            let o = o - f.start;
            f.data[o] -= s.force;
            t.data[o] += s.torque_j;
            c.data[o] += (s.overlap > 0.0) as u32;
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
