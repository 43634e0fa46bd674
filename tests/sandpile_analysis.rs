//! `bridge analyze sandpile` on constructed run folders with known answers: lattices (exact
//! void ratios), a cone of known slope with a uniform load on the panel, and bad input.
//!
//! About 440 lines: the constructed folders (lattice, cone, bad input) share their writers,
//! so they stay in one binary.

mod common;
use common::*;

use std::path::Path;

use bridge::analysis::sandpile::laguerre::{tessellate, Container, HalfSpace};
use native_solver::Vec3;
use serde_json::{json, Value};

const D: f64 = 0.002;

fn scene(walls: Value) -> Value {
    json!({
        "name": "constructed",
        "gravity": [0.0, 0.0, -9.81],
        "domain": {"min": [-0.05, -0.05, -0.01], "max": [0.05, 0.05, 0.05]},
        "time": {"dt": 1e-5, "end": 1.0, "output_interval": 0.1},
        "materials": {"sand": material(2700.0, 5e6, 0.3, 0.7, 0.7, 0.0)},
        "contact": {"model": "hertz"},
        "walls": walls
    })
}

fn panel_walls(radius: f64) -> Value {
    json!([
        {"type": "disc", "center": [0, 0, 0], "radius": radius, "material": "sand"},
        {"type": "ring", "center": [0, 0, 0], "radius": radius, "height": D, "material": "sand"}
    ])
}

/// A contact row: i, j or wall, force on i, normal towards i, point.
struct Row(u64, Option<u64>, Option<usize>, Vec3, Vec3, Vec3);

fn write_run(dir: &Path, scene: &Value, particles: &[(u64, Vec3)], contacts: &[Row]) {
    std::fs::create_dir_all(dir).unwrap();
    std::fs::write(
        dir.join("scene.json"),
        serde_json::to_string_pretty(scene).unwrap(),
    )
    .unwrap();
    let mut p = String::from("id,x,y,z,vx,vy,vz,diameter,material\n");
    for (id, x) in particles {
        p += &format!("{id},{},{},{},0,0,0,{D},sand\n", x.x, x.y, x.z);
    }
    std::fs::write(dir.join("particles_final.csv"), p).unwrap();
    let mut c = String::from("i,j,wall,fx,fy,fz,nx,ny,nz,px,py,pz\n");
    let o = |v: Option<u64>| v.map(|x| x.to_string()).unwrap_or_default();
    for Row(i, j, w, f, n, q) in contacts {
        let w = w.map(|x| x.to_string()).unwrap_or_default();
        c += &format!(
            "{i},{},{w},{},{},{},{},{},{},{},{},{}\n",
            o(*j),
            f.x,
            f.y,
            f.z,
            n.x,
            n.y,
            n.z,
            q.x,
            q.y,
            q.z
        );
    }
    std::fs::write(dir.join("contacts_final.csv"), c).unwrap();
}

/// A simple cubic cone of touching 2 mm spheres on a panel of radius R: every lattice site
/// (i d, j d, d/2 + k d) with r <= R - d/2 whose top lies under z = H0 - r tan(phi). Pair
/// contacts join lattice neighbours; the bottom layer touches the panel (wall 0), each with
/// the same vertical force `load` (a uniform load).
fn cone(big_r: f64, phi_deg: f64, load: f64) -> (Vec<(u64, Vec3)>, Vec<Row>) {
    let tan = phi_deg.to_radians().tan();
    let h0 = big_r * tan + D;
    let n = (big_r / D).ceil() as i64;
    let mut sites = std::collections::HashMap::new();
    let mut particles = Vec::new();
    for k in 0..(h0 / D) as i64 + 1 {
        for j in -n..=n {
            for i in -n..=n {
                let x = Vec3::new(i as f64 * D, j as f64 * D, 0.5 * D + k as f64 * D);
                let r = x.x.hypot(x.y);
                if r <= big_r - 0.5 * D && x.z + 0.5 * D <= h0 - r * tan {
                    let id = particles.len() as u64 + 1;
                    sites.insert((i, j, k), id);
                    particles.push((id, x));
                }
            }
        }
    }
    let mut contacts = Vec::new();
    for (&(i, j, k), &a) in &sites {
        for (di, dj, dk) in [(1, 0, 0), (0, 1, 0), (0, 0, 1)] {
            if let Some(&b) = sites.get(&(i + di, j + dj, k + dk)) {
                let n = -Vec3::new(di as f64, dj as f64, dk as f64);
                let xa = particles[a as usize - 1].1;
                contacts.push(Row(a, Some(b), None, 1e-4 * n, n, xa - 0.5 * D * n));
            }
        }
        if k == 0 {
            let xa = particles[a as usize - 1].1;
            contacts.push(Row(
                a,
                None,
                Some(0),
                Vec3::new(0.0, 0.0, load),
                Vec3::z(),
                Vec3::new(xa.x, xa.y, 0.0),
            ));
        }
    }
    (particles, contacts)
}

