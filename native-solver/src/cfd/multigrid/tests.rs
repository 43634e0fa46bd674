//! The V-cycle against what conjugate gradients needs of a preconditioner, and MGPCG
//! against PCG/DIC on the same systems.

use super::*;
use crate::cfd::grid::Grid;
use crate::cfd::par;
use crate::cfd::pressure::{solve, PressureSolver};
use crate::math::Aabb;
use crate::Vec3;

/// A two-phase operator like the projection's on a unit box: coefficient (A / h) / rho
/// per face, water (1000) below z = 0.4, air (1) above, a void fraction dip in the
/// middle, an open top.
fn two_phase(n: [usize; 3]) -> (Grid, Operator) {
    two_phase_in(Vec3::new(1.0, 1.0, 1.0), n)
}

/// [`two_phase`] on a box of size `size` (the heights scaled with it).
fn two_phase_in(size: Vec3, n: [usize; 3]) -> (Grid, Operator) {
    let g = Grid::new(&Aabb::new(Vec3::zeros(), size), n);
    let cells = g.cells();
    let mut op = Operator::zeros(cells);
    let rho = |c: usize| {
        if g.centre(g.coords(c)).z < 0.4 * size.z {
            1000.0
        } else {
            1.0
        }
    };
    let eps = |c: usize| {
        let x = g.centre(g.coords(c)).component_div(&size);
        if (x - Vec3::new(0.5, 0.5, 0.3)).norm() < 0.2 {
            0.4
        } else {
            1.0
        }
    };
    let h = g.h;
    // Face area over the distance of the cell centres, per axis.
    let geometry = [0, 1, 2].map(|a| h[(a + 1) % 3] * h[(a + 2) % 3] / h[a]);
    let s = [1, n[0], n[0] * n[1]];
    for c in 0..cells {
        let x = g.coords(c);
        for a in 0..3 {
            if x[a] + 1 < n[a] {
                let nb = c + s[a];
                let k = geometry[a] * 0.5 * (eps(c) + eps(nb)) * 2.0 / (rho(c) + rho(nb));
                op.up[a][c] = k;
                op.diag[c] += k;
                op.diag[nb] += k;
            }
        }
        if x[2] + 1 == n[2] {
            op.diag[c] += 2.0 * geometry[2] * eps(c) / rho(c);
        }
    }
    (g, op)
}

fn rhs(cells: usize) -> Vec<f64> {
    (0..cells)
        .map(|c| ((c * 7919) % 101) as f64 - 50.0)
        .collect()
}

#[test]
fn v_cycle_is_symmetric_and_positive() {
    // x.M^-1 y = y.M^-1 x and x.M^-1 x > 0, to round-off: what CG's convergence relies on.
    let n = [13, 6, 21];
    let (g, op) = two_phase(n);
    let cells = n.iter().product();
    let mut mg = Multigrid::new(n, g.h, &op);
    assert!(mg.depth() >= 2);
    let x = rhs(cells);
    let y: Vec<f64> = (0..cells).map(|c| ((c * 31) % 17) as f64 - 8.0).collect();
    let (mut mx, mut my) = (vec![0.0; cells], vec![0.0; cells]);
    mg.apply(&op, &x, &mut mx);
    mg.apply(&op, &y, &mut my);
    let (a, b) = (par::dot(&y, &mx), par::dot(&x, &my));
    assert!((a - b).abs() <= 1e-10 * a.abs().max(b.abs()), "{a} {b}");
    assert!(par::dot(&x, &mx) > 0.0);
}

#[test]
fn mgpcg_solves_what_pcg_dic_solves_in_fewer_iterations() {
    let n = [24, 16, 40];
    let (g, op) = two_phase(n);
    let cells = g.cells();
    let run = |solver| {
        let (mut o, mut b, mut p) = (op.clone(), rhs(cells), vec![0.0; cells]);
        let st = solve(&g, &mut o, &mut b, &mut p, false, 1e-10, 4000, solver);
        assert!(st.converged && st.relative_residual <= 1e-10, "{st:?}");
        (p, st.iterations)
    };
    let (p_mg, it_mg) = run(PressureSolver::Multigrid);
    let (p_dic, it_dic) = run(PressureSolver::PcgDic);
    // Both residuals are below 1e-10 |b|; the solutions differ by at most cond(A) times
    // that, relative. cond(A) is about 1e3 (density) x 1e3 (grid) here: 1e-4 of the
    // largest |p| bounds it.
    let pmax = p_dic.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let dmax = p_mg
        .iter()
        .zip(&p_dic)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(dmax <= 1e-4 * pmax, "{dmax} vs {pmax}");
    assert!(it_mg * 3 < it_dic, "multigrid {it_mg}, DIC {it_dic}");
}

