//! Pouring: insertion of many particles in a region at a rate, without initial overlaps,
//! reproducible from a seed (PCG64 stream).
//!
//! Every `interval` seconds from `start`, the particles owed by then
//! (`rate * (t - start)`, at most `count`) are placed at random in the region, each wholly
//! inside it and clear of every particle already there; a particle that finds no free
//! spot in `max_attempts` tries stays owed for the next event (LIGGGHTS `insert/rate/region`
//! behaves alike).
//!
//! Sizes: one diameter, or a cumulative distribution [(d, F(d))] interpolated linearly in d,
//! by number or by mass (sieve curves are by mass: diameters are then drawn from the mass
//! curve and kept with probability (d_min/d)^3, which turns mass fractions into counts).

use std::collections::HashMap;

use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

use super::particles::{ParticleInit, Particles};
use crate::math::{perpendicular, Vec3};

#[derive(Clone, Debug, PartialEq)]
pub enum Region {
    Box {
        min: Vec3,
        max: Vec3,
    },
    Cylinder {
        center: Vec3,
        axis: Vec3,
        radius: f64,
        height: f64,
    },
}

impl Region {
    /// A uniform random centre for a sphere of radius r wholly inside the region.
    fn sample(&self, r: f64, rng: &mut Pcg64) -> Option<Vec3> {
        match self {
            Region::Box { min, max } => {
                let mut p = Vec3::zeros();
                for k in 0..3 {
                    let (a, b) = (min[k] + r, max[k] - r);
                    if a > b {
                        return None;
                    }
                    p[k] = if a == b { a } else { rng.gen_range(a..=b) };
                }
                Some(p)
            }
            Region::Cylinder {
                center,
                axis,
                radius,
                height,
            } => {
                let (rr, h) = (radius - r, height - 2.0 * r);
                if rr < 0.0 || h < 0.0 {
                    return None;
                }
                let a = axis.normalize();
                let e1 = perpendicular(&a);
                let e2 = a.cross(&e1);
                let rho = rr * rng.gen::<f64>().sqrt();
                let phi = rng.gen::<f64>() * std::f64::consts::TAU;
                let z = r + h * rng.gen::<f64>();
                Some(center + z * a + rho * (phi.cos() * e1 + phi.sin() * e2))
            }
        }
    }

    /// An axis-aligned box around the region.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        match self {
            Region::Box { min, max } => (*min, *max),
            Region::Cylinder {
                center,
                axis,
                radius,
                height,
            } => {
                let top = center + axis.normalize() * *height;
                let r = Vec3::repeat(*radius);
                (center.inf(&top) - r, center.sup(&top) + r)
            }
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub enum SizeDistribution {
    Mono(f64),
    /// Points (d, F) with d and F ascending, F from 0 to 1.
    Cumulative {
        points: Vec<(f64, f64)>,
        by_mass: bool,
    },
}

impl SizeDistribution {
    pub fn max_diameter(&self) -> f64 {
        match self {
            SizeDistribution::Mono(d) => *d,
            SizeDistribution::Cumulative { points, .. } => points.last().map_or(0.0, |p| p.0),
        }
    }

    fn sample(&self, rng: &mut Pcg64) -> f64 {
        match self {
            SizeDistribution::Mono(d) => *d,
            SizeDistribution::Cumulative { points, by_mass } => loop {
                let d = invert(points, rng.gen::<f64>());
                if !by_mass {
                    return d;
                }
                let dmin = points[0].0;
                if rng.gen::<f64>() < (dmin / d).powi(3) {
                    return d;
                }
            },
        }
    }
}

fn invert(points: &[(f64, f64)], u: f64) -> f64 {
    for w in points.windows(2) {
        let ((d0, f0), (d1, f1)) = (w[0], w[1]);
        if u <= f1 && f1 > f0 {
            return d0 + (d1 - d0) * ((u - f0) / (f1 - f0)).clamp(0.0, 1.0);
        }
    }
    points.last().map_or(0.0, |p| p.0)
}

#[derive(Clone, Debug, PartialEq)]
pub struct PourSpec {
    pub region: Region,
    pub count: usize,
    /// Particles per second.
    pub rate: f64,
    pub start: f64,
    /// Seconds between insertion events.
    pub interval: f64,
    pub sizes: SizeDistribution,
    pub material: usize,
    pub velocity: Vec3,
    pub seed: u64,
    pub max_attempts: usize,
}

/// Progress of a pour; part of the solver state (and so of a checkpoint).
#[derive(Clone, Debug)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct PourState {
    rng: Pcg64,
    pub inserted: usize,
    pub next_time: f64,
    pub next_id: u64,
}