fn analyze(dir: &Path) -> std::process::Output {
    bridge()
        .args(["analyze", "sandpile"])
        .arg(dir)
        .output()
        .expect("bridge runs")
}

fn report(dir: &Path) -> Value {
    let out = analyze(dir);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_str(&std::fs::read_to_string(dir.join("sandpile.json")).unwrap()).unwrap()
}

fn no_extra(_: usize) -> Vec<HalfSpace> {
    Vec::new()
}
fn keep_none(_: usize) -> bool {
    false
}

/// Interior cells of touching spheres on a lattice have the lattice's void ratio exactly:
/// SC (cube cells of side d): e = d^3 / (pi d^3 / 6) - 1 = 6/pi - 1; FCC (rhombic dodecahedra
/// of volume a^3/4, a = sqrt2 d): e = (sqrt2 d^3 / 2) / (pi d^3 / 6) - 1 = 3 sqrt2 / pi - 1.
/// All cells together fill the box.
#[test]
fn lattices_give_their_exact_void_ratios_and_cells_fill_the_box() {
    let sc: Vec<Vec3> = (0..6 * 6 * 6)
        .map(|k| Vec3::new((k % 6) as f64, (k / 6 % 6) as f64, (k / 36) as f64) * D)
        .collect();
    let mut fcc = Vec::new();
    let a = 2f64.sqrt() * D;
    for k in 0..5 * 5 * 5 {
        let c = Vec3::new((k % 5) as f64, (k / 5 % 5) as f64, (k / 25) as f64) * a;
        for o in [
            [0.0, 0.0, 0.0],
            [0.5, 0.5, 0.0],
            [0.5, 0.0, 0.5],
            [0.0, 0.5, 0.5],
        ] {
            fcc.push(c + Vec3::new(o[0], o[1], o[2]) * a);
        }
    }
    let pi = std::f64::consts::PI;
    for (name, pos, exact) in [
        ("SC", sc, 6.0 / pi - 1.0),
        ("FCC", fcc, 3.0 * 2f64.sqrt() / pi - 1.0),
    ] {
        let radius = vec![0.5 * D; pos.len()];
        let (lo, hi) = (
            Vec3::repeat(-0.7 * D),
            pos.iter().fold(Vec3::zeros(), |m, p| m.sup(p)) + Vec3::repeat(0.7 * D),
        );
        let c = Container {
            min: lo,
            max: hi,
            extra: &no_extra,
            keep: &keep_none,
        };
        let cells = tessellate(&pos, &radius, &c, 1e-9 * D);
        let total: f64 = cells.iter().map(|c| c.volume).sum();
        let box_volume = (hi - lo).product();
        // Only round-off separates the tiling from the box (1e-12 relative per cell).
        assert!(
            (total / box_volume - 1.0).abs() < 1e-10,
            "{name}: cells sum to {total}, box {box_volume}"
        );
        let solid = pi / 6.0 * D.powi(3);
        let interior: Vec<f64> = cells
            .iter()
            .filter(|c| c.boundaries == 0)
            .map(|c| c.volume / solid - 1.0)
            .collect();
        assert!(
            interior.len() > 50,
            "{name}: {} interior cells",
            interior.len()
        );
        for e in &interior {
            assert!((e - exact).abs() < 1e-9, "{name}: e = {e}, exact {exact}");
        }
    }
}

