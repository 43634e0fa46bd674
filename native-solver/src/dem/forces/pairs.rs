//! Pass 1 of the force evaluation: each particle's half-list pairs (see the parent module).

use super::batch::{self, Inputs, Sums};
use super::kernel::{kernel, share, Contact, History};
use super::{ForceBuffers, ForceContext, PairSlot};
use crate::dem::contact::ContactLaw;
use crate::dem::material::PairParams;
use crate::dem::neighbours::Lists;
use crate::dem::parallel::{self, Csr, Scatter, Slices};
use crate::dem::particles::Particles;
use crate::dem::rolling::RollingLaw;
use crate::math::Vec3;

/// What one piece of pass 1 writes in its own rows: per pair (first: the cuts balance
/// pairs), then per particle. The slots go to a [`Scatter`], in column order.
type Out<'a> = (
    ((Csr<'a, u8>, Csr<'a, Vec3>), Option<Csr<'a, Vec3>>),
    ((Slices<'a, Vec3>, Slices<'a, Vec3>), Slices<'a, u32>),
);

/// Particle data the kernel reads (shared by all pieces; each copies it into registers).
#[derive(Clone, Copy)]
pub(super) struct View<'a> {
    pub pos: &'a [Vec3],
    pub vel: &'a [Vec3],
    pub omega: &'a [Vec3],
    pub radius: &'a [f64],
    pub mass: &'a [f64],
    pub inv_inertia: &'a [f64],
    pub material: &'a [u16],
    /// Contact counts of the last evaluation.
    pub contacts: &'a [u32],
    /// (R*, m*) of every pair when all particles have one radius and one mass (computed
    /// once, as the kernel would for each pair).
    pub uniform: Option<(f64, f64)>,
}

/// The value every element of `v` has, if they all have one.
pub(super) fn all_equal<T: Copy + PartialEq>(v: &[T]) -> Option<T> {
    let &a = v.first()?;
    // Every element looked at (no early exit): the loops vectorise, and a pass runs this
    // on one thread before the pieces start.
    v.iter().fold(true, |s, &x| s & (x == a)).then_some(a)
}

/// (R*, m*) = (r r / (r + r), m m / (m + m)) when every particle has radius r and mass m.
pub(super) fn uniform(radius: &[f64], mass: &[f64]) -> Option<(f64, f64)> {
    let (r, m) = (all_equal(radius)?, all_equal(mass)?);
    Some((r * r / (r + r), m * m / (m + m)))
}

/// The material pair of every particle pair when all particles are of one material.
fn one_material<'a, L, R>(
    ctx: &ForceContext<'a, L, R>,
    material: &[u16],
) -> Option<&'a PairParams> {
    all_equal(material).map(|m| ctx.table.get(m, m))
}

pub(super) fn evaluate<L: ContactLaw, R: RollingLaw>(
    ctx: &ForceContext<L, R>,
    p: &mut Particles,
    l: &mut Lists,
    out: &mut ForceBuffers,
) {
    let Particles {
        pos,
        vel,
        omega,
        force,
        torque,
        radius,
        mass,
        inv_inertia,
        material,
        contacts,
        fluid_force,
        ..
    } = p;
    let view = View {
        pos,
        vel,
        omega,
        radius,
        mass,
        inv_inertia,
        material,
        contacts,
        uniform: uniform(radius, mass),
    };
    let (row, partner) = (&l.row[..], &l.partner[..]);
    let roll = (!l.roll.is_empty()).then(|| Csr::whole(row, &mut l.roll));
    let piece: Out = (
        (
            (
                Csr::whole(row, &mut l.touching),
                Csr::whole(row, &mut l.shear),
            ),
            roll,
        ),
        (
            (Slices::whole(force), Slices::whole(torque)),
            Slices::whole(&mut out.contacts),
        ),
    );
    let slots = Columns {
        col_slot: &l.col_slot,
        slots: Scatter::new(&mut out.pairs),
        on: Scatter::new(&mut out.on),
    };
    let slots = &slots;
    let fluid: &[Vec3] = fluid_force;
    let ctx = *ctx;
    if let Some(params) = one_material(&ctx, material) {
        let inputs = Inputs {
            ctx,
            view,
            partner,
            first_of: &l.first,
            fluid,
            params,
        };
        parallel::for_each(piece, &|piece: Out| {
            let (mut pr, mut sums) = open(piece, slots);
            batch::with(|b| inputs.run(&mut pr, &mut sums, b));
        });
        return;
    }
    parallel::for_each(piece, &|piece: Out| {
        // Local copies: the loops keep them in registers.
        let (ctx, view, partner, fluid) = (ctx, view, partner, fluid);
        let mass = view.mass;
        let (mut pr, s) = open(piece, slots);
        for (k, i) in (s.first..s.first + s.force.len()).enumerate() {
            let body = mass[i] * ctx.gravity + fluid[i];
            let (fi, ti, ni) = particle(&ctx, &view, partner, &mut pr, i, body);
            s.force[k] = fi;
            s.torque[k] = ti;
            s.contacts[k] = ni;
        }
    });
}

