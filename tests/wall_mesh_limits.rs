//! What LIGGGHTS' meshes do that the native walls do not, and what external mode refuses:
//! the second contact next to a facet edge (measured across one facet), mesh contacts named
//! by scene wall in contacts_final.csv, and walls external mode cannot make the same body.

mod common;

use std::f64::consts::PI;

use common::walls::*;
use common::{bridge, run_scene};
use serde_json::json;

/// contacts_final.csv names the scene wall of a mesh contact (LIGGGHTS reports the mesh of
/// each contact): particles resting on a disc, beside a ring, and on top of a cylinder along
/// x carry their weight on the wall the native mode names.
#[test]
#[cfg_attr(
    not(external_liggghts),
    ignore = "liggghts is not on PATH: run `bridge setup external`"
)]
fn mesh_contacts_name_the_scene_wall() {
    let mut sc = scene(
        "contacts",
        LO,
        HI,
        json!([
            {"type": "disc", "center": [0, 0, 0], "radius": R, "material": "m"},
            {"type": "ring", "center": [0, 0, 0], "radius": R, "height": 0.002, "material": "m"},
            {"type": "cylinder", "center": [0.002, 0, 0.008], "axis": [1, 0, 0], "radius": 0.003, "height": 0.005, "material": "m"}
        ]),
        &[
            shot("", [-0.004, 0.0, RP], [0.0; 3], true),
            shot("", [0.0, -R + 1.2 * RP, RP], [0.0; 3], true),
            shot("", [0.004, 0.0, 0.011 + RP], [0.0; 3], true),
        ],
    );
    sc["gravity"] = json!([0, 0, -9.81]);
    sc["time"]["end"] = json!(0.05);
    let mut rows = Vec::new();
    for mode in [&[][..], &["--external"][..]] {
        let r = run_scene(&sc, mode);
        assert_eq!(r.code(), 0, "{}", r.stderr());
        let c = r.csv("contacts_final.csv");
        let mut v: Vec<(String, String, f64)> = (0..c.rows.len())
            .map(|k| {
                (
                    c.rows[k][c.col("i")].clone(),
                    c.rows[k][c.col("wall")].clone(),
                    c.f(k, "fz"),
                )
            })
            .collect();
        v.sort_by(|a, b| a.partial_cmp(b).unwrap());
        rows.push(v);
    }
    let weight = 2500.0 * 4.0 / 3.0 * PI * RP.powi(3) * 9.81;
    let expected = [("0", "0"), ("1", "0"), ("2", "2")];
    for v in &rows {
        let named: Vec<(&str, &str)> = v.iter().map(|(i, w, _)| (i.as_str(), w.as_str())).collect();
        assert_eq!(named, expected, "{rows:?}");
        for (_, _, fz) in v {
            // At rest after 50 ms (the contact time is 0.3 ms): the weight, to 0.1%.
            assert!(
                (fz / weight - 1.0).abs() < 1e-3,
                "fz {fz:e}, weight {weight:e}"
            );
        }
    }
}

/// The limit of LIGGGHTS' meshes (docs/scene-format.md, "Walls in external mode"): a particle
/// whose contact patch reaches the edge a neighbouring facet owns gets a second contact from
/// that facet. Face-on impacts at 16 points across one facet, inside and outside the
/// cylinder: where the patch stays clear of the edges the rebound is the native one;
/// elsewhere it is at worst that of two contacts in parallel (twice the stiffness and the
/// damping on one mass: the damping ratio sqrt(2) times larger), never more.
#[test]
#[cfg_attr(
    not(external_liggghts),
    ignore = "liggghts is not on PATH: run `bridge setup external`"
)]
fn facet_edges_add_at_most_one_contact() {
    let h = 0.01;
    let walls = json!([{"type": "cylinder", "center": [0, 0, 0], "radius": R, "height": h, "material": "m"}]);
    let (n, _) = mesh_of(&walls, R);
    // Peak Hertz overlap at V (E* = E / (2 (1 - nu^2)), m* = m, R* = r) and the angle round
    // the axis the contact patch spans: sqrt(2 r delta) / R.
    let m = 2500.0 * 4.0 / 3.0 * PI * RP.powi(3);
    let e_star = 5e6 / (2.0 * (1.0 - 0.09));
    let delta = (15.0 * m * V * V / (16.0 * e_star * RP.sqrt())).powf(0.4);
    let patch = (2.0 * RP * delta).sqrt() / R;
    let share = patch / (2.0 * PI / n as f64);
    let e_two = hertz_rebound(2.0, m, e_star);
    let e_one = hertz_rebound(1.0, m, e_star);
    assert!((e_one / E - 1.0).abs() < 2e-3, "one contact: {e_one}");
    for (side, rho, vr) in [("inside", R - 1.5 * RP, V), ("outside", R + 1.5 * RP, -V)] {
        let shots: Vec<Shot> = (0..16)
            .map(|i| {
                let f = i as f64 / 16.0;
                let az = 90.0 + ((i * n / 16) as f64 + f) * 360.0 / n as f64;
                let z = if i % 2 == 0 { 0.3 * h } else { 0.7 * h };
                shot("", at(az, rho, z), radial(az, vr, 0.0), true)
            })
            .collect();
        let sc = scene("facet-scan", LO, HI, walls.clone(), &shots);
        let rebound = |extra: &[&str]| -> Vec<f64> {
            let r = run_scene(&sc, extra);
            assert_eq!(r.code(), 0, "{}", r.stderr());
            let p = r.csv("particles_final.csv");
            (0..16)
                .map(|k| p.f(k, "vx").hypot(p.f(k, "vy")) / V)
                .collect()
        };
        let (native, external) = (rebound(&[]), rebound(&["--external"]));
        let clean = (0..16)
            .filter(|&k| (external[k] / native[k] - 1.0).abs() < 0.01)
            .count();
        println!(
            "{side}, N = {n}: rebound / impact speed at facet fractions 0, 1/16, ..., 15/16 from a vertex: native {:.3}-{:.3}, external {}; {clean}/16 within 1% of native (the patch spans {:.1}% of a facet; two contacts: {e_two:.3})",
            native.iter().cloned().fold(1.0, f64::min),
            native.iter().cloned().fold(0.0, f64::max),
            external.iter().map(|e| format!("{e:.3}")).collect::<Vec<_>>().join(" "),
            100.0 * share
        );
        for k in 0..16 {
            // Never above the native rebound, beyond the 1% the step phase makes (see
            // `check`); never below two contacts in parallel (hertz_rebound), beyond 3%: a
            // double contact is stiffer and shorter (36 steps), and its rebound at a vertex
            // moves with the step phase from 0.360 to 0.368 V (start shifted by quarter steps).
            assert!(
                external[k] <= native[k] * 1.01,
                "{side} {k}: {}",
                external[k]
            );
            assert!(external[k] >= e_two * 0.97, "{side} {k}: {}", external[k]);
        }
        // An extra contact needs the patch to reach an owned edge on one side: at most
        // `share` of the positions, plus one sample of 16 for the edges of the band.
        assert!(
            16 - clean <= (16.0 * share).ceil() as usize + 1,
            "{side}: {} of 16 positions off the native rebound",
            16 - clean
        );
    }
}

