//! The cell grid of the neighbour search and the cell order of the particles.

use crate::math::{Aabb, Vec3};

/// A uniform grid of cubic cells over the domain (positions outside are clamped in).
pub(super) struct CellGrid {
    min: Vec3,
    inv: f64,
    pub dims: [i64; 3],
    pub count: usize,
}

impl CellGrid {
    pub fn new(domain: &Aabb, min_size: f64, n: usize) -> Self {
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

    /// The cell coordinate along k, clamped to the grid. Truncation (`as i64`) instead of
    /// `floor`, which is a library call on the baseline x86-64 target: the two differ only
    /// below zero, where both clamp to 0 (and both give 0 for NaN).
    fn coord(&self, p: &Vec3, k: usize) -> i64 {
        (((p[k] - self.min[k]) * self.inv) as i64).clamp(0, self.dims[k] - 1)
    }

    pub fn cell(&self, p: &Vec3) -> usize {
        let (x, y, z) = (self.coord(p, 0), self.coord(p, 1), self.coord(p, 2));
        ((z * self.dims[1] + y) * self.dims[0] + x) as usize
    }

    pub fn coords(&self, c: usize) -> (i64, i64, i64) {
        let c = c as i64;
        let x = c % self.dims[0];
        let y = (c / self.dims[0]) % self.dims[1];
        (x, y, c / (self.dims[0] * self.dims[1]))
    }
}

/// Particles by cell: `order[k]` is the particle that goes to place k (a stable counting
/// sort, so deterministic), `start[c]..start[c + 1]` the places of cell c, and `cell[k]`
/// the cell of place k.
#[derive(Clone, Debug, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub(super) struct CellOrder {
    pub order: Vec<u32>,
    pub start: Vec<u32>,
    pub cell: Vec<u32>,
    fill: Vec<u32>,
}

impl CellOrder {
    pub fn sort(&mut self, grid: &CellGrid, pos: &[Vec3]) {
        let n = pos.len();
        self.cell.clear();
        self.cell.extend(pos.iter().map(|p| grid.cell(p) as u32));
        self.start.clear();
        self.start.resize(grid.count + 1, 0);
        for &c in &self.cell {
            self.start[c as usize + 1] += 1;
        }
        for c in 0..grid.count {
            self.start[c + 1] += self.start[c];
        }
        self.fill.clear();
        self.fill.extend_from_slice(&self.start[..grid.count]);
        self.order.clear();
        self.order.resize(n, 0);
        for (k, &c) in self.cell.iter().enumerate() {
            let f = &mut self.fill[c as usize];
            self.order[*f as usize] = k as u32;
            *f += 1;
        }
        // The cells in place order, from the particles (not a pass over every cell: most
        // of the up to 8 per particle are empty). `fill` is done with and takes them.
        let (cell, fill) = (&self.cell, &mut self.fill);
        fill.clear();
        fill.extend(self.order.iter().map(|&k| cell[k as usize]));
        std::mem::swap(&mut self.cell, &mut self.fill);
    }

    pub fn is_identity(&self) -> bool {
        self.order.iter().enumerate().all(|(k, &o)| k as u32 == o)
    }

    pub fn memory_bytes(&self) -> usize {
        use crate::dem::particles::vec_bytes;
        vec_bytes(&self.order)
            + vec_bytes(&self.start)
            + vec_bytes(&self.cell)
            + vec_bytes(&self.fill)
    }
}
