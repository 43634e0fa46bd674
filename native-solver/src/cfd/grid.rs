//! The uniform Cartesian fluid grid over the domain, with a staggered (MAC) layout:
//! pressure, water fraction and void fraction at cell centres, each velocity component
//! on the faces normal to it.
//!
//! Cell `(i, j, k)` has index `i + nx (j + ny k)`: x fastest, then y, then z (the order
//! of OpenFOAM's blockMesh for one hex block, so the external mode hands fields over
//! without reordering).

use crate::math::{Aabb, Vec3};

/// What a domain face does to the fluid.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Boundary {
    /// No slip: zero velocity.
    Wall,
    /// Free slip: zero normal velocity, zero tangential stress.
    Slip,
    /// Fixed pressure (p_rgh = 0): flow may enter or leave.
    Open,
}

/// The six faces, in the order xmin, xmax, ymin, ymax, zmin, zmax.
pub type Boundaries = [Boundary; 6];

#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    pub n: [usize; 3],
    pub origin: Vec3,
    /// Cell size along x, y, z (m).
    pub h: [f64; 3],
}

impl Grid {
    pub fn new(domain: &Aabb, n: [usize; 3]) -> Self {
        let e = domain.extent();
        Self {
            n,
            origin: domain.min,
            h: [e.x / n[0] as f64, e.y / n[1] as f64, e.z / n[2] as f64],
        }
    }

    pub fn cells(&self) -> usize {
        self.n[0] * self.n[1] * self.n[2]
    }

    pub fn cell_volume(&self) -> f64 {
        self.h[0] * self.h[1] * self.h[2]
    }

    #[inline]
    pub fn idx(&self, c: [usize; 3]) -> usize {
        c[0] + self.n[0] * (c[1] + self.n[1] * c[2])
    }

    #[inline]
    pub fn coords(&self, idx: usize) -> [usize; 3] {
        let i = idx % self.n[0];
        let j = (idx / self.n[0]) % self.n[1];
        [i, j, idx / (self.n[0] * self.n[1])]
    }

    /// Centre of a cell.
    pub fn centre(&self, c: [usize; 3]) -> Vec3 {
        Vec3::new(
            self.origin.x + (c[0] as f64 + 0.5) * self.h[0],
            self.origin.y + (c[1] as f64 + 0.5) * self.h[1],
            self.origin.z + (c[2] as f64 + 0.5) * self.h[2],
        )
    }

    /// Position of grid line `i` along axis `a`.
    #[inline]
    pub fn line(&self, a: usize, i: usize) -> f64 {
        self.origin[a] + i as f64 * self.h[a]
    }

    /// The cell holding a point; points on or beyond the boundary go to the nearest cell.
    pub fn cell_of(&self, x: &Vec3) -> [usize; 3] {
        let mut c = [0; 3];
        for a in 0..3 {
            let f = ((x[a] - self.origin[a]) / self.h[a]).floor();
            c[a] = if f < 0.0 {
                0
            } else {
                (f as usize).min(self.n[a] - 1)
            };
        }
        c
    }

    /// Number of faces normal to axis `a` (the storage of velocity component `a`).
    pub fn faces(&self, a: usize) -> usize {
        let mut m = self.n;
        m[a] += 1;
        m[0] * m[1] * m[2]
    }

    /// Index of the face normal to `a` at lattice position `f` (f[a] in 0..=n[a]).
    #[inline]
    pub fn fidx(&self, a: usize, f: [usize; 3]) -> usize {
        let mut m = self.n;
        m[a] += 1;
        f[0] + m[0] * (f[1] + m[1] * f[2])
    }
}