/// The cone of 30 degrees on a 30 mm panel: the repose angle is the lattice cone's slope
/// within 0.5 degrees in both fitted ranges; the uniform panel load gives a flat profile and
/// no dip beyond its sampling error; the counted cells are SC cubes.
#[test]
fn a_lattice_cone_with_a_uniform_load_gives_its_slope_and_a_flat_base_profile() {
    let dir = tempfile::tempdir().unwrap();
    let big_r = 0.03;
    let (mut particles, contacts) = cone(big_r, 30.0, 1e-3);
    let n_pile = particles.len();
    // A particle left in the hopper: no contact, not in the pile.
    particles.push((99_999, Vec3::new(0.0, 0.0, 0.045)));
    write_run(
        dir.path(),
        &scene(panel_walls(big_r)),
        &particles,
        &contacts,
    );
    let r = report(dir.path());
    assert_eq!(r["final_particles"], json!(n_pile));
    for fit in r["repose"]["fits"].as_array().unwrap() {
        let phi = fit["angle_deg"].as_f64().unwrap();
        assert!((phi - 30.0).abs() < 0.5, "{}: {phi} degrees", fit["name"]);
    }
    assert!((r["repose_angle_deg"].as_f64().unwrap() - 30.0).abs() < 0.5);
    // Flat: every ring within three of its errors of the mean pressure.
    let rings = r["base_pressure"]["rings"].as_array().unwrap();
    let (f, a): (f64, f64) = rings.iter().fold((0.0, 0.0), |(f, a), ring| {
        let (ri, ro) = (
            ring["r_inner"].as_f64().unwrap(),
            ring["r_outer"].as_f64().unwrap(),
        );
        (
            f + ring["force"].as_f64().unwrap(),
            a + std::f64::consts::PI * (ro * ro - ri * ri),
        )
    });
    let mean = f / a;
    for ring in rings {
        let (s, e) = (
            ring["stress"].as_f64().unwrap(),
            ring["stress_err"].as_f64().unwrap(),
        );
        assert!(
            (s - mean).abs() < 3.0 * e,
            "ring at {}: {s} +- {e} against {mean}",
            ring["r_inner"]
        );
    }
    let (rd, rd_err) = (
        r["relative_pressure_dip"].as_f64().unwrap(),
        r["relative_pressure_dip_err"].as_f64().unwrap(),
    );
    assert!(rd <= 3.0 * rd_err, "dip {rd} +- {rd_err}");
    // Counted cells are whole cubes: e = 6/pi - 1.
    let e = r["average_void_ratio"].as_f64().unwrap();
    assert!(
        (e - (6.0 / std::f64::consts::PI - 1.0)).abs() < 1e-6,
        "e = {e}"
    );
    for name in bridge::analysis::sandpile::OUTPUTS {
        assert!(dir.path().join(name).exists(), "{name} not written");
    }
    // The same pile under water: the buoyant unit weight (rho_s - rho_w) g (1 - n), so the
    // normalised pressures grow by rho_s / (rho_s - rho_w); with the water surface below the
    // panel it is dry again.
    let mut wet = scene(panel_walls(big_r));
    wet["fluid"] = json!({"cells": [4, 4, 4], "phases": {"water": {"density": 998.2, "viscosity": 1e-3}, "air": {"density": 1.2, "viscosity": 1.8e-5}}, "water_level": 0.04});
    std::fs::write(dir.path().join("scene.json"), wet.to_string()).unwrap();
    let w = report(dir.path());
    assert_eq!(w["case"]["wet"], json!(true));
    let ratio = w["unit_weight"].as_f64().unwrap() / r["unit_weight"].as_f64().unwrap();
    assert!((ratio - (2700.0 - 998.2) / 2700.0).abs() < 1e-12, "{ratio}");
    let grow = w["peak_stress"].as_f64().unwrap() / r["peak_stress"].as_f64().unwrap();
    assert!((grow - 2700.0 / (2700.0 - 998.2)).abs() < 1e-9, "{grow}");
    wet["fluid"]["water_level"] = json!(-0.005);
    std::fs::write(dir.path().join("scene.json"), wet.to_string()).unwrap();
    let d = report(dir.path());
    assert_eq!(d["case"]["wet"], json!(false));
    // Dry in air: (rho_s - rho_air) g (1 - n).
    let ratio = d["unit_weight"].as_f64().unwrap() / r["unit_weight"].as_f64().unwrap();
    assert!((ratio - (2700.0 - 1.2) / 2700.0).abs() < 1e-12, "{ratio}");
}

