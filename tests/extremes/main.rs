//! The extremes matrix (docs/extremes.md): each corner either runs with every invariant of
//! [`invariants`] holding, or is refused by `bridge check` and `bridge run` before the first
//! step with the reason and a setting that works. The tests here are a fast subset (a few
//! seconds each); `matrix` (ignored) runs the whole matrix with `bridge sweep` and writes
//! docs/extremes/:
//!
//! ```sh
//! BRIDGE_EXTREMES_OUT=docs/extremes nice cargo test --release --test extremes -- --ignored matrix
//! ```

#[path = "../common/mod.rs"]
mod common;

mod invariants;
mod matrix;
mod scenes;
mod watchdog;

use std::path::Path;

use common::*;
use scenes::Corner;

/// How a corner ended.
#[derive(Debug)]
pub enum Outcome {
    Ran {
        dt: f64,
        measured: invariants::Measured,
    },
    /// Refused before the first step: `bridge check`'s message and `bridge run`'s.
    Refused { check: String, run: String },
}

/// The largest safe dt `bridge check` prints for the corner (it prints it also when it
/// refuses the fluid settings). A corner refused before that (the centre method on cells
/// smaller than a particle) takes the step of the same corner with the divided method: the
/// DEM step does not depend on it.
pub fn safe_dt(dir: &Path, c: &Corner) -> f64 {
    let probe = |c: &Corner| {
        let path = dir.join(format!("{}-probe.json", c.name));
        std::fs::write(&path, c.scene(1e-9).to_string()).unwrap();
        let out = bridge().arg("check").arg(&path).output().unwrap();
        let text = String::from_utf8_lossy(&out.stdout).into_owned();
        let found = text
            .lines()
            .find_map(|l| l.strip_prefix("largest safe dt: "))
            .map(|l| l.trim_end_matches(" s").parse::<f64>().unwrap());
        (found, text + &String::from_utf8_lossy(&out.stderr))
    };
    match probe(c) {
        (Some(dt), _) => dt,
        (None, text) if c.void_fraction == "centre" => {
            let divided = Corner {
                void_fraction: "divided",
                ..c.clone()
            };
            probe(&divided)
                .0
                .unwrap_or_else(|| panic!("{}: no safe dt in {text}", c.name))
        }
        (None, text) => panic!("{}: no safe dt in {text}", c.name),
    }
}

/// Checks, then runs the corner at `dt` in `mode` ("--native" or "--external").
pub fn run_corner(dir: &Path, c: &Corner, dt: f64, mode: &str) -> Outcome {
    let path = dir.join(format!("{}.json", c.name));
    std::fs::write(&path, c.scene(dt).to_string()).unwrap();
    let mut check = bridge();
    check.arg("check").arg(&path);
    if mode == "--external" {
        check.arg("--external");
    }
    let check = check.output().unwrap();
    let out = dir.join(format!("{}-{}", c.name, &mode[2..]));
    let run = bridge()
        .args(["run", mode])
        .arg(&path)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let stderr = |o: &std::process::Output| String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(!stderr(&run).contains("panicked"), "{}", stderr(&run));
    if check.status.code() == Some(1) {
        assert_eq!(
            run.status.code(),
            Some(1),
            "{}: check refused, run did not",
            c.name
        );
        assert!(
            !out.join("summary.json").exists(),
            "{}: refused, yet a run started",
            c.name
        );
        return Outcome::Refused {
            check: stderr(&check),
            run: stderr(&run),
        };
    }
    Outcome::Ran {
        dt,
        measured: invariants::measure(&out),
    }
}

/// Runs the corner at the fraction `frac` of its safe step and asserts every invariant.
fn holds(dir: &Path, c: &Corner, frac: f64) -> invariants::Measured {
    let dt = frac * safe_dt(dir, c);
    match run_corner(dir, c, dt, "--native") {
        Outcome::Ran { measured, .. } => {
            let v = measured.violations();
            assert!(v.is_empty(), "{} at dt = {dt:e}: {}", c.name, v.join("; "));
            measured
        }
        Outcome::Refused { check, .. } => panic!("{}: refused: {check}", c.name),
    }
}

/// Asserts that the corner is refused by check and run, with every needle in both.
fn refused(dir: &Path, c: &Corner, dt: f64, needles: &[&str]) -> String {
    match run_corner(dir, c, dt, "--native") {
        Outcome::Refused { check, run } => {
            for n in needles {
                assert!(check.contains(n), "{}: check lacks '{n}': {check}", c.name);
                assert!(run.contains(n), "{}: run lacks '{n}': {run}", c.name);
            }
            check
        }
        Outcome::Ran { .. } => panic!("{}: ran, should be refused", c.name),
    }
}

#[test]
fn contacts_from_1e4_to_1e12_pa_at_the_rayleigh_limit_and_below() {
    let dir = tempfile::tempdir().unwrap();
    for (e, frac) in [(1e4, 1.0), (1e12, 1.0), (1e12, 0.25)] {
        let c = Corner {
            youngs_modulus: e,
            steps: 2000,
            ..Corner::base(&format!("e{e:e}-{frac}"))
        };
        holds(dir.path(), &c, frac);
    }
    // Twice the safe step: refused with the limit and the value that works, which runs.
    let c = Corner {
        youngs_modulus: 1e10,
        steps: 2000,
        ..Corner::base("e1e10-over")
    };
    let safe = safe_dt(dir.path(), &c);
    refused(
        dir.path(),
        &c,
        2.0 * safe,
        &[
            "time.dt",
            "Rayleigh time",
            &format!("largest safe value is {safe:.3e} s"),
        ],
    );
    holds(dir.path(), &c, 1.0);
}

