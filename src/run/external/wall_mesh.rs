//! The scene's walls that LIGGGHTS has no exact primitive for, as triangle meshes, and how
//! far each mesh lies from its exact surface.
//!
//! LIGGGHTS' primitives are exact only for infinite planes normal to x, y or z (a `plane`
//! wall so oriented and the faces of a `domain` wall stay primitives). Its cylinder primitive
//! is infinitely long, so every bounded wall goes to it as an STL mesh (`fix mesh/surface`):
//! `cylinder`, `cone`, `ring` and `disc`, along any axis, and a `plane` with an oblique
//! normal (its polygon inside the domain).
//!
//! A surface of revolution is the native solver's body (native-solver/src/dem/walls/
//! axisymmetric.rs): the profile segment from (rho0, zeta0) to (rho1, zeta1) swept round the
//! axis, open at its ends, two-sided, rims included. The mesh has N segments round, with its
//! vertices on the exact circles (an inscribed polygon) and the profile cut into rows. Its
//! rims are boundary edges, which LIGGGHTS treats as contact edges, so a particle touches the
//! rim as it touches the exact rim. The largest distance between the mesh and the exact
//! surface is r_max (1 - cos(pi/N)), at the facet centres of the widest circle, and facet
//! normals are within pi/N of the exact normal; [`super::mesh_deviation`] measures the
//! distance on the generated mesh.
//!
//! N is the smallest count that keeps that distance within [`ERROR_FRACTION`] of the smallest
//! particle radius (at least [`MIN_SEGMENTS`]), and no more, because LIGGGHTS 3.8 counts one
//! contact per triangle: a particle over one facet whose contact patch reaches the edge the
//! neighbouring facet owns (LIGGGHTS gives each shared edge to one of its two triangles) gets
//! a second contact from that neighbour, from either side of the wall. The patch reaches
//! sqrt(2 r delta)/R round the axis for an overlap delta, so the share of facet width where
//! this happens grows with N; docs/scene-format.md gives the measured effect.
//!
//! About 430 lines, 55 of them tests (the facet-count bound, rows of tall walls, oblique
//! planes): every wall kind's mesh in one place, as LIGGGHTS reads them.

use std::f64::consts::PI;
use std::fmt::Write as _;

use native_solver::dem::walls::{Axisymmetric, Plane, WallGeometry};
use native_solver::Vec3;

use super::error::SceneError;
use crate::scene::format::{Scene, WallSpec};

/// Largest distance between a mesh and its exact surface, as a fraction of the smallest
/// particle radius.
pub const ERROR_FRACTION: f64 = 0.01;
/// Fewest segments round: facet normals within pi/36 = 5 degrees of the exact normal.
pub const MIN_SEGMENTS: usize = 36;
/// Most segments round: neighbouring facets 0.5 degree apart. LIGGGHTS takes facets within
/// 0.26 degree of each other as coplanar (their shared edge is then no contact edge) and
/// rejects triangles with an angle below that.
pub const MAX_SEGMENTS: usize = 720;
/// Longest over shortest side of a lateral quad (rows keep tall surfaces within it).
const MAX_ASPECT: f64 = 20.0;
/// Smallest triangle angle LIGGGHTS accepts with a margin (it rejects 0.26 degree).
const MIN_ANGLE_DEG: f64 = 0.3;
/// Most triangles in one wall's mesh.
const MAX_TRIANGLES: usize = 200_000;

/// One wall as a mesh.
#[derive(Clone, Debug)]
pub struct MeshWall {
    /// Index of the wall in the scene's `walls`.
    pub source: usize,
    pub kind: &'static str,
    /// Segments round (0 for a plane's polygon).
    pub segments: usize,
    pub rows: usize,
    pub triangles: Vec<[Vec3; 3]>,
    /// The exact surface (the native solver's wall).
    pub exact: WallGeometry,
}

impl MeshWall {
    /// ASCII STL.
    pub fn stl(&self) -> String {
        let mut s = String::from("solid bridge\n");
        for [a, b, c] in &self.triangles {
            let n = (b - a).cross(&(c - a));
            let n = if n.norm() > 0.0 { n.normalize() } else { n };
            let _ = writeln!(
                s,
                " facet normal {:e} {:e} {:e}\n  outer loop",
                n.x, n.y, n.z
            );
            for p in [a, b, c] {
                let _ = writeln!(s, "   vertex {:e} {:e} {:e}", p.x, p.y, p.z);
            }
            s.push_str("  endloop\n endfacet\n");
        }
        s.push_str("endsolid bridge\n");
        s
    }
}