fn error_of(dir: &Path) -> String {
    let out = analyze(dir);
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    err
}

/// The cone of radius `BAD_R` on its panel: a good run folder `name` under `t`, which a
/// case then spoils.
const BAD_R: f64 = 0.03;
fn good_run(t: &Path, name: &str) -> std::path::PathBuf {
    let (particles, contacts) = cone(BAD_R, 30.0, 1e-3);
    let d = t.join(name);
    write_run(&d, &scene(panel_walls(BAD_R)), &particles, &contacts);
    d
}

#[test]
fn bad_run_folders_give_clear_errors() {
    let big_r = BAD_R;
    let (particles, contacts) = cone(big_r, 30.0, 1e-3);
    let t = tempfile::tempdir().unwrap();
    let case = |name: &str| good_run(t.path(), name);
    let d = case("no-contacts");
    std::fs::remove_file(d.join("contacts_final.csv")).unwrap();
    assert!(error_of(&d).contains("contacts_final.csv: cannot read"));

    let d = case("not-on-panel");
    let pairs: Vec<Row> = cone(big_r, 30.0, 1e-3)
        .1
        .into_iter()
        .filter(|c| c.2.is_none())
        .collect();
    write_run(&d, &scene(panel_walls(big_r)), &particles, &pairs);
    let e = error_of(&d);
    assert!(
        e.contains("no particle is on the panel") && e.contains("walls 0 and 1"),
        "{e}"
    );

    let d = case("empty");
    std::fs::write(
        d.join("particles_final.csv"),
        "id,x,y,z,vx,vy,vz,diameter,material\n",
    )
    .unwrap();
    std::fs::write(
        d.join("contacts_final.csv"),
        "i,j,wall,fx,fy,fz,nx,ny,nz,px,py,pz\n",
    )
    .unwrap();
    assert!(error_of(&d).contains("particles_final.csv: holds no particles"));

    // A heap in the middle of a panel ten times wider: nothing on the flank's range.
    let d = case("empty-flank");
    write_run(&d, &scene(panel_walls(10.0 * big_r)), &particles, &contacts);
    let e = error_of(&d);
    assert!(e.contains("surface points between 0.2R and 0.85R"), "{e}");
}

