//! The contact kernel: force and torques of one contact from its geometry, kinematics and
//! history, for any contact law and rolling model (both inlined).

use crate::dem::contact::ContactLaw;
use crate::dem::lanes::{Lane, V3};
use crate::dem::material::PairParams;
use crate::dem::rolling::{RollingInput, RollingLaw};
use crate::math::Vec3;

/// What a contact remembers between steps.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct History {
    /// Tangential elastic displacement of i relative to j (m).
    pub shear: Vec3,
    /// Rolling spring torque on i (N m), EPSD only.
    pub roll: Vec3,
}

/// Force on the first particle of a contact and the torques on both.
#[derive(Clone, Copy, Debug, Default)]
pub struct PairForce {
    pub force: Vec3,
    pub torque_i: Vec3,
    pub torque_j: Vec3,
    /// Overlap (m); <= 0 when not in contact.
    pub overlap: f64,
}

/// Geometry and kinematics of one contact, as the kernel needs them (`S`: of two
/// contacts in lanes, see [`Lane`]).
#[derive(Clone, Copy)]
pub struct Contact<S = f64> {
    pub n: V3<S>,
    pub delta: S,
    pub r_eff: S,
    pub m_eff: S,
    pub arm_i: S,
    pub arm_j: S,
    pub rel_vel: V3<S>,
    pub w_i: V3<S>,
    pub w_j: V3<S>,
    pub inv_inertia_sum: S,
    pub share: S,
    pub params: PairParams<S>,
}

/// What the kernel returns of a contact: the force on i, the torques on both (`S`: see
/// [`Lane`]).
#[derive(Clone, Copy)]
pub struct Reaction<S> {
    pub force: V3<S>,
    pub torque_i: V3<S>,
    pub torque_j: V3<S>,
}

/// A contact's history in the kernel's terms.
#[derive(Clone, Copy)]
pub struct Memory<S> {
    pub shear: V3<S>,
    pub roll: V3<S>,
}

/// 1 / k for k < 64 (entry 0 unused), the same IEEE division as at run time.
const RECIPROCALS: [f64; 64] = {
    let mut t = [0.0; 64];
    let mut k = 1;
    while k < 64 {
        t[k] = 1.0 / k as f64;
        k += 1;
    }
    t
};

/// 1 / max(contacts, 1): a rolling torque's share among the contacts of the busier
/// particle (a table for the usual counts, bit-identical to the division).
#[inline(always)]
pub fn share(contacts: u32) -> f64 {
    let c = contacts.max(1) as usize;
    if c < RECIPROCALS.len() {
        RECIPROCALS[c]
    } else {
        1.0 / c as f64
    }
}

/// One contact: force and torques from geometry, kinematics and history (updated).
#[inline(always)]
pub fn kernel<L: ContactLaw, R: RollingLaw>(
    law: &L,
    rolling: &R,
    c: &Contact,
    h: &mut History,
    dt: f64,
) -> PairForce {
    let mut m = Memory {
        shear: h.shear.into(),
        roll: h.roll.into(),
    };
    let r = kernel_lanes(law, rolling, c, &mut m, dt);
    h.shear = m.shear.into();
    h.roll = m.roll.into();
    PairForce {
        force: r.force.into(),
        torque_i: r.torque_i.into(),
        torque_j: r.torque_j.into(),
        overlap: c.delta,
    }
}

/// The contact kernel over lanes: the scalar [`kernel`] on `f64`, two contacts on [`F2`]
/// (each lane the same operations: see [`crate::dem::lanes`]).
#[inline(always)]
pub fn kernel_lanes<S: Lane, L: ContactLaw, R: RollingLaw>(
    law: &L,
    rolling: &R,
    c: &Contact<S>,
    h: &mut Memory<S>,
    dt: f64,
) -> Reaction<S> {
    let k = law.coefficients(&c.params, c.delta, c.r_eff, c.m_eff);
    let n = c.n;
    let vn = c.rel_vel.dot(&n);
    let w_sum = c.w_i.scale(c.arm_i) + c.w_j.scale(c.arm_j);
    let vt = c.rel_vel - n.scale(vn) - w_sum.cross(&n);
    let fn_mag = k.kn * c.delta - k.gamma_n * vn;

    // Tangential displacement, kept in the current tangent plane.
    let mut s = h.shear + vt.scale(S::splat(dt));
    s = s - n.scale(s.dot(&n));
    let fs = k.kt * s.norm();
    let fc = c.params.friction * fn_mag.abs();
    // Sliding: Coulomb limit, the spring stretched no further than the limit (x 1 keeps
    // a sticking lane's spring as it is, to the bit).
    let sliding = fs.gt(fc);
    let zero = S::splat(0.0);
    let cap = S::select(fs.gt(zero), fc / fs, zero);
    s = s.scale(S::select(sliding, cap, S::splat(1.0)));
    let spring = s.scale(-k.kt);
    let ft = V3::select(sliding, spring, spring - vt.scale(k.gamma_t));
    h.shear = s;

    let nxft = n.cross(&ft);
    let w_rel = c.w_i - c.w_j;
    let w_roll = w_rel - n.scale(w_rel.dot(&n));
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

    Reaction {
        force: n.scale(fn_mag) + ft,
        torque_i: nxft.scale(-c.arm_i) + m_roll,
        torque_j: nxft.scale(-c.arm_j) - m_roll,
    }
}