fn v3(a: &[f64; 3]) -> Vec3 {
    Vec3::new(a[0], a[1], a[2])
}

/// The axis (0, 1, 2) of a vector along x, y or z.
pub fn axis_of(v: &[f64; 3]) -> Option<usize> {
    let n = v3(v);
    let len = n.norm();
    (0..3).find(|&k| len > 0.0 && (n[k].abs() - len).abs() <= 1e-12 * len)
}

/// Unit vectors (u, w) completing the unit vector `a` to an orthonormal basis.
pub fn basis(a: Vec3) -> (Vec3, Vec3) {
    let t = if a.x.abs() < 0.9 {
        Vec3::x()
    } else {
        Vec3::y()
    };
    let u = a.cross(&t).normalize();
    (u, a.cross(&u))
}

/// The smallest particle radius of the scene (initial particles and the pour).
pub fn smallest_radius(scene: &Scene) -> Option<f64> {
    let pour = scene.pour.iter().flat_map(|p| {
        p.diameter
            .into_iter()
            .chain(p.size_distribution.iter().flatten().map(|r| r[0]))
    });
    scene
        .particles
        .iter()
        .map(|p| p.diameter)
        .chain(pour)
        .filter(|d| *d > 0.0)
        .map(|d| 0.5 * d)
        .reduce(f64::min)
}

/// Segments round a surface of revolution of largest radius `r_max` and profile length
/// `slant`, for particles of smallest radius `r_min`.
pub fn segments(r_max: f64, slant: f64, r_min: Option<f64>) -> usize {
    let mut n = MIN_SEGMENTS as f64;
    if let Some(rp) = r_min {
        // r_max (1 - cos(pi/N)) <= ERROR_FRACTION rp.
        let c = 1.0 - ERROR_FRACTION * rp / r_max;
        if c > -1.0 && c < 1.0 {
            n = n.max(PI / c.acos());
        }
    }
    if slant > 0.0 {
        // The chord 2 pi r_max / N within MAX_ASPECT profile lengths.
        n = n.max(2.0 * PI * r_max / (MAX_ASPECT * slant));
    }
    (n.ceil() as usize).min(MAX_SEGMENTS)
}

/// The meshes of the scene's walls that go to LIGGGHTS as meshes, in scene order.
pub fn build(scene: &Scene) -> Result<Vec<MeshWall>, SceneError> {
    let r_min = smallest_radius(scene);
    let lo = v3(&scene.domain.min);
    let hi = v3(&scene.domain.max);
    let mut out = Vec::new();
    for (k, w) in scene.walls.iter().enumerate() {
        let revolution = |kind, c: &[f64; 3], a: &[f64; 3], p0: [f64; 2], p1: [f64; 2]| {
            let exact = Axisymmetric::new(v3(c), v3(a), p0, p1);
            revolution_mesh(k, kind, exact, r_min)
        };
        let mesh = match w {
            WallSpec::Domain { .. } => None,
            WallSpec::Plane { point, normal, .. } => match axis_of(normal) {
                Some(_) => None,
                None => Some(plane_mesh(k, v3(point), v3(normal), lo, hi)?),
            },
            WallSpec::Cylinder {
                center,
                axis,
                radius,
                height,
                ..
            } => Some(revolution(
                "cylinder",
                center,
                axis,
                [*radius, 0.0],
                [*radius, *height],
            )),
            WallSpec::Ring {
                center,
                axis,
                radius,
                height,
                ..
            } => Some(revolution(
                "ring",
                center,
                axis,
                [*radius, 0.0],
                [*radius, *height],
            )),
            WallSpec::Cone {
                center,
                axis,
                radius_bottom,
                radius_top,
                height,
                ..
            } => Some(revolution(
                "cone",
                center,
                axis,
                [*radius_bottom, 0.0],
                [*radius_top, *height],
            )),
            WallSpec::Disc {
                center,
                normal,
                radius,
                ..
            } => Some(revolution(
                "disc",
                center,
                normal,
                [0.0, 0.0],
                [*radius, 0.0],
            )),
        };
        if let Some(m) = mesh {
            check_mesh(&m, lo, hi)?;
            out.push(m);
        }
    }
    Ok(out)
}

