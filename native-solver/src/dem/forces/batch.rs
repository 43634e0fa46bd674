//! Pass 1's touching pairs in batches, so that the contact kernel runs on several pairs at
//! once (SIMD lanes).
//!
//! One pair at a time, the kernel is a chain of square roots and divisions that the
//! processor cannot overlap with the next pair's. Here a piece of pass 1 runs in three
//! stages per batch of up to [`CAP`] touching pairs:
//! 1. gather: the piece's pairs are tested in list order, in one loop over them all (each
//!    pair's first particle from `Lists::first`), and the touching ones noted with no
//!    branch on the test (whether a pair in the list touches is, to the branch
//!    predictor, a coin: on the settled bed the branch took a third of pass 1); then their
//!    geometry, kinematics and history are copied into the batch's columns (one array per
//!    quantity);
//! 2. kernel: one loop over the columns with no branch but selects, which the compiler
//!    turns into vector instructions (on x86-64 with AVX-512 or AVX2 when the processor
//!    has it, [`crate::simd`], else SSE2);
//! 3. scatter: histories and slots written back, and each pair's force and torque added to
//!    its first particle's sums, in the order of the pairs.
//!
//! Every number is made by the same IEEE operations in the same order as one pair at a
//! time (vector square roots, divisions, products and sums round as the scalar ones; no
//! fused multiply-add is made, as Rust does not contract), and each particle's sums take
//! the same terms in the same order, so the results are bit-identical to the scalar path
//! (`pairs::particle`), which is kept for pieces whose particles are of several materials
//! (the kernel here takes one material pair for the whole batch).

use super::kernel::{kernel, share, Contact, History};
use super::pairs::{PairRows, View};
use super::{ForceContext, PairSlot};
use crate::dem::contact::ContactLaw;
use crate::dem::material::PairParams;
use crate::dem::rolling::RollingLaw;
use crate::math::Vec3;

/// Pairs per batch: the batch's 36 columns of 64 numbers (18 KiB) stay in the L1 cache,
/// and 64 pairs fill 16 vectors of four lanes.
pub(super) const CAP: usize = 64;

/// Fewest pairs tested in one go: a batch with less room than this is flushed first.
const MIN_SEGMENT: usize = 16;

type Col = [f64; CAP];
type Col3 = [Col; 3];

/// The columns of one batch (inputs of the kernel, then its outputs).
pub(super) struct Batch {
    pub(super) len: usize,
    /// The pair (its index in the neighbour list), or the wall candidate (in the piece).
    pub(super) pair: [u32; CAP],
    /// Position of the pair's first particle in the piece.
    pub(super) owner: [u32; CAP],
    /// Was the pair touching at the last step (its history is live)?
    pub(super) live: [u8; CAP],
    /// x_i - x_j (a wall lane: the unit normal).
    pub(super) d: Col3,
    pub(super) dist2: Col,
    /// r_i + r_j (a wall lane: the overlap).
    pub(super) r_sum: Col,
    pub(super) r_eff: Col,
    pub(super) m_eff: Col,
    pub(super) arm_i: Col,
    pub(super) arm_j: Col,
    pub(super) rel_vel: Col3,
    pub(super) w_i: Col3,
    pub(super) w_j: Col3,
    pub(super) inv_inertia_sum: Col,
    pub(super) share: Col,
    /// History in, updated history out.
    pub(super) shear: Col3,
    pub(super) roll: Col3,
    pub(super) force: Col3,
    pub(super) torque_i: Col3,
    pub(super) torque_j: Col3,
    pub(super) overlap: Col,
}

std::thread_local! {
    /// Each thread's batch (made once: nothing allocated per step).
    static BATCH: std::cell::RefCell<Box<Batch>> = std::cell::RefCell::new(Batch::new());
}

/// `f` on this thread's batch.
pub(super) fn with<T>(f: impl FnOnce(&mut Batch) -> T) -> T {
    BATCH.with_borrow_mut(|b| f(b))
}

