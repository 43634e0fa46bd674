//! The contact kernel: force and torques of one contact from its geometry, kinematics and
//! history, for any contact law and rolling model (both inlined).

use crate::dem::contact::ContactLaw;
use crate::dem::material::PairParams;
use crate::dem::parallel::Csr;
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

impl History {
    /// The history kept at place q of a piece's contact rows (`shear`, `roll`: the rows
    /// of the pairs or of the wall candidates); zero unless the contact touched at the
    /// last step (`live`).
    #[inline(always)]
    pub(super) fn kept(shear: &Csr<Vec3>, roll: &Option<Csr<Vec3>>, q: usize, live: bool) -> Self {
        let zero = Vec3::zeros();
        History {
            shear: if live { shear.data[q] } else { zero },
            roll: match roll {
                Some(r) if live => r.data[q],
                _ => zero,
            },
        }
    }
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

/// Geometry and kinematics of one contact, as the kernel needs them.
pub struct Contact<'a> {
    pub n: Vec3,
    pub delta: f64,
    pub r_eff: f64,
    pub m_eff: f64,
    pub arm_i: f64,
    pub arm_j: f64,
    pub rel_vel: Vec3,
    pub w_i: Vec3,
    pub w_j: Vec3,
    pub inv_inertia_sum: f64,
    pub share: f64,
    pub params: &'a PairParams,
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

#[inline(always)]
pub fn kernel<L: ContactLaw, R: RollingLaw>(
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
        overlap: c.delta,
    }
}
