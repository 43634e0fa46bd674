//! `bridge bench fluid`: fluid cell-steps per second of the native solver next to stock
//! OpenFOAM interFoam on the same mesh, measured in the same run:
//! - the paper's settling mesh (20 x 10 x 30 cells, air over water at rest);
//! - a 100 x 100 x 100 box with a collapsing water column (a dam break).
//!
//! interFoam runs the case bridge's external mode makes (openfoam-case-templates/), with
//! the same fixed time step; its start-up (reading the mesh and fields) is measured with a
//! one-step run and subtracted.
//!
//! `bridge bench coupled`: wall time of the built-in settling and consolidation scenes in
//! native and in external mode, as ratios, with the share of external time spent in
//! LIGGGHTS, in OpenFOAM and in bridge's exchanges.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Instant;

use native_solver::cfd::grid::{Boundary, Grid};
use native_solver::cfd::{self, FluidModel, FluidState, Phase, Sources};
use native_solver::coupling::{CouplingModel, DragModel, DragTreatment, VoidFractionMethod};
use native_solver::math::Aabb;
use native_solver::pipeline::coupled::FluidCoupling;
use native_solver::Vec3;

use crate::run::external::openfoam::{self, FoamSetup};
use crate::scene::format::Scene;

struct Case {
    name: &'static str,
    n: [usize; 3],
    size: [f64; 3],
    dt: f64,
    /// Water below this height, or in the column x < 0.4 L, z < 0.6 H (dam break).
    level: f64,
    dam_break: bool,
}

fn model(c: &Case) -> FluidModel {
    let domain = Aabb::new(Vec3::zeros(), Vec3::new(c.size[0], c.size[1], c.size[2]));
    FluidModel {
        grid: Grid::new(&domain, c.n),
        water: Some(Phase {
            density: 998.2,
            viscosity: 9.982e-4,
        }),
        air: Some(Phase {
            density: 1.2,
            viscosity: 1.78e-5,
        }),
        boundaries: [
            Boundary::Wall,
            Boundary::Wall,
            Boundary::Wall,
            Boundary::Wall,
            Boundary::Wall,
            Boundary::Open,
        ],
        gravity: Vec3::new(0.0, 0.0, -9.81),
        tolerance: 1e-8,
        max_courant: 0.5,
        compression: 1.0,
        x_top: domain.max,
    }
}

fn initial(c: &Case, m: &FluidModel) -> FluidState {
    let mut s = FluidState::new(m, Some(c.level));
    if c.dam_break {
        let g = &m.grid;
        let a = s.alpha.as_mut().expect("two phases");
        for (k, x) in a.iter_mut().enumerate() {
            let ctr = g.centre(g.coords(k));
            *x = if ctr.x < 0.4 * c.size[0] && ctr.z < 0.6 * c.size[2] {
                1.0
            } else {
                0.0
            };
        }
    }
    s
}

/// Native cell-steps per second over `steps` fluid steps.
fn native(c: &Case, steps: usize) -> f64 {
    let m = model(c);
    let mut s = initial(c, &m);
    let eps = vec![1.0; m.grid.cells()];
    let t = Instant::now();
    for _ in 0..steps {
        cfd::advance(&m, &mut s, &eps, &Sources::default(), c.dt);
    }
    (m.grid.cells() * steps) as f64 / t.elapsed().as_secs_f64()
}

/// A scene carrying the case for the OpenFOAM case templates.
fn scene_for(c: &Case) -> Scene {
    let json = serde_json::json!({
        "name": c.name,
        "domain": {"min": [0, 0, 0], "max": c.size},
        "time": {"dt": c.dt, "end": c.dt, "output_interval": c.dt},
        "materials": {"m": {"density": 2000, "youngs_modulus": 1e7, "poisson_ratio": 0.3, "restitution": 0.5, "friction": 0.5}},
        "contact": {"model": "hertz"},
        "fluid": {"cells": c.n, "phases": {"water": {"density": 998.2, "viscosity": 9.982e-4}, "air": {"density": 1.2, "viscosity": 1.78e-5}}, "water_level": c.level},
        "coupling": {"interval": 1}
    });
    serde_json::from_value(json).expect("bench scene")
}

