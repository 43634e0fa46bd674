//! Pass 1 of the force evaluation: each particle's half-list pairs (see the parent module).

use super::kernel::{kernel, kernel_lanes, share, Contact, History, Memory, PairForce};
use super::{ForceBuffers, ForceContext, PairSlot};
use crate::dem::contact::ContactLaw;
use crate::dem::lanes::{Lane, F2, V3};
use crate::dem::material::PairParams;
use crate::dem::neighbours::Lists;
use crate::dem::parallel::{self, Csr, Slices};
use crate::dem::particles::Particles;
use crate::dem::rolling::RollingLaw;
use crate::math::Vec3;

/// What one piece of pass 1 writes: per pair (first: the cuts balance pairs), then per
/// particle.
type Out<'a> = (
    (
        (Csr<'a, u8>, Csr<'a, Vec3>),
        (Csr<'a, PairSlot>, Option<Csr<'a, Vec3>>),
    ),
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

/// (R*, m*) = (r r / (r + r), m m / (m + m)) when every particle has radius r and mass m.
pub(super) fn uniform(radius: &[f64], mass: &[f64]) -> Option<(f64, f64)> {
    let (&r, &m) = (radius.first()?, mass.first()?);
    let same = radius.iter().all(|&x| x == r) && mass.iter().all(|&x| x == m);
    same.then(|| (r * r / (r + r), m * m / (m + m)))
}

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
    let roll = (!l.roll.is_empty()).then(|| csr(row, &mut l.roll));
    let piece: Out = (
        (
            (csr(row, &mut l.touching), csr(row, &mut l.shear)),
            (csr(row, &mut out.pairs), roll),
        ),
        ((slices(force), slices(torque)), slices(&mut out.contacts)),
    );
    let fluid: &[Vec3] = fluid_force;
    let ctx = *ctx;
    parallel::for_each(piece, &|piece: Out| {
        // Local copies: the loops keep them in registers.
        let (ctx, view, partner, fluid) = (ctx, view, partner, fluid);
        let mass = view.mass;
        let (((touching, shear), (slots, roll)), ((f, t), c)) = piece;
        let mut pr = PairRows {
            touching,
            shear,
            slots,
            roll,
        };
        let mut out = Sums { f, t, c };
        let mut waiting = None;
        for k in 0..out.f.data.len() {
            let i = out.f.start + k;
            out.f.data[k] = mass[i] * ctx.gravity + fluid[i];
            out.t.data[k] = Vec3::zeros();
            out.c.data[k] = 0;
            particle(&ctx, &view, partner, &mut pr, &mut out, &mut waiting, k);
        }
        if let Some(a) = waiting {
            // The piece's last touching pair, alone.
            let c = Geometry::gather(&ctx, &view, &a).contact(view.uniform);
            let mut h = a.history;
            let pf = kernel(ctx.law, ctx.rolling, &c, &mut h, ctx.dt);
            apply(&mut pr, &mut out, &a, &pf, &h);
        }
    });
}

/// The per-pair arrays of one piece.
struct PairRows<'a> {
    touching: Csr<'a, u8>,
    shear: Csr<'a, Vec3>,
    slots: Csr<'a, PairSlot>,
    roll: Option<Csr<'a, Vec3>>,
}

/// The per-particle sums of one piece: force, torque, contacts.
struct Sums<'a> {
    f: Slices<'a, Vec3>,
    t: Slices<'a, Vec3>,
    c: Slices<'a, u32>,
}

/// A touching pair of pass 1 waiting for the kernel: where it is and what it remembers.
#[derive(Clone, Copy)]
struct Touch {
    /// Particle i's place in the piece, the pair's in the piece's pair arrays.
    k: usize,
    q: usize,
    i: usize,
    j: usize,
    d: Vec3,
    dist2: f64,
    history: History,
}

/// The pairs (i, j > i) of the piece's particle `k`, in list order: each touching pair
/// waits in `waiting` for a second one, and the two go through the kernel side by side
/// (lanes); results are added to the sums in list order, so every sum is the one the
/// pairs would give one at a time.
#[inline(always)]
#[allow(clippy::needless_range_loop)] // q indexes the list and the per-pair arrays
fn particle<L: ContactLaw, R: RollingLaw>(
    ctx: &ForceContext<L, R>,
    v: &View,
    partner: &[u32],
    pr: &mut PairRows,
    out: &mut Sums,
    waiting: &mut Option<Touch>,
    k: usize,
) {
    let i = out.f.start + k;
    let (pi, ri) = (v.pos[i], v.radius[i]);
    let base = pr.touching.base();
    let row = pr.touching.row;
    for q in row[i] as usize - base..row[i + 1] as usize - base {
        let j = partner[q + base] as usize;
        let d = pi - v.pos[j];
        let r_sum = ri + v.radius[j];
        let dist2 = d.norm_squared();
        if dist2 >= r_sum * r_sum {
            // Out of contact: adds nothing (see the parent module on zeros).
            pr.touching.data[q] = 0;
            continue;
        }
        let mut history = History::default();
        if pr.touching.data[q] != 0 {
            history.shear = pr.shear.data[q];
            if let Some(r) = &pr.roll {
                history.roll = r.data[q];
            }
        }
        let b = Touch {
            k,
            q,
            i,
            j,
            d,
            dist2,
            history,
        };
        let Some(a) = waiting.take() else {
            *waiting = Some(b);
            continue;
        };
        let g = Geometry::pack(&Geometry::gather(ctx, v, &a), &Geometry::gather(ctx, v, &b));
        let mut m = Memory {
            shear: V3::pack(&a.history.shear, &b.history.shear),
            roll: V3::pack(&a.history.roll, &b.history.roll),
        };
        let c = g.contact(v.uniform);
        let r = kernel_lanes(ctx.law, ctx.rolling, &c, &mut m, ctx.dt);
        let (force, torque_i, torque_j) = (r.force.lanes(), r.torque_i.lanes(), r.torque_j.lanes());
        let (shear, roll, overlap) = (m.shear.lanes(), m.roll.lanes(), c.delta.lanes());
        for (lane, t) in [a, b].iter().enumerate() {
            let pf = PairForce {
                force: force[lane],
                torque_i: torque_i[lane],
                torque_j: torque_j[lane],
                overlap: overlap[lane],
            };
            let h = History {
                shear: shear[lane],
                roll: roll[lane],
            };
            apply(pr, out, t, &pf, &h);
        }
    }
}