#[test]
fn singular_system_is_solved_with_the_pin() {
    // All walls (no open face): the mean-free right-hand side with cell 0 pinned.
    let n = [10, 9, 17];
    let g = Grid::new(&Aabb::new(Vec3::zeros(), Vec3::new(1.0, 1.0, 1.0)), n);
    let cells = g.cells();
    let mut op = Operator::zeros(cells);
    let s = [1, n[0], n[0] * n[1]];
    for c in 0..cells {
        let x = g.coords(c);
        for a in 0..3 {
            if x[a] + 1 < n[a] {
                op.up[a][c] = 1.0;
                op.diag[c] += 1.0;
                op.diag[c + s[a]] += 1.0;
            }
        }
    }
    let (mut b, mut p) = (rhs(cells), vec![0.0; cells]);
    let st = solve(
        &g,
        &mut op,
        &mut b,
        &mut p,
        true,
        1e-10,
        4000,
        PressureSolver::Multigrid,
    );
    assert!(st.converged, "{st:?}");
    // The pin makes p_0 = 0 the exact solution's value; CG reaches it to the tolerance.
    assert!(p[0].abs() < 1e-6, "{}", p[0]);
}

/// The textbook red-black half-sweep into a second array: the cells of `colour` relaxed
/// against `src`, the others copied (what the in-place sweep must reproduce bit for bit).
fn reference_half_sweep(a: &Stencil, src: &[f64], b: &[f64], colour: usize) -> Vec<f64> {
    let n = a.n;
    let s = [1, n[0], n[0] * n[1]];
    let mut dst = src.to_vec();
    for c in 0..a.cells() {
        let x = [c % n[0], (c / n[0]) % n[1], c / s[2]];
        if (x[0] + x[1] + x[2]) & 1 != colour {
            continue;
        }
        // Neighbours in the kernel's order: -x, +x, -y, +y, -z, +z.
        let mut v = 0.0;
        for ax in 0..3 {
            if x[ax] > 0 {
                v += a.up[ax][c - s[ax]] * src[c - s[ax]];
            }
            if x[ax] + 1 < n[ax] {
                v += a.up[ax][c] * src[c + s[ax]];
            }
        }
        dst[c] = (b[c] + v) * a.inv_diag[c];
    }
    dst
}

#[test]
fn in_place_sweep_and_fused_restriction_match_the_two_pass_kernels_bit_for_bit() {
    // Odd sizes: aggregates of one cell at the +ends, rows starting on either colour.
    let n = [9, 6, 7];
    let (_, op) = two_phase(n);
    let inv = stencil::inverse(&op.diag);
    let a = fine_view(n, &op, &inv);
    let b = rhs(a.cells());
    // From zero, forward: red against zeros, then black.
    let zero = vec![0.0; a.cells()];
    let red = reference_half_sweep(&a, &zero, &b, 0);
    let want = reference_half_sweep(&a, &red, &b, 1);
    let mut x = vec![f64::NAN; a.cells()];
    a.sweep(&mut x, &b, true, true);
    assert!(x.iter().zip(&want).all(|(p, q)| p.to_bits() == q.to_bits()));
    // From that x, backward: black then red.
    let want = reference_half_sweep(&a, &reference_half_sweep(&a, &x, &b, 1), &b, 0);
    a.sweep(&mut x, &b, false, false);
    assert!(x.iter().zip(&want).all(|(p, q)| p.to_bits() == q.to_bits()));
    // The fused residual restriction against r = b - A x summed over each aggregate.
    let g = Grid::new(&Aabb::new(Vec3::zeros(), Vec3::new(1.0, 1.0, 1.0)), n);
    check_restriction(&a, &op, &g, &x, &b, [true; 3]);
}

/// The fused restriction of level `a` (the operator `op` on `g`) coarsened `along`,
/// against r = b - A x summed over each aggregate (row by row, x fastest, each fine row's
/// pair first, as the fused kernel adds).
fn check_restriction(a: &Stencil, op: &Operator, g: &Grid, x: &[f64], b: &[f64], along: [bool; 3]) {
    let n = a.n;
    let mut ax = vec![0.0; a.cells()];
    op.apply(g, x, &mut ax);
    let nc = coarsen::coarse_dims(n, along);
    let mut coarse = vec![0.0; nc.iter().product()];
    coarsen::restrict_residual(a, x, b, nc, &mut coarse);
    let parent = |d: usize, i: usize| if along[d] { i / 2 } else { i };
    let mut want = vec![0.0; coarse.len()];
    for k in 0..n[2] {
        for j in 0..n[1] {
            let row = |i: usize| b[i + n[0] * (j + n[1] * k)] - ax[i + n[0] * (j + n[1] * k)];
            for ic in 0..nc[0] {
                let kids = if along[0] {
                    2 * ic..(2 * ic + 2).min(n[0])
                } else {
                    ic..ic + 1
                };
                let sum: f64 = kids.map(row).sum();
                want[ic + nc[0] * (parent(1, j) + nc[1] * parent(2, k))] += sum;
            }
        }
    }
    for (c, w) in coarse.iter().zip(&want) {
        // Op::apply adds the same products in the same order as the stencil's residual, so
        // the two agree to round-off of one subtraction; 1e-12 of the scale bounds it.
        assert!(
            (c - w).abs() <= 1e-12 * (1.0 + w.abs()),
            "{along:?}: {c} vs {w}"
        );
    }
}

