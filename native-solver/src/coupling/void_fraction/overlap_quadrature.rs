//! Test reference for [`super::overlap`]: the volume of a sphere inside a box by quadrature
//! (the method bridge used before the closed form). A slice of the sphere at abscissa x is
//! a disc; its area inside the box's (y, z) rectangle has a closed form (circular segments
//! and corner pieces). The integral over x is split at every x where that area stops being
//! analytic (the disc reaching a rectangle edge or corner), and each smooth piece is
//! integrated by 80-point Gauss-Legendre after the substitution x = a + (b - a)(3t^2 - 2t^3),
//! which makes the (x - x*)^(3/2) behaviour at the break points polynomial. With 80 points
//! it agrees with a 100-point rule to about 1e-15 of the sphere's volume (20 points left
//! up to 2e-10 on some boxes).

use std::f64::consts::PI;
use std::sync::OnceLock;

/// Area of the disc of radius r centred at the origin with y > b (a circular segment).
#[inline]
fn segment(r: f64, b: f64) -> f64 {
    if b >= r {
        0.0
    } else if b <= -r {
        PI * r * r
    } else {
        r * r * (b / r).clamp(-1.0, 1.0).acos() - b * (r * r - b * b).max(0.0).sqrt()
    }
}

/// Area of the disc of radius r with y > b and z > c.
fn corner(r: f64, b: f64, c: f64) -> f64 {
    if b < 0.0 {
        return segment(r, c) - corner(r, -b, c);
    }
    if c < 0.0 {
        return segment(r, b) - corner(r, b, -c);
    }
    if b * b + c * c >= r * r {
        return 0.0;
    }
    let y1 = (r * r - c * c).max(0.0).sqrt();
    let sb = (r * r - b * b).max(0.0).sqrt();
    0.5 * r * r * ((y1 / r).clamp(-1.0, 1.0).asin() - (b / r).clamp(-1.0, 1.0).asin())
        - 0.5 * y1 * c
        - 0.5 * b * sb
        + c * b
}

/// Area of the disc of radius r centred at the origin inside [y0, y1] x [z0, z1].
fn disc_rectangle_area(r: f64, y0: f64, y1: f64, z0: f64, z1: f64) -> f64 {
    if r <= 0.0 || y1 <= -r || y0 >= r || z1 <= -r || z0 >= r {
        return 0.0;
    }
    (corner(r, y0, z0) - corner(r, y1, z0) - corner(r, y0, z1) + corner(r, y1, z1)).max(0.0)
}

const ORDER: usize = 80;

/// Gauss-Legendre nodes and weights on [0, 1].
fn gauss() -> &'static [(f64, f64); ORDER] {
    static RULE: OnceLock<[(f64, f64); ORDER]> = OnceLock::new();
    RULE.get_or_init(|| {
        let n = ORDER;
        let mut rule = [(0.0, 0.0); ORDER];
        for (k, slot) in rule.iter_mut().enumerate() {
            // Newton on P_n from the Chebyshev-like initial guess.
            let mut x = (PI * (k as f64 + 0.75) / (n as f64 + 0.5)).cos();
            let mut dp = 0.0;
            for _ in 0..100 {
                let (mut p0, mut p1) = (1.0, x);
                for m in 2..=n {
                    let p2 = ((2 * m - 1) as f64 * x * p1 - (m - 1) as f64 * p0) / m as f64;
                    p0 = p1;
                    p1 = p2;
                }
                dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
                let dx = p1 / dp;
                x -= dx;
                if dx.abs() < 1e-16 {
                    break;
                }
            }
            let w = 2.0 / ((1.0 - x * x) * dp * dp);
            *slot = (0.5 * (1.0 - x), 0.5 * w);
        }
        rule
    })
}

/// Volume of the sphere (centre `c`, radius `r`) inside the box [lo, hi].
pub fn sphere_box_volume_quadrature(c: [f64; 3], r: f64, lo: [f64; 3], hi: [f64; 3]) -> f64 {
    // Coordinates relative to the centre.
    let x0 = (lo[0] - c[0]).max(-r);
    let x1 = (hi[0] - c[0]).min(r);
    if x1 <= x0 {
        return 0.0;
    }
    let (y0, y1) = (lo[1] - c[1], hi[1] - c[1]);
    let (z0, z1) = (lo[2] - c[2], hi[2] - c[2]);
    if y1 <= -r || y0 >= r || z1 <= -r || z0 >= r {
        return 0.0;
    }
    // Box wholly inside the sphere, or sphere wholly inside the box: no integral needed.
    if x0 <= -r && x1 >= r && y0 <= -r && y1 >= r && z0 <= -r && z1 >= r {
        return 4.0 / 3.0 * PI * r * r * r;
    }
    // Break points: |x| where the slice radius equals an edge or corner distance.
    // At most 2 ends, 2 x 8 edge and corner points and 0: on the stack (this runs for
    // every particle and cell it touches at every exchange).
    let mut cuts = [0.0f64; 19];
    cuts[0] = x0;
    cuts[1] = x1;
    let mut len = 2;
    let mut add = |d2: f64| {
        let s2 = r * r - d2;
        if s2 > 0.0 {
            let s = s2.sqrt();
            for x in [-s, s] {
                if x > x0 && x < x1 {
                    cuts[len] = x;
                    len += 1;
                }
            }
        }
    };
    for y in [y0, y1] {
        add(y * y);
        for z in [z0, z1] {
            add(y * y + z * z);
        }
    }
    for z in [z0, z1] {
        add(z * z);
    }
    // Halving at x = 0 (the widest slice) shortens the pieces.
    if x0 < 0.0 && x1 > 0.0 {
        cuts[len] = 0.0;
        len += 1;
    }
    let cuts = &mut cuts[..len];
    cuts.sort_by(|a, b| a.total_cmp(b));
    let rule = gauss();
    let mut v = 0.0;
    for w in cuts.windows(2) {
        let (a, b) = (w[0], w[1]);
        let len = b - a;
        if len <= 0.0 {
            continue;
        }
        let mut s = 0.0;
        for &(t, wt) in rule.iter() {
            let x = a + len * t * t * (3.0 - 2.0 * t);
            let dxdt = 6.0 * len * t * (1.0 - t);
            let rs = (r * r - x * x).max(0.0).sqrt();
            s += wt * dxdt * disc_rectangle_area(rs, y0, y1, z0, z1);
        }
        v += s;
    }
    v
}
