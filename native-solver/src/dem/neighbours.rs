//! O(N) neighbour search: a cell grid builds Verlet lists with a skin.
//!
//! Pairs whose surfaces are closer than `skin` are listed; the list stays valid until some
//! particle has moved more than skin/2 since the build. At each build the particles are
//! reordered by cell (neighbours sit close in memory) and the contact histories (tangential
//! displacement, rolling torque) move with their pairs, keyed by particle ids.
//! Particle-wall candidates are listed the same way.

use std::collections::HashMap;

use super::particles::Particles;
use super::walls::Wall;
use crate::math::{Aabb, Vec3};

/// What a contact remembers between steps.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct History {
    /// Tangential elastic displacement of i relative to j (m).
    pub shear: Vec3,
    /// Rolling spring torque on i (N m), EPSD only.
    pub roll: Vec3,
}

impl History {
    fn is_zero(&self) -> bool {
        self.shear == Vec3::zeros() && self.roll == Vec3::zeros()
    }
}

/// Verlet lists of particle pairs and particle-wall pairs, with their histories.
#[derive(Clone, Debug, Default)]
pub struct NeighbourList {
    pub skin: f64,
    /// Pairs (i, j), i < j, sorted by i.
    pub pairs: Vec<(u32, u32)>,
    pub history: Vec<History>,
    /// Pairs with first index i: `i_start[i]..i_start[i + 1]`.
    pub i_start: Vec<u32>,
    /// Pairs with second index j: `j_pairs[j_start[j]..j_start[j + 1]]`, ascending.
    pub j_start: Vec<u32>,
    pub j_pairs: Vec<u32>,
    /// Particle-wall candidates (particle, wall), sorted by particle.
    pub wall_pairs: Vec<(u32, u16)>,
    pub wall_history: Vec<History>,
    /// Wall candidates of particle i: `w_start[i]..w_start[i + 1]`.
    pub w_start: Vec<u32>,
    pos_at_build: Vec<Vec3>,
    /// Particle ids in index order at the last build: histories are keyed by these, since
    /// removals and insertions change the indices before the next build.
    ids_at_build: Vec<u64>,
    pub builds: u64,
}

impl NeighbourList {
    pub fn new(skin: f64) -> Self {
        Self {
            skin,
            ..Default::default()
        }
    }

    /// True when the list no longer covers every possible contact.
    pub fn needs_rebuild(&self, particles: &Particles) -> bool {
        if self.pos_at_build.len() != particles.len() {
            return true;
        }
        let lim2 = (0.5 * self.skin).powi(2);
        particles
            .pos
            .iter()
            .zip(&self.pos_at_build)
            .any(|(p, q)| (p - q).norm_squared() > lim2)
    }

    /// Rebuilds the lists, reordering `particles` by cell. Histories follow their pairs.
    #[allow(clippy::needless_range_loop)] // i indexes several parallel arrays
    pub fn rebuild(&mut self, particles: &mut Particles, walls: &[Wall], domain: &Aabb) {
        let n = particles.len();
        // Keep the histories of active contacts, keyed by ids.
        let mut kept: HashMap<(u64, u64), History> = HashMap::new();
        for (k, &(i, j)) in self.pairs.iter().enumerate() {
            let h = self.history[k];
            if !h.is_zero() {
                let ids = &self.ids_at_build;
                kept.insert((ids[i as usize], ids[j as usize]), h);
            }
        }
        let mut kept_wall: HashMap<(u64, u16), History> = HashMap::new();
        for (k, &(i, w)) in self.wall_pairs.iter().enumerate() {
            let h = self.wall_history[k];
            if !h.is_zero() {
                kept_wall.insert((self.ids_at_build[i as usize], w), h);
            }
        }

        let grid = CellGrid::new(domain, 2.0 * particles.max_radius() + self.skin, n);
        // Sort particles by cell (counting sort: stable, deterministic).
        let cell_of: Vec<usize> = particles.pos.iter().map(|p| grid.cell(p)).collect();
        let mut cell_start = vec![0u32; grid.count + 1];
        for &c in &cell_of {
            cell_start[c + 1] += 1;
        }
        for c in 0..grid.count {
            cell_start[c + 1] += cell_start[c];
        }
        let mut fill = cell_start.clone();
        let mut order = vec![0u32; n];
        for (k, &c) in cell_of.iter().enumerate() {
            order[fill[c] as usize] = k as u32;
            fill[c] += 1;
        }
        if order.iter().enumerate().any(|(k, &o)| k as u32 != o) {
            particles.permute(&order);
        }
        let cell_sorted: Vec<usize> = order.iter().map(|&k| cell_of[k as usize]).collect();

        self.pairs.clear();
        self.history.clear();
        self.i_start.clear();
        self.i_start.reserve(n + 1);
        for i in 0..n {
            self.i_start.push(self.pairs.len() as u32);
            let pi = particles.pos[i];
            let ri = particles.radius[i];
            let (cx, cy, cz) = grid.coords(cell_sorted[i]);
            for dz in -1i64..=1 {
                for dy in -1i64..=1 {
                    for dx in -1i64..=1 {
                        let Some(c) = grid.index(cx + dx, cy + dy, cz + dz) else {
                            continue;
                        };
                        let (s, e) = (cell_start[c] as usize, cell_start[c + 1] as usize);
                        for j in s.max(i + 1)..e {
                            let cut = ri + particles.radius[j] + self.skin;
                            if (particles.pos[j] - pi).norm_squared() < cut * cut {
                                self.pairs.push((i as u32, j as u32));
                            }
                        }
                    }
                }
            }
            // Pairs of i are appended cell by cell; sort j so the order is canonical.
            let s = self.i_start[i] as usize;
            self.pairs[s..].sort_unstable_by_key(|p| p.1);
        }
        self.i_start.push(self.pairs.len() as u32);
        let ids = &particles.id;
        self.history.extend(self.pairs.iter().map(|&(i, j)| {
            let (a, b) = (ids[i as usize], ids[j as usize]);
            if let Some(h) = kept.get(&(a, b)) {
                *h
            } else if let Some(h) = kept.get(&(b, a)) {
                // Seen from the other particle: displacement and torque change sign.
                History {
                    shear: -h.shear,
                    roll: -h.roll,
                }
            } else {
                History::default()
            }
        }));

        // Second-index CSR.
        self.j_start.clear();
        self.j_start.resize(n + 1, 0);
        for &(_, j) in &self.pairs {
            self.j_start[j as usize + 1] += 1;
        }
        for j in 0..n {
            self.j_start[j + 1] += self.j_start[j];
        }
        let mut fill = self.j_start.clone();
        self.j_pairs.clear();
        self.j_pairs.resize(self.pairs.len(), 0);
        for (k, &(_, j)) in self.pairs.iter().enumerate() {
            self.j_pairs[fill[j as usize] as usize] = k as u32;
            fill[j as usize] += 1;
        }

        // Wall candidates.
        self.wall_pairs.clear();
        self.wall_history.clear();
        self.w_start.clear();
        for i in 0..n {
            self.w_start.push(self.wall_pairs.len() as u32);
            let reach = particles.radius[i] + self.skin;
            for (w, wall) in walls.iter().enumerate() {
                if let Some((d, _)) = wall.distance(&particles.pos[i], reach) {
                    if d < reach {
                        self.wall_pairs.push((i as u32, w as u16));
                        self.wall_history.push(
                            kept_wall
                                .get(&(ids[i], w as u16))
                                .copied()
                                .unwrap_or_default(),
                        );
                    }
                }
            }
        }
        self.w_start.push(self.wall_pairs.len() as u32);

        self.pos_at_build.clear();
        self.pos_at_build.extend_from_slice(&particles.pos);
        self.ids_at_build.clear();
        self.ids_at_build.extend_from_slice(&particles.id);
        self.builds += 1;
    }
}