#[test]
fn sweep_in_blocks_of_planes_on_two_threads_is_the_sequential_red_black_sweep() {
    // 18,000 cells: above par::PARALLEL_FROM, so two threads split the planes into two
    // blocks, whose seams (planes 9 and 10) wait for the second step. Every cell must get
    // the value of two whole half-sweeps to the bit, on one thread and on two.
    let n = [30, 30, 20];
    assert!(n.iter().product::<usize>() >= par::PARALLEL_FROM);
    let (_, op) = two_phase(n);
    let inv = stencil::inverse(&op.diag);
    let a = fine_view(n, &op, &inv);
    let b = rhs(a.cells());
    let zero = vec![0.0; a.cells()];
    let forward = reference_half_sweep(&a, &reference_half_sweep(&a, &zero, &b, 0), &b, 1);
    let back = reference_half_sweep(&a, &reference_half_sweep(&a, &forward, &b, 1), &b, 0);
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let mut x = vec![f64::NAN; a.cells()];
        pool.install(|| a.sweep(&mut x, &b, true, true));
        assert!(x
            .iter()
            .zip(&forward)
            .all(|(p, q)| p.to_bits() == q.to_bits()));
        pool.install(|| a.sweep(&mut x, &b, false, false));
        assert!(x.iter().zip(&back).all(|(p, q)| p.to_bits() == q.to_bits()));
    }
}

#[test]
fn levels_coarsen_the_axes_of_the_smaller_cells_until_the_cells_are_near_cubes() {
    // The settling mesh's 1 x 1 x 1.67 mm cells: x and y first, then all three.
    let (n, h) = ([20, 10, 30], [1e-3, 1e-3, 0.05 / 30.0]);
    let along = coarsen::coarsened_axes(n, h);
    assert_eq!(along, [true, true, false]);
    let (n, h) = (
        coarsen::coarse_dims(n, along),
        coarsen::coarse_size(h, along),
    );
    assert_eq!(n, [10, 5, 30]);
    assert_eq!(coarsen::coarsened_axes(n, h), [true; 3]);
    // Cubic cells coarsen everywhere; an axis of one cell never, whatever its size.
    assert_eq!(coarsen::coarsened_axes([8, 8, 8], [1.0; 3]), [true; 3]);
    assert_eq!(
        coarsen::coarsened_axes([1, 1, 50], [0.01, 0.01, 0.001]),
        [false, false, true]
    );
}

#[test]
fn semi_coarsening_solves_elongated_cells_in_fewer_iterations_than_full_coarsening() {
    // The settling box and mesh (cells 1 x 1 x 1.67 mm, z couplings 0.36 of the others).
    let n = [20, 10, 30];
    let (g, op) = two_phase_in(Vec3::new(0.02, 0.01, 0.05), n);
    // The same operator with a hierarchy built for cubic cells: coarsened along every axis.
    let cubic = Grid::new(&Aabb::new(Vec3::zeros(), Vec3::new(20.0, 10.0, 30.0)), n);
    let cells = g.cells();
    let run = |grid: &Grid, solver| {
        let (mut o, mut b, mut p) = (op.clone(), rhs(cells), vec![0.0; cells]);
        let st = solve(grid, &mut o, &mut b, &mut p, false, 1e-10, 4000, solver);
        assert!(st.converged && st.relative_residual <= 1e-10, "{st:?}");
        (p, st.iterations)
    };
    let (p_semi, it_semi) = run(&g, PressureSolver::Multigrid);
    let (_, it_full) = run(&cubic, PressureSolver::Multigrid);
    let (p_dic, _) = run(&g, PressureSolver::PcgDic);
    // As in mgpcg_solves_what_pcg_dic_solves_in_fewer_iterations: both at 1e-10 |b|,
    // apart by at most cond(A) times that.
    let pmax = p_dic.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let dmax = p_semi
        .iter()
        .zip(&p_dic)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(dmax <= 1e-4 * pmax, "{dmax} vs {pmax}");
    // 7 iterations against 15 here (13.6 against 6.0 a step on the settling run); at
    // least a quarter fewer is the claim.
    assert!(4 * it_semi <= 3 * it_full, "semi {it_semi}, full {it_full}");
}

#[test]
fn restriction_along_some_axes_sums_each_aggregate() {
    // The fused restriction on levels that keep x, y or z.
    let n = [9, 6, 7];
    let (g, op) = two_phase(n);
    let inv = stencil::inverse(&op.diag);
    let a = fine_view(n, &op, &inv);
    let b = rhs(a.cells());
    let x: Vec<f64> = (0..a.cells())
        .map(|c| ((c * 13) % 7) as f64 - 3.0)
        .collect();
    for along in [
        [false, true, true],
        [true, false, true],
        [true, true, false],
    ] {
        check_restriction(&a, &op, &g, &x, &b, along);
    }
}
