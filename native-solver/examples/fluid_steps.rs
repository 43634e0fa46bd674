//! `cargo run --release -p native-solver --features parallel --example fluid_steps --
//! CASE STEPS THREADS [OUT]`: the fluid alone (void fraction 1, no particle) stepped STEPS
//! times, for profiling (perf, callgrind) and for comparing two builds' results (OUT: the
//! final pressure and velocities as little-endian f64, for `cmp`). CASE: `settling` (the
//! settling scene's fluid on cells of half a diameter, 40 x 20 x 100, water surface tilted
//! by 20% of the depth across x, dt 5e-4 s) or `dam` (a 0.1 m box of 100^3 cells with a
//! water column x < 0.4 L, z < 0.6 H, dt 2e-4 s): the cases of `bridge bench fluid`.

use native_solver::cfd::grid::{Boundary, Grid};
use native_solver::cfd::{self, FluidModel, FluidState, Phase, PressureSolver, Sources};
use native_solver::math::Aabb;
use native_solver::Vec3;

const USAGE: &str = "usage: fluid_steps settling|dam STEPS THREADS [OUT]";

/// Prints why the arguments are refused and the usage, and exits with status 2.
fn refuse(why: &str) -> ! {
    eprintln!("fluid_steps: {why}\n{USAGE}");
    std::process::exit(2)
}

fn model(case: &str) -> (FluidModel, f64, Option<f64>) {
    let (max, n, dt, level, open) = match case {
        "settling" => (
            Vec3::new(0.02, 0.01, 0.05),
            [40, 20, 100],
            5e-4,
            Some(0.024166666666666666),
            true,
        ),
        "dam" => (Vec3::new(0.1, 0.1, 0.1), [100, 100, 100], 2e-4, None, false),
        other => refuse(&format!("CASE `{other}`: not settling or dam")),
    };
    let mut boundaries = [Boundary::Wall; 6];
    if open {
        boundaries[5] = Boundary::Open;
    }
    let m = FluidModel {
        grid: Grid::new(&Aabb::new(Vec3::zeros(), max), n),
        water: Some(Phase {
            density: 998.2,
            viscosity: 9.982e-4,
        }),
        air: Some(Phase {
            density: 1.2,
            viscosity: 1.78e-5,
        }),
        boundaries,
        gravity: Vec3::new(0.0, 0.0, -9.81),
        tolerance: 1e-10,
        pressure_solver: PressureSolver::Multigrid,
        max_courant: 0.5,
        compression: 1.0,
        x_top: max,
    };
    (m, dt, level)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let case = args.get(1).map_or("settling", |s| s.as_str());
    let number = |k: usize, name: &str, default: usize| {
        args.get(k).map_or(default, |s| {
            s.parse()
                .unwrap_or_else(|_| refuse(&format!("{name} `{s}`: not a whole number")))
        })
    };
    let (steps, threads) = (number(2, "STEPS", 5), number(3, "THREADS", 1));
    let (m, dt, level) = model(case);
    let g = m.grid.clone();
    let mut s = FluidState::new(&m, level);
    let hi = m.x_top;
    let Some(a) = s.alpha.as_mut() else {
        refuse("the case has one phase")
    };
    for (k, x) in a.iter_mut().enumerate() {
        let ctr = g.centre(g.coords(k));
        *x = match level {
            None => f64::from(u8::from(ctr.x < 0.4 * hi.x && ctr.z < 0.6 * hi.z)),
            Some(l) => {
                let xi = ctr.x / hi.x - 0.5;
                let h = l + 0.2 * l * xi;
                ((h - (ctr.z - 0.5 * g.h[2])) / g.h[2]).clamp(0.0, 1.0)
            }
        };
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap_or_else(|e| refuse(&format!("THREADS {threads}: {e}")));
    let eps = vec![1.0; g.cells()];
    pool.install(|| {
        for _ in 0..steps {
            cfd::advance(&m, &mut s, &eps, &Sources::default(), dt);
            println!(
                "substeps {} iterations {} residual {:.3e}",
                s.last.substeps,
                s.last.pressure_iterations_total,
                s.last.pressure.relative_residual
            );
        }
    });
    if let Some(out) = args.get(4) {
        let mut bytes = Vec::new();
        for v in
            s.p.iter()
                .chain(s.u.iter().flatten())
                .chain(s.alpha.iter().flatten())
        {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
        if let Err(e) = std::fs::write(out, bytes) {
            refuse(&format!("OUT {out}: {e}"));
        }
    }
}
