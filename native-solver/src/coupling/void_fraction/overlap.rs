//! Exact volume of a sphere inside an axis-aligned box, in closed form.
//!
//! With the sphere's centre at the origin, let `beyond(a, b, c)` be the volume of the ball
//! with x > a, y > b and z > c. A box [x0, x1] x [y0, y1] x [z0, z1] holds the
//! inclusion-exclusion sum of `beyond` over its eight corners (sign + where an even number
//! of upper bounds is taken), and coordinates beyond the sphere may be clamped to [-R, R].
//!
//! Negative bounds reflect away: the volume with x > -a is the volume of the y, z
//! quadrant-wedge less the volume with x > a, and a wedge with y > -b is the spherical
//! cap z > c less the wedge with y > b. That leaves the octant piece with a, b, c >= 0,
//! the integral over x in [a, xm] (xm^2 = R^2 - b^2 - c^2) of the area of the slice disc,
//! radius rho (rho^2 = R^2 - x^2), with y > b and z > c:
//!
//!   A(x) = rho^2 pi / 4 - g_c(x) - g_b(x) + b c,
//!   g_c(x) = rho^2 asin(c / rho) / 2 + c sqrt(rho^2 - c^2) / 2.
//!
//! Integrating g_c by parts (the remaining integrand is rational in x over
//! sqrt(R^2 - c^2 - x^2)) gives, with s_c = sqrt(R^2 - c^2 - x^2),
//!
//!   G_c(x) = (R^2 x - x^3 / 3) atan2(c, s_c) / 2 + c (3 R^2 - c^2) atan2(x, s_c) / 6
//!            + c x s_c / 3 - R^3 atan2(x c, R s_c) / 3,
//!
//! so the octant piece is F(xm) - F(a) with
//!
//!   F(x) = (R^2 x - x^3 / 3) pi / 4 - G_c(x) - G_b(x) + b c x.
//!
//! Every inverse sine is written as an `atan2`, which stays well conditioned
//! where the slice meets a corner (asin near 1 would lose half the digits); at x = xm,
//! s_c = b and s_b = c exactly. The tests check the result against an 80-point
//! Gauss-Legendre quadrature of the slice areas (`overlap_quadrature`) to 1e-13 of the
//! sphere's volume, and the cap formula, halves and eighths exactly.

use std::f64::consts::PI;

/// Volume of the ball of radius r centred at the origin with z > c (a spherical cap).
#[inline]
fn cap(r: f64, c: f64) -> f64 {
    if c >= r {
        0.0
    } else if c <= -r {
        4.0 / 3.0 * PI * r * r * r
    } else {
        PI * (r - c) * (r - c) * (2.0 * r + c) / 3.0
    }
}

/// G_c of the module doc at abscissa x, with s = sqrt(R^2 - c^2 - x^2) given.
#[inline]
fn g(r: f64, x: f64, c: f64, s: f64) -> f64 {
    0.5 * (r * r * x - x * x * x / 3.0) * c.atan2(s)
        + c * (3.0 * r * r - c * c) / 6.0 * x.atan2(s)
        + c * x * s / 3.0
        - r * r * r / 3.0 * (x * c).atan2(r * s)
}

/// Volume of the ball with x > a, y > b, z > c, for a, b, c >= 0.
fn octant(r: f64, a: f64, b: f64, c: f64) -> f64 {
    let xm2 = r * r - b * b - c * c;
    if a * a >= xm2 {
        return 0.0;
    }
    let xm = xm2.sqrt();
    let f = |x: f64, sc: f64, sb: f64| {
        (r * r * x - x * x * x / 3.0) * (0.25 * PI) - g(r, x, c, sc) - g(r, x, b, sb) + b * c * x
    };
    let at_a = if a == 0.0 {
        0.0 // every term of F vanishes at x = 0
    } else {
        f(
            a,
            (r * r - a * a - c * c).max(0.0).sqrt(),
            (r * r - a * a - b * b).max(0.0).sqrt(),
        )
    };
    f(xm, b, c) - at_a
}

/// Volume of the ball with y > b and z > c (a wedge along x), any signs.
fn wedge(r: f64, b: f64, c: f64) -> f64 {
    if b < 0.0 {
        cap(r, c) - wedge(r, -b, c)
    } else if c < 0.0 {
        cap(r, b) - wedge(r, b, -c)
    } else {
        2.0 * octant(r, 0.0, b, c)
    }
}

/// Volume of the ball of radius r centred at the origin with x > a, y > b and z > c, for
/// a, b, c in [-r, r].
pub(crate) fn beyond(r: f64, a: f64, b: f64, c: f64) -> f64 {
    if a >= r || b >= r || c >= r {
        0.0
    } else if a <= -r {
        if b <= -r {
            cap(r, c)
        } else if c <= -r {
            cap(r, b)
        } else {
            wedge(r, b, c)
        }
    } else if a < 0.0 {
        wedge(r, b, c) - beyond(r, -a, b, c)
    } else if b < 0.0 {
        wedge(r, a, c) - beyond(r, a, -b, c)
    } else if c < 0.0 {
        wedge(r, a, b) - beyond(r, a, b, -c)
    } else {
        octant(r, a, b, c)
    }
}