/// A touching pair's results: its slot and history, and the sums of its particle i.
#[inline(always)]
fn apply(pr: &mut PairRows, out: &mut Sums, t: &Touch, pf: &PairForce, h: &History) {
    let q = t.q;
    pr.touching.data[q] = 1;
    pr.shear.data[q] = h.shear;
    if let Some(roll) = &mut pr.roll {
        roll.data[q] = h.roll;
    }
    pr.slots.data[q] = PairSlot {
        force: pf.force,
        torque_j: pf.torque_j,
        overlap: pf.overlap,
    };
    out.f.data[t.k] += pf.force;
    out.t.data[t.k] += pf.torque_i;
    out.c.data[t.k] += (pf.overlap > 0.0) as u32;
}

/// What the kernel needs of a touching pair, read from the particles (`S`: of two pairs
/// in lanes).
#[derive(Clone, Copy)]
struct Geometry<S> {
    d: V3<S>,
    dist2: S,
    r: [S; 2],
    m: [S; 2],
    vel: [V3<S>; 2],
    omega: [V3<S>; 2],
    inv_inertia: [S; 2],
    share: S,
    params: PairParams<S>,
}

impl Geometry<f64> {
    #[inline(always)]
    fn gather<L, R>(ctx: &ForceContext<L, R>, v: &View, t: &Touch) -> Self {
        let (i, j) = (t.i, t.j);
        Geometry {
            d: t.d.into(),
            dist2: t.dist2,
            r: [v.radius[i], v.radius[j]],
            m: [v.mass[i], v.mass[j]],
            vel: [v.vel[i].into(), v.vel[j].into()],
            omega: [v.omega[i].into(), v.omega[j].into()],
            inv_inertia: [v.inv_inertia[i], v.inv_inertia[j]],
            share: share(v.contacts[i].max(v.contacts[j])),
            params: *ctx.table.get(v.material[i], v.material[j]),
        }
    }
}

impl Geometry<F2> {
    /// Two pairs in lanes.
    #[inline(always)]
    fn pack(a: &Geometry<f64>, b: &Geometry<f64>) -> Self {
        let two = |x: f64, y: f64| F2::pack(x, y);
        let v3 = |x: &V3<f64>, y: &V3<f64>| V3::pack(&(*x).into(), &(*y).into());
        Geometry {
            d: v3(&a.d, &b.d),
            dist2: two(a.dist2, b.dist2),
            r: [two(a.r[0], b.r[0]), two(a.r[1], b.r[1])],
            m: [two(a.m[0], b.m[0]), two(a.m[1], b.m[1])],
            vel: [v3(&a.vel[0], &b.vel[0]), v3(&a.vel[1], &b.vel[1])],
            omega: [v3(&a.omega[0], &b.omega[0]), v3(&a.omega[1], &b.omega[1])],
            inv_inertia: [
                two(a.inv_inertia[0], b.inv_inertia[0]),
                two(a.inv_inertia[1], b.inv_inertia[1]),
            ],
            share: two(a.share, b.share),
            params: PairParams::pack(&a.params, &b.params),
        }
    }
}

impl<S: Lane> Geometry<S> {
    /// The contact, as the kernel sees it. `uniform`: (R*, m*) of every pair.
    #[inline(always)]
    fn contact(&self, uniform: Option<(f64, f64)>) -> Contact<S> {
        let [ri, rj] = self.r;
        let [mi, mj] = self.m;
        let r_sum = ri + rj;
        let dist = self.dist2.sqrt();
        let (r_eff, m_eff) = match uniform {
            Some((r, m)) => (S::splat(r), S::splat(m)),
            None => (ri * rj / r_sum, mi * mj / (mi + mj)),
        };
        Contact {
            n: V3 {
                x: self.d.x / dist,
                y: self.d.y / dist,
                z: self.d.z / dist,
            },
            delta: r_sum - dist,
            r_eff,
            m_eff,
            arm_i: ri,
            arm_j: rj,
            rel_vel: self.vel[0] - self.vel[1],
            w_i: self.omega[0],
            w_j: self.omega[1],
            inv_inertia_sum: self.inv_inertia[0] + self.inv_inertia[1],
            share: self.share,
            params: self.params,
        }
    }
}
