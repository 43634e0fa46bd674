//! Checks of each wall's own fields, and of hoppers (cones and cylinders) narrower than the
//! particles they are meant to hold.

use super::super::format::WallSpec;
use super::Checker;

pub(super) fn check(c: &mut Checker) {
    let scene = c.scene;
    for (w, wall) in scene.walls.iter().enumerate() {
        let f = |k: &str| format!("walls[{w}].{k}");
        c.material(&f("material"), wall.material());
        match wall {
            WallSpec::Plane { normal, .. } => c.nonzero_vec(&f("normal"), normal),
            WallSpec::Domain { .. } => {}
            WallSpec::Cylinder {
                axis,
                radius,
                height,
                ..
            }
            | WallSpec::Ring {
                axis,
                radius,
                height,
                ..
            } => {
                c.nonzero_vec(&f("axis"), axis);
                c.positive(&f("radius"), *radius);
                c.positive(&f("height"), *height);
            }
            WallSpec::Cone {
                axis,
                radius_bottom,
                radius_top,
                height,
                ..
            } => {
                c.nonzero_vec(&f("axis"), axis);
                c.non_negative(&f("radius_bottom"), *radius_bottom);
                c.non_negative(&f("radius_top"), *radius_top);
                c.positive(&f("height"), *height);
                if *radius_bottom == 0.0 && *radius_top == 0.0 {
                    c.err(
                        f("radius_top"),
                        "a cone needs a non-zero radius at one end at least",
                    );
                }
            }
            WallSpec::Disc { normal, radius, .. } => {
                c.nonzero_vec(&f("normal"), normal);
                c.positive(&f("radius"), *radius);
            }
        }
    }
    hoppers_hold_the_particles(c);
}

/// A cylinder or cone, however short, must be wider somewhere than the largest particle
/// (initial or poured): a hopper whose widest opening is narrower than a particle holds
/// none of them, a sign of a radius given as a diameter or in other units.
fn hoppers_hold_the_particles(c: &mut Checker) {
    let scene = c.scene;
    let d = super::pour::largest_diameter(scene);
    if !(d > 0.0 && d.is_finite()) {
        return;
    }
    for (w, wall) in scene.walls.iter().enumerate() {
        let (field, widest) = match wall {
            WallSpec::Cylinder { radius, .. } | WallSpec::Ring { radius, .. } => {
                ("radius", *radius)
            }
            WallSpec::Cone {
                radius_bottom,
                radius_top,
                ..
            } if radius_bottom >= radius_top => ("radius_bottom", *radius_bottom),
            WallSpec::Cone { radius_top, .. } => ("radius_top", *radius_top),
            _ => continue,
        };
        if widest > 0.0 && 2.0 * widest < d {
            c.err(
                format!("walls[{w}].{field}"),
                format!(
                    "the hopper is {:.4e} m across at its widest, narrower than the largest particle ({d} m): no particle fits inside it; give a {field} of at least {} m (radii are in metres: half the diameter)",
                    2.0 * widest,
                    0.5 * d
                ),
            );
        }
    }
}
