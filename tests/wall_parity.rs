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

use std::f64::consts::PI;

use common::{bridge, need_liggghts, run_scene, Csv};
use serde_json::{json, Value};

/// Particle radius (m), speed (m/s), restitution, duration (s).
const RP: f64 = 0.001;
const V: f64 = 0.2;
const E: f64 = 0.5;
const T_END: f64 = 0.02;
/// Wall radius of the round walls (m).
const R: f64 = 0.01;

struct Shot {
    pos: [f64; 3],
    vel: [f64; 3],
    what: &'static str,
    /// Whether it touches the wall (otherwise it must fly straight in both modes).
    touches: bool,
    /// Whether the mesh's offset eps lies across the approach (a rim struck from above half
    /// a radius beyond it) rather than along it.
    across: bool,
}

fn shot(what: &'static str, pos: [f64; 3], vel: [f64; 3], touches: bool) -> Shot {
    Shot {
        pos,
        vel,
        what,
        touches,
        across: false,
    }
}

/// A point at azimuth `az` (degrees from +x), distance `rho` from the z axis, height `z`.
fn at(az: f64, rho: f64, z: f64) -> [f64; 3] {
    let a = az.to_radians();
    [rho * a.cos(), rho * a.sin(), z]
}

/// A velocity of radial component `vr` at azimuth `az`, axial `vz`.
fn radial(az: f64, vr: f64, vz: f64) -> [f64; 3] {
    let a = az.to_radians();
    [vr * a.cos(), vr * a.sin(), vz]
}

/// Azimuth (degrees) of the centre of facet k of a mesh N round the z axis.
fn facet_centre(n: usize, k: usize) -> f64 {
    90.0 + (k as f64 + 0.5) * 360.0 / n as f64
}

fn scene(name: &str, lo: [f64; 3], hi: [f64; 3], walls: Value, shots: &[Shot]) -> Value {
    let particles: Vec<Value> = shots
        .iter()
        .enumerate()
        .map(|(i, s)| json!({"id": i, "position": s.pos, "velocity": s.vel, "diameter": 2.0 * RP, "material": "m"}))
        .collect();
    json!({
        "name": name,
        "gravity": [0, 0, 0],
        "domain": {"min": lo, "max": hi},
        "time": {"dt": 1e-5, "end": T_END, "output_interval": 0.0005},
        "materials": {"m": {"density": 2500, "youngs_modulus": 5e6, "poisson_ratio": 0.3,
            "restitution": E, "friction": 0.3, "rolling_friction": 0.05}},
        "contact": {"model": "hertz"},
        "walls": walls,
        "particles": particles,
        "trace": "all",
        "output": {"vtk": false}
    })
}

/// (segments round, largest distance to the exact surface) of each meshed wall, from
/// `bridge check --external`.
fn meshes(scene: &Value) -> Vec<(usize, f64)> {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("scene.json");
    std::fs::write(&path, scene.to_string()).unwrap();
    let o = bridge()
        .args(["check", "--external"])
        .arg(&path)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    text.lines()
        .filter(|l| l.contains(": mesh of "))
        .map(|l| {
            let n = l.split('(').nth(1).unwrap().split(' ').next().unwrap();
            let d = l
                .split("exact surface ")
                .nth(1)
                .unwrap()
                .split(' ')
                .next()
                .unwrap();
            (n.parse().unwrap_or(0), d.parse().unwrap())
        })
        .collect()
}

/// Per particle: (largest position difference over the trace, velocity difference at the
/// end, native velocity change from start to end).
fn both_modes(scene: &Value) -> Vec<(f64, f64, f64)> {
    let native = run_scene(scene, &[]);
    let external = run_scene(scene, &["--external"]);
    assert_eq!(native.code(), 0, "{}", native.stderr());
    assert_eq!(external.code(), 0, "{}", external.stderr());
    let (tn, te) = (native.csv("trace.csv"), external.csv("trace.csv"));
    let n = scene["particles"].as_array().unwrap().len();
    (0..n as u64)
        .map(|id| {
            let (a, b) = (tn.of_id(id), te.of_id(id));
            assert_eq!(a.len(), b.len(), "particle {id}: trace lengths");
            let get = |t: &Csv, row: usize, c: [&str; 3]| c.map(|c| t.f(row, c));
            let dist = |p: [f64; 3], q: [f64; 3]| {
                ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
            };
            let (xyz, vel) = (["x", "y", "z"], ["vx", "vy", "vz"]);
            let dx = a
                .iter()
                .zip(&b)
                .map(|(&i, &j)| dist(get(&tn, i, xyz), get(&te, j, xyz)))
                .fold(0.0, f64::max);
            let (la, lb) = (*a.last().unwrap(), *b.last().unwrap());
            let dv = dist(get(&tn, la, vel), get(&te, lb, vel));
            let change = dist(get(&tn, la, vel), get(&tn, a[0], vel));
            (dx, dv, change)
        })
        .collect()
}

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

const LO: [f64; 3] = [-0.02, -0.02, -0.01];
const HI: [f64; 3] = [0.02, 0.02, 0.025];

/// The segments round of the one meshed wall of `walls`, and its reported error; checks
/// that the report is the inscribed polygon's R (1 - cos(pi/N)).
fn mesh_of(walls: &Value, r_max: f64) -> (usize, f64) {
    let probe = scene(
        "probe",
        LO,
        HI,
        walls.clone(),
        &[shot("", [0.0, 0.0, 0.02], [0.0; 3], false)],
    );
    let m = meshes(&probe);
    assert_eq!(m.len(), 1, "{m:?}");
    let (n, d) = m[0];
    let formula = r_max * (1.0 - (PI / n as f64).cos());
    // The report is printed to 4 significant digits.
    assert!(
        (d / formula - 1.0).abs() < 1e-3,
        "reported {d:e}, R (1 - cos(pi/N)) = {formula:e}"
    );
    // The facet count keeps the mesh within 1% of the particle radius.
    assert!(d <= 0.01 * RP * 1.001, "{d:e}");
    (n, d)
}

#[test]
fn cylinder_is_the_same_body() {
    if !need_liggghts("cylinder_is_the_same_body") {
        return;
    }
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
fn cone_is_the_same_body() {
    if !need_liggghts("cone_is_the_same_body") {
        return;
    }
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
fn disc_is_the_same_body() {
    if !need_liggghts("disc_is_the_same_body") {
        return;
    }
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
fn ring_is_the_same_body() {
    if !need_liggghts("ring_is_the_same_body") {
        return;
    }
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
fn plane_is_the_same_body() {
    if !need_liggghts("plane_is_the_same_body") {
        return;
    }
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
fn domain_is_the_same_body() {
    if !need_liggghts("domain_is_the_same_body") {
        return;
    }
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

/// contacts_final.csv names the scene wall of a mesh contact (LIGGGHTS reports the mesh of
/// each contact): particles resting on a disc, beside a ring, and on top of a cylinder along
/// x carry their weight on the wall the native mode names.
#[test]
fn mesh_contacts_name_the_scene_wall() {
    if !need_liggghts("mesh_contacts_name_the_scene_wall") {
        return;
    }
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
fn facet_edges_add_at_most_one_contact() {
    if !need_liggghts("facet_edges_add_at_most_one_contact") {
        return;
    }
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
        let plain = bridge().arg("check").arg(&path).output().unwrap();
        assert!(
            plain.status.success(),
            "{}",
            String::from_utf8_lossy(&plain.stderr)
        );
        let o = bridge()
            .args(["check", "--external"])
            .arg(&path)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{err}");
        assert!(err.contains("walls[0]") && err.contains(says), "{err}");
    }
}
