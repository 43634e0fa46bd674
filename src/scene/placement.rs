//! Geometric checks of a scene that parses: what cannot be built in its domain.
//! - an initial particle overlapping a wall, or behind a one-sided plane (the wall's
//!   distance function from the native solver, so both agree on what "inside" means);
//! - a particle larger than the domain, usually a unit slip (2 for 2 mm);
//! - a water level outside the domain;
//! - a pour into a closed box that holds more solid than random close packing allows;
//! - a cell that a particle alone overfills with the `centre` void fraction method.
//!
//! Each error names the field and what would be valid.

use std::f64::consts::PI;

use native_solver::math::Aabb;

use super::error::SceneError;
use super::format::*;
use super::solver::{v3, walls};

/// Random close packing of monosized spheres: no pour packs denser.
const RANDOM_CLOSE_PACKING: f64 = 0.64;

/// Particles larger than the domain: checked with everything else (a unit slip explains
/// the other errors it causes, such as a pour region narrower than its particles).
pub fn sizes(scene: &Scene) -> Vec<SceneError> {
    let mut errors = Vec::new();
    let extent = (0..3)
        .map(|k| scene.domain.max[k] - scene.domain.min[k])
        .fold(f64::INFINITY, f64::min);
    if extent > 0.0 && extent.is_finite() {
        particle_sizes(scene, extent, &mut errors);
    }
    errors
}

/// The rest, for a scene whose walls, sizes and fluid passed their own checks.
pub fn check(scene: &Scene) -> Vec<SceneError> {
    let mut errors = Vec::new();
    against_walls(scene, &mut errors);
    water_level(scene, &mut errors);
    pour_fits(scene, &mut errors);
    cells_hold_a_particle(scene, &mut errors);
    errors
}

fn too_large(field: String, d: f64, extent: f64) -> SceneError {
    let hint = if d > 10.0 * extent {
        format!(
            "units? a diameter of {d} m in a {extent} m domain (lengths are in metres: 2 mm is 0.002)"
        )
    } else {
        format!("a diameter of {d} m is larger than the domain's smallest extent of {extent} m")
    };
    SceneError::new(
        field,
        format!("{hint}; give a diameter of at most {extent}"),
    )
}

fn particle_sizes(scene: &Scene, extent: f64, errors: &mut Vec<SceneError>) {
    for (k, p) in scene.particles.iter().enumerate() {
        if p.diameter > extent * (1.0 + 1e-9) {
            errors.push(too_large(
                format!("particles[{k}].diameter"),
                p.diameter,
                extent,
            ));
        }
    }
    if let Some(p) = &scene.pour {
        let d = p.diameter.or_else(|| {
            p.size_distribution
                .as_ref()
                .and_then(|s| s.last().map(|x| x[0]))
        });
        if let Some(d) = d.filter(|d| *d > extent * (1.0 + 1e-9)) {
            let field = if p.diameter.is_some() {
                "pour.diameter"
            } else {
                "pour.size_distribution"
            };
            errors.push(too_large(field.into(), d, extent));
        }
    }
}

fn wall_kind(w: &WallSpec) -> &'static str {
    match w {
        WallSpec::Plane { .. } => "plane",
        WallSpec::Domain { .. } => "domain",
        WallSpec::Cylinder { .. } => "cylinder",
        WallSpec::Cone { .. } => "cone",
        WallSpec::Disc { .. } => "disc",
        WallSpec::Ring { .. } => "ring",
    }
}