impl PourState {
    pub fn new(spec: &PourSpec, first_id: u64) -> Self {
        Self {
            rng: Pcg64::seed_from_u64(spec.seed),
            inserted: 0,
            next_time: spec.start,
            next_id: first_id,
        }
    }

    pub fn finished(&self, spec: &PourSpec) -> bool {
        self.inserted >= spec.count
    }

    /// Inserts what is owed at `time`; returns how many particles were added.
    pub fn insert(
        &mut self,
        spec: &PourSpec,
        time: f64,
        particles: &mut Particles,
        density: f64,
    ) -> usize {
        let new = self.place(spec, time, &particles.pos, &particles.radius);
        for p in &new {
            particles.push(p, density);
        }
        new.len()
    }

    /// The step of the next insertion event for steps of `dt` from time 0 (None once the
    /// pour is complete): the first step whose time `step * dt` [`Self::place`] takes as
    /// due.
    pub fn next_event_step(&self, spec: &PourSpec, dt: f64) -> Option<u64> {
        if self.finished(spec) {
            return None;
        }
        let due = |n: u64| n as f64 * dt + 1e-12 >= self.next_time;
        let mut n = ((self.next_time - 1e-12) / dt).ceil().max(0.0) as u64;
        while !due(n) {
            n += 1;
        }
        while n > 0 && due(n - 1) {
            n -= 1;
        }
        Some(n)
    }

    /// The particles owed at `time`, placed clear of the existing spheres (centres `pos`,
    /// radii `radius`) and of each other; they take the next ids. Empty when nothing is due.
    /// The one placement of both modes: the native pour pushes them ([`Self::insert`]),
    /// external mode has LIGGGHTS create them.
    pub fn place(
        &mut self,
        spec: &PourSpec,
        time: f64,
        pos: &[Vec3],
        radius: &[f64],
    ) -> Vec<ParticleInit> {
        let mut new = Vec::new();
        if self.finished(spec) || time + 1e-12 < self.next_time {
            return new;
        }
        while self.next_time <= time + 1e-12 {
            self.next_time += spec.interval;
        }
        let owed_total = ((spec.rate * (time - spec.start)).floor() as usize + 1).min(spec.count);
        let owed = owed_total.saturating_sub(self.inserted);
        if owed == 0 {
            return new;
        }
        let dmax = spec.sizes.max_diameter();
        let cell = dmax
            .max(radius.iter().cloned().fold(0.0, f64::max) * 2.0)
            .max(1e-12);
        let (lo, hi) = spec.region.bounds();
        let (lo, hi) = (lo - Vec3::repeat(cell), hi + Vec3::repeat(cell));
        let key = |p: &Vec3| {
            (
                (p.x / cell).floor() as i64,
                (p.y / cell).floor() as i64,
                (p.z / cell).floor() as i64,
            )
        };
        let mut grid: HashMap<(i64, i64, i64), Vec<(Vec3, f64)>> = HashMap::new();
        for (p, &r) in pos.iter().zip(radius) {
            if (0..3).all(|k| p[k] >= lo[k] && p[k] <= hi[k]) {
                grid.entry(key(p)).or_default().push((*p, r));
            }
        }
        for _ in 0..owed {
            let d = spec.sizes.sample(&mut self.rng);
            let r = 0.5 * d;
            let mut placed = None;
            for _ in 0..spec.max_attempts {
                let Some(c) = spec.region.sample(r, &mut self.rng) else {
                    break;
                };
                let (kx, ky, kz) = key(&c);
                let free = (-1..=1).all(|dx| {
                    (-1..=1).all(|dy| {
                        (-1..=1).all(|dz| {
                            grid.get(&(kx + dx, ky + dy, kz + dz)).is_none_or(|v| {
                                v.iter()
                                    .all(|(q, rq)| (q - c).norm_squared() >= (r + rq).powi(2))
                            })
                        })
                    })
                });
                if free {
                    placed = Some(c);
                    break;
                }
            }
            let Some(c) = placed else {
                break;
            };
            grid.entry(key(&c)).or_default().push((c, r));
            new.push(ParticleInit {
                id: self.next_id,
                position: c,
                velocity: spec.velocity,
                angular_velocity: Vec3::zeros(),
                diameter: d,
                material: spec.material,
            });
            self.next_id += 1;
            self.inserted += 1;
        }
        new
    }
}
