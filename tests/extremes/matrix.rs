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

fn sweep(
    name: &'static str,
    what: &'static str,
    mode: &'static str,
    paths: &'static str,
    points: Vec<(Corner, f64)>,
) -> Sweep {
    Sweep {
        name,
        what,
        mode,
        paths,
        points,
    }
}

/// At the largest safe step.
fn safe(c: Corner) -> (Corner, f64) {
    (c, 1.0)
}

fn sweeps() -> Vec<Sweep> {
    let mut out = contacts_and_densities();
    out.extend(fluids_and_cells());
    out.extend(coupling_and_flow());
    out
}

fn contacts_and_densities() -> Vec<Sweep> {
    let b = Corner::base;
    let mut e = Vec::new();
    for x in [1e4, 1e6, 1e8, 1e10, 1e12] {
        for frac in [1.0, 0.25] {
            let c = Corner {
                youngs_modulus: x,
                ..b("e")
            };
            e.push((c, frac));
        }
    }
    let over = Corner {
        youngs_modulus: 1e8,
        ..b("e")
    };
    e.push((over, 2.0));
    let rho = [1.05 * 998.2, 2650.0, 8000.0].map(|d| {
        safe(Corner {
            density: d,
            ..b("rho")
        })
    });
    let air = [300.0, 3000.0].map(|d| {
        safe(Corner {
            density: d,
            air_only: true,
            ..b("rho")
        })
    });
    vec![
        sweep("stiffness", "Young's modulus 1e4..1e12 Pa at the safe dt and a quarter of it (and twice it: refused)", "native", "materials.m.youngs_modulus+time", e),
        sweep("density-water", "particle/water density ratio 1.05, 2.65, 8", "native", "materials.m.density+time", rho.to_vec()),
        sweep("density-air", "particle/air density ratio 250 and 2500", "native", "materials.m.density+time", air.to_vec()),
    ]
}

fn fluids_and_cells() -> Vec<Sweep> {
    let b = Corner::base;
    let mu = [1e-5, 1e-3, 0.1, 10.0].map(|m| {
        safe(Corner {
            viscosity: m,
            interval: 200,
            ..b("mu")
        })
    });
    let mut cells = Vec::new();
    for n in [12, 6, 3, 2, 1] {
        for m in ["centre", "divided"] {
            cells.push(safe(Corner {
                cells: n,
                void_fraction: m,
                layers: 2,
                steps: 1000,
                ..b("cells")
            }));
        }
    }
    let wide = ["centre", "divided"].map(|m| {
        safe(Corner {
            wide: true,
            void_fraction: m,
            ..b("wide")
        })
    });
    vec![
        sweep("viscosity", "water viscosity 1e-5..10 Pa s, 200 DEM steps a fluid step", "native", "fluid.phases.water.viscosity+time", mu.to_vec()),
        sweep("cells", "cells of 0.5, 1, 2, 3 and 6 diameters over a dense bed (FCC, 2 cubes high), both void fraction methods", "native", "fluid.cells+coupling.void_fraction+time", cells),
        sweep("cells-20d", "one cell of 20 diameters across a 20 mm box, both methods", "native", "coupling.void_fraction+time", wide.to_vec()),
    ]
}

fn coupling_and_flow() -> Vec<Sweep> {
    let b = Corner::base;
    let mut iv = Vec::new();
    for n in [1u64, 10, 100, 1000, 10_000] {
        for t in ["explicit", "semi_implicit"] {
            iv.push(safe(Corner {
                interval: n,
                treatment: t,
                steps: (3 * n).max(2000),
                end_max: 1.0,
                ..b("interval")
            }));
        }
    }
    let shot = b("re").scene(1e-6)["trace"][0].as_u64().unwrap() - 1;
    let re = [
        (1e-3, 1.0),
        (0.01, 0.01),
        (0.1, 1e-3),
        (1.0, 1e-4),
        (10.0, 1e-3),
    ]
    .map(|(v, m)| {
        safe(Corner {
            shot: v,
            viscosity: m,
            steps: 2000,
            ..b("re")
        })
    });
    let re_paths: &'static str = Box::leak(
        format!("particles.{shot}.velocity+fluid.phases.water.viscosity+time").into_boxed_str(),
    );
    let ext = [(1e5, 1e-3), (5e6, 10.0)].map(|(e, m)| {
        safe(Corner {
            youngs_modulus: e,
            viscosity: m,
            layers: 0,
            steps: 1000,
            interval: 40,
            ..b("ext")
        })
    });
    vec![
        sweep("interval", "coupling interval 1..10,000 DEM steps, explicit and semi-implicit drag (three fluid steps at least)", "native", "coupling.interval+coupling.drag_treatment+time", iv),
        sweep("reynolds", "particle Reynolds number rho_w v d / mu of the shot sphere 1e-3, 1, 100, 1e4 (twice)", "native", re_paths, re.to_vec()),
        sweep("both-modes", "soft particles (1e5 Pa) and a 10 Pa s fluid in both modes (two spheres)", "both", "materials.m.youngs_modulus+fluid.phases.water.viscosity+time", ext.to_vec()),
    ]
}

/// Runs one sweep into `dir`, returns its corners.md rows.
fn run_sweep(s: &Sweep, dir: &Path, tmp: &Path) -> String {
    let base = &s.points[0].0;
    let base_path = tmp.join(format!("{}.json", s.name));
    std::fs::write(&base_path, base.scene(1e-6).to_string()).unwrap();
    let values = vary_values(s, tmp);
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
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    let head = format!("\n## {} ({})\n\n{}\n\n", s.name, s.mode, s.what);
    let Ok(text) = std::fs::read_to_string(out.join("sweep.json")) else {
        // The whole sweep refused before any run: that is the corner's outcome.
        let why = stderr.trim().replace('\n', " ");
        return format!("{head}**refused** by `bridge sweep` before any run: {why}\n");
    };
    let sweep: Value = serde_json::from_str(&text).unwrap();
    let mut rows = format!(
        "{head}| corner | mode | outcome | max K / bound | water drift | balance | substeps | bed void fraction | wall s |\n|---|---|---|---|---|---|---|---|---|\n"
    );
    for p in sweep["runs"].as_array().unwrap() {
        rows.push_str(&corner_row(p));
    }
    let _ = std::fs::remove_dir_all(out.join("runs"));
    rows
}

/// Each corner's values of the sweep's linked paths, `[v1,v2,...]` (its time with the dt of
/// the corner's fraction of the safe dt).
fn vary_values(s: &Sweep, tmp: &Path) -> Vec<String> {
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
    values
}

/// One run's corners.md row: refused, or its invariants measured.
fn corner_row(p: &Value) -> String {
    let mut rows = String::new();
    let dt = p["settings"]
        .as_array()
        .and_then(|s| s.iter().find(|x| x[0] == json!("time")))
        .and_then(|x| serde_json::from_str::<Value>(x[1].as_str()?).ok())
        .and_then(|t| t["dt"].as_f64())
        .unwrap_or(f64::NAN);
    let label = format!(
        "{}, dt {dt:.3e}",
        p["label"].as_str().unwrap_or("?").replace('|', "/")
    );
    let mode = p["mode"].as_str().unwrap_or("?");
    if p["status"] == json!("invalid") {
        let why = p["error_message"].as_str().unwrap_or("").replace('|', "/");
        let _ = writeln!(
            rows,
            "| {label} | {mode} | **refused**: {why} | | | | | | |"
        );
        return rows;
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
