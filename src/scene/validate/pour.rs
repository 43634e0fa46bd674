//! Checks of the pour: its fields, its size distribution and its region (inside the domain,
//! wider than its largest particle).

use super::super::format::{RegionSpec, Scene, V3};
use super::Checker;

pub(super) fn check(c: &mut Checker) {
    let scene = c.scene;
    let Some(pour) = &scene.pour else { return };
    c.material("pour.material", &pour.material);
    if pour.count == 0 {
        c.err("pour.count", "must be at least 1");
    }
    c.positive("pour.rate", pour.rate);
    c.positive("pour.interval", pour.interval);
    c.non_negative("pour.start", pour.start);
    if pour.max_attempts == 0 {
        c.err("pour.max_attempts", "must be at least 1");
    }
    match (&pour.diameter, &pour.size_distribution) {
        (Some(d), None) => c.positive("pour.diameter", *d),
        (None, Some(points)) => check_distribution(c, points),
        (Some(_), Some(_)) => c.err(
            "pour.diameter",
            "give either diameter or size_distribution, not both",
        ),
        (None, None) => c.err(
            "pour.diameter",
            "a pour needs a diameter or a size_distribution",
        ),
    }
    let dmax = pour
        .diameter
        .or_else(|| {
            pour.size_distribution
                .as_ref()
                .and_then(|p| p.last().map(|x| x[0]))
        })
        .unwrap_or(0.0);
    region(c, &pour.region, dmax);
}

/// The largest particle of the scene, initial or poured (0 with none).
pub(super) fn largest_diameter(scene: &Scene) -> f64 {
    let poured = scene.pour.as_ref().and_then(|p| {
        p.diameter.or_else(|| {
            p.size_distribution
                .as_ref()
                .and_then(|s| s.last().map(|x| x[0]))
        })
    });
    scene
        .particles
        .iter()
        .map(|p| p.diameter)
        .chain(poured)
        .filter(|d| d.is_finite())
        .fold(0.0, f64::max)
}

fn region(c: &mut Checker, region: &RegionSpec, dmax: f64) {
    let scene = c.scene;
    match region {
        RegionSpec::Box { min, max } => {
            for k in 0..3 {
                if max[k] - min[k] < dmax {
                    c.err(
                        format!("pour.region.max[{k}]"),
                        format!(
                            "the region is narrower than the largest particle ({} < {dmax})",
                            max[k] - min[k]
                        ),
                    );
                }
            }
            if !c.inside_domain(min) || !c.inside_domain(max) {
                c.err(
                    "pour.region",
                    format!(
                        "{min:?}..{max:?} must lie inside the domain {:?}..{:?}",
                        scene.domain.min, scene.domain.max
                    ),
                );
            }
        }
        RegionSpec::Cylinder {
            center,
            axis,
            radius,
            height,
        } => {
            c.nonzero_vec("pour.region.axis", axis);
            cylinder_inside(c, center, axis, *radius, *height);
            if 2.0 * radius < dmax {
                c.err(
                    "pour.region.radius",
                    format!(
                        "the region is narrower than the largest particle ({} < {dmax})",
                        2.0 * radius
                    ),
                );
            }
            if *height < dmax {
                c.err(
                    "pour.region.height",
                    format!("the region is lower than the largest particle ({height} < {dmax})"),
                );
            }
        }
    }
}

/// A cylinder region must lie inside the domain: its exact axis-aligned bounds (the end
/// discs, each r sqrt(1 - a_k^2) wide along axis k) within the domain's.
fn cylinder_inside(c: &mut Checker, center: &V3, axis: &V3, radius: f64, height: f64) {
    let n = axis.iter().map(|x| x * x).sum::<f64>().sqrt();
    if !(n > 0.0 && radius > 0.0 && height > 0.0) {
        return; // reported above
    }
    let d = &c.scene.domain;
    for k in 0..3 {
        let a = axis[k] / n;
        let top = center[k] + a * height;
        let half = radius * (1.0 - a * a).max(0.0).sqrt();
        let (lo, hi) = (center[k].min(top) - half, center[k].max(top) + half);
        // Round-off at a face is allowed.
        let slack = 1e-9 * (d.max[k] - d.min[k]).abs();
        if lo < d.min[k] - slack || hi > d.max[k] + slack {
            c.err(
                "pour.region",
                format!(
                    "the cylinder reaches from {lo} to {hi} along axis {k}, outside the domain ({} to {}); the region (center {center:?}, the base; axis {axis:?}, radius {radius}, height {height}) must lie inside it",
                    d.min[k], d.max[k]
                ),
            );
            return;
        }
    }
}

fn check_distribution(c: &mut Checker, points: &[[f64; 2]]) {
    if points.len() < 2 {
        c.err(
            "pour.size_distribution",
            "needs two points at least ([[d_min, 0], ..., [d_max, 1]])",
        );
        return;
    }
    for (k, w) in points.windows(2).enumerate() {
        if w[1][0] <= w[0][0] {
            c.err(
                format!("pour.size_distribution[{}]", k + 1),
                "diameters must increase",
            );
        }
        if w[1][1] < w[0][1] {
            c.err(
                format!("pour.size_distribution[{}]", k + 1),
                "cumulative fractions must not decrease",
            );
        }
    }
    if points[0][0] <= 0.0 {
        c.err("pour.size_distribution[0]", "diameters must be positive");
    }
    if points[0][1] != 0.0 {
        c.err(
            "pour.size_distribution[0]",
            "the first fraction must be 0 (nothing finer)",
        );
    }
    if (points[points.len() - 1][1] - 1.0).abs() > 1e-9 {
        c.err(
            format!("pour.size_distribution[{}]", points.len() - 1),
            "the last fraction must be 1",
        );
    }
}
