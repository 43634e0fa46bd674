//! `bridge bench fluid`: seconds per fluid step of the native solver next to
//! bridgeInterFoam (the OpenFOAM solver of external mode) on the same case, in the same
//! run:
//! - `settling`: the built-in settling scene's fluid (air over water at rest, dt_f = 5e-4 s)
//!   on its own 20 x 10 x 30 mesh and on cells of half the particle diameter, 40 x 20 x 100;
//! - `dam break`: a 100 x 100 x 100 box of 0.1 m with a water column (x < 0.4 L, z < 0.6 H)
//!   collapsing under air, dt_f = 2e-4 s.
//!
//! `--no-foam` times the native solver only. The fluid alone (no particle): void fraction 1, no exchange terms. Native runs the scene's
//! model (pressure tolerance 1e-10, relative residual) with the multigrid preconditioner on
//! 1 and 2 threads and with DIC on 2; bridgeInterFoam gets the case external mode writes
//! (its own tolerance 1e-9, GAMG) and is stepped through its FIFOs exactly as in a coupled
//! run; its first step (start-up) is not timed.

use std::time::Instant;

use native_solver::cfd::{self, FluidState, PressureSolver, Sources};
use native_solver::pipeline::coupled::FluidCoupling;
use native_solver::Vec3;

use super::BenchError;
use crate::run::external::openfoam::{self, FoamDriver, FoamSetup};
use crate::scene::format::Scene;

struct Case {
    name: String,
    scene: Scene,
    fc: FluidCoupling,
    start: Start,
    steps: usize,
}

/// The water at the start.
#[derive(Clone, Copy, PartialEq)]
enum Start {
    /// The settling scene's water surface tilted by 20% of the depth across x, so that the
    /// water sloshes (level water at rest needs no pressure iteration in either code).
    Tilted,
    /// A column x < 0.4 L, z < 0.6 H.
    Column,
}

fn settling(cells: Option<[usize; 3]>, steps: usize) -> Result<Case, BenchError> {
    let mut sets = vec!["output.vtk=false".to_string()];
    if let Some(n) = cells {
        sets.push(format!("fluid.cells=[{},{},{}]", n[0], n[1], n[2]));
    }
    let (scene, _) = crate::scene::prepare("settling", &sets)?;
    let fc = crate::scene::solver::build_fluid(&scene)
        .ok_or(BenchError::Missing("settling has no fluid"))?;
    let n = fc.fluid.grid.n;
    Ok(Case {
        name: format!("settling {}x{}x{}, tilted water surface", n[0], n[1], n[2]),
        scene,
        fc,
        start: Start::Tilted,
        steps,
    })
}

fn dam_break(steps: usize) -> Result<Case, BenchError> {
    let json = serde_json::json!({
        "name": "bench-dam-break",
        "domain": {"min": [0, 0, 0], "max": [0.1, 0.1, 0.1]},
        "time": {"dt": 2e-4, "end": 2e-4, "output_interval": 2e-4},
        "materials": {"m": {"density": 2000, "youngs_modulus": 1e7, "poisson_ratio": 0.3, "restitution": 0.5, "friction": 0.5}},
        "contact": {"model": "hertz"},
        "fluid": {"cells": [100, 100, 100], "phases": {"water": {"density": 998.2, "viscosity": 9.982e-4}, "air": {"density": 1.2, "viscosity": 1.78e-5}}, "water_level": 0.0},
        "coupling": {"interval": 1}
    });
    let scene: Scene = serde_json::from_value(json)?;
    crate::scene::validate::validate(&scene)?;
    let fc = crate::scene::solver::build_fluid(&scene).ok_or(BenchError::Missing("no fluid"))?;
    Ok(Case {
        name: "dam break 100x100x100".into(),
        scene,
        fc,
        start: Start::Column,
        steps,
    })
}

fn initial(c: &Case) -> FluidState {
    let m = &c.fc.fluid;
    let g = &m.grid;
    let (lo, hi) = (c.scene.domain.min, c.scene.domain.max);
    // Both codes start from the hydrostatic pressure of the untilted level (of air for the
    // column): only the first pressure solve's guess.
    let mut s = FluidState::new(m, c.fc.water_level);
    let level = c.fc.water_level.unwrap_or(hi[2]);
    let depth = level - lo[2];
    let a = s.alpha.as_mut().expect("two phases");
    for (k, x) in a.iter_mut().enumerate() {
        let ctr = g.centre(g.coords(k));
        let z0 = ctr.z - 0.5 * g.h[2];
        *x = match c.start {
            Start::Column => {
                let wet = ctr.x < 0.4 * hi[0] && ctr.z < 0.6 * hi[2];
                if wet {
                    1.0
                } else {
                    0.0
                }
            }
            Start::Tilted => {
                let xi = (ctr.x - lo[0]) / (hi[0] - lo[0]) - 0.5;
                let h = level + 0.2 * depth * xi;
                ((h - z0) / g.h[2]).clamp(0.0, 1.0)
            }
        };
    }
    s
}

/// CPU seconds of this process so far (user + system, all threads; None where /proc does
/// not say). Clock ticks of 10 ms: read over whole runs.
fn process_cpu() -> Option<f64> {
    cpu_of("self")
}