/// Rebound over impact speed of a sphere (mass m, radius RP, restitution E) striking a wall
/// through `contacts` identical Hertz contacts in parallel (docs/scene-format.md: F = k_n
/// delta - gamma_n v_n, k_n = 4/3 Y* sqrt(r delta), gamma_n = -2 sqrt(5/6) beta sqrt(S_n m),
/// S_n = 2 Y* sqrt(r delta)), integrated with RK4 at 1e-4 of the contact time.
fn hertz_rebound(contacts: f64, m: f64, y_star: f64) -> f64 {
    let beta = E.ln() / (E.ln().powi(2) + PI * PI).sqrt();
    let force = |x: f64, v: f64| -> f64 {
        let d = x.max(0.0);
        let kn = 4.0 / 3.0 * y_star * (RP * d).sqrt();
        let gn = -2.0 * (5.0f64 / 6.0).sqrt() * beta * (2.0 * y_star * (RP * d).sqrt() * m).sqrt();
        -contacts * (kn * d + gn * v) / m
    };
    let (mut x, mut v, dt) = (0.0f64, V, 3e-8);
    loop {
        let (k1x, k1v) = (v, force(x, v));
        let (k2x, k2v) = (
            v + 0.5 * dt * k1v,
            force(x + 0.5 * dt * k1x, v + 0.5 * dt * k1v),
        );
        let (k3x, k3v) = (
            v + 0.5 * dt * k2v,
            force(x + 0.5 * dt * k2x, v + 0.5 * dt * k2v),
        );
        let (k4x, k4v) = (v + dt * k3v, force(x + dt * k3x, v + dt * k3v));
        x += dt / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
        v += dt / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        if x < 0.0 {
            return -v / V;
        }
    }
}

/// What external mode cannot make the same body is refused before any engine starts, with
/// the wall named: a round wall reaching outside the domain (LIGGGHTS drops mesh elements
/// outside its box), and a particle behind a one-sided plane (LIGGGHTS' planes are
/// two-sided). `bridge check` without `--external` accepts both (the native solver runs them).
#[test]
fn external_check_refuses_walls_it_cannot_match() {
    let tall = json!([{"type": "cylinder", "center": [0, 0, -0.02], "radius": R, "height": 0.03, "material": "m"}]);
    let behind =
        json!([{"type": "plane", "point": [0, 0, 0.005], "normal": [0, 0, 1], "material": "m"}]);
    for (walls, says) in [
        (tall, "outside the domain"),
        (behind, "behind this one-sided plane"),
    ] {
        let sc = scene(
            "refused",
            LO,
            HI,
            walls,
            &[shot("", [0.0, 0.0, 0.0], [0.0; 3], false)],
        );
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("scene.json");
        std::fs::write(&path, sc.to_string()).unwrap();
        let plain = bridge()
            .args(["check", "--no-estimate"])
            .arg(&path)
            .output()
            .unwrap();
        let plain_err = String::from_utf8_lossy(&plain.stderr);
        if says.starts_with("behind") {
            // Both modes refuse a particle behind a one-sided plane (scene::placement): the
            // native solver would ignore it where LIGGGHTS cannot place it.
            assert_eq!(plain.status.code(), Some(1), "{plain_err}");
            assert!(plain_err.contains("behind walls[0] (plane)"), "{plain_err}");
            continue;
        }
        assert!(plain.status.success(), "{plain_err}");
        let o = bridge()
            .args(["check", "--external", "--no-estimate"])
            .arg(&path)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{err}");
        assert!(err.contains("walls[0]") && err.contains(says), "{err}");
    }
}
