//! Every wall type is the same body in both modes (issue 16). For each type one particle hits
//! the wall face-on, one hits it at an edge or end, and one passes just beyond the end, each
//! run with `bridge run --native` and `--external`; the trajectories agree within the mesh
//! approximation.
//!
//! External mode sends cylinders, cones, discs, rings and oblique planes to LIGGGHTS as
//! inscribed polygonal meshes, N segments round; `bridge check --external` reports N and the
//! largest distance eps = R (1 - cos(pi/N)) between mesh and exact surface. The particles
//! hit facet centres (their azimuths follow from N: a mesh round the z axis has its first
//! vertex on +y), where a facet or rim chord is parallel to the exact surface and eps closer
//! to the axis: a contact there happens eps/v early and leaves the rebounding particle
//! (1 + e) eps from the native one, at the same velocity. Away from facet centres LIGGGHTS
//! also counts the edge a neighbouring facet owns when the contact patch reaches it; that is
//! measured in docs/scene-format.md ("Walls in external mode"), not here.
//!
//! No gravity: straight flights at V = 0.2 m/s for 20 ms; particles sharing a scene never
//! come near each other.

mod common;

use common::walls::*;
use serde_json::{json, Value};

/// Runs `shots` in both modes and checks them against the mesh error `eps` (m).
fn check(wall: &str, scene: &Value, shots: &[Shot], eps: f64) {
    let diffs = both_modes(scene);
    for (s, (dx, dv, change)) in shots.iter().zip(diffs) {
        println!(
            "{wall} {}: max |dx| {dx:.3e} m, end |dv| {dv:.3e} m/s (eps {eps:.3e} m)",
            s.what
        );
        if s.touches {
            assert!(
                change > 0.1 * V,
                "{wall} {}: no contact in native mode",
                s.what
            );
            // The mesh is eps nearer or farther along the approach: the rebound leaves the
            // particle (1 + e) eps from the native one. Across the approach (a rim struck
            // from above, its centre half a radius beyond it, the contact normal 30 degrees
            // off the approach) the offset turns the contact normal by
            // eps / (r cos 30 deg), and the rebound velocity by (1 + e) V times that.
            // Beyond the mesh, the two codes agree to 1% of the impact speed: the rebound
            // speed depends by up to 1% on where in a time step the contact begins (47 steps
            // per contact; native runs shifted by fractions of a step rebound at
            // 0.0990-0.0999 m/s), and friction and rolling differ by 0.25% of V on the exact
            // plane at 45 degrees. Over the run that is 0.01 V T_END = 40 um.
            let turn = if s.across {
                eps / (RP * 30f64.to_radians().cos())
            } else {
                0.0
            };
            let tol_v = 0.01 * V + (1.0 + E) * V * turn;
            let tol_x = (1.0 + E) * eps + tol_v * T_END;
            assert!(
                dx <= tol_x,
                "{wall} {}: positions differ by {dx:e} m > {tol_x:e} m",
                s.what
            );
            assert!(
                dv <= tol_v,
                "{wall} {}: final velocities differ by {dv:e} m/s > {tol_v:e} m/s",
                s.what
            );
        } else {
            // Nothing touched it in either mode: the same straight flight, to round-off.
            assert!(
                change < 1e-12,
                "{wall} {}: native mode deflected it",
                s.what
            );
            assert!(
                dx < 1e-12 && dv < 1e-12,
                "{wall} {}: external mode deflected it (|dx| {dx:e} m, |dv| {dv:e} m/s): the wall reaches beyond its end there",
                s.what
            );
        }
    }
}