/// The box's volume from `beyond` at its corners, `w[i][j][k]` at (x_i, y_j, z_k) with
/// index 0 the lower and 1 the upper bound: one fixed order of summation, so that a cell
/// computed alone and the same cell in a table of shared corners agree to the last bit.
#[inline]
pub(crate) fn from_corners(w: [[[f64; 2]; 2]; 2]) -> f64 {
    ((w[0][0][0] - w[1][0][0]) - (w[0][1][0] - w[1][1][0]))
        - ((w[0][0][1] - w[1][0][1]) - (w[0][1][1] - w[1][1][1]))
}

/// Whether the sphere (centre at the origin) reaches into the box at all: the box's
/// nearest point lies inside. A box it does not reach holds exactly nothing, which the
/// corner sum would give only to round-off.
#[inline]
pub(crate) fn reaches(r: f64, lo: [f64; 3], hi: [f64; 3]) -> bool {
    let d2: f64 = (0..3)
        .map(|a| {
            let d = lo[a].max(0.0) + (-hi[a]).max(0.0);
            d * d
        })
        .sum();
    d2 < r * r && (0..3).all(|a| lo[a] < hi[a])
}

/// Volume of the sphere (centre `c`, radius `r`) inside the box [lo, hi].
pub fn sphere_box_volume(c: [f64; 3], r: f64, lo: [f64; 3], hi: [f64; 3]) -> f64 {
    let rel = |v: f64, a: usize| (v - c[a]).clamp(-r, r);
    let lo = [rel(lo[0], 0), rel(lo[1], 1), rel(lo[2], 2)];
    let hi = [rel(hi[0], 0), rel(hi[1], 1), rel(hi[2], 2)];
    if !reaches(r, lo, hi) {
        return 0.0;
    }
    if lo == [-r; 3] && hi == [r; 3] {
        return 4.0 / 3.0 * PI * r * r * r;
    }
    let (x, y, z) = ([lo[0], hi[0]], [lo[1], hi[1]], [lo[2], hi[2]]);
    let mut w = [[[0.0; 2]; 2]; 2];
    for (i, wi) in w.iter_mut().enumerate() {
        for (j, wij) in wi.iter_mut().enumerate() {
            for (k, wijk) in wij.iter_mut().enumerate() {
                *wijk = beyond(r, x[i], y[j], z[k]);
            }
        }
    }
    from_corners(w).max(0.0)
}

#[cfg(test)]
mod tests {
    use super::super::overlap_quadrature::sphere_box_volume_quadrature;
    use super::*;

    #[test]
    fn whole_halves_eighths_and_caps() {
        let r = 0.5;
        let v = 4.0 / 3.0 * PI * r * r * r;
        let c = [0.1, 0.2, 0.3];
        let whole = sphere_box_volume(c, r, [-5.0; 3], [5.0; 3]);
        assert_eq!(whole, v);
        // Symmetry gives these exactly; the closed form rounds at about 1e-16 of v.
        let half = sphere_box_volume(c, r, [0.1, -5.0, -5.0], [5.0, 5.0, 5.0]);
        assert!((half - 0.5 * v).abs() < 1e-14 * v, "{half}");
        let eighth = sphere_box_volume(c, r, [0.1, 0.2, 0.3], [5.0, 5.0, 5.0]);
        assert!((eighth - v / 8.0).abs() < 1e-14 * v, "{eighth}");
        // A single cut: pi h^2 (3R - h) / 3.
        let h = 0.5 - 0.17;
        let cap = PI * h * h * (3.0 * r - h) / 3.0;
        let one = sphere_box_volume(c, r, [-5.0, -5.0, 0.47], [5.0; 3]);
        assert!((one - cap).abs() < 1e-14 * v, "{one} {cap}");
        // A box the sphere's bounding box reaches but the sphere does not.
        assert_eq!(sphere_box_volume(c, r, [0.5, 0.6, 0.7], [1.0; 3]), 0.0);
    }

    #[test]
    fn agrees_with_the_quadrature_on_random_boxes() {
        // A fixed linear congruential sequence: boxes of every shape and position against
        // the sphere, across faces, edges and corners, and wholly inside or outside.
        let mut seed: u64 = 0x9e37_79b9_7f4a_7c15;
        let mut uniform = |lo: f64, hi: f64| {
            seed = seed
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            lo + (hi - lo) * ((seed >> 11) as f64 / (1u64 << 53) as f64)
        };
        let r = 0.4;
        let v = 4.0 / 3.0 * PI * r * r * r;
        let mut worst: f64 = 0.0;
        for _ in 0..2000 {
            let c = [uniform(-0.3, 1.3), uniform(-0.3, 1.3), uniform(-0.3, 1.3)];
            let lo = [uniform(-0.2, 0.6), uniform(-0.2, 0.6), uniform(-0.2, 0.6)];
            let hi = [
                lo[0] + uniform(0.05, 1.0),
                lo[1] + uniform(0.05, 1.0),
                lo[2] + uniform(0.05, 1.0),
            ];
            let e = sphere_box_volume(c, r, lo, hi) - sphere_box_volume_quadrature(c, r, lo, hi);
            worst = worst.max(e.abs() / v);
        }
        // Both are exact up to round-off: the closed form's terms are of order R^3 and
        // cancel to the piece's volume (about 1e-15 of v); the quadrature's 80 points
        // converge to about 1e-15 of v.
        assert!(
            worst < 1e-13,
            "worst difference {worst:e} of the sphere's volume"
        );
    }
}