/// The profile from `exact.a` to `exact.b` swept round the axis.
pub(super) fn revolution_mesh(
    source: usize,
    kind: &'static str,
    exact: Axisymmetric,
    r_min: Option<f64>,
) -> MeshWall {
    let ([r0, z0], [r1, z1]) = (exact.a, exact.b);
    let slant = (r1 - r0).hypot(z1 - z0);
    let r_max = r0.max(r1);
    let n = segments(r_max, slant, r_min);
    let chord = |r: f64| 2.0 * r * (PI / n as f64).sin();
    let r_small = if r0.min(r1) > 0.0 { r0.min(r1) } else { r_max };
    let rows = if chord(r_small) > 0.0 {
        ((slant / (MAX_ASPECT * chord(r_small))).ceil() as usize).max(1)
    } else {
        1
    };
    let (u, w) = basis(exact.axis);
    let at = |j: usize, k: usize| {
        let s = j as f64 / rows as f64;
        let (r, z) = (r0 + s * (r1 - r0), z0 + s * (z1 - z0));
        let t = 2.0 * PI * (k % n) as f64 / n as f64;
        exact.origin + z * exact.axis + r * (t.cos() * u + t.sin() * w)
    };
    let radius = |j: usize| r0 + (j as f64 / rows as f64) * (r1 - r0);
    let mut triangles = Vec::with_capacity(2 * n * rows);
    for j in 0..rows {
        for k in 0..n {
            let (p0, p1, q0, q1) = (at(j, k), at(j, k + 1), at(j + 1, k), at(j + 1, k + 1));
            if radius(j) > 0.0 {
                triangles.push([p0, p1, q1]);
            }
            if radius(j + 1) > 0.0 {
                triangles.push([p0, q1, q0]);
            }
        }
    }
    MeshWall {
        source,
        kind,
        segments: n,
        rows,
        triangles,
        exact: WallGeometry::Axisymmetric(exact),
    }
}

/// An oblique plane's polygon inside the domain box, as a fan from its centroid.
fn plane_mesh(
    source: usize,
    point: Vec3,
    normal: Vec3,
    lo: Vec3,
    hi: Vec3,
) -> Result<MeshWall, SceneError> {
    let n = normal.normalize();
    let f = |p: Vec3| (p - point).dot(&n);
    let corner = |i: usize| {
        Vec3::new(
            if i & 1 == 0 { lo.x } else { hi.x },
            if i & 2 == 0 { lo.y } else { hi.y },
            if i & 4 == 0 { lo.z } else { hi.z },
        )
    };
    // Where the plane crosses the box's 12 edges (corners differing in one bit).
    let mut pts: Vec<Vec3> = Vec::new();
    for i in 0..8usize {
        for bit in [1usize, 2, 4] {
            let j = i | bit;
            if j == i {
                continue;
            }
            let (a, b) = (corner(i), corner(j));
            let (fa, fb) = (f(a), f(b));
            if (fa <= 0.0 && fb >= 0.0) || (fa >= 0.0 && fb <= 0.0) {
                let t = if fa == fb { 0.0 } else { fa / (fa - fb) };
                pts.push(a + t * (b - a));
            }
        }
    }
    let size = (hi - lo).norm();
    // Merge crossings closer than 1e-6 of the box (a plane through a corner).
    let mut poly: Vec<Vec3> = Vec::new();
    for p in pts {
        if poly.iter().all(|q| (p - q).norm() > 1e-6 * size) {
            poly.push(p);
        }
    }
    if poly.len() < 3 {
        return Err(SceneError::PlaneOutside(source));
    }
    let c = poly.iter().fold(Vec3::zeros(), |s, p| s + p) / poly.len() as f64;
    let (u, w) = basis(n);
    poly.sort_by(|a, b| {
        let ta = (a - c).dot(&w).atan2((a - c).dot(&u));
        let tb = (b - c).dot(&w).atan2((b - c).dot(&u));
        ta.total_cmp(&tb)
    });
    let triangles = (0..poly.len())
        .map(|i| [c, poly[i], poly[(i + 1) % poly.len()]])
        .collect();
    Ok(MeshWall {
        source,
        kind: "plane",
        segments: 0,
        rows: 1,
        triangles,
        exact: WallGeometry::Plane(Plane::new(point, n)),
    })
}