#[test]
fn density_ratios_from_1_05_to_2500() {
    let dir = tempfile::tempdir().unwrap();
    let light = Corner {
        density: 1.05 * 998.2,
        ..Corner::base("ratio-1.05")
    };
    holds(dir.path(), &light, 1.0);
    let in_air = Corner {
        density: 3000.0,
        air_only: true,
        ..Corner::base("ratio-2500")
    };
    assert_eq!(in_air.density / in_air.fluid_density(), 2500.0);
    holds(dir.path(), &in_air, 1.0);
}

#[test]
fn viscosity_from_1e_5_to_10_pa_s() {
    let dir = tempfile::tempdir().unwrap();
    for mu in [1e-5, 10.0] {
        let c = Corner {
            viscosity: mu,
            interval: 200,
            ..Corner::base(&format!("mu{mu:e}"))
        };
        let m = holds(dir.path(), &c, 1.0);
        if mu == 10.0 {
            // nu dt_f sum 1/h^2 = 1e-2 * 200 dt * 3 / (2 mm)^2: the native fluid sub-steps.
            assert!(m.substeps_max > 1.0, "{m:?}");
        }
    }
}

#[test]
fn cells_from_half_a_diameter_to_twenty_with_both_methods_and_a_dense_bed() {
    let dir = tempfile::tempdir().unwrap();
    // Half a diameter, divided, a bed two cubes high: the probe inside reads the dense bed.
    let fine = Corner {
        cells: 12,
        layers: 2,
        steps: 1000,
        ..Corner::base("cells-0.5d-divided")
    };
    let m = holds(dir.path(), &fine, 1.0);
    // Touching FCC is 0.26 solid-free; a 0.5 mm cell in it lies between 0.2 and 0.5.
    assert!(m.bed_void_fraction < 0.5, "{m:?}");
    // The same with the centre method: a cell smaller than a particle, refused.
    let centre = Corner {
        name: "cells-0.5d-centre".into(),
        void_fraction: "centre",
        ..fine.clone()
    };
    let dt = safe_dt(dir.path(), &fine);
    refused(
        dir.path(),
        &centre,
        dt,
        &["fluid.cells", "larger than a cell", "\"divided\""],
    );
    // Two diameters, centre, dense bed (2 mm cells: about 0.36 in the bed).
    let dense = Corner {
        void_fraction: "centre",
        layers: 2,
        ..Corner::base("cells-2d-centre")
    };
    let m = holds(dir.path(), &dense, 1.0);
    assert!(m.bed_void_fraction < 0.45, "{m:?}");
    // Twenty diameters: one cell across the 20 mm box, both methods.
    for method in ["centre", "divided"] {
        let wide = Corner {
            wide: true,
            void_fraction: method,
            ..Corner::base(&format!("cells-20d-{method}"))
        };
        holds(dir.path(), &wide, 1.0);
    }
}

#[test]
fn coupling_intervals_from_1_to_10000_explicit_and_semi_implicit() {
    let dir = tempfile::tempdir().unwrap();
    let one = Corner {
        interval: 1,
        treatment: "explicit",
        steps: 1000,
        ..Corner::base("interval-1-explicit")
    };
    holds(dir.path(), &one, 1.0);
    // 10,000 steps a fluid step (0.15 s), semi-implicit: three fluid steps.
    let long = Corner {
        interval: 10_000,
        steps: 30_000,
        end_max: 1.0,
        ..Corner::base("interval-10000-semi")
    };
    holds(dir.path(), &long, 1.0);
    // Explicit at 10,000: refused with the largest safe interval, which runs.
    let explicit = Corner {
        name: "interval-10000-explicit".into(),
        treatment: "explicit",
        ..long.clone()
    };
    let dt = safe_dt(dir.path(), &explicit);
    let text = refused(
        dir.path(),
        &explicit,
        dt,
        &[
            "coupling.interval",
            "explicit drag",
            "largest safe interval is",
        ],
    );
    let safe: u64 = text
        .split("largest safe interval is ")
        .nth(1)
        .and_then(|t| t.split(|c: char| !c.is_ascii_digit()).next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no interval in {text}"));
    let at_safe = Corner {
        name: format!("interval-{safe}-explicit"),
        interval: safe,
        steps: 3 * safe.max(1000),
        ..explicit
    };
    holds(dir.path(), &at_safe, 1.0);
}

#[test]
fn particle_reynolds_from_1e_3_to_1e4() {
    let dir = tempfile::tempdir().unwrap();
    // Re = rho_w v d / mu of the shot sphere at the start.
    for (v, mu) in [(1e-3, 1.0), (10.0, 1e-3)] {
        let re = 998.2 * v * scenes::D / mu;
        let c = Corner {
            shot: v,
            viscosity: mu,
            steps: 2000,
            ..Corner::base(&format!("re{re:.0e}"))
        };
        assert!((0.9e-3..1.1e4).contains(&re));
        holds(dir.path(), &c, 1.0);
    }
}