/// A piece's pair rows (with the slots) and its per-particle sums.
fn open<'a, 's>(piece: Out<'a>, slots: &'s Columns<'s>) -> (PairRows<'a, 's>, Sums<'a>) {
    let (((touching, shear), roll), ((f, t), c)) = piece;
    let rows = PairRows {
        touching,
        shear,
        roll,
        slots,
    };
    let sums = Sums {
        first: f.start,
        force: f.data,
        torque: t.data,
        contacts: c.data,
    };
    (rows, sums)
}

/// The per-pair arrays of one piece, and the slots.
pub(super) struct PairRows<'a, 's> {
    pub touching: Csr<'a, u8>,
    pub shear: Csr<'a, Vec3>,
    pub roll: Option<Csr<'a, Vec3>>,
    pub slots: &'s Columns<'s>,
}

/// The pairs' slots and touching flags, in column order (see `ForceBuffers::pairs`).
pub(super) struct Columns<'a> {
    col_slot: &'a [u32],
    slots: Scatter<'a, PairSlot>,
    on: Scatter<'a, u8>,
}

impl Columns<'_> {
    /// The slot of pair k, which touches, and its touching flag (pass 2 reads the flag and
    /// sets it back to 0, so the flags of the pairs that do not touch are never written).
    #[inline(always)]
    pub fn set(&self, k: usize, slot: PairSlot) {
        let at = self.col_slot[k] as usize;
        // SAFETY: pair k is in the rows of one piece only, and `col_slot` is a permutation
        // (the inverse of the transpose's `col_pairs`), so no other piece writes here.
        unsafe {
            self.slots.write(at, slot);
            self.on.write(at, 1);
        }
    }
}

/// The pairs (i, j > i): force and torque on i (from `body`), contacts counted.
#[inline(always)]
#[allow(clippy::needless_range_loop)] // k indexes the list and the per-pair arrays
fn particle<L: ContactLaw, R: RollingLaw>(
    ctx: &ForceContext<L, R>,
    v: &View,
    partner: &[u32],
    pr: &mut PairRows,
    i: usize,
    body: Vec3,
) -> (Vec3, Vec3, u32) {
    let (pi, ri, mi) = (v.pos[i], v.radius[i], v.mass[i]);
    let mut fi = body;
    let mut ti = Vec3::zeros();
    let mut count = 0;
    let base = pr.touching.base();
    let row = pr.touching.row;
    for k in row[i] as usize..row[i + 1] as usize {
        let q = k - base;
        let j = partner[k] as usize;
        let d = pi - v.pos[j];
        let rj = v.radius[j];
        let r_sum = ri + rj;
        let dist2 = d.norm_squared();
        if dist2 >= r_sum * r_sum {
            // Out of contact: adds nothing (see the parent module on zeros).
            pr.touching.data[q] = 0;
            continue;
        }
        let live = pr.touching.data[q] != 0;
        let mut h = History::kept(&pr.shear, &pr.roll, q, live);
        let dist = dist2.sqrt();
        let mj = v.mass[j];
        let (r_eff, m_eff) = match v.uniform {
            Some(u) => u,
            None => (ri * rj / r_sum, mi * mj / (mi + mj)),
        };
        let c = Contact {
            n: d / dist,
            delta: r_sum - dist,
            r_eff,
            m_eff,
            arm_i: ri,
            arm_j: rj,
            rel_vel: v.vel[i] - v.vel[j],
            w_i: v.omega[i],
            w_j: v.omega[j],
            inv_inertia_sum: v.inv_inertia[i] + v.inv_inertia[j],
            share: share(v.contacts[i].max(v.contacts[j])),
            params: ctx.table.get(v.material[i], v.material[j]),
        };
        let pf = kernel(ctx.law, ctx.rolling, &c, &mut h, ctx.dt);
        pr.touching.data[q] = 1;
        pr.shear.data[q] = h.shear;
        if let Some(r) = &mut pr.roll {
            r.data[q] = h.roll;
        }
        pr.slots.set(
            k,
            PairSlot {
                force: pf.force,
                torque_j: pf.torque_j,
                overlap: pf.overlap,
            },
        );
        fi += pf.force;
        ti += pf.torque_i;
        count += (pf.overlap > 0.0) as u32;
    }
    (fi, ti, count)
}