#[test]
#[cfg_attr(
    not(external_liggghts),
    ignore = "liggghts is not on PATH: run `bridge setup external`"
)]
fn cylinder_is_the_same_body() {
    let h = 0.01;
    let walls = json!([{"type": "cylinder", "center": [0, 0, 0], "radius": R, "height": h, "material": "m"}]);
    let (n, eps) = mesh_of(&walls, R);
    let az = |k: usize| facet_centre(n, k * n / 4);
    let shots = [
        shot(
            "face-on inside",
            at(az(0), R - 1.5 * RP, 0.5 * h),
            radial(az(0), V, 0.0),
            true,
        ),
        shot(
            "top rim",
            at(az(1), R - 1.5 * RP, h + 0.5 * RP),
            radial(az(1), V, 0.0),
            true,
        ),
        shot(
            "just above the top",
            at(az(2), R - 1.5 * RP, h + 1.05 * RP),
            radial(az(2), V, 0.0),
            false,
        ),
        shot(
            "face-on outside",
            at(az(3), R + 1.5 * RP, 0.3 * h),
            radial(az(3), -V, 0.0),
            true,
        ),
    ];
    check(
        "cylinder",
        &scene("cylinder", LO, HI, walls, &shots),
        &shots,
        eps,
    );
}

#[test]
#[cfg_attr(
    not(external_liggghts),
    ignore = "liggghts is not on PATH: run `bridge setup external`"
)]
fn cone_is_the_same_body() {
    // 5 mm at z = 0 to 10 mm at z = 10 mm; (rho, z) inward normal of the inner face.
    let (rb, rt, h) = (0.005, R, 0.01);
    let walls = json!([{"type": "cone", "center": [0, 0, 0], "radius_bottom": rb, "radius_top": rt, "height": h, "material": "m"}]);
    let (n, eps) = mesh_of(&walls, rt);
    let az = |k: usize| facet_centre(n, k * n / 4);
    let s = ((rt - rb) / h, 1.0);
    let l = s.0.hypot(s.1);
    let n_in = (-s.1 / l, s.0 / l);
    let (rho_s, z_s, g) = (0.5 * (rb + rt), 0.5 * h, 1.5 * RP);
    let shots = [
        shot(
            "face-on inside",
            at(az(0), rho_s + g * n_in.0, z_s + g * n_in.1),
            radial(az(0), -V * n_in.0, -V * n_in.1),
            true,
        ),
        shot(
            "top rim",
            at(az(1), rt - 1.5 * RP, h + 0.5 * RP),
            radial(az(1), V, 0.0),
            true,
        ),
        shot(
            "through the outlet",
            at(az(2), rb - 1.05 * RP, 0.002),
            [0.0, 0.0, -V],
            false,
        ),
        shot(
            "just above the top",
            at(az(3), rt - 1.5 * RP, h + 1.05 * RP),
            radial(az(3), V, 0.0),
            false,
        ),
    ];
    check("cone", &scene("cone", LO, HI, walls, &shots), &shots, eps);
}

#[test]
#[cfg_attr(
    not(external_liggghts),
    ignore = "liggghts is not on PATH: run `bridge setup external`"
)]
fn disc_is_the_same_body() {
    let walls = json!([{"type": "disc", "center": [0, 0, 0], "radius": R, "material": "m"}]);
    let (n, eps) = mesh_of(&walls, R);
    let az = |k: usize| facet_centre(n, k * n / 4);
    let shots = [
        shot(
            "face-on from above",
            at(az(0), 0.3 * R, 1.5 * RP),
            [0.0, 0.0, -V],
            true,
        ),
        Shot {
            across: true,
            ..shot(
                "rim",
                at(az(1), R + 0.5 * RP, 1.5 * RP),
                [0.0, 0.0, -V],
                true,
            )
        },
        shot(
            "just beyond the rim",
            at(az(2), R + 1.05 * RP, 2.0 * RP),
            [0.0, 0.0, -V],
            false,
        ),
        shot(
            "face-on from below",
            at(az(3), 0.5 * R, -1.5 * RP),
            [0.0, 0.0, V],
            true,
        ),
    ];
    check("disc", &scene("disc", LO, HI, walls, &shots), &shots, eps);
}

