//! A convex polyhedron kept as its faces (each a convex polygon with its outward plane and a
//! tag saying what made it), cut by half-spaces. It is what a Laguerre cell is built from
//! ([`super::laguerre`]): start from a box, cut by one radical plane per neighbour.
//!
//! Cutting by the half-space n.x <= d (Sutherland-Hodgman on every face, then the new face
//! made of the points on the plane, ordered by angle round their centroid). Vertices within
//! `eps` of the plane count as on it, so planes through existing vertices and edges (every
//! lattice) add no slivers and no duplicates.
//!
//! Volume: V = sum_f A_f h_f / 3, h_f the distance of face f's plane from an interior point.

use native_solver::Vec3;

/// What a face of a cell lies on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Tag {
    /// The radical plane with this neighbour (index into the tessellated set).
    Neighbour(usize),
    /// A boundary of the container (its number is the caller's).
    Boundary(u8),
}

#[derive(Clone, Debug)]
pub struct Face {
    pub verts: Vec<Vec3>,
    /// Outward unit normal and offset: the face lies on n.x = d.
    pub n: Vec3,
    pub d: f64,
    pub tag: Tag,
}

#[derive(Clone, Debug, Default)]
pub struct Polyhedron {
    pub faces: Vec<Face>,
}

impl Polyhedron {
    /// The box [min, max], its faces tagged Boundary(0..6) in the order -x, +x, -y, +y, -z, +z.
    pub fn cuboid(min: Vec3, max: Vec3) -> Polyhedron {
        let c = |i: usize| {
            Vec3::new(
                if i & 1 == 0 { min.x } else { max.x },
                if i & 2 == 0 { min.y } else { max.y },
                if i & 4 == 0 { min.z } else { max.z },
            )
        };
        // Corner indices of each face, counter-clockwise seen from outside.
        let quads: [([usize; 4], Vec3, f64); 6] = [
            ([0, 4, 6, 2], -Vec3::x(), -min.x),
            ([1, 3, 7, 5], Vec3::x(), max.x),
            ([0, 1, 5, 4], -Vec3::y(), -min.y),
            ([2, 6, 7, 3], Vec3::y(), max.y),
            ([0, 2, 3, 1], -Vec3::z(), -min.z),
            ([4, 5, 7, 6], Vec3::z(), max.z),
        ];
        let faces = quads
            .iter()
            .enumerate()
            .map(|(k, (q, n, d))| Face {
                verts: q.iter().map(|&i| c(i)).collect(),
                n: *n,
                d: *d,
                tag: Tag::Boundary(k as u8),
            })
            .collect();
        Polyhedron { faces }
    }

    pub fn is_empty(&self) -> bool {
        self.faces.is_empty()
    }

    /// Keeps the part with n.x <= d (n a unit vector); the new face gets `tag`. Returns
    /// whether anything was cut away.
    pub fn cut(&mut self, n: Vec3, d: f64, tag: Tag, eps: f64) -> bool {
        let dist = |p: &Vec3| n.dot(p) - d;
        let outside = self
            .faces
            .iter()
            .any(|f| f.verts.iter().any(|p| dist(p) > eps));
        if !outside {
            return false;
        }
        let mut on_plane: Vec<Vec3> = Vec::new();
        let mut faces = Vec::with_capacity(self.faces.len() + 1);
        for f in self.faces.drain(..) {
            let mut kept: Vec<Vec3> = Vec::with_capacity(f.verts.len() + 2);
            let m = f.verts.len();
            for k in 0..m {
                let (a, b) = (f.verts[k], f.verts[(k + 1) % m]);
                let (da, db) = (dist(&a), dist(&b));
                if da <= eps {
                    kept.push(a);
                    if da >= -eps {
                        on_plane.push(a);
                    }
                }
                if (da < -eps && db > eps) || (da > eps && db < -eps) {
                    let p = a + (b - a) * (da / (da - db));
                    kept.push(p);
                    on_plane.push(p);
                }
            }
            dedup_ring(&mut kept, eps);
            if kept.len() >= 3 {
                faces.push(Face { verts: kept, ..f });
            }
        }
        if let Some(verts) = convex_polygon(on_plane, &n, eps) {
            faces.push(Face { verts, n, d, tag });
        }
        self.faces = faces;
        true
    }

    /// Mean of the vertices (an interior point of a convex polyhedron).
    pub fn centroid(&self) -> Vec3 {
        let (mut s, mut k) = (Vec3::zeros(), 0usize);
        for f in &self.faces {
            for p in &f.verts {
                s += p;
                k += 1;
            }
        }
        if k == 0 {
            s
        } else {
            s / k as f64
        }
    }

    pub fn volume(&self) -> f64 {
        let c = self.centroid();
        self.faces
            .iter()
            .map(|f| area(&f.verts, &f.n) * (f.d - f.n.dot(&c)) / 3.0)
            .sum()
    }

