//! How far a wall mesh ([`MeshWall`]) lies from its exact surface, measured on the mesh:
//! `bridge check --external` reports it per wall.

use std::f64::consts::PI;

use native_solver::dem::walls::WallGeometry;
use native_solver::Vec3;

use super::wall_mesh::{basis, MeshWall};

/// The closest point to `p` on the triangle (a, b, c) (Voronoi regions of its vertices,
/// edges and face).
fn closest_on_triangle(p: Vec3, a: Vec3, b: Vec3, c: Vec3) -> Vec3 {
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(&ap), ac.dot(&ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(&bp), ac.dot(&bp));
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + d1 / (d1 - d3) * ab;
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(&cp), ac.dot(&cp));
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + d2 / (d2 - d6) * ac;
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && d4 >= d3 && d5 >= d6 {
        return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
    }
    let s = 1.0 / (va + vb + vc);
    a + (vb * s) * ab + (vc * s) * ac
}

fn distance_to_mesh(p: Vec3, triangles: &[[Vec3; 3]]) -> f64 {
    triangles
        .iter()
        .map(|[a, b, c]| (p - closest_on_triangle(p, *a, *b, *c)).norm())
        .fold(f64::INFINITY, f64::min)
}

/// The largest distance between the mesh and its exact surface (m), both ways: mesh points
/// to the exact surface, and exact surface points to the mesh (for a surface of revolution,
/// over the first sector, which every sector repeats; a plane's polygon is the exact plane
/// inside the domain). Sampled on grids that hold the facet centres and rim midpoints, where
/// the largest distances lie.
pub fn deviation(m: &MeshWall) -> f64 {
    let exact_distance = |p: &Vec3| match &m.exact {
        WallGeometry::Plane(w) => (p - w.point).dot(&w.normal).abs(),
        WallGeometry::Axisymmetric(w) => w.distance(p).0,
    };
    let k = 4;
    let mut worst: f64 = 0.0;
    for [a, b, c] in &m.triangles {
        for i in 0..=k {
            for j in 0..=(k - i) {
                let (s, t) = (i as f64 / k as f64, j as f64 / k as f64);
                let p = a + s * (b - a) + t * (c - a);
                worst = worst.max(exact_distance(&p));
            }
        }
    }
    if let WallGeometry::Axisymmetric(w) = &m.exact {
        let (u, v) = basis(w.axis);
        let sector = 2.0 * PI / m.segments as f64;
        for i in 0..=8 {
            let th = sector * i as f64 / 8.0;
            for j in 0..=16 {
                let s = j as f64 / 16.0;
                let r = w.a[0] + s * (w.b[0] - w.a[0]);
                let z = w.a[1] + s * (w.b[1] - w.a[1]);
                let p = w.origin + z * w.axis + r * (th.cos() * u + th.sin() * v);
                worst = worst.max(distance_to_mesh(p, &m.triangles));
            }
        }
    }
    worst
}

#[cfg(test)]
mod tests {
    use super::super::wall_mesh::{revolution_mesh, ERROR_FRACTION};
    use super::*;
    use native_solver::dem::walls::Axisymmetric;

    fn revolution(a: [f64; 2], b: [f64; 2], r_min: f64) -> MeshWall {
        let ex = Axisymmetric::new(Vec3::new(0.01, -0.02, 0.03), Vec3::new(1.0, 2.0, 2.0), a, b);
        revolution_mesh(0, "test", ex, Some(r_min))
    }

    /// The measured distance is the inscribed polygon's r_max (1 - cos(pi/N)), for every
    /// kind of surface of revolution, on an oblique axis.
    #[test]
    fn deviation_is_the_inscribed_polygon_error() {
        for (a, b) in [
            ([0.01, 0.0], [0.01, 0.02]),   // cylinder
            ([0.004, 0.0], [0.012, 0.02]), // cone widening upwards
            ([0.012, 0.0], [0.0, 0.01]),   // full cone
            ([0.0, 0.0], [0.02, 0.0]),     // disc
        ] {
            let m = revolution(a, b, 0.001);
            let r_max = a[0].max(b[0]);
            let formula = r_max * (1.0 - (PI / m.segments as f64).cos());
            let measured = deviation(&m);
            assert!(
                (measured / formula - 1.0).abs() < 1e-6,
                "{a:?}-{b:?}: measured {measured:e}, formula {formula:e}"
            );
            assert!(formula <= ERROR_FRACTION * 0.001 * (1.0 + 1e-12));
        }
    }

    #[test]
    fn closest_point_regions() {
        let (a, b, c) = (Vec3::zeros(), Vec3::x(), Vec3::y());
        let p = Vec3::new(0.2, 0.3, 1.0);
        assert!((closest_on_triangle(p, a, b, c) - Vec3::new(0.2, 0.3, 0.0)).norm() < 1e-15);
        let p = Vec3::new(2.0, -1.0, 0.5);
        assert!((closest_on_triangle(p, a, b, c) - b).norm() < 1e-15);
        let p = Vec3::new(1.0, 1.0, 0.0);
        assert!((closest_on_triangle(p, a, b, c) - Vec3::new(0.5, 0.5, 0.0)).norm() < 1e-15);
        let p = Vec3::new(0.5, -1.0, 0.0);
        assert!((closest_on_triangle(p, a, b, c) - Vec3::new(0.5, 0.0, 0.0)).norm() < 1e-15);
    }
}