/// A uniform grid of cubic cells over the domain (positions outside are clamped in).
struct CellGrid {
    min: Vec3,
    inv: f64,
    dims: [i64; 3],
    count: usize,
}

impl CellGrid {
    fn new(domain: &Aabb, min_size: f64, n: usize) -> Self {
        let ext = domain.extent();
        let mut size = min_size.max(1e-12);
        // Bound memory: at most about 8 cells per particle (and at least a few thousand).
        let cap = (8 * n).max(4096) as f64;
        loop {
            let cells: f64 = (0..3).map(|k| (ext[k] / size).floor().max(1.0)).product();
            if cells <= cap {
                break;
            }
            size *= 1.25;
        }
        let dims = [0, 1, 2].map(|k| ((ext[k] / size).floor() as i64).max(1));
        // Stretch cells to fill the domain exactly (never below `size`).
        let inv = (0..3)
            .map(|k| dims[k] as f64 / ext[k].max(1e-300))
            .fold(f64::INFINITY, f64::min)
            .min(1.0 / size);
        Self {
            min: domain.min,
            inv,
            dims,
            count: (dims[0] * dims[1] * dims[2]) as usize,
        }
    }

    fn coord(&self, p: &Vec3, k: usize) -> i64 {
        (((p[k] - self.min[k]) * self.inv).floor() as i64).clamp(0, self.dims[k] - 1)
    }

    fn cell(&self, p: &Vec3) -> usize {
        let (x, y, z) = (self.coord(p, 0), self.coord(p, 1), self.coord(p, 2));
        ((z * self.dims[1] + y) * self.dims[0] + x) as usize
    }

    fn coords(&self, c: usize) -> (i64, i64, i64) {
        let c = c as i64;
        let x = c % self.dims[0];
        let y = (c / self.dims[0]) % self.dims[1];
        (x, y, c / (self.dims[0] * self.dims[1]))
    }

    fn index(&self, x: i64, y: i64, z: i64) -> Option<usize> {
        if x < 0 || y < 0 || z < 0 || x >= self.dims[0] || y >= self.dims[1] || z >= self.dims[2] {
            None
        } else {
            Some(((z * self.dims[1] + y) * self.dims[0] + x) as usize)
        }
    }
}

impl NeighbourList {
    /// Bytes allocated by the lists.
    pub fn memory_bytes(&self) -> usize {
        use super::particles::vec_bytes;
        vec_bytes(&self.pairs)
            + vec_bytes(&self.history)
            + vec_bytes(&self.i_start)
            + vec_bytes(&self.j_start)
            + vec_bytes(&self.j_pairs)
            + vec_bytes(&self.wall_pairs)
            + vec_bytes(&self.wall_history)
            + vec_bytes(&self.w_start)
            + vec_bytes(&self.pos_at_build)
            + vec_bytes(&self.ids_at_build)
    }
}
