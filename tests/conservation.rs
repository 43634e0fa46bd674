//! Elastic collisions (e = 1, no friction) conserve energy over 1e5 steps, and a Hooke
//! column at rest is compressed contact by contact by the weight above over k_n.

mod common;
use common::*;
use serde_json::json;

// Velocity Verlet is symplectic: its energy error stays bounded, of order (omega dt)^2
// during a contact (omega^-1 ~ t_c / 3). With 100 steps per contact that is ~1e-3 of the
// energy held in one contact spring at peak; averaged over 27 particles, most of them in
// free flight, the total stays within 1e-4 (issue) of its start.
#[test]
fn elastic_collisions_conserve_energy_over_1e5_steps() {
    let d = 0.002;
    let mut particles = Vec::new();
    let mut id = 1;
    // A 3x3x3 lattice with pseudo-random velocities (fixed, reproducible).
    for i in 0..3 {
        for j in 0..3 {
            for k in 0..3 {
                let h = ((i * 7 + j * 13 + k * 29) % 17) as f64 / 17.0 - 0.5;
                let g = ((i * 11 + j * 5 + k * 3) % 13) as f64 / 13.0 - 0.5;
                particles.push(json!({
                    "id": id,
                    "position": [0.003 + 0.004 * i as f64, 0.003 + 0.004 * j as f64, 0.003 + 0.004 * k as f64],
                    "velocity": [0.4 * h, 0.4 * g, 0.4 * (h - g)],
                    "diameter": d, "material": "m"
                }));
                id += 1;
            }
        }
    }
    let scene = json!({
        "name": "elastic-box",
        "gravity": [0, 0, 0],
        "domain": {"min": [0, 0, 0], "max": [0.014, 0.014, 0.014]},
        "time": {"dt": 2e-6, "end": 0.2, "output_interval": 2e-4},
        "materials": {"m": material(2500.0, 1e7, 0.3, 1.0, 0.0, 0.0)},
        "contact": {"model": "hertz"},
        "walls": [{"type": "domain", "material": "m"}],
        "particles": particles,
        "output": {"vtk": false}
    });
    let r = run_ok(&scene, &[]);
    assert_eq!(r.summary()["dem_steps"], json!(100_000));
    let e = r.csv("energy.csv");
    let e0 = e.f(0, "total");
    assert!(e0 > 0.0);
    let mut worst: f64 = 0.0;
    let mut collisions_seen = false;
    for k in 0..e.rows.len() {
        worst = worst.max((e.f(k, "total") / e0 - 1.0).abs());
        collisions_seen |= e.f(k, "elastic") > 0.0;
    }
    assert!(
        collisions_seen,
        "no contact was ever active: the test would prove nothing"
    );
    assert!(
        worst < 1e-4,
        "energy drifts by {worst} of its initial value"
    );
}

// Theory: at rest, contact k (from the bottom; the floor is contact 0) carries the weight of
// the particles above it, so its overlap is (n - k) m g / k_n. Tolerance 0.5% (issue); the
// residual motion after 0.5 s of damped settling (e = 0.3) is far below that.
#[test]
fn hooke_column_compressed_by_weight_above() {
    let (d, n, kn, rho, g) = (0.001, 10usize, 100.0, 2650.0, 9.81);
    let particles: Vec<_> = (0..n)
        .map(|k| json!({"id": k + 1, "position": [0, 0, d / 2.0 + k as f64 * d], "diameter": d, "material": "m"}))
        .collect();
    let scene = json!({
        "name": "hooke-column",
        "gravity": [0, 0, -g],
        "domain": {"min": [-0.001, -0.001, 0], "max": [0.001, 0.001, 0.012]},
        "time": {"dt": 1e-5, "end": 0.5, "output_interval": 0.01},
        "materials": {"m": material(rho, 1e7, 0.3, 0.3, 0.0, 0.0)},
        "contact": {"model": "hooke", "normal_stiffness": kn, "tangential_stiffness": 2.0 / 7.0 * kn},
        "walls": [{"type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1], "material": "m"}],
        "particles": particles,
        "output": {"vtk": false}
    });
    let r = run_ok(&scene, &[]);
    let p = r.csv("particles_final.csv");
    let m = rho * std::f64::consts::PI / 6.0 * d * d * d;
    let z: Vec<f64> = (0..n).map(|k| p.f(k, "z")).collect();
    for k in 0..n {
        let overlap = if k == 0 {
            d / 2.0 - z[0]
        } else {
            d - (z[k] - z[k - 1])
        };
        let expected = (n - k) as f64 * m * g / kn;
        assert!(
            (overlap / expected - 1.0).abs() < 0.005,
            "contact {k}: overlap {overlap}, theory {expected}"
        );
    }
    // contacts_final.csv agrees: the floor contact carries the whole weight.
    let c = r.csv("contacts_final.csv");
    let floor: Vec<usize> = (0..c.rows.len())
        .filter(|&k| !c.rows[k][c.col("wall")].is_empty())
        .collect();
    assert_eq!(floor.len(), 1);
    let fz = c.f(floor[0], "fz");
    assert!(
        (fz / (n as f64 * m * g) - 1.0).abs() < 0.005,
        "floor force {fz}"
    );
}