/// A mesh LIGGGHTS takes: inside the domain box (it drops elements outside its box and stops),
/// no triangle thinner than [`MIN_ANGLE_DEG`], at most [`MAX_TRIANGLES`].
fn check_mesh(m: &MeshWall, lo: Vec3, hi: Vec3) -> Result<(), SceneError> {
    let (wall, kind) = (m.source, m.kind);
    if m.triangles.len() > MAX_TRIANGLES {
        return Err(SceneError::TooManyTriangles {
            wall,
            kind,
            triangles: m.triangles.len(),
            max: MAX_TRIANGLES,
        });
    }
    let tol = 1e-9 * (hi - lo).norm();
    for ax in 0..3 {
        let (mut a, mut b) = (f64::INFINITY, f64::NEG_INFINITY);
        for p in m.triangles.iter().flatten() {
            a = a.min(p[ax]);
            b = b.max(p[ax]);
        }
        if a < lo[ax] - tol || b > hi[ax] + tol {
            return Err(SceneError::MeshOutside {
                wall,
                kind,
                axis: ["x", "y", "z"][ax],
                from: a,
                to: b,
                lo: lo[ax],
                hi: hi[ax],
            });
        }
    }
    let min_cos = (MIN_ANGLE_DEG.to_radians()).cos();
    for t in &m.triangles {
        for i in 0..3 {
            let (a, b, c) = (t[i], t[(i + 1) % 3], t[(i + 2) % 3]);
            let cos = (b - a).normalize().dot(&(c - a).normalize());
            if cos > min_cos {
                return Err(SceneError::ThinTriangle {
                    wall,
                    kind,
                    min_deg: MIN_ANGLE_DEG,
                });
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::super::mesh_deviation::deviation;
    use super::*;

    fn revolution(a: [f64; 2], b: [f64; 2], r_min: f64) -> MeshWall {
        let ex = Axisymmetric::new(Vec3::new(0.01, -0.02, 0.03), Vec3::new(1.0, 2.0, 2.0), a, b);
        revolution_mesh(0, "test", ex, Some(r_min))
    }

    #[test]
    fn segment_count_follows_the_error_bound() {
        // 20 mm disc, 1 mm particles: pi/acos(1 - 0.01/20) = 99.3.
        assert_eq!(segments(0.02, 0.02, Some(0.001)), 100);
        // 2 mm ring, 1 mm particles: pi/acos(1 - 0.01/2) = 31.4, below the minimum.
        assert_eq!(segments(0.002, 0.002, Some(0.001)), MIN_SEGMENTS);
        // 0.5 m cylinder, 1 mm particles: pi/acos(1 - 2e-5) = 496.7.
        assert_eq!(segments(0.5, 0.1, Some(0.001)), 497);
        assert_eq!(segments(5.0, 1.0, Some(0.001)), MAX_SEGMENTS);
    }

    #[test]
    fn tall_walls_are_cut_into_rows() {
        let m = revolution([0.005, 0.0], [0.005, 0.2], 0.001);
        // N = pi/acos(1 - 0.01/5) = 49.6 -> 50; chord 2 * 5 mm * sin(pi/50) = 0.6279 mm;
        // 200 mm / (20 * 0.6279 mm) = 15.9.
        assert_eq!((m.segments, m.rows), (50, 16));
        assert_eq!(m.triangles.len(), 2 * 50 * 16);
        check_mesh(&m, Vec3::repeat(-1.0), Vec3::repeat(1.0)).unwrap();
    }

    #[test]
    fn oblique_plane_is_its_polygon_in_the_box() {
        let (lo, hi) = (Vec3::zeros(), Vec3::new(0.02, 0.01, 0.03));
        let m = plane_mesh(
            3,
            Vec3::new(0.0, 0.0, 0.01),
            Vec3::new(-1.0, 0.0, 2.0),
            lo,
            hi,
        )
        .unwrap();
        // A plane through two opposite edges' worth of the box: a quadrilateral.
        assert_eq!(m.triangles.len(), 4);
        assert!(deviation(&m) < 1e-17);
        let area: f64 = m
            .triangles
            .iter()
            .map(|[a, b, c]| 0.5 * (b - a).cross(&(c - a)).norm())
            .sum();
        // It spans x 0..0.02 (z = 0.01 + x/2) and y 0..0.01: 0.02 * sqrt(1.25) * 0.01.
        assert!((area / (0.02 * 1.25f64.sqrt() * 0.01) - 1.0).abs() < 1e-12);
        check_mesh(&m, lo, hi).unwrap();
    }
}
