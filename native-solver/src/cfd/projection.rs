//! The projection of a fluid substep: the pressure equation assembled from the predicted
//! face velocities, the correction u = u* - b grad p, and the volumetric fluxes eps U A with
//! the continuity check. On open faces the boundary pressure sits half a cell from the
//! cell centre (interFoam's `totalPressure`, [`open_pressure`]).

use super::grid::{Boundary, Grid};
use super::momentum::Predicted;
use super::open_boundary::open_pressure;
use super::pressure::Operator;
use super::{face_mean, inner_faces, par, FluidModel, FluidState, InnerFaces};

/// Face areas normal to x, y and z.
fn areas(g: &Grid) -> [f64; 3] {
    [g.h[1] * g.h[2], g.h[0] * g.h[2], g.h[0] * g.h[1]]
}

/// The pressure equation: sum_f eps_f b_f A_f (p_j - p_nb) / h = -div(eps u*) - d(eps V)/dt,
/// with the open faces' pressure moved to the right-hand side. Cell by cell in parallel
/// chunks: each cell adds its six faces' terms in the order of the earlier face-by-face
/// loop (the -x face, the +x face, then y, then z), so the sums are the same to the bit.
pub(crate) fn assemble(
    model: &FluidModel,
    state: &FluidState,
    eps1: &[f64],
    ev1: &[f64],
    pred: &Predicted,
    rho: &[f64],
    dt: f64,
) -> (Operator, Vec<f64>) {
    let g = &model.grid;
    let vol = g.cell_volume();
    let area = areas(g);
    let s = [1, g.n[0], g.n[0] * g.n[1]];
    // The flux eps_f u* A and the coefficient eps_f b A of a face between cells lo and hi.
    let face = |a: usize, f: usize, lo: Option<usize>, hi: Option<usize>| {
        let eps_f = face_mean(eps1, lo, hi);
        (
            eps_f * pred.u[a][f] * area[a],
            eps_f * pred.b[a][f] * area[a],
        )
    };
    let generic = |c: usize, x: [usize; 3]| {
        let mut b = -(ev1[c] - state.eps_volume[c]) * vol / dt;
        let (mut diag, mut up) = (0.0, [0.0; 3]);
        for a in 0..3 {
            // The -a face: this cell is above it.
            let f = g.fidx(a, x);
            let (flux, coef) = face(a, f, (x[a] > 0).then(|| c - s[a]), Some(c));
            b += flux;
            if x[a] > 0 {
                diag += coef / g.h[a];
            } else if model.boundaries[2 * a] == Boundary::Open {
                let k = coef / (0.5 * g.h[a]);
                diag += k;
                b += k * open_pressure(model, rho, c, a, false, -state.u[a][f]);
            }
            // The +a face: this cell is below it.
            let mut xu = x;
            xu[a] += 1;
            let f = g.fidx(a, xu);
            let (flux, coef) = face(a, f, Some(c), (x[a] + 1 < g.n[a]).then(|| c + s[a]));
            b -= flux;
            if x[a] + 1 < g.n[a] {
                let k = coef / g.h[a];
                diag += k;
                up[a] = k;
            } else if model.boundaries[2 * a + 1] == Boundary::Open {
                let k = coef / (0.5 * g.h[a]);
                diag += k;
                b += k * open_pressure(model, rho, c, a, true, state.u[a][f]);
            }
        }
        [diag, up[0], up[1], up[2], b]
    };
    // A cell with all six neighbours: `generic`'s terms in its order, the faces' indices
    // from the row's (f[a]: its -a face; the +a face is `s[a]` further, as the a-face
    // lattice has the cells' strides along a).
    let inner = |c: usize, f: [usize; 3]| {
        let mut b = -(ev1[c] - state.eps_volume[c]) * vol / dt;
        let (mut diag, mut up) = (0.0, [0.0; 3]);
        for a in 0..3 {
            let (u, bf) = (&pred.u[a], &pred.b[a]);
            let e = 0.5 * (eps1[c - s[a]] + eps1[c]);
            b += e * u[f[a]] * area[a];
            diag += e * bf[f[a]] * area[a] / g.h[a];
            let e = 0.5 * (eps1[c] + eps1[c + s[a]]);
            b -= e * u[f[a] + s[a]] * area[a];
            let k = e * bf[f[a] + s[a]] * area[a] / g.h[a];
            diag += k;
            up[a] = k;
        }
        [diag, up[0], up[1], up[2], b]
    };
    let n = g.n;
    let rows: Vec<[f64; 5]> = par::collect_rows(n, |row, j, k, out| {
        let c0 = row * n[0];
        let middle = j > 0 && j + 1 < n[1] && k > 0 && k + 1 < n[2];
        // The -x, -y and -z faces of the row's first cell.
        let f0 = [(n[0] + 1) * row, n[0] * (j + (n[1] + 1) * k), c0];
        for (i, o) in out.iter_mut().enumerate() {
            o.write(if middle && i > 0 && i + 1 < n[0] {
                inner(c0 + i, f0.map(|f| f + i))
            } else {
                generic(c0 + i, [i, j, k])
            });
        }
    });
    // One pass per array, in cell order (a copy: sequential costs less than splitting).
    let column = |k: usize| rows.iter().map(|r| r[k]).collect::<Vec<f64>>();
    let op = Operator {
        diag: column(0),
        up: [column(1), column(2), column(3)],
    };
    (op, column(4))
}

