//! The whole matrix, with `bridge sweep` (ignored: about two minutes natively, plus the few
//! external corners): one sweep per dimension over the base scene of [`super::scenes`],
//! each varied setting linked with the `time` object it needs (the step from `bridge
//! check`'s largest safe dt, the end time from the step count). It writes, under
//! `$BRIDGE_EXTREMES_OUT` (default: a temporary folder), one folder per sweep (sweep.csv,
//! sweep.json, report.md, report.html; the run folders under runs/ are removed after
//! measuring, to keep the committed report small) and corners.md: every corner with its
//! invariants, or the refusal text.

use std::fmt::Write as _;
use std::path::Path;

use serde_json::{json, Value};

use super::common::*;
use super::invariants::{self, ENERGY_TOL};
use super::safe_dt;
use super::scenes::Corner;

/// One sweep: a name, a base corner, and per grid point the corner and the fraction of
/// its safe step.
struct Sweep {
    name: &'static str,
    what: &'static str,
    mode: &'static str,
    paths: &'static str,
    points: Vec<(Corner, f64)>,
}

fn time_of(c: &Corner, dt: f64) -> Value {
    c.scene(dt)["time"].clone()
}

/// The value of `path` in the corner's scene (the settings a sweep varies).
fn at(scene: &Value, path: &str) -> Value {
    let mut v = scene;
    for p in path.split('.') {
        v = match p.parse::<usize>() {
            Ok(i) => &v[i],
            Err(_) => &v[p],
        };
    }
    v.clone()
}

fn sweeps() -> Vec<Sweep> {
    let b = Corner::base;
    let mut out = Vec::new();
    let mut e = Vec::new();
    for x in [1e4, 1e6, 1e8, 1e10, 1e12] {
        for frac in [1.0, 0.25] {
            e.push((
                Corner {
                    youngs_modulus: x,
                    ..b("e")
                },
                frac,
            ));
        }
    }
    e.push((
        Corner {
            youngs_modulus: 1e8,
            ..b("e")
        },
        2.0,
    ));
    out.push(Sweep { name: "stiffness", what: "Young's modulus 1e4..1e12 Pa at the safe dt and a quarter of it (and twice it: refused)", mode: "native", paths: "materials.m.youngs_modulus+time", points: e });
    let rho = [1.05 * 998.2, 2650.0, 8000.0].map(|d| {
        (
            Corner {
                density: d,
                ..b("rho")
            },
            1.0,
        )
    });
    out.push(Sweep {
        name: "density-water",
        what: "particle/water density ratio 1.05, 2.65, 8",
        mode: "native",
        paths: "materials.m.density+time",
        points: rho.to_vec(),
    });
    let air = [300.0, 3000.0].map(|d| {
        (
            Corner {
                density: d,
                air_only: true,
                ..b("rho")
            },
            1.0,
        )
    });
    out.push(Sweep {
        name: "density-air",
        what: "particle/air density ratio 250 and 2500",
        mode: "native",
        paths: "materials.m.density+time",
        points: air.to_vec(),
    });
    let mu = [1e-5, 1e-3, 0.1, 10.0].map(|m| {
        (
            Corner {
                viscosity: m,
                interval: 200,
                ..b("mu")
            },
            1.0,
        )
    });
    out.push(Sweep {
        name: "viscosity",
        what: "water viscosity 1e-5..10 Pa s, 200 DEM steps a fluid step",
        mode: "native",
        paths: "fluid.phases.water.viscosity+time",
        points: mu.to_vec(),
    });
    let mut cells = Vec::new();
    for n in [12, 6, 3, 2, 1] {
        for m in ["centre", "divided"] {
            cells.push((
                Corner {
                    cells: n,
                    void_fraction: m,
                    layers: 2,
                    steps: 1000,
                    ..b("cells")
                },
                1.0,
            ));
        }
    }
    out.push(Sweep { name: "cells", what: "cells of 0.5, 1, 2, 3 and 6 diameters over a dense bed (FCC, 2 cubes high), both void fraction methods", mode: "native", paths: "fluid.cells+coupling.void_fraction+time", points: cells });
    let wide = ["centre", "divided"].map(|m| {
        (
            Corner {
                wide: true,
                void_fraction: m,
                ..b("wide")
            },
            1.0,
        )
    });
    out.push(Sweep {
        name: "cells-20d",
        what: "one cell of 20 diameters across a 20 mm box, both methods",
        mode: "native",
        paths: "coupling.void_fraction+time",
        points: wide.to_vec(),
    });
    let mut iv = Vec::new();
    for n in [1u64, 10, 100, 1000, 10_000] {
        for t in ["explicit", "semi_implicit"] {
            let steps = (3 * n).max(2000);
            iv.push((
                Corner {
                    interval: n,
                    treatment: t,
                    steps,
                    end_max: 1.0,
                    ..b("interval")
                },
                1.0,
            ));
        }
    }
    out.push(Sweep { name: "interval", what: "coupling interval 1..10,000 DEM steps, explicit and semi-implicit drag (three fluid steps at least)", mode: "native", paths: "coupling.interval+coupling.drag_treatment+time", points: iv });
    let shot = super::scenes::Corner::base("re").scene(1e-6)["trace"][0]
        .as_u64()
        .unwrap()
        - 1;
    let re = [
        (1e-3, 1.0),
        (0.01, 0.01),
        (0.1, 1e-3),
        (1.0, 1e-4),
        (10.0, 1e-3),
    ]
    .map(|(v, m)| {
        (
            Corner {
                shot: v,
                viscosity: m,
                steps: 2000,
                ..b("re")
            },
            1.0,
        )
    });
    let re_paths: &'static str = Box::leak(
        format!("particles.{shot}.velocity+fluid.phases.water.viscosity+time").into_boxed_str(),
    );
    out.push(Sweep {
        name: "reynolds",
        what:
            "particle Reynolds number rho_w v d / mu of the shot sphere 1e-3, 1, 100, 1e4 (twice)",
        mode: "native",
        paths: re_paths,
        points: re.to_vec(),
    });
    let ext = [(1e5, 1e-3), (5e6, 10.0)].map(|(e, m)| {
        (
            Corner {
                youngs_modulus: e,
                viscosity: m,
                layers: 0,
                steps: 1000,
                interval: 100,
                ..b("ext")
            },
            1.0,
        )
    });
    out.push(Sweep {
        name: "both-modes",
        what: "soft particles (1e5 Pa) and a 10 Pa s fluid in both modes (two spheres)",
        mode: "both",
        paths: "materials.m.youngs_modulus+fluid.phases.water.viscosity+time",
        points: ext.to_vec(),
    });
    out
}

