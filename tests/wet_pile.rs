//! A wet pile whose pour lifts the water to the open top (issue 15), natively and against
//! the external engines.
//!
//! The scene, made smaller so that each run fits in well under a minute: 600 grains
//! of 2 mm (not 3000) poured at 1500 /s onto a 15 mm disc with a 2 mm ring, in a
//! 40 x 40 x 40 mm domain (not 60 x 60 x 70) of 8 x 8 x 8 cells (5 mm), water 3 mm below
//! the open top (the issue: 5 mm). The grains displace 2.5e-6 m^3, 1.6 mm of water over the
//! cross-section, so the surface reaches the top cell and water leaves. Before the fix
//! (open faces took the water fraction of the cell inside for inflow too) this scene
//! failed the same way as the issue's: after the pour the fluid's largest speed grew from
//! 0.04 m/s at 1.2 s to 0.83 m/s at 2.0 s, the water volume rose 3.7% from its low and
//! the panel carried 0.85 of the grains' weight instead of their buoyant weight (0.63).

mod common;

use common::{bridge, run_ok, Csv};
use serde_json::{json, Value};
use std::path::Path;

const RHO_P: f64 = 2700.0;
const RHO_W: f64 = 998.2;
const G: f64 = 9.81;
const PANEL: f64 = 0.015;

fn scene(end: f64) -> Value {
    json!({
        "name": "pile-wet-small", "gravity": [0, 0, -G],
        "domain": {"min": [-0.02, -0.02, -0.005], "max": [0.02, 0.02, 0.035]},
        "time": {"dt": 2e-05, "end": end, "output_interval": 0.05},
        "materials": {"sand": {"density": RHO_P, "youngs_modulus": 5e6, "poisson_ratio": 0.3,
                               "restitution": 0.7, "friction": 0.7, "rolling_friction": 0.0}},
        "contact": {"model": "hertz", "rolling": "constant_torque"},
        "walls": [{"type": "disc", "center": [0, 0, 0], "radius": PANEL, "material": "sand"},
                  {"type": "ring", "center": [0, 0, 0], "radius": PANEL, "height": 0.002, "material": "sand"}],
        "pour": {"region": {"type": "cylinder", "center": [0, 0, 0.02], "radius": 0.005, "height": 0.01},
                 "count": 600, "rate": 1500, "interval": 0.05, "diameter": 0.002, "material": "sand",
                 "velocity": [0, 0, -0.2], "seed": 1},
        "trace": [],
        "output": {"vtk": false},
        "fluid": {"cells": [8, 8, 8], "water_level": 0.032,
                  "phases": {"water": {"density": RHO_W, "viscosity": 0.001},
                             "air": {"density": 1.2, "viscosity": 1.8e-05}}},
        "coupling": {"interval": 50}
    })
}

/// The grains on the panel (centre above it, within its radius) and what the panel carries.
struct Panel {
    count: usize,
    /// Sum of the z-forces of the contacts on the disc and the ring (N).
    force: f64,
    weight: f64,
    kinetic: f64,
    /// The pile's potential energy over one grain diameter, N m g d (J).
    scale: f64,
}

impl Panel {
    fn read(dir: &Path) -> Panel {
        let p = Csv::read(&dir.join("particles_final.csv"));
        let (mut count, mut mass, mut kinetic) = (0, 0.0, 0.0);
        for k in 0..p.rows.len() {
            let (x, y, z) = (p.f(k, "x"), p.f(k, "y"), p.f(k, "z"));
            if x.hypot(y) <= PANEL && z > 0.0 {
                let d = p.f(k, "diameter");
                let m = RHO_P * std::f64::consts::PI / 6.0 * d.powi(3);
                let v2 = p.f(k, "vx").powi(2) + p.f(k, "vy").powi(2) + p.f(k, "vz").powi(2);
                count += 1;
                mass += m;
                kinetic += 0.5 * m * v2;
            }
        }
        let c = Csv::read(&dir.join("contacts_final.csv"));
        let wall = c.col("wall");
        let force = (0..c.rows.len())
            .filter(|&k| !c.rows[k][wall].is_empty())
            .map(|k| c.f(k, "fz"))
            .sum();
        Panel {
            count,
            force,
            weight: mass * G,
            kinetic,
            scale: mass * G * 0.002,
        }
    }