#[test]
#[cfg_attr(
    not(external_liggghts),
    ignore = "liggghts is not on PATH: run `bridge setup external`"
)]
fn ring_is_the_same_body() {
    let h = 0.002;
    let walls =
        json!([{"type": "ring", "center": [0, 0, 0], "radius": R, "height": h, "material": "m"}]);
    let (n, eps) = mesh_of(&walls, R);
    let az = |k: usize| facet_centre(n, k * n / 4);
    let out = |k: usize, z: f64| (at(az(k), R - 1.5 * RP, z), radial(az(k), V, 0.0));
    let shots = [
        ("face-on inside", out(0, 0.5 * h), true),
        ("top rim", out(1, h + 0.5 * RP), true),
        ("just above the top", out(2, h + 1.05 * RP), false),
        ("bottom rim", out(3, -0.5 * RP), true),
    ]
    .map(|(w, (p, v), t)| shot(w, p, v, t));
    check("ring", &scene("ring", LO, HI, walls, &shots), &shots, eps);
}

/// The plane z = 0 (a LIGGGHTS primitive) and an oblique plane (a mesh: its polygon in the
/// domain): face-on, at 45 degrees with friction, and sliding past just out of reach.
#[test]
#[cfg_attr(
    not(external_liggghts),
    ignore = "liggghts is not on PATH: run `bridge setup external`"
)]
fn plane_is_the_same_body() {
    let q = 0.5f64.sqrt();
    for (normal, t2) in [
        ([0.0, 0.0, 1.0], [0.0, 1.0, 0.0]),
        ([0.0, 0.6, 0.8], [0.0, 0.8, -0.6]),
    ] {
        // Plane frame: x along t1 = x, t2 in the plane, n off it.
        let p = |a: f64, b: f64, h: f64| [a, b * t2[1] + h * normal[1], b * t2[2] + h * normal[2]];
        let walls =
            json!([{"type": "plane", "point": [0, 0, 0], "normal": normal, "material": "m"}]);
        let shots = [
            shot(
                "face-on",
                p(-0.005, -0.004, 1.5 * RP),
                p(0.0, 0.0, -V),
                true,
            ),
            shot(
                "at 45 degrees",
                p(0.005, -0.004, 1.5 * RP),
                p(V * q, 0.0, -V * q),
                true,
            ),
            shot(
                "sliding past out of reach",
                p(-0.005, 0.004, 1.05 * RP),
                p(V, 0.0, 0.0),
                false,
            ),
        ];
        let sc = scene("plane", LO, HI, walls, &shots);
        // The oblique plane's polygon is the exact plane inside the domain.
        let eps = meshes(&sc).first().map_or(0.0, |m| m.1);
        assert!(eps < 1e-15, "{eps:e}");
        check(&format!("plane {normal:?}"), &sc, &shots, eps);
    }
}

/// The six faces of the box: face-on onto the floor, into the edge where two faces meet, and
/// sliding along a face just out of reach.
#[test]
#[cfg_attr(
    not(external_liggghts),
    ignore = "liggghts is not on PATH: run `bridge setup external`"
)]
fn domain_is_the_same_body() {
    let q = 0.5f64.sqrt();
    let (lo, hi) = ([-0.01, -0.01, 0.0], [0.01, 0.01, 0.01]);
    let walls = json!([{"type": "domain", "material": "m"}]);
    let shots = [
        shot("face-on", [0.0, 0.0, 1.5 * RP], [0.0, 0.0, -V], true),
        shot(
            "into an edge",
            [-0.01 + 1.5 * RP, 0.0, 0.01 - 1.5 * RP],
            [-V * q, 0.0, V * q],
            true,
        ),
        shot(
            "sliding past out of reach",
            [-0.005, 0.01 - 1.05 * RP, 0.005],
            [V, 0.0, 0.0],
            false,
        ),
    ];
    check(
        "domain",
        &scene("domain", lo, hi, walls, &shots),
        &shots,
        0.0,
    );
}