/// CPU seconds of process `pid` ("self" or a number) so far, from /proc/PID/stat.
fn cpu_of(pid: &str) -> Option<f64> {
    let s = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    let rest = &s[s.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

/// Native: wall seconds per step, CPU seconds per step, mean pressure iterations per step.
fn native(c: &Case, solver: PressureSolver, threads: usize) -> Result<(f64, f64, f64), BenchError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|source| BenchError::Threads { threads, source })?;
    let mut m = c.fc.fluid.clone();
    m.pressure_solver = solver;
    let dt = c.fc.coupling.interval as f64 * c.scene.time.dt;
    Ok(pool.install(|| {
        let mut s = initial(c);
        let eps = vec![1.0; m.grid.cells()];
        let mut iterations = 0;
        let cpu = process_cpu();
        let t = Instant::now();
        for _ in 0..c.steps {
            cfd::advance(&m, &mut s, &eps, &Sources::default(), dt);
            iterations += s.last.pressure_iterations_total;
        }
        let n = c.steps as f64;
        let per = t.elapsed().as_secs_f64() / n;
        let cpu = process_cpu()
            .zip(cpu)
            .map_or(f64::NAN, |(b, a)| (b - a) / n);
        (per, cpu, iterations as f64 / n)
    }))
}

/// bridgeInterFoam: wall and CPU seconds per step after the first.
fn foam(setup: &FoamSetup, c: &Case) -> Result<(f64, f64), BenchError> {
    let dir = tempfile::tempdir().map_err(BenchError::Temp)?;
    let case = dir.path().join("case");
    std::fs::create_dir_all(&case).map_err(BenchError::file(&case))?;
    openfoam::make_case(setup, &c.scene, &c.fc, &case)?;
    write_alpha(&case, initial(c).alpha.as_ref().expect("alpha"))?;
    let n = c.fc.fluid.grid.cells();
    let (eps, zero, zv) = (vec![1.0; n], vec![0.0; n], vec![Vec3::zeros(); n]);
    let mut d = FoamDriver::start(setup, &case, &dir.path().join("foam.log"), &eps, 1, None)?;
    d.step(1, &eps, &zero, &zv, &zv)?;
    let pid = d.pid().to_string();
    let cpu = cpu_of(&pid);
    let t = Instant::now();
    for k in 0..c.steps {
        d.step(k as u64 + 2, &eps, &zero, &zv, &zv)?;
    }
    let n = c.steps as f64;
    let per = t.elapsed().as_secs_f64() / n;
    let cpu = cpu_of(&pid).zip(cpu).map_or(f64::NAN, |(b, a)| (b - a) / n);
    d.finish()?;
    Ok((per, cpu))
}

/// The dam-break column written cell by cell into 0/alpha.water.
fn write_alpha(case: &std::path::Path, a: &[f64]) -> Result<(), BenchError> {
    let body: String = a.iter().map(|x| format!("{x}\n")).collect();
    let path = case.join("0/alpha.water");
    let text = std::fs::read_to_string(&path).map_err(BenchError::file(&path))?;
    let start = text
        .find("internalField")
        .ok_or(BenchError::Missing("alpha.water has no internalField"))?;
    let stop = start
        + text[start..]
            .find(';')
            .ok_or(BenchError::Missing("bad alpha.water"))?;
    let new = format!(
        "{}internalField   nonuniform List<scalar>\n{}\n(\n{body});{}",
        &text[..start],
        a.len(),
        &text[stop + 1..]
    );
    std::fs::write(&path, new).map_err(BenchError::file(&path))
}

fn one(c: &Case, setup: Option<&FoamSetup>) -> Result<(), BenchError> {
    println!(
        "{} ({} cells, {} timed steps)",
        c.name,
        c.fc.fluid.grid.cells(),
        c.steps
    );
    let runs = [
        ("native multigrid, 1 thread ", PressureSolver::Multigrid, 1),
        ("native multigrid, 2 threads", PressureSolver::Multigrid, 2),
        ("native pcg_dic, 2 threads  ", PressureSolver::PcgDic, 2),
    ];
    let mut times = Vec::new();
    for (label, solver, threads) in runs {
        let (per, cpu, it) = native(c, solver, threads)?;
        println!(
            "  {label}  {per:>9.4} s/step  ({cpu:.4} CPU s/step)  {it:>6.1} pressure iterations/step"
        );
        times.push((label, per, cpu));
    }
    let Some(setup) = setup else {
        return Ok(());
    };
    let (of, of_cpu) = foam(setup, c)?;
    println!("  bridgeInterFoam (serial)     {of:>9.4} s/step  ({of_cpu:.4} CPU s/step)");
    for (label, per, cpu) in times {
        println!(
            "  bridgeInterFoam / {}: {:.2} (wall), {:.2} (CPU)",
            label.trim_end(),
            of / per,
            of_cpu / cpu
        );
    }
    Ok(())
}

/// `bridge bench fluid`.
pub fn run(steps: usize, big_steps: usize, no_foam: bool) -> Result<(), BenchError> {
    let setup = openfoam::find_setup().filter(|_| !no_foam);
    if setup.is_none() && !no_foam {
        println!("OpenFOAM is not set up (bridge setup external): timing the native solver only");
    }
    let cases = [
        settling(None, steps)?,
        settling(Some([40, 20, 100]), (steps / 4).max(2))?,
        dam_break(big_steps)?,
    ];
    for c in &cases {
        one(c, setup.as_ref())?;
    }
    Ok(())
}
