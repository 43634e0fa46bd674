//! Energy bookkeeping: kinetic, rotational, gravitational and elastic (contact springs).

use super::contact::ContactModel;
use super::forces::ForceBuffers;
use super::material::PairTable;
use super::neighbours::NeighbourList;
use super::particles::Particles;
use super::walls::Wall;
use crate::math::Vec3;

#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Energy {
    pub translational: f64,
    pub rotational: f64,
    /// -m g . x, zero at the origin.
    pub gravitational: f64,
    /// Normal springs plus tangential springs (1/2 k_t |s|^2 at the current k_t).
    pub elastic: f64,
}

impl Energy {
    pub fn kinetic(&self) -> f64 {
        self.translational + self.rotational
    }
    pub fn total(&self) -> f64 {
        self.translational + self.rotational + self.gravitational + self.elastic
    }
}

pub fn energy(
    p: &Particles,
    gravity: &Vec3,
    nl: &NeighbourList,
    buf: &ForceBuffers,
    law: &ContactModel,
    table: &PairTable,
    walls: &[Wall],
) -> Energy {
    let mut e = Energy::default();
    for i in 0..p.len() {
        e.translational += 0.5 * p.mass[i] * p.vel[i].norm_squared();
        e.rotational += 0.5 * p.omega[i].norm_squared() / p.inv_inertia[i];
        e.gravitational -= p.mass[i] * gravity.dot(&p.pos[i]);
    }
    let spring = |delta: f64, r_eff: f64, a: u16, b: u16, s: &Vec3| {
        let pp = table.get(a, b);
        let kt = match law {
            ContactModel::Hertz(_) => 8.0 * pp.g_star * (r_eff * delta).sqrt(),
            ContactModel::Hooke(h) => h.kt,
        };
        law.normal_energy(pp, delta, r_eff) + 0.5 * kt * s.norm_squared()
    };
    let l = &nl.lists;
    for (k, i, j) in l.pairs() {
        let d = buf.pair(l, k).map_or(0.0, |f| f.overlap);
        if l.touching[k] != 0 && d > 0.0 {
            let r_eff = p.radius[i] * p.radius[j] / (p.radius[i] + p.radius[j]);
            e.elastic += spring(d, r_eff, p.material[i], p.material[j], &l.shear[k]);
        }
    }
    for (k, i, w) in l.wall_pairs() {
        let d = buf.walls.get(k).map_or(0.0, |f| f.overlap);
        if l.wall_touching[k] != 0 && d > 0.0 {
            e.elastic += spring(
                d,
                p.radius[i],
                p.material[i],
                walls[w].material,
                &l.wall_shear[k],
            );
        }
    }
    e
}