    fn buoyant_weight(&self) -> f64 {
        self.weight * (1.0 - RHO_W / RHO_P)
    }
}

#[test]
fn a_pour_that_lifts_the_water_to_the_open_top_comes_to_rest() {
    // 2 s: the fault appeared from 1.35 s on.
    let r = run_ok(&scene(2.0), &[]);
    assert_eq!(r.summary()["status"], "completed", "{}", r.stderr());
    let f = r.csv("fluid.csv");
    let n = f.rows.len();
    // Water volume + outflow is conserved: the transport is in flux form and the outflow
    // sums the open faces' fluxes, so only the clip to [0, 1] (round-off, about 1e-19 m^3
    // a step here) and summation round-off move it: 2000 steps give about 1e-11; 1e-9.
    let v0 = f.f(0, "water_volume");
    let out = f.f(n - 1, "water_outflow");
    for k in 0..n {
        let c = f.f(k, "water_volume") + f.f(k, "water_outflow");
        assert!(
            (c / v0 - 1.0).abs() < 1e-9,
            "t = {}: water + outflow {c:e} against {v0:e}",
            f.f(k, "time")
        );
    }
    // Water did leave, so the scene exercises the open top: the surface, lifted 1.6 mm
    // to 1.4 mm below the top, lies in the top cell (30-35 mm), and the flow through the
    // top face carries that cell's water fraction. (A sharp surface would keep the water
    // in; measured 3.8e-6 m^3, more than the grains' 2.5e-6 m^3: the circulation left
    // by the pour keeps trading the top cell's water for air, 1e-6 m^3/s at 0.015 m/s.)
    let grains = 600.0 * std::f64::consts::PI / 6.0 * 8e-9;
    assert!(
        out > 0.3 * grains,
        "outflow {out:e} m^3 for {grains:e} m^3 of grains"
    );
    // The fluid's speed is bounded once the pour is over (its last grains went in at
    // 0.75 s): below 1/5 of a grain's terminal speed in water (0.24 m/s, `bridge check`)
    // from 1 s on, and falling. Before the fix it grew to 0.83 m/s.
    let speeds: Vec<f64> = (0..n)
        .filter(|&k| f.f(k, "time") >= 1.0 - 1e-9)
        .map(|k| f.f(k, "max_speed"))
        .collect();
    let top = speeds.iter().cloned().fold(0.0, f64::max);
    assert!(top < 0.05, "fluid speed {top} m/s after the pour");
    assert!(speeds[speeds.len() - 1] < speeds[0], "{speeds:?}");
    // At rest, the panel carries the grains' buoyant weight: 2% (measured 0.01%).
    let p = Panel::read(&r.out());
    assert!(p.kinetic < 1e-4 * p.scale, "not at rest: {} J", p.kinetic);
    let ratio = p.force / p.buoyant_weight();
    assert!(
        (ratio - 1.0).abs() < 0.02,
        "panel force / buoyant weight {ratio}"
    );
    // The recording gives fluid.csv back byte for byte, outflow included.
    let replayed = r.dir.path().join("replayed");
    let o = bridge()
        .arg("replay")
        .arg(r.out())
        .arg("--out")
        .arg(&replayed)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        std::fs::read(r.out().join("fluid.csv")).unwrap()
            == std::fs::read(replayed.join("fluid.csv")).unwrap()
    );
}

