//! Radical (Laguerre) tessellation of spheres: the cell of sphere i is the set of points whose
//! power |x - x_i|^2 - r_i^2 is smallest among all spheres,
//!
//!   C_i = { x : |x - x_i|^2 - r_i^2 <= |x - x_j|^2 - r_j^2 for all j },
//!
//! bounded by a container. With D = |x_j - x_i| and n = (x_j - x_i)/D, sphere j cuts C_i by
//! the radical plane n.(x - x_i) <= (D^2 + r_i^2 - r_j^2) / (2D). For equal radii this is the
//! ordinary Voronoi bisector; for touching spheres it passes through the contact point, which
//! is why polydisperse packings need it (a bisector would cut through the larger sphere).
//!
//! Each cell is built on its own: the container box cut by the radical planes of the spheres
//! in order of distance, stopping once no farther sphere can cut it. If the cell's farthest
//! vertex is rho from x_i, a vertex v can be nearer (in power) to j only if
//! (D - rho)^2 - r_j^2 < rho^2 - r_i^2, i.e. D < rho + sqrt(rho^2 + r_j^2 - r_i^2), so the
//! spheres beyond rho + sqrt(rho^2 + r_max^2 - r_i^2) are never needed.
//!
//! Written here rather than taken from a crate: no crate gives correct radical cells in a
//! box (see Cargo.toml next to `statrs`, and docs/sandpile.md).

use native_solver::Vec3;
use rayon::prelude::*;

use super::polyhedron::{Polyhedron, Tag};

/// One extra half-space of a cell's container: n.x <= d (n unit), with its boundary number.
pub type HalfSpace = (Vec3, f64, u8);

pub struct Container<'a> {
    pub min: Vec3,
    pub max: Vec3,
    /// Extra bounding half-spaces of cell i (the pile's surface, the baffle), in addition to
    /// the box. Boundary numbers 0-5 are the box faces.
    pub extra: &'a (dyn Fn(usize) -> Vec<HalfSpace> + Sync),
    /// Which cells to keep whole (for slices); the others keep only their measures.
    pub keep: &'a (dyn Fn(usize) -> bool + Sync),
}

pub struct Cell {
    pub volume: f64,
    /// Bit k set: the cell has a face of positive area on boundary k.
    pub boundaries: u32,
    pub shape: Option<Polyhedron>,
}

/// Uniform grid of sphere indices for neighbour search.
struct Grid {
    origin: Vec3,
    h: f64,
    dims: [usize; 3],
    cells: Vec<Vec<usize>>,
}

