//! The projection of a fluid substep: the pressure equation assembled from the predicted
//! face velocities, the correction u = u* - b grad p, and the volumetric fluxes eps U A with
//! the continuity check. On open faces the boundary pressure sits half a cell from the
//! cell centre (interFoam's `totalPressure`, [`open_pressure`]).

use super::grid::{Boundary, Grid};
use super::momentum::Predicted;
use super::open_boundary::open_pressure;
use super::pressure::Operator;
use super::{face_cells, face_coords, face_mean, FluidModel, FluidState};

/// Face areas normal to x, y and z.
fn areas(g: &Grid) -> [f64; 3] {
    [g.h[1] * g.h[2], g.h[0] * g.h[2], g.h[0] * g.h[1]]
}

/// The pressure equation: sum_f eps_f b_f A_f (p_j - p_nb) / h = -div(eps u*) - d(eps V)/dt,
/// with the open faces' pressure moved to the right-hand side.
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
    let cells = g.cells();
    let mut op = Operator::zeros(cells);
    let vol = g.cell_volume();
    let mut b: Vec<f64> = (0..cells)
        .map(|c| -(ev1[c] - state.eps_volume[c]) * vol / dt)
        .collect();
    let area = areas(g);
    for a in 0..3 {
        for f in 0..g.faces(a) {
            let fc = face_coords(g, a, f);
            let (lo, hi) = face_cells(g, a, fc);
            let eps_f = face_mean(eps1, lo, hi);
            let flux = eps_f * pred.u[a][f] * area[a];
            let coef = eps_f * pred.b[a][f] * area[a];
            match (lo, hi) {
                (Some(l), Some(r)) => {
                    let c = coef / g.h[a];
                    op.diag[l] += c;
                    op.diag[r] += c;
                    op.up[a][l] = c;
                    b[l] -= flux;
                    b[r] += flux;
                }
                (Some(l), None) => {
                    // Face on the max side: outward +a.
                    b[l] -= flux;
                    if model.boundaries[2 * a + 1] == Boundary::Open {
                        let c = coef / (0.5 * g.h[a]);
                        op.diag[l] += c;
                        b[l] += c * open_pressure(model, rho, l, a, true, state.u[a][f]);
                    }
                }
                (None, Some(r)) => {
                    b[r] += flux;
                    if model.boundaries[2 * a] == Boundary::Open {
                        let c = coef / (0.5 * g.h[a]);
                        op.diag[r] += c;
                        b[r] += c * open_pressure(model, rho, r, a, false, -state.u[a][f]);
                    }
                }
                (None, None) => {}
            }
        }
    }
    (op, b)
}

/// The corrected face velocities u = u* - b grad p (state.p solved, state.u the old ones
/// for the open faces' direction).
pub(crate) fn correct(
    model: &FluidModel,
    state: &FluidState,
    pred: Predicted,
    rho: &[f64],
) -> [Vec<f64>; 3] {
    let g = &model.grid;
    let mut u = pred.u;
    for (a, ua) in u.iter_mut().enumerate() {
        for (f, uf) in ua.iter_mut().enumerate() {
            let fc = face_coords(g, a, f);
            match face_cells(g, a, fc) {
                (Some(l), Some(r)) => {
                    *uf -= pred.b[a][f] * (state.p[r] - state.p[l]) / g.h[a];
                }
                (Some(l), None) if model.boundaries[2 * a + 1] == Boundary::Open => {
                    let pb = open_pressure(model, rho, l, a, true, state.u[a][f]);
                    *uf -= pred.b[a][f] * (pb - state.p[l]) / (0.5 * g.h[a]);
                }
                (None, Some(r)) if model.boundaries[2 * a] == Boundary::Open => {
                    let pb = open_pressure(model, rho, r, a, false, -state.u[a][f]);
                    *uf -= pred.b[a][f] * (state.p[r] - pb) / (0.5 * g.h[a]);
                }
                _ => {}
            }
        }
    }
    u
}

/// The volumetric face fluxes eps U A and the largest continuity error of a cell,
/// |div(eps U A) + d(eps V)/dt| (m³/s).
pub(crate) fn fluxes(
    g: &Grid,
    state: &FluidState,
    eps1: &[f64],
    ev1: &[f64],
    u: &[Vec<f64>; 3],
    dt: f64,
) -> ([Vec<f64>; 3], f64) {
    let cells = g.cells();
    let vol = g.cell_volume();
    let area = areas(g);
    let mut phi: [Vec<f64>; 3] = [Vec::new(), Vec::new(), Vec::new()];
    let mut div = vec![0.0; cells];
    for a in 0..3 {
        phi[a] = (0..g.faces(a))
            .map(|f| {
                let (lo, hi) = face_cells(g, a, face_coords(g, a, f));
                let x = face_mean(eps1, lo, hi) * u[a][f] * area[a];
                if let Some(l) = lo {
                    div[l] += x;
                }
                if let Some(r) = hi {
                    div[r] -= x;
                }
                x
            })
            .collect();
    }
    let cont = (0..cells)
        .map(|c| (div[c] + (ev1[c] - state.eps_volume[c]) * vol / dt).abs())
        .fold(0.0, f64::max);
    (phi, cont)
}
