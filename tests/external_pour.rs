//! An external pour placed by bridge (src/run/external/placement.rs) inserts the particles
//! the native pour inserts: the same ids, sizes and places, drawn by the one placement code
//! (native-solver/src/dem/insertion.rs) from the same seeded stream.
//!
//! Needs `liggghts`: ignored (and counted so in the summary) when build.rs did not find it
//! on PATH; tests/external_setup.rs fails then if `BRIDGE_REQUIRE_EXTERNAL=1`.

mod common;

use common::{run_scene, Csv};
use serde_json::json;

/// A column of particles_final.csv as text.
fn column(t: &Csv, name: &str) -> Vec<String> {
    let k = t.header.iter().position(|h| h == name).unwrap();
    t.rows.iter().map(|r| r[k].clone()).collect()
}

/// Five events of a polydisperse pour (by mass), every sphere still falling freely at the
/// end (20 ms: at most 2.4 mm of fall from a region 20 mm above the floor, and spheres of
/// one velocity that never meet). Both place the first sphere against no other particle,
/// the later ones against the spheres of that step (whose z differ by the half kick below).
#[test]
#[cfg_attr(
    not(external_liggghts),
    ignore = "liggghts is not on PATH: run `bridge setup external`"
)]
fn native_and_external_pour_the_same_particles() {
    let scene = json!({
        "name": "pour-parity",
        "gravity": [0, 0, -9.81],
        "domain": {"min": [-0.01, -0.01, 0], "max": [0.01, 0.01, 0.03]},
        "time": {"dt": 1e-5, "end": 0.02, "output_interval": 0.01},
        "materials": {"m": {"density": 2500, "youngs_modulus": 5e6, "poisson_ratio": 0.3,
                            "restitution": 0.5, "friction": 0.3}},
        "contact": {"model": "hertz"},
        "walls": [{"type": "domain", "material": "m"}],
        "pour": {"region": {"type": "box", "min": [-0.008, -0.008, 0.02], "max": [0.008, 0.008, 0.028]},
                 "count": 40, "rate": 1000, "interval": 0.005,
                 "size_distribution": [[0.001, 0.0], [0.0015, 0.4], [0.002, 1.0]],
                 "material": "m", "velocity": [0, 0, -0.05], "seed": 3},
        "output": {"vtk": false}
    });
    let runs: Vec<(Csv, u64)> = [&["--native"][..], &["--external"][..]]
        .iter()
        .map(|mode| {
            let r = run_scene(&scene, &[mode, &["--no-record"][..]].concat());
            assert_eq!(r.code(), 0, "{mode:?}: {}", r.stderr());
            let n = r.summary()["metrics"]["inserted"].as_u64().unwrap();
            (Csv::read(&r.dir.path().join("out/particles_final.csv")), n)
        })
        .collect();
    // Events at 0, 5, 10, 15 and 20 ms: floor(1000 t) + 1 = 21 owed by the last (20 where
    // 1000 t rounds below 20), the same count in both.
    assert!((20..=21).contains(&runs[0].1), "{} inserted", runs[0].1);
    assert_eq!(runs[0].1, runs[1].1, "inserted: native against external");
    let (n, e) = (&runs[0].0, &runs[1].0);
    assert_eq!(column(n, "id"), column(e, "id"), "the same ids");
    // Horizontal velocity 0 and no contact: x and y stay as placed in both codes, and the
    // diameters are as drawn, so they agree to the printed precision (17 digits).
    for c in ["x", "y", "diameter"] {
        assert_eq!(column(n, c), column(e, c), "{c}");
    }
    // z: the first sphere (step 0, no other particle) falls alike in both codes, to the
    // printed precision. A later sphere gets, natively, the second half kick of the step
    // it is inserted in (v + g dt / 2), LIGGGHTS none (it is created between steps): a
    // constant velocity offset of g dt / 2 = 4.9e-5 m/s, at most 0.98 um of fall by 20 ms
    // (measured below); a sphere placed elsewhere is off by the region's draw, millimetres.
    assert_eq!(
        n.rows[0][n.col("z")],
        e.rows[0][e.col("z")],
        "the first sphere's z"
    );
    let dz = (0..n.rows.len())
        .map(|k| (n.f(k, "z") - e.f(k, "z")).abs())
        .fold(0.0, f64::max);
    println!("native against external: max |dz| = {dz:e} m");
    assert!(
        dz <= 0.5 * 9.81 * 1e-5 * 0.02 * (1.0 + 1e-9),
        "z differs by {dz:e} m"
    );
}

/// Particles that leave the box before the next event: LIGGGHTS would give the next created
/// atom the largest id present plus one (an id used before); bridge fills the ids between
/// with placeholders deleted again, so the ids are the native ones. Each event's spheres
/// (3 m/s down, 0.5-3 mm up) are out of the open box within 1 ms, before the next event;
/// the initial particle (id 50) stays.
#[test]
#[cfg_attr(
    not(external_liggghts),
    ignore = "liggghts is not on PATH: run `bridge setup external`"
)]
fn ids_of_particles_that_left_are_not_used_again() {
    let scene = json!({
        "name": "pour-gap",
        "gravity": [0, 0, -9.81],
        "domain": {"min": [-0.005, -0.005, 0], "max": [0.005, 0.005, 0.01]},
        "time": {"dt": 1e-5, "end": 0.003, "output_interval": 0.001},
        "materials": {"m": {"density": 2500, "youngs_modulus": 5e6, "poisson_ratio": 0.3,
                            "restitution": 0.5, "friction": 0.3}},
        "contact": {"model": "hertz"},
        "particles": [{"id": 50, "position": [0, 0, 0.008], "diameter": 0.001, "material": "m"}],
        "pour": {"region": {"type": "box", "min": [-0.004, -0.004, 0.0005], "max": [0.004, 0.004, 0.003]},
                 "count": 12, "rate": 4000, "interval": 0.001, "diameter": 0.001,
                 "material": "m", "velocity": [0, 0, -3]},
        "output": {"vtk": false}
    });
    let runs: Vec<(Csv, serde_json::Value)> = [&["--native"][..], &["--external"][..]]
        .iter()
        .map(|mode| {
            let r = run_scene(&scene, &[mode, &["--no-record"][..]].concat());
            assert_eq!(r.code(), 0, "{mode:?}: {}", r.stderr());
            let csv = Csv::read(&r.dir.path().join("out/particles_final.csv"));
            (csv, r.summary())
        })
        .collect();
    let (n, e) = (&runs[0], &runs[1]);
    // Events at 0, 1, 2 and 3 ms owe 1, 5, 9 and 12 (floor(4000 t) + 1, at most 12): the
    // 9 of the first three events have left, the last event's 3 (ids 60-62) and id 50 stay.
    assert_eq!(column(&n.0, "id"), ["50", "60", "61", "62"], "native ids");
    assert_eq!(column(&n.0, "id"), column(&e.0, "id"), "the same ids");
    for k in ["particles", "removed"] {
        assert_eq!(n.1[k], e.1[k], "{k}");
    }
    assert_eq!(n.1["metrics"]["inserted"], e.1["metrics"]["inserted"]);
    // Placed at the last step against the same particles: the same places, to 17 digits.
    for c in ["x", "y", "z"] {
        assert_eq!(column(&n.0, c), column(&e.0, c), "{c}");
    }
}