impl Grid {
    fn new(pos: &[Vec3], h: f64) -> Grid {
        let mut lo = Vec3::repeat(f64::INFINITY);
        let mut hi = Vec3::repeat(f64::NEG_INFINITY);
        for p in pos {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        let dims = [0, 1, 2].map(|k| (((hi[k] - lo[k]) / h).floor() as usize + 1).min(1 << 10));
        let mut g = Grid {
            origin: lo,
            h,
            dims,
            cells: vec![Vec::new(); dims[0] * dims[1] * dims[2]],
        };
        for (i, p) in pos.iter().enumerate() {
            let c = g.coord(p);
            let k = g.index(c);
            g.cells[k].push(i);
        }
        g
    }
    fn coord(&self, p: &Vec3) -> [usize; 3] {
        [0, 1, 2].map(|k| {
            (((p[k] - self.origin[k]) / self.h).floor().max(0.0) as usize).min(self.dims[k] - 1)
        })
    }
    fn index(&self, c: [usize; 3]) -> usize {
        (c[2] * self.dims[1] + c[1]) * self.dims[0] + c[0]
    }
    /// Spheres within `s` of p (by grid cell), with squared distances, sorted.
    fn near(&self, pos: &[Vec3], p: &Vec3, s: f64, me: usize) -> Vec<(f64, usize)> {
        let c = self.coord(p);
        let reach = (s / self.h).ceil() as usize;
        let span = |k: usize| c[k].saturating_sub(reach)..=(c[k] + reach).min(self.dims[k] - 1);
        let mut out = Vec::new();
        for z in span(2) {
            for y in span(1) {
                for x in span(0) {
                    for &j in &self.cells[self.index([x, y, z])] {
                        let d2 = (pos[j] - p).norm_squared();
                        if j != me && d2 <= s * s {
                            out.push((d2, j));
                        }
                    }
                }
            }
        }
        out.sort_by(|a, b| a.0.total_cmp(&b.0));
        out
    }
}

/// The cells of every sphere, in input order. `eps` is the geometric tolerance (m).
pub fn tessellate(pos: &[Vec3], radius: &[f64], container: &Container, eps: f64) -> Vec<Cell> {
    if pos.is_empty() {
        return Vec::new();
    }
    let r_max = radius.iter().copied().fold(0.0, f64::max);
    let r_mean = radius.iter().sum::<f64>() / radius.len() as f64;
    let grid = Grid::new(pos, (2.0 * r_mean).max(1e-300));
    (0..pos.len())
        .into_par_iter()
        .map(|i| cell(i, pos, radius, r_max, &grid, container, eps))
        .collect()
}

fn cell(
    i: usize,
    pos: &[Vec3],
    radius: &[f64],
    r_max: f64,
    grid: &Grid,
    container: &Container,
    eps: f64,
) -> Cell {
    let xi = pos[i];
    let ri = radius[i];
    // Work relative to x_i: planes and vertices stay well conditioned.
    let mut poly = Polyhedron::cuboid(container.min - xi, container.max - xi);
    for (n, d, b) in (container.extra)(i) {
        poly.cut(n, d - n.dot(&xi), Tag::Boundary(b), eps);
    }
    let bound = |poly: &Polyhedron| {
        let rho2 = poly.max_dist2(&Vec3::zeros());
        rho2.sqrt() + (rho2 + r_max * r_max - ri * ri).max(0.0).sqrt()
    };
    let mut searched = 0.0;
    let mut s = 4.0 * r_max.max(eps);
    loop {
        let need = bound(&poly);
        let near = grid.near(pos, &xi, s.min(need), i);
        for &(d2, j) in &near {
            if d2 <= searched * searched {
                continue;
            }
            let dist = d2.sqrt();
            if poly.is_empty() || dist >= bound(&poly) {
                break;
            }
            if dist <= eps {
                continue; // coincident centres: no radical plane
            }
            let n = (pos[j] - xi) / dist;
            let d = (d2 + ri * ri - radius[j] * radius[j]) / (2.0 * dist);
            poly.cut(n, d, Tag::Neighbour(j), eps);
        }
        searched = s.min(need);
        if poly.is_empty() || bound(&poly) <= searched {
            break;
        }
        s *= 2.0;
    }
    let min_area = eps * (container.max - container.min).norm();
    let mut boundaries = 0u32;
    for f in &poly.faces {
        if let Tag::Boundary(b) = f.tag {
            if super::polyhedron::area(&f.verts, &f.n) > min_area {
                boundaries |= 1 << b;
            }
        }
    }
    let volume = poly.volume();
    let shape = (container.keep)(i).then(|| {
        for f in &mut poly.faces {
            for v in &mut f.verts {
                *v += xi;
            }
            f.d += f.n.dot(&xi);
        }
        poly
    });
    Cell {
        volume,
        boundaries,
        shape,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    fn no_extra(_: usize) -> Vec<HalfSpace> {
        Vec::new()
    }
    fn keep_all(_: usize) -> bool {
        true
    }

    fn random_spheres(n: usize, seed: u64) -> (Vec<Vec3>, Vec<f64>) {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
        let pos = (0..n)
            .map(|_| Vec3::new(rng.gen(), rng.gen(), rng.gen()))
            .collect();
        // Radii from 0.01 to 0.06 in a unit box: strongly polydisperse.
        let radius = (0..n).map(|_| rng.gen_range(0.01..0.06)).collect();
        (pos, radius)
    }

    #[test]
    fn cells_of_a_polydisperse_set_fill_the_box_and_hold_the_points_of_least_power() {
        let (pos, radius) = random_spheres(400, 3);
        let c = Container {
            min: Vec3::zeros(),
            max: Vec3::repeat(1.0),
            extra: &no_extra,
            keep: &keep_all,
        };
        let cells = tessellate(&pos, &radius, &c, 1e-12);
        let total: f64 = cells.iter().map(|c| c.volume).sum();
        // Exact tiling: only round-off (1e-12 per vertex) separates the sum from 1.
        assert!((total - 1.0).abs() < 1e-9, "volumes sum to {total}");
        // Every sample point lies in the cell of the sphere of least power (the definition).
        let mut rng = rand_pcg::Pcg64::seed_from_u64(9);
        for _ in 0..2000 {
            let x = Vec3::new(rng.gen(), rng.gen(), rng.gen());
            let power = |j: usize| (x - pos[j]).norm_squared() - radius[j] * radius[j];
            let best = (0..pos.len())
                .min_by(|&a, &b| power(a).total_cmp(&power(b)))
                .unwrap();
            let shape = cells[best].shape.as_ref().unwrap();
            assert!(shape.contains(&x, 1e-9), "{x:?} not in the cell of {best}");
        }
    }

    #[test]
    fn two_unequal_spheres_split_the_box_at_their_radical_plane() {
        // Spheres at x = 0.25 and 0.75 (D = 0.5), radii 0.2 and 0.1: the plane lies at
        // x = 0.25 + (0.25 + 0.04 - 0.01) / 1.0 = 0.53, not at the bisector 0.5.
        let pos = vec![Vec3::new(0.25, 0.5, 0.5), Vec3::new(0.75, 0.5, 0.5)];
        let c = Container {
            min: Vec3::zeros(),
            max: Vec3::repeat(1.0),
            extra: &no_extra,
            keep: &keep_all,
        };
        let cells = tessellate(&pos, &[0.2, 0.1], &c, 1e-12);
        assert!(
            (cells[0].volume - 0.53).abs() < 1e-13,
            "{}",
            cells[0].volume
        );
        assert!((cells[1].volume - 0.47).abs() < 1e-13);
        // Both touch the box on five faces.
        assert_eq!(cells[0].boundaries, 0b111101);
        assert_eq!(cells[1].boundaries, 0b111110);
    }
}