impl Batch {
    fn new() -> Box<Self> {
        let c = [0.0; CAP];
        let c3 = [c; 3];
        Box::new(Batch {
            len: 0,
            pair: [0; CAP],
            owner: [0; CAP],
            live: [0; CAP],
            d: c3,
            dist2: c,
            r_sum: c,
            r_eff: c,
            m_eff: c,
            arm_i: c,
            arm_j: c,
            rel_vel: c3,
            w_i: c3,
            w_j: c3,
            inv_inertia_sum: c,
            share: c,
            shear: c3,
            roll: c3,
            force: c3,
            torque_i: c3,
            torque_j: c3,
            overlap: c,
        })
    }
}

#[inline(always)]
pub(super) fn get(c: &Col3, k: usize) -> Vec3 {
    Vec3::new(c[0][k], c[1][k], c[2][k])
}

#[inline(always)]
pub(super) fn set(c: &mut Col3, k: usize, v: Vec3) {
    c[0][k] = v.x;
    c[1][k] = v.y;
    c[2][k] = v.z;
}

/// Stage 2: the kernel on every lane of the batch, the unit normal and the overlap of lane
/// k from `geometry(b, k)`.
#[inline(always)]
pub(super) fn compute<L: ContactLaw, R: RollingLaw>(
    law: &L,
    rolling: &R,
    params: &PairParams,
    dt: f64,
    b: &mut Batch,
    geometry: impl Fn(&Batch, usize) -> (Vec3, f64),
) {
    for k in 0..b.len.min(CAP) {
        let (n, delta) = geometry(b, k);
        let c = Contact {
            n,
            delta,
            r_eff: b.r_eff[k],
            m_eff: b.m_eff[k],
            arm_i: b.arm_i[k],
            arm_j: b.arm_j[k],
            rel_vel: get(&b.rel_vel, k),
            w_i: get(&b.w_i, k),
            w_j: get(&b.w_j, k),
            inv_inertia_sum: b.inv_inertia_sum[k],
            share: b.share[k],
            params,
        };
        let mut h = History {
            shear: get(&b.shear, k),
            roll: get(&b.roll, k),
        };
        let pf = kernel(law, rolling, &c, &mut h, dt);
        set(&mut b.shear, k, h.shear);
        set(&mut b.roll, k, h.roll);
        set(&mut b.force, k, pf.force);
        set(&mut b.torque_i, k, pf.torque_i);
        set(&mut b.torque_j, k, pf.torque_j);
        b.overlap[k] = pf.overlap;
    }
}

/// One piece's per-particle sums (force, torque, contact count), from its first particle.
pub(super) struct Sums<'a> {
    pub first: usize,
    pub force: &'a mut [Vec3],
    pub torque: &'a mut [Vec3],
    pub contacts: &'a mut [u32],
}

/// What a piece of pass 1 reads.
#[derive(Clone, Copy)]
pub(super) struct Inputs<'a, L, R> {
    pub ctx: ForceContext<'a, L, R>,
    pub view: View<'a>,
    pub partner: &'a [u32],
    /// The first particle of each pair (`Lists::first`).
    pub first_of: &'a [u32],
    pub fluid: &'a [Vec3],
    /// The one material pair of every pair of the piece.
    pub params: &'a PairParams,
}

