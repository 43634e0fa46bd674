//! `cargo bench -p native-solver --features parallel --bench pressure`: one pressure solve
//! (relative residual 1e-10 from a zero guess) of a two-phase operator like the projection's, face
//! coefficient eps_f / rho_f, a water column (rho 1000) in a quarter of the box under air
//! (rho 1.2), a sphere of void fraction 0.4 inside the water, an open top:
//! - on the settling mesh with half-diameter cells (40 x 20 x 100) and on 100^3;
//! - by MGPCG (the default) and PCG/DIC, each on one thread; MGPCG also on two.
//!
//! The iteration counts are printed once per case. Whole fluid steps against interFoam are
//! `bridge bench fluid` (BENCHMARKS.md).

use criterion::{criterion_group, criterion_main, Criterion};

use native_solver::cfd::grid::Grid;
use native_solver::cfd::pressure::{solve, Operator, PressureSolver};
use native_solver::math::Aabb;
use native_solver::Vec3;

fn operator(n: [usize; 3]) -> (Grid, Operator, Vec<f64>) {
    let g = Grid::new(&Aabb::new(Vec3::zeros(), Vec3::new(1.0, 1.0, 1.0)), n);
    let cells = g.cells();
    let at = |c: usize| {
        let x = g.centre(g.coords(c));
        let rho = if x.x < 0.4 && x.z < 0.6 { 1000.0 } else { 1.2 };
        let eps = if (x - Vec3::new(0.2, 0.5, 0.3)).norm() < 0.1 {
            0.4
        } else {
            1.0
        };
        (rho, eps)
    };
    let mut op = Operator::zeros(cells);
    let s = [1, n[0], n[0] * n[1]];
    for c in 0..cells {
        let x = g.coords(c);
        let (r0, e0) = at(c);
        for a in 0..3 {
            let area = g.cell_volume() / g.h[a];
            if x[a] + 1 < n[a] {
                let (r1, e1) = at(c + s[a]);
                let k = 0.5 * (e0 + e1) * 2.0 / (r0 + r1) * area / g.h[a];
                op.up[a][c] = k;
                op.diag[c] += k;
                op.diag[c + s[a]] += k;
            } else if a == 2 {
                op.diag[c] += e0 / r0 * area / (0.5 * g.h[a]);
            }
        }
    }
    let b = (0..cells)
        .map(|c| ((c * 7919) % 101) as f64 - 50.0)
        .collect();
    (g, op, b)
}

fn run(g: &Grid, op: &Operator, b: &[f64], solver: PressureSolver) -> usize {
    let (mut o, mut rhs, mut p) = (op.clone(), b.to_vec(), vec![0.0; b.len()]);
    let st = solve(g, &mut o, &mut rhs, &mut p, false, 1e-10, 20_000, solver);
    assert!(st.converged, "{st:?}");
    st.iterations
}

fn pressure(c: &mut Criterion) {
    let mut group = c.benchmark_group("pressure_solve");
    group.sample_size(10);
    for (name, n) in [("40x20x100", [40, 20, 100]), ("100^3", [100, 100, 100])] {
        let (g, op, b) = operator(n);
        for (label, solver, threads) in [
            ("mgpcg_1", PressureSolver::Multigrid, 1),
            ("mgpcg_2", PressureSolver::Multigrid, 2),
            ("pcg_dic_1", PressureSolver::PcgDic, 1),
        ] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let it = pool.install(|| run(&g, &op, &b, solver));
            println!("{name} {label}: {it} iterations");
            group.bench_function(format!("{name}/{label}"), |bch| {
                bch.iter(|| pool.install(|| run(&g, &op, &b, solver)))
            });
        }
    }
    group.finish();
}

criterion_group!(benches, pressure);
criterion_main!(benches);
