//! Geometric impossibilities: particles inside or across walls, larger than the domain,
//! hoppers narrower than the particles, pour regions outside the domain or too small, pours
//! that cannot fit.
//!
//! [`cases`] is one table of cases (what is wrong, the scene, the words the error must
//! contain: the field and what would be valid), long because it is data: one entry per bad
//! input.

use serde_json::json;

use super::*;

pub fn cases() -> Vec<SceneCase> {
    let cyl = |x: f64| {
        let s = push_wall(
            good(),
            json!({"type": "cylinder", "center": [0.01, 0.01, 0], "radius": 0.008, "height": 0.05, "material": "sand"}),
        );
        with(s, "particles.0.position", json!([x, 0.01, 0.02]))
    };
    vec![
        case(
            "particle cutting a cylinder wall from inside",
            cyl(0.0177),
            &[
                "particles[0].position",
                "walls[1] (cylinder)",
                "further from the wall",
            ],
        ),
        case(
            "particle centred on a cylinder wall",
            cyl(0.018),
            &[
                "particles[0].position",
                "walls[1] (cylinder)",
                "less than its radius",
            ],
        ),
        case(
            "particle cutting the domain floor",
            with(good(), "particles.0.position", json!([0.01, 0.01, 0.0003])),
            &["particles[0].position", "walls[0] (domain)", "radius"],
        ),
        case(
            "particle cutting a plane",
            push_wall(
                good(),
                json!({"type": "plane", "point": [0, 0, 0.0198], "normal": [0, 0, 1], "material": "sand"}),
            ),
            &["particles[0].position", "walls[1] (plane)", "further"],
        ),
        case(
            "particle behind a one-sided plane",
            push_wall(
                good(),
                json!({"type": "plane", "point": [0, 0, 0.025], "normal": [0, 0, 1], "material": "sand"}),
            ),
            &[
                "particles[0].position",
                "behind walls[1] (plane)",
                "side the normal points to",
            ],
        ),
        case(
            "particle cutting a cone",
            with(
                push_wall(
                    good(),
                    json!({"type": "cone", "center": [0.01, 0.01, 0.01], "radius_bottom": 0.0003, "radius_top": 0.006, "height": 0.02, "material": "sand"}),
                ),
                "particles.0.position",
                json!([0.01315, 0.01, 0.02]),
            ),
            &["particles[0].position", "walls[1] (cone)"],
        ),
        case(
            "particle cutting a disc",
            push_wall(
                good(),
                json!({"type": "disc", "center": [0.01, 0.01, 0.0302], "normal": [0, 0, 1], "radius": 0.005, "material": "sand"}),
            ),
            &["particles[1].position", "walls[1] (disc)"],
        ),
        case(
            "a particle wider than the domain",
            with(good(), "particles.0.diameter", json!(0.025)),
            &[
                "particles[0].diameter",
                "larger than the domain",
                "at most 0.02",
            ],
        ),
        case(
            "a pour that cannot fit the closed box",
            with(
                good(),
                "pour",
                json!({"region": {"type": "box", "min": [0, 0, 0.04], "max": [0.02, 0.02, 0.05]},
                       "count": 100000, "rate": 1e6, "material": "sand", "diameter": 0.001}),
            ),
            &["pour.count", "random close packing", "at most 24444 fit"],
        ),
        case(
            "pour region outside the domain",
            with(
                good(),
                "pour",
                json!({"region": {"type": "box", "min": [0, 0, 0.04], "max": [0.02, 0.02, 0.06]},
                       "count": 10, "rate": 100, "material": "sand", "diameter": 0.001}),
            ),
            &[
                "pour.region",
                "must lie inside the domain [0.0, 0.0, 0.0]..[0.02, 0.02, 0.05]",
            ],
        ),
        case(
            "pour region narrower than its particles",
            with(
                good(),
                "pour",
                json!({"region": {"type": "box", "min": [0, 0, 0.04], "max": [0.0005, 0.02, 0.05]},
                       "count": 10, "rate": 100, "material": "sand", "diameter": 0.001}),
            ),
            &["pour.region.max[0]", "narrower than the largest particle"],
        ),
        case(
            "inverted domain",
            with(good(), "domain.min", json!([0, 0, 0.06])),
            &["domain.max[2]", "greater than domain.min[2]"],
        ),
        case(
            "cone with no radius",
            push_wall(
                good(),
                json!({"type": "cone", "center": [0.01, 0.01, 0], "radius_bottom": 0, "radius_top": 0, "height": 0.01, "material": "sand"}),
            ),
            &["walls[1].radius_top", "non-zero radius"],
        ),
        case(
            "a hopper narrower than its particles",
            with(
                push_wall(
                    with(good(), "particles", json!([])),
                    json!({"type": "cone", "center": [0.01, 0.01, 0.01], "radius_bottom": 0.0002, "radius_top": 0.0004, "height": 0.02, "material": "sand"}),
                ),
                "pour",
                json!({"region": {"type": "box", "min": [0, 0, 0.04], "max": [0.02, 0.02, 0.05]},
                       "count": 10, "rate": 100, "material": "sand", "diameter": 0.001}),
            ),
            &[
                "walls[1].radius_top",
                "narrower than the largest particle (0.001 m)",
                "at least 0.0005 m",
            ],
        ),
        case(
            "a cylinder (silo) narrower than its particles, radius given as a diameter in mm",
            push_wall(
                good(),
                json!({"type": "cylinder", "center": [0.01, 0.01, 0], "radius": 0.0004, "height": 0.01, "material": "sand"}),
            ),
            &[
                "walls[1].radius",
                "no particle fits inside it",
                "at least 0.0005 m",
            ],
        ),
        case(
            "a cylinder pour region reaching out of the domain",
            with(
                good(),
                "pour",
                json!({"region": {"type": "cylinder", "center": [0.01, 0.01, 0.04], "radius": 0.005, "height": 0.02},
                       "count": 10, "rate": 100, "material": "sand", "diameter": 0.001}),
            ),
            &[
                "pour.region",
                "along axis 2",
                "outside the domain (0 to 0.05)",
            ],
        ),
        case(
            "a tilted cylinder pour region crossing a side of the domain",
            with(
                good(),
                "pour",
                json!({"region": {"type": "cylinder", "center": [0.004, 0.01, 0.03], "axis": [-1, 0, 1], "radius": 0.002, "height": 0.01},
                       "count": 10, "rate": 100, "material": "sand", "diameter": 0.001}),
            ),
            &[
                "pour.region",
                "along axis 0",
                "outside the domain (0 to 0.02)",
            ],
        ),
    ]
}

#[test]
fn geometric_impossibilities_are_refused() {
    refuse_all(&cases());
}