impl<L: ContactLaw, R: RollingLaw> Inputs<'_, L, R> {
    crate::simd::widest! {
        /// Pass 1 over one piece, batched, with the widest vectors the processor has.
        pub(super) fn run = run_any / run_avx512 / run_avx2
            (&self, pr: &mut PairRows, s: &mut Sums, b: &mut Batch)
    }

    #[inline(always)]
    fn run_any(&self, pr: &mut PairRows, s: &mut Sums, b: &mut Batch) {
        let mass = self.view.mass;
        for o in 0..s.force.len() {
            let i = s.first + o;
            s.force[o] = mass[i] * self.ctx.gravity + self.fluid[i];
            s.torque[o] = Vec3::zeros();
            s.contacts[o] = 0;
        }
        b.len = 0;
        self.gather(pr, s, b);
        self.flush(pr, s, b);
    }

    /// Stage 1 for the piece's pairs, in one loop over them all (one loop per particle
    /// would end after its 0 to 10 pairs, a branch the processor mispredicts about once a
    /// particle): the touching ones into the batch, flushed whenever it is full. First the
    /// pairs are tested and the touching ones noted, with no branch on the test (which is
    /// no better than a coin for the processor's branch predictor); then their columns are
    /// filled.
    #[inline(always)]
    fn gather(&self, pr: &mut PairRows, s: &mut Sums, b: &mut Batch) {
        let v = &self.view;
        let base = pr.touching.base();
        let (mut k, end) = (base, base + pr.touching.data.len());
        let first = s.first as u32;
        while k < end {
            if b.len > CAP - MIN_SEGMENT {
                self.flush(pr, s, b);
            }
            let seg = (end - k).min(CAP - b.len);
            let mut n = b.len;
            for k in k..k + seg {
                let q = k - base;
                let (i, j) = (self.first_of[k], self.partner[k] as usize);
                let d = v.pos[i as usize] - v.pos[j];
                let r_sum = v.radius[i as usize] + v.radius[j];
                let touch = d.norm_squared() < r_sum * r_sum;
                b.pair[n] = k as u32;
                b.owner[n] = i - first;
                b.live[n] = pr.touching.data[q];
                pr.touching.data[q] = 0;
                n += touch as usize;
            }
            b.len = n;
            k += seg;
        }
    }

    /// The columns of the batch's pairs.
    #[inline(always)]
    fn fill(&self, pr: &PairRows, b: &mut Batch, first: usize) {
        let v = &self.view;
        let base = pr.touching.base();
        for n in 0..b.len.min(CAP) {
            let k = b.pair[n] as usize;
            let (i, j) = (first + b.owner[n] as usize, self.partner[k] as usize);
            let q = k - base;
            let d = v.pos[i] - v.pos[j];
            let (ri, rj) = (v.radius[i], v.radius[j]);
            let r_sum = ri + rj;
            let h = History::kept(&pr.shear, &pr.roll, q, b.live[n] != 0);
            let (r_eff, m_eff) = match v.uniform {
                Some(u) => u,
                None => {
                    let (mi, mj) = (v.mass[i], v.mass[j]);
                    (ri * rj / r_sum, mi * mj / (mi + mj))
                }
            };
            set(&mut b.d, n, d);
            b.dist2[n] = d.norm_squared();
            b.r_sum[n] = r_sum;
            b.r_eff[n] = r_eff;
            b.m_eff[n] = m_eff;
            b.arm_i[n] = ri;
            b.arm_j[n] = rj;
            set(&mut b.rel_vel, n, v.vel[i] - v.vel[j]);
            set(&mut b.w_i, n, v.omega[i]);
            set(&mut b.w_j, n, v.omega[j]);
            b.inv_inertia_sum[n] = v.inv_inertia[i] + v.inv_inertia[j];
            b.share[n] = share(v.contacts[i].max(v.contacts[j]));
            set(&mut b.shear, n, h.shear);
            set(&mut b.roll, n, h.roll);
        }
    }

    /// Stages 2 and 3: the kernel on the batch, then its results written back and summed.
    #[inline(always)]
    fn flush(&self, pr: &mut PairRows, s: &mut Sums, b: &mut Batch) {
        let ctx = &self.ctx;
        self.fill(pr, b, s.first);
        compute(ctx.law, ctx.rolling, self.params, ctx.dt, b, |b, k| {
            let dist = b.dist2[k].sqrt();
            (get(&b.d, k) / dist, b.r_sum[k] - dist)
        });
        let base = pr.touching.base();
        for k in 0..b.len.min(CAP) {
            let (q, o) = (b.pair[k] as usize - base, b.owner[k] as usize);
            pr.touching.data[q] = 1;
            pr.shear.data[q] = get(&b.shear, k);
            if let Some(r) = &mut pr.roll {
                r.data[q] = get(&b.roll, k);
            }
            let force = get(&b.force, k);
            pr.slots.set(
                b.pair[k] as usize,
                PairSlot {
                    force,
                    torque_j: get(&b.torque_j, k),
                    overlap: b.overlap[k],
                },
            );
            s.force[o] += force;
            s.torque[o] += get(&b.torque_i, k);
            s.contacts[o] += (b.overlap[k] > 0.0) as u32;
        }
        b.len = 0;
    }
}