/// Initial particles may touch a wall but not cut it; at most 10 errors.
fn against_walls(scene: &Scene, errors: &mut Vec<SceneError>) {
    let domain = Aabb::new(v3(&scene.domain.min), v3(&scene.domain.max));
    let ws = walls(scene, &|_| 0, &domain);
    let mut found = 0;
    for (k, p) in scene.particles.iter().enumerate() {
        let r = 0.5 * p.diameter;
        let x = v3(&p.position);
        for w in &ws {
            let src = w.source;
            let what = format!("walls[{src}] ({})", wall_kind(&scene.walls[src]));
            let reason = match w.distance(&x, r) {
                // Touching within round-off is allowed.
                Some((d, _)) if d < r * (1.0 - 1e-9) && d >= 0.0 => format!(
                    "particle {} cuts {what}: its centre is {d:.3e} m from the wall, less than its radius {r:.3e} m; move it at least {:.3e} m further from the wall",
                    p.id,
                    r - d
                ),
                Some((d, _)) if d < 0.0 => format!(
                    "particle {} lies behind {what} ({:.3e} m on the wall's back side); particles must be on the side the normal points to, at least one radius ({r:.3e} m) away",
                    p.id, -d
                ),
                None => format!(
                    "particle {} lies behind {what}; particles must be on the side the normal points to, at least one radius ({r:.3e} m) away",
                    p.id
                ),
                _ => continue,
            };
            errors.push(SceneError::new(format!("particles[{k}].position"), reason));
            found += 1;
            if found >= 10 {
                return;
            }
            break;
        }
    }
}

fn water_level(scene: &Scene, errors: &mut Vec<SceneError>) {
    let Some(z) = scene.fluid.as_ref().and_then(|f| f.water_level) else {
        return;
    };
    let (lo, hi) = (scene.domain.min[2], scene.domain.max[2]);
    if z.is_finite() && !(lo..=hi).contains(&z) {
        let side = if z > hi { "above" } else { "below" };
        errors.push(SceneError::new(
            "fluid.water_level",
            format!(
                "{z} m is {side} the domain (z from {lo} to {hi}); give a level between them, or one phase only for a domain full of water (or of air)"
            ),
        ));
    }
}

fn ball(d: f64) -> f64 {
    PI / 6.0 * d * d * d
}

/// A pour into a closed box (a `domain` wall) cannot put in more than random close packing.
fn pour_fits(scene: &Scene, errors: &mut Vec<SceneError>) {
    let Some(p) = &scene.pour else { return };
    if !scene
        .walls
        .iter()
        .any(|w| matches!(w, WallSpec::Domain { .. }))
    {
        return;
    }
    // The smallest size the pour can insert: the count is refused only if even those overfill.
    let d = p.smallest_diameter();
    let vd: f64 = (0..3)
        .map(|k| scene.domain.max[k] - scene.domain.min[k])
        .product();
    let initial: f64 = scene.particles.iter().map(|q| ball(q.diameter)).sum();
    let room = RANDOM_CLOSE_PACKING * vd - initial;
    if d > 0.0 && p.count as f64 * ball(d) > room {
        let fit = (room.max(0.0) / ball(d)).floor() as u64;
        errors.push(SceneError::new(
            "pour.count",
            format!(
                "{} particles of {d} m take {:.3e} m^3, more than the closed domain holds at random close packing ({RANDOM_CLOSE_PACKING} of {vd:.3e} m^3, less the initial particles); at most {fit} fit",
                p.count,
                p.count as f64 * ball(d)
            ),
        ));
    }
}

/// With the `centre` method a particle's whole volume goes to the cell holding its centre:
/// a particle larger than a cell would leave a negative void fraction there.
fn cells_hold_a_particle(scene: &Scene, errors: &mut Vec<SceneError>) {
    let Some(f) = &scene.fluid else { return };
    let cp = scene.coupling.clone().unwrap_or_default();
    if cp.void_fraction != VoidFractionName::Centre || f.cells.contains(&0) {
        return;
    }
    let vc: f64 = (0..3)
        .map(|k| (scene.domain.max[k] - scene.domain.min[k]) / f.cells[k] as f64)
        .product();
    let d = scene
        .particles
        .iter()
        .map(|p| p.diameter)
        .chain(scene.pour.as_ref().map(Pour::largest_diameter))
        .fold(0.0, f64::max);
    if ball(d) >= vc {
        errors.push(SceneError::new(
            "fluid.cells",
            format!(
                "with \"void_fraction\": \"centre\" a particle's volume goes to one cell, and a {d} m particle ({:.3e} m^3) is larger than a cell ({vc:.3e} m^3); use fewer cells (cells of 3 diameters or more are advised) or \"void_fraction\": \"divided\"",
                ball(d)
            ),
        ));
    }
}
