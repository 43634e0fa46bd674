//! Which particles make the pile, and their coordinates in the panel's frame.
//!
//! The pile: every particle that touches the panel or its baffle, and every particle joined
//! to one of those through a chain of particle-particle contacts (contacts_final.csv).
//! Particles still in the hopper, in flight, or fallen off the panel are not in it. The
//! frame: w the height above the panel plane along its upward normal, (u, v) horizontal with
//! u along the scene's x axis projected on the panel (y where x is normal to it), r = |(u, v)|.

use std::collections::VecDeque;

use native_solver::Vec3;

use super::input::{Contacts, Panel, Particles};
use super::Error;

#[derive(Clone, Copy, Debug)]
pub struct Frame {
    pub origin: Vec3,
    pub up: Vec3,
    pub e1: Vec3,
    pub e2: Vec3,
}

impl Frame {
    pub fn of(panel: &Panel) -> Frame {
        let up = panel.up;
        let mut e1 = Vec3::x() - up * up.x;
        if e1.norm() < 1e-6 {
            e1 = Vec3::y() - up * up.y;
        }
        let e1 = e1.normalize();
        Frame {
            origin: panel.center,
            up,
            e1,
            e2: up.cross(&e1),
        }
    }
    /// (u, v, w) of a point.
    pub fn local(&self, p: &Vec3) -> Vec3 {
        let d = p - self.origin;
        Vec3::new(d.dot(&self.e1), d.dot(&self.e2), d.dot(&self.up))
    }
    /// A direction in local components.
    pub fn local_dir(&self, d: &Vec3) -> Vec3 {
        Vec3::new(d.dot(&self.e1), d.dot(&self.e2), d.dot(&self.up))
    }
}

/// The pile's particles (struct of arrays, in the order of particles_final.csv).
#[derive(Clone, Debug, Default)]
pub struct Pile {
    /// Index into the particles.
    pub index: Vec<usize>,
    /// (u, v, w) of the centre.
    pub local: Vec<Vec3>,
    pub radius: Vec<f64>,
    /// Position in `index` of each particle of the run, None when not in the pile.
    pub slot: Vec<Option<usize>>,
}

impl Pile {
    pub fn len(&self) -> usize {
        self.index.len()
    }
    pub fn is_empty(&self) -> bool {
        self.index.is_empty()
    }
    pub fn r(&self, k: usize) -> f64 {
        self.local[k].x.hypot(self.local[k].y)
    }
    pub fn mean_radius(&self) -> f64 {
        self.radius.iter().sum::<f64>() / self.radius.len().max(1) as f64
    }
}

pub fn find(p: &Particles, c: &Contacts, panel: &Panel, frame: &Frame) -> Result<Pile, Error> {
    if p.id.is_empty() {
        return Err(Error::new(
            "particles_final.csv",
            "holds no particles: there is no pile to analyse",
        ));
    }
    let n = p.id.len();
    let mut adj: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut on = vec![false; n];
    let mut queue = VecDeque::new();
    for k in 0..c.i.len() {
        match (c.j[k], c.wall[k]) {
            (Some(j), _) => {
                adj[c.i[k]].push(j);
                adj[j].push(c.i[k]);
            }
            (None, Some(w)) if (w == panel.wall || Some(w) == panel.baffle) && !on[c.i[k]] => {
                on[c.i[k]] = true;
                queue.push_back(c.i[k]);
            }
            _ => {}
        }
    }
    if queue.is_empty() {
        let walls = match panel.baffle {
            Some(b) => format!("walls {} and {b} (the panel and its baffle)", panel.wall),
            None => format!("wall {} (the panel)", panel.wall),
        };
        return Err(Error::new(
            "contacts_final.csv",
            format!("no particle is on the panel: none of the {n} particles touches {walls}"),
        ));
    }
    while let Some(i) = queue.pop_front() {
        for &j in &adj[i] {
            if !on[j] {
                on[j] = true;
                queue.push_back(j);
            }
        }
    }
    let mut pile = Pile {
        slot: vec![None; n],
        ..Pile::default()
    };
    for i in (0..n).filter(|&i| on[i]) {
        pile.slot[i] = Some(pile.index.len());
        pile.index.push(i);
        pile.local.push(frame.local(&p.pos[i]));
        pile.radius.push(p.radius[i]);
    }
    Ok(pile)
}