    /// The largest squared distance of a vertex from `p`.
    pub fn max_dist2(&self, p: &Vec3) -> f64 {
        self.faces
            .iter()
            .flat_map(|f| f.verts.iter())
            .map(|v| (v - p).norm_squared())
            .fold(0.0, f64::max)
    }

    /// Whether `p` is inside (within eps of every face plane).
    pub fn contains(&self, p: &Vec3, eps: f64) -> bool {
        !self.faces.is_empty() && self.faces.iter().all(|f| f.n.dot(p) - f.d <= eps)
    }

    /// The polygon where the plane n.x = d meets the polyhedron (vertices ordered), if any.
    pub fn section(&self, n: Vec3, d: f64, eps: f64) -> Option<Vec<Vec3>> {
        let mut pts = Vec::new();
        for f in &self.faces {
            let m = f.verts.len();
            for k in 0..m {
                let (a, b) = (f.verts[k], f.verts[(k + 1) % m]);
                let (da, db) = (n.dot(&a) - d, n.dot(&b) - d);
                if da.abs() <= eps {
                    pts.push(a);
                } else if (da < 0.0) != (db < 0.0) && db.abs() > eps {
                    pts.push(a + (b - a) * (da / (da - db)));
                }
            }
        }
        convex_polygon(pts, &n, eps)
    }
}

/// Area of a planar convex polygon with unit normal n.
pub fn area(v: &[Vec3], n: &Vec3) -> f64 {
    let mut s = Vec3::zeros();
    for k in 1..v.len().saturating_sub(1) {
        s += (v[k] - v[0]).cross(&(v[k + 1] - v[0]));
    }
    0.5 * s.dot(n).abs()
}

/// Removes consecutive points closer than eps (also last against first).
fn dedup_ring(v: &mut Vec<Vec3>, eps: f64) {
    v.dedup_by(|a, b| (*a - *b).norm() <= eps);
    while v.len() > 1 && (v[0] - v[v.len() - 1]).norm() <= eps {
        v.pop();
    }
}

/// The points (all on one plane of normal n) as a convex polygon ordered counter-clockwise
/// about n; None when fewer than three distinct points remain.
fn convex_polygon(mut pts: Vec<Vec3>, n: &Vec3, eps: f64) -> Option<Vec<Vec3>> {
    let mut uniq: Vec<Vec3> = Vec::with_capacity(pts.len());
    for p in pts.drain(..) {
        if uniq.iter().all(|q| (p - q).norm() > eps) {
            uniq.push(p);
        }
    }
    if uniq.len() < 3 {
        return None;
    }
    let c = uniq.iter().sum::<Vec3>() / uniq.len() as f64;
    let e1 = native_solver::math::perpendicular(n);
    let e2 = n.cross(&e1);
    uniq.sort_by(|a, b| {
        let (pa, pb) = (a - c, b - c);
        pa.dot(&e2)
            .atan2(pa.dot(&e1))
            .total_cmp(&pb.dot(&e2).atan2(pb.dot(&e1)))
    });
    (area(&uniq, n) > eps * eps).then_some(uniq)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cube_cut_through_its_diagonal_plane_keeps_half_its_volume() {
        let mut p = Polyhedron::cuboid(Vec3::zeros(), Vec3::new(1.0, 1.0, 1.0));
        assert!((p.volume() - 1.0).abs() < 1e-14);
        // x + y <= 1 halves the unit cube (an exact prism).
        let n = Vec3::new(1.0, 1.0, 0.0).normalize();
        assert!(p.cut(n, 1.0 / 2f64.sqrt(), Tag::Neighbour(7), 1e-12));
        assert!((p.volume() - 0.5).abs() < 1e-14, "{}", p.volume());
        assert_eq!(p.faces.len(), 5);
        // A plane through an existing edge cuts nothing away and adds nothing.
        assert!(!p.cut(Vec3::x(), 1.0, Tag::Neighbour(8), 1e-12));
        assert_eq!(p.faces.len(), 5);
        // The corner tetrahedron x + y + z <= 1: volume 1/6.
        let n = Vec3::new(1.0, 1.0, 1.0).normalize();
        p.cut(n, 1.0 / 3f64.sqrt(), Tag::Neighbour(9), 1e-12);
        assert!((p.volume() - 1.0 / 6.0).abs() < 1e-14, "{}", p.volume());
        assert_eq!(p.faces.len(), 4);
        let s = p.section(Vec3::z(), 0.5, 1e-12).unwrap();
        // The section z = 1/2 of that tetrahedron is the triangle x, y >= 0, x + y <= 1/2.
        assert!((area(&s, &Vec3::z()) - 0.125).abs() < 1e-14);
    }

    #[test]
    fn cutting_everything_away_leaves_an_empty_cell() {
        let mut p = Polyhedron::cuboid(Vec3::zeros(), Vec3::new(1.0, 1.0, 1.0));
        p.cut(Vec3::x(), -0.5, Tag::Boundary(9), 1e-12);
        assert!(p.is_empty());
        assert_eq!(p.volume(), 0.0);
    }
}