#[test]
#[cfg_attr(
    not(external_engines),
    ignore = "external mode not set up: run `bridge setup external`"
)]
fn the_wet_pile_agrees_with_the_external_engines() {
    // 1.2 s: both piles at rest (the last grains land by 0.9 s).
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("scene.json");
    std::fs::write(&path, scene(1.2).to_string()).unwrap();
    let mut piles = Vec::new();
    for mode in ["--native", "--external"] {
        let out = dir.path().join(mode.trim_start_matches('-'));
        let o = bridge()
            .args(["run", mode])
            .arg(&path)
            .arg("--out")
            .arg(&out)
            .arg("--no-record")
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "{mode}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        piles.push(Panel::read(&out));
    }
    let (n, e) = (&piles[0], &piles[1]);
    println!(
        "on the panel: native {} external {}; panel force / buoyant weight: native {:.4} external {:.4}",
        n.count,
        e.count,
        n.force / n.buoyant_weight(),
        e.force / e.buoyant_weight()
    );
    // The same coupling code, two DEM engines and two fluid solvers (measured before the
    // divided method's velocity fix: 568 against 562 grains, forces within 0.2%; after it:
    // 583 against 563). The count is more robust here
    // because the 15 mm panel keeps 95% of the grains. It is not where the panel sheds a
    // third: with a 12 mm panel single runs differed by 7-9% wet and 8% dry (native 364,
    // external 341 wet; 312 and 288 dry), when the two modes poured different sequences
    // (LIGGGHTS drew its own insertion positions; bridge now places both, the same
    // sequence) and native seeds alone spreading 2%.
    // Single runs are chaotic in the count: solver round-off alone moves it (the multigrid
    // pressure solve, equal to PCG/DIC within 1e-11, gave 572 against 568), and native seeds
    // 1-4 give 583, 568, 573 and 579 (sigma 1.1%). Two single runs then differ by sigma
    // sqrt(2) = 1.6% from the pour alone; 5% is three of those (measured 583 against 563,
    // 3.5%, with LIGGGHTS' own pour; 583 against 569, 2.4%, with the same pour in both).
    let dc = (n.count as f64 / e.count as f64 - 1.0).abs();
    assert!(
        dc < 0.05,
        "grains on the panel: native {} external {}",
        n.count,
        e.count
    );
    // The panel force per buoyant weight of the grains on it, so that the count's scatter
    // above does not enter: each mode's balance, within 2% of each other (measured 0.9990
    // against 1.0042).
    let (bn, be) = (n.force / n.buoyant_weight(), e.force / e.buoyant_weight());
    assert!(
        (bn / be - 1.0).abs() < 0.02,
        "panel force / buoyant weight: native {bn} external {be}"
    );
}

#[test]
fn check_warns_that_the_pour_lifts_the_water_to_the_open_top() {
    let check = |s: &Value| {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("scene.json");
        std::fs::write(&path, s.to_string()).unwrap();
        let o = bridge()
            .args(["check", "--no-estimate"])
            .arg(&path)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stdout).into_owned()
    };
    // 600 grains of 2 mm over 40 x 40 mm: 600 pi/6 (2 mm)^3 / 1600 mm^2 = 1.57 mm; with
    // one 5 mm cell the surface needs 6.57 mm below the open top and has 3.
    let text = check(&scene(1.0));
    let warning = text
        .lines()
        .find(|l| l.starts_with("warning: the particles that can end up under water"))
        .unwrap_or_else(|| panic!("no free-surface warning:\n{text}"));
    for part in [
        "by up to 1.57 mm",
        "Headroom needed: 6.57 mm",
        "available 3.00 mm",
    ] {
        assert!(warning.contains(part), "{part}: {warning}");
    }
    // 7 mm below the top, it is quiet; with a closed top, too.
    let mut low = scene(1.0);
    low["fluid"]["water_level"] = json!(0.028);
    assert!(!check(&low).contains("raise the free surface"));
    let mut closed = scene(1.0);
    closed["fluid"]["boundaries"] = json!({"zmax": "wall", "xmax": "open"});
    let text = check(&closed);
    assert!(!text.contains("raise the free surface"), "{text}");
    assert!(text.contains("touches the open xmax face"), "{text}");
}