#[test]
fn malformed_rows_and_scenes_give_clear_errors() {
    let t = tempfile::tempdir().unwrap();
    let case = |name: &str| good_run(t.path(), name);
    let d = case("bad-number");
    let text = std::fs::read_to_string(d.join("particles_final.csv"))
        .unwrap()
        .replacen(",sand\n", ",sand\n7,0.001,abc,0.001,0,0,0,0.002,sand\n", 1);
    std::fs::write(d.join("particles_final.csv"), text).unwrap();
    let e = error_of(&d);
    assert!(
        e.contains("particles_final.csv: line 3: field `y`: 'abc' is not a finite number"),
        "{e}"
    );

    let d = case("short-row");
    let mut text = std::fs::read_to_string(d.join("contacts_final.csv")).unwrap();
    text.push_str("1,2,,0.1\n");
    std::fs::write(d.join("contacts_final.csv"), text).unwrap();
    let e = error_of(&d);
    assert!(
        e.contains("contacts_final.csv: line") && e.contains("4 fields where the header has 12"),
        "{e}"
    );

    let d = case("unknown-particle");
    let mut text = std::fs::read_to_string(d.join("contacts_final.csv")).unwrap();
    text.push_str("1,123456,,0,0,0,0,0,1,0,0,0\n");
    std::fs::write(d.join("contacts_final.csv"), text).unwrap();
    assert!(error_of(&d).contains("field `j`: '123456' is no particle of particles_final.csv"));

    let d = case("no-disc");
    let walls =
        json!([{"type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1], "material": "sand"}]);
    std::fs::write(
        d.join("scene.json"),
        serde_json::to_string(&scene(walls)).unwrap(),
    )
    .unwrap();
    let e = error_of(&d);
    assert!(e.contains("scene.json: `walls`: no `disc` wall"), "{e}");
}

/// A real run folder: a square pyramid of 140 spheres (7 layers of cannonballs) released on
/// a panel with a baffle, settled natively for 0.6 s (kinetic energy about 2e-9 J, about
/// 2 s of wall time). Every headline field of sandpile.json is a number, and at rest the
/// panel and baffle carry the pile's weight: (panel + baffle) / sum m g = 1 (Newton's
/// second law with no acceleration; 0.5% allows for the residual motion).
#[test]
fn a_settled_native_pile_balances_its_weight_and_gives_every_field() {
    let (d, s, n) = (D, D * 1.005, 7usize);
    let mut particles = Vec::new();
    for k in 0..n {
        let m = n - k;
        for i in 0..m {
            for j in 0..m {
                let c = |a: usize| (a as f64 - (m as f64 - 1.0) / 2.0) * s;
                let z = 0.5 * d + 1e-4 + k as f64 * s / 2f64.sqrt();
                particles.push(json!({"id": particles.len() + 1, "position": [c(i), c(j), z], "diameter": d, "material": "sand"}));
            }
        }
    }
    let mut sc = scene(json!([
        {"type": "disc", "center": [0, 0, 0], "radius": 0.011, "material": "steel"},
        {"type": "ring", "center": [0, 0, 0], "radius": 0.011, "height": D, "material": "steel"}
    ]));
    sc["materials"]["steel"] = material(7800.0, 5e7, 0.3, 0.5, 0.7, 0.1);
    sc["name"] = json!("pyramid");
    sc["time"] = json!({"dt": 2e-5, "end": 0.6, "output_interval": 0.1});
    sc["materials"]["sand"]["rolling_friction"] = json!(0.1);
    sc["materials"]["sand"]["restitution"] = json!(0.5);
    sc["contact"]["rolling"] = json!("epsd");
    sc["particles"] = Value::Array(particles);
    sc["trace"] = json!([1]);
    sc["output"] = json!({"vtk": false});
    let run = run_ok(&sc, &["--no-record"]);
    let r = report(&run.out());
    for key in [
        "repose_angle_deg",
        "apex_height",
        "flat_top_height",
        "dip_stress",
        "peak_stress",
        "relative_pressure_dip",
        "average_void_ratio",
        "gamma_shape",
        "gamma_scale",
        "fabric_anisotropy",
    ] {
        assert!(
            r[key].as_f64().is_some_and(f64::is_finite),
            "{key} = {}",
            r[key]
        );
    }
    // Every sphere stays on the panel (none leaves the domain or rests off the pile).
    assert_eq!(r["final_particles"], json!(140));
    let ratio = r["static_balance"]["ratio"].as_f64().unwrap();
    assert!(
        (ratio - 1.0).abs() < 5e-3,
        "panel + baffle carry {ratio} of the weight"
    );
}