fn interfoam_run(setup: &FoamSetup, case: &Path, steps: usize, dt: f64) -> Result<f64, String> {
    let ctl = case.join("system/controlDict");
    let text = std::fs::read_to_string(&ctl).map_err(|e| e.to_string())?;
    let end = format!("endTime         {:e};", steps as f64 * dt);
    let text: String = text
        .lines()
        .map(|l| {
            if l.trim_start().starts_with("endTime") {
                end.clone()
            } else if l.trim_start().starts_with("application") {
                "application     interFoam;".to_string()
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    std::fs::write(&ctl, text).map_err(|e| e.to_string())?;
    let t = Instant::now();
    let st = Command::new("interFoam")
        .arg("-case")
        .arg(case)
        .envs(setup.env.iter().map(|(k, v)| (k.as_str(), v.as_str())))
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .map_err(|e| format!("interFoam: {e}"))?;
    if !st.success() {
        return Err(format!("interFoam failed ({st}) in {}", case.display()));
    }
    Ok(t.elapsed().as_secs_f64())
}

/// interFoam cell-steps per second on the same case, start-up subtracted.
fn interfoam(setup: &FoamSetup, c: &Case, steps: usize) -> Result<f64, String> {
    let scene = scene_for(c);
    let m = model(c);
    let fc = FluidCoupling {
        fluid: m.clone(),
        coupling: CouplingModel {
            interval: 1,
            void_fraction: VoidFractionMethod::Divided,
            drag: DragModel::None,
            buoyancy: false,
            treatment: DragTreatment::SemiImplicit,
            void_fraction_min: 0.1,
            two_way: false,
            ddt_void_fraction: true,
        },
        water_level: Some(c.level),
    };
    let dir = tempfile::tempdir().map_err(|e| e.to_string())?;
    let mut times = Vec::new();
    for n in [1, steps] {
        let case = dir.path().join(format!("case{n}"));
        std::fs::create_dir_all(&case).map_err(|e| e.to_string())?;
        openfoam::make_case(setup, &scene, &fc, &case)?;
        if c.dam_break {
            // The same column as the native run: alpha written cell by cell.
            let s = initial(c, &m);
            let a = s.alpha.as_ref().expect("alpha");
            let body: String = a.iter().map(|x| format!("{x}\n")).collect();
            let path = case.join("0/alpha.water");
            let text = std::fs::read_to_string(&path).map_err(|e| e.to_string())?;
            let start = text
                .find("internalField")
                .ok_or("alpha.water has no internalField")?;
            let stop = start + text[start..].find(';').ok_or("bad alpha.water")?;
            let new = format!(
                "{}internalField   nonuniform List<scalar>\n{}\n(\n{body});{}",
                &text[..start],
                a.len(),
                &text[stop + 1..]
            );
            std::fs::write(&path, new).map_err(|e| e.to_string())?;
        }
        times.push(interfoam_run(setup, &case, n, c.dt)?);
    }
    let stepping = (times[1] - times[0]).max(1e-9);
    Ok((m.grid.cells() * (steps - 1)) as f64 / stepping)
}

pub fn fluid(steps: usize, big_steps: usize) -> i32 {
    let cases = [
        (
            Case {
                name: "settling mesh 20x10x30, water at rest under air",
                n: [20, 10, 30],
                size: [0.02, 0.01, 0.05],
                dt: 5e-4,
                level: 0.024166666666666666,
                dam_break: false,
            },
            steps,
        ),
        (
            Case {
                name: "100x100x100 box, dam break",
                n: [100, 100, 100],
                size: [0.1, 0.1, 0.1],
                dt: 2e-4,
                level: 0.0,
                dam_break: true,
            },
            big_steps,
        ),
    ];
    let setup = openfoam::find_setup();
    if setup.is_none() {
        println!("OpenFOAM is not set up (bridge setup external): timing the native solver only");
    }
    println!("threads: {}", rayon::current_num_threads());
    for (c, n) in &cases {
        let nat = native(c, *n);
        print!("{:<52} native {:.3e} cell-steps/s", c.name, nat);
        if let Some(s) = &setup {
            match interfoam(s, c, *n) {
                Ok(of) => print!(
                    "   interFoam {:.3e} cell-steps/s   native/interFoam {:.2}",
                    of,
                    nat / of
                ),
                Err(e) => print!("   interFoam: {e}"),
            }
        }
        println!("   ({n} steps)");
    }
    0
}

pub fn coupled(scenes: &[String]) -> i32 {
    let Some(setup) = openfoam::find_setup() else {
        eprintln!("error: {}", openfoam::INSTALL_HINT);
        return 1;
    };
    let Ok(exe) = crate::run::external::liggghts_or_hint() else {
        eprintln!("error: liggghts is not installed (bridge setup external)");
        return 1;
    };
    println!(
        "{:<15} {:>10} {:>10} {:>15} {:>10} {:>10} {:>10}",
        "scene", "native s", "external s", "external/native", "LIGGGHTS", "OpenFOAM", "exchange"
    );
    for name in scenes {
        let (scene, source) = match crate::scene::prepare(name, &["output.vtk=false".to_string()]) {
            Ok(s) => s,
            Err(e) => {
                eprintln!("error: {e}");
                return 1;
            }
        };
        let dir = match tempfile::tempdir() {
            Ok(d) => d,
            Err(e) => {
                eprintln!("error: {e}");
                return 1;
            }
        };
        let opts = |sub: &str| crate::run::RunOptions {
            out: dir.path().join(sub),
            progress: crate::run::ProgressMode::Off,
        };
        for sub in ["n", "e"] {
            let _ = std::fs::create_dir_all(dir.path().join(sub));
        }
        let n = crate::run::run(&scene, &source, &opts("n"), None, None);
        let engines = crate::run::Engines {
            liggghts: exe.clone(),
            openfoam: scene.fluid.is_some().then(|| setup.clone()),
            ranks: Default::default(),
        };
        let e = crate::run::run(&scene, &source, &opts("e"), Some(&engines), None);
        if let Some(err) = n.error.as_ref().or(e.error.as_ref()) {
            eprintln!("error: {name}: {err}");
            return 1;
        }
        let share = |k: &str| {
            e.metrics.get(k).and_then(|v| v.as_f64()).unwrap_or(0.0) / e.wall_seconds * 100.0
        };
        println!(
            "{:<15} {:>10.2} {:>10.2} {:>15.1} {:>9.0}% {:>9.0}% {:>9.1}%",
            name,
            n.wall_seconds,
            e.wall_seconds,
            e.wall_seconds / n.wall_seconds,
            share("seconds_liggghts"),
            share("seconds_openfoam"),
            share("seconds_exchange")
        );
    }
    0
}
