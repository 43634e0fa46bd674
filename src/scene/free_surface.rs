//! How far the particles raise the free surface of a two-phase scene, for `bridge check`.
//!
//! Every particle that ends up under water displaces its own volume of it. The fluid
//! starts at the void fraction of the initial particles with the water fraction set by
//! `fluid.water_level`, so initial particles below the level displace nothing more; the
//! poured ones and the initial ones above the level can all end up submerged. Spread over
//! the domain's cross-section A, their volume V lifts the surface by at most V / A (less
//! where particles stay above the water or leave the domain). Water in the top cell can
//! leave through an open top whenever the flow there points up (interFoam's inletOutlet
//! then lets air back in), so the surface should stay a cell below an open top: the
//! headroom needed above `water_level` is V / A plus one cell height.

use super::format::{BoundaryName, Scene};

/// The rise of the free surface and the headroom it needs.
#[derive(Clone, Debug, PartialEq)]
pub struct SurfaceRise {
    /// Volume of the particles that can end up under water (m^3).
    pub displaced: f64,
    /// Horizontal cross-section of the domain (m^2).
    pub area: f64,
    /// displaced / area (m).
    pub rise: f64,
    pub level: f64,
    /// The top of the domain less the water level (m).
    pub headroom: f64,
    /// rise + one cell height (m).
    pub needed: f64,
    pub top_open: bool,
}

/// Mean particle volume of a pour's size distribution (the number distribution: by-mass
/// points are drawn with probability (d_min / d)^3, see `dem::insertion`), for points
/// (d, F) with d uniform between consecutive points.
pub fn mean_volume(diameter: Option<f64>, points: Option<&[[f64; 2]]>, by_mass: bool) -> f64 {
    let v = |d: f64| std::f64::consts::PI / 6.0 * d * d * d;
    if let Some(d) = diameter {
        return v(d);
    }
    let Some(p) = points else { return 0.0 };
    // Integrals over the segments of d^3 dF (number) or of d^-3 dF (mass).
    let (mut m3, mut inv3) = (0.0, 0.0);
    for w in p.windows(2) {
        let ([d0, f0], [d1, f1]) = (w[0], w[1]);
        let df = f1 - f0;
        if df <= 0.0 {
            continue;
        }
        if d1 > d0 {
            m3 += df * (d1.powi(4) - d0.powi(4)) / (4.0 * (d1 - d0));
            inv3 += df * (d0.powi(-2) - d1.powi(-2)) / (2.0 * (d1 - d0));
        } else {
            m3 += df * d0.powi(3);
            inv3 += df * d0.powi(-3);
        }
    }
    let mean_d3 = if by_mass { 1.0 / inv3 } else { m3 };
    std::f64::consts::PI / 6.0 * mean_d3
}

/// None without a water level (one phase, or no water).
pub fn rise(scene: &Scene) -> Option<SurfaceRise> {
    let f = scene.fluid.as_ref()?;
    let level = f.water_level?;
    let d = &scene.domain;
    let area = (d.max[0] - d.min[0]) * (d.max[1] - d.min[1]);
    let above: f64 = scene
        .particles
        .iter()
        .filter(|p| p.position[2] > level)
        .map(|p| std::f64::consts::PI / 6.0 * p.diameter.powi(3))
        .sum();
    let poured = scene.pour.as_ref().map_or(0.0, |p| {
        let by_mass = p.distribution_basis == super::format::DistributionBasis::Mass;
        let points = p.size_distribution.as_deref();
        p.count as f64 * mean_volume(p.diameter, points, by_mass)
    });
    let displaced = above + poured;
    let rise = displaced / area;
    let hz = (d.max[2] - d.min[2]) / f.cells[2].max(1) as f64;
    Some(SurfaceRise {
        displaced,
        area,
        rise,
        level: level + rise,
        headroom: d.max[2] - level,
        needed: rise + hz,
        top_open: f.boundaries.zmax == BoundaryName::Open,
    })
}

/// The warnings of `bridge check`: water reaching an open top, or touching an open side
/// or bottom face.
pub fn warnings(scene: &Scene) -> Vec<String> {
    let mut out = Vec::new();
    let (Some(f), Some(r)) = (&scene.fluid, rise(scene)) else {
        return out;
    };
    let level0 = r.level - r.rise;
    if r.top_open && r.needed > r.headroom {
        out.push(format!(
            "the particles that can end up under water ({:.3e} m^3) raise the free surface by up to {:.2} mm over the {:.3e} m^2 cross-section, from fluid.water_level = {:.4} m to {:.4} m: within a cell of the open top at {:.4} m, so water will leave through it (fluid.csv's water_outflow counts it). Headroom needed: {:.2} mm (rise + one cell), available {:.2} mm: raise domain.max[2] to {:.4} m or lower fluid.water_level to {:.4} m",
            r.displaced,
            1e3 * r.rise,
            r.area,
            level0,
            r.level,
            scene.domain.max[2],
            1e3 * r.needed,
            1e3 * r.headroom,
            level0 + r.needed,
            scene.domain.max[2] - r.needed
        ));
    }
    let names = ["xmin", "xmax", "ymin", "ymax", "zmin"];
    for (k, b) in f.boundaries.faces()[..5].iter().enumerate() {
        if *b == BoundaryName::Open && level0 > scene.domain.min[2] {
            out.push(format!(
                "the water touches the open {} face from the start: it can leave there, and what enters is air (inletOutlet, as in interFoam)",
                names[k]
            ));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_volume_of_distributions() {
        let v = |d: f64| std::f64::consts::PI / 6.0 * d * d * d;
        assert_eq!(mean_volume(Some(2e-3), None, false), v(2e-3));
        // Uniform number distribution on [1, 3] mm: E[d^3] = (3^4 - 1) / (4 * 2) mm^3 = 10.
        let p = [[1e-3, 0.0], [3e-3, 1.0]];
        let m = mean_volume(None, Some(&p), false);
        assert!((m / (std::f64::consts::PI / 6.0 * 10e-9) - 1.0).abs() < 1e-12);
        // Uniform mass distribution on [1, 3] mm: number density ~ 1/d^3, so E[d^3] =
        // 1 / mean(d^-3 under mass) = 1 / ((1 - 1/9) / (2 * 2)) mm^3 = 4.5 mm^3.
        let m = mean_volume(None, Some(&p), true);
        assert!((m / (std::f64::consts::PI / 6.0 * 4.5e-9) - 1.0).abs() < 1e-12);
    }
}