/// Runs one sweep into `dir`, returns its corners.md rows.
fn run_sweep(s: &Sweep, dir: &Path, tmp: &Path) -> String {
    let base = &s.points[0].0;
    let base_path = tmp.join(format!("{}.json", s.name));
    std::fs::write(&base_path, base.scene(1e-6).to_string()).unwrap();
    let mut values = Vec::new();
    for (c, frac) in &s.points {
        let dt = frac * safe_dt(tmp, c);
        let scene = c.scene(dt);
        let vals: Vec<String> = s
            .paths
            .split('+')
            .map(|p| {
                if p == "time" {
                    time_of(c, dt)
                } else {
                    at(&scene, p)
                }
                .to_string()
            })
            .collect();
        values.push(format!("[{}]", vals.join(",")));
    }
    let out = dir.join(s.name);
    let _ = std::fs::remove_dir_all(&out);
    let r = bridge()
        .args(["sweep", &base_path.display().to_string()])
        .arg("--vary")
        .arg(format!("{}={}", s.paths, values.join(",")))
        .args([
            "--mode",
            s.mode,
            "--reference",
            "finest",
            "--jobs",
            "2",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&r.stdout);
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    let sweep: Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("sweep.json"))
            .unwrap_or_else(|e| panic!("{}: {e}: {stdout} {stderr}", s.name)),
    )
    .unwrap();
    let mut rows = format!(
        "\n## {} ({})\n\n{}\n\n| corner | mode | outcome | max K / bound | water drift | balance | substeps | bed void fraction | wall s |\n|---|---|---|---|---|---|---|---|---|\n",
        s.name, s.mode, s.what
    );
    for p in sweep["points"].as_array().unwrap() {
        let label = p["label"].as_str().unwrap_or("?").replace('|', "/");
        let mode = p["mode"].as_str().unwrap_or("?");
        if p["status"] == json!("invalid") {
            let why = p["error_message"].as_str().unwrap_or("").replace('|', "/");
            let _ = writeln!(
                rows,
                "| {label} | {mode} | **refused**: {why} | | | | | | |"
            );
            continue;
        }
        let run = Path::new(p["dir"].as_str().unwrap());
        let m = invariants::measure(run);
        let v = m.violations();
        let outcome = if v.is_empty() {
            "ok".to_string()
        } else {
            format!("**FAILS**: {}", v.join("; ").replace('|', "/"))
        };
        let _ = writeln!(
            rows,
            "| {label} | {mode} | {outcome} | {:.2e} | {:.1e} | {:.1e} | {} | {:.3} | {:.2} |",
            m.kinetic_max / m.kinetic_bound,
            m.water_drift,
            m.balance,
            m.substeps_max,
            m.bed_void_fraction,
            m.wall_seconds
        );
    }
    let _ = std::fs::remove_dir_all(out.join("runs"));
    rows
}

#[test]
#[ignore = "the whole matrix: about two minutes, writes $BRIDGE_EXTREMES_OUT"]
fn matrix() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = std::env::var("BRIDGE_EXTREMES_OUT")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|_| tmp.path().join("extremes"));
    std::fs::create_dir_all(&dir).unwrap();
    let mut md = format!(
        "# The extremes matrix: every corner\n\nMade by `BRIDGE_EXTREMES_OUT=docs/extremes nice cargo test --release --test extremes -- --ignored matrix` (tests/extremes/matrix.rs), one `bridge sweep` per section. Invariants (tests/extremes/invariants.rs, docs/extremes.md): no NaN or infinity in any output; max over outputs of the particle + fluid kinetic energy over the bound of what the scene can release (<= 1 + {ENERGY_TOL}); water volume drift |V - V0 + outflow| / V0 (<= {:e}); momentum exchange balance of the last exchange (<= {:e}). A refused corner shows `bridge check`'s and `bridge run`'s reason.\n",
        invariants::WATER_TOL,
        invariants::BALANCE_TOL
    );
    let external = need_external("extremes matrix, both modes");
    for s in sweeps() {
        if s.mode == "both" && !external {
            continue;
        }
        md.push_str(&run_sweep(&s, &dir, tmp.path()));
    }
    std::fs::write(dir.join("corners.md"), md).unwrap();
}