/// The corrected face velocities u = u* - b grad p (state.p solved, state.u the old ones
/// for the open faces' direction), face by face.
pub(crate) fn correct(
    model: &FluidModel,
    state: &FluidState,
    pred: Predicted,
    rho: &[f64],
) -> [Vec<f64>; 3] {
    let g = &model.grid;
    let mut u = pred.u;
    for (a, ua) in u.iter_mut().enumerate() {
        let b = &pred.b[a];
        let mut m = g.n;
        m[a] += 1;
        par::rows(m, ua, |row, j, k, ch| {
            let inner = inner_faces(g, a, j, k);
            // The faces between two cells from the row's slices (the first arm below).
            let (mid, above, below) = InnerFaces::run(inner.as_ref());
            let (f0, len) = (m[0] * row + mid.start, mid.len());
            let (pr, pl) = (
                &state.p[above..above + len],
                &state.p[above - below..][..len],
            );
            let bm = &b[f0..f0 + len];
            for (((uf, bf), r), l) in ch[mid.clone()].iter_mut().zip(bm).zip(pr).zip(pl) {
                *uf -= bf * (r - l) / g.h[a];
            }
            for (i, uf) in ch.iter_mut().enumerate() {
                if mid.contains(&i) {
                    continue;
                }
                let f = i + m[0] * row;
                let fc = [i, j, k];
                match InnerFaces::cells_of(inner.as_ref(), g, a, fc) {
                    (Some(l), Some(r)) => {
                        *uf -= b[f] * (state.p[r] - state.p[l]) / g.h[a];
                    }
                    (Some(l), None) if model.boundaries[2 * a + 1] == Boundary::Open => {
                        let pb = open_pressure(model, rho, l, a, true, state.u[a][f]);
                        *uf -= b[f] * (pb - state.p[l]) / (0.5 * g.h[a]);
                    }
                    (None, Some(r)) if model.boundaries[2 * a] == Boundary::Open => {
                        let pb = open_pressure(model, rho, r, a, false, -state.u[a][f]);
                        *uf -= b[f] * (state.p[r] - pb) / (0.5 * g.h[a]);
                    }
                    _ => {}
                }
            }
        });
    }
    u
}

/// The volumetric face fluxes eps U A and the largest continuity error of a cell,
/// |div(eps U A) + d(eps V)/dt| (m³/s). The divergence is gathered cell by cell, the -x
/// face first as in the earlier face-by-face loop.
pub(crate) fn fluxes(
    g: &Grid,
    state: &FluidState,
    eps1: &[f64],
    ev1: &[f64],
    u: &[Vec<f64>; 3],
    dt: f64,
) -> ([Vec<f64>; 3], f64) {
    let vol = g.cell_volume();
    let area = areas(g);
    let phi: [Vec<f64>; 3] = [0, 1, 2].map(|a| {
        let mut m = g.n;
        m[a] += 1;
        let mut phi_a = vec![0.0; g.faces(a)];
        par::rows(m, &mut phi_a, |row, j, k, ch| {
            let inner = inner_faces(g, a, j, k);
            let ua = &u[a][m[0] * row..m[0] * (row + 1)];
            // The faces between two cells from the row's slices, face_mean's terms in its
            // order; the others through it.
            let (mid, above, below) = InnerFaces::run(inner.as_ref());
            let len = mid.len();
            let (eh, el) = (&eps1[above..above + len], &eps1[above - below..][..len]);
            for (((o, uf), l), h) in ch[mid.clone()]
                .iter_mut()
                .zip(&ua[mid.clone()])
                .zip(el)
                .zip(eh)
            {
                *o = 0.5 * (l + h) * uf * area[a];
            }
            for (i, o) in ch.iter_mut().enumerate() {
                if !mid.contains(&i) {
                    let (lo, hi) = InnerFaces::cells_of(inner.as_ref(), g, a, [i, j, k]);
                    *o = face_mean(eps1, lo, hi) * ua[i] * area[a];
                }
            }
        });
        phi_a
    });
    let cont_of = |c: usize, x: [usize; 3]| {
        let mut div = 0.0;
        for a in 0..3 {
            let mut xu = x;
            xu[a] += 1;
            div -= phi[a][g.fidx(a, x)];
            div += phi[a][g.fidx(a, xu)];
        }
        (div + (ev1[c] - state.eps_volume[c]) * vol / dt).abs()
    };
    let cont = par::collect_grid(g.n, cont_of)
        .into_iter()
        .fold(0.0, f64::max);
    (phi, cont)
}
