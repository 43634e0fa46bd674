//! The domain's open faces, as interFoam's usual open set (the patch types the external
//! mode writes into the OpenFOAM case, openfoam-case-templates/0):
//! - p_rgh `totalPressure` with p0 = 0 ([`open_pressure`]);
//! - U `pressureInletOutletVelocity`: the normal velocity from the pressure, zero gradient
//!   of the tangential velocity where the fluid leaves and none where it enters
//!   ([`inflow_at`] picks the ghost rule of the momentum predictor);
//! - alpha `inletOutlet` with inlet value 0 ([`super::vof::boundary_alpha`]).
//!
//! What crosses them is summed into `FluidState::water_outflow` ([`boundary_outflow`] for
//! one phase, the transport's own face fluxes with two).

use super::grid::Grid;
use super::{face_coords, vof, FluidModel};

/// Net outward volumetric flux through the domain's boundary faces (m^3/s): only open
/// faces carry one.
pub(crate) fn boundary_outflow(g: &Grid, phi: &[Vec<f64>; 3]) -> f64 {
    let mut out = 0.0;
    for a in 0..3 {
        for (f, &x) in phi[a].iter().enumerate() {
            let k = face_coords(g, a, f)[a];
            if k == 0 {
                out -= x;
            } else if k == g.n[a] {
                out += x;
            }
        }
    }
    out
}

/// Pressure on an open face next to `cell`, interFoam's `totalPressure` with p0 = 0 on
/// p_rgh: p_rgh = 0 where the fluid leaves, p_rgh = -1/2 rho_in u_n^2 where it enters
/// (rho_in: the density of what enters, air for two phases), with `outward` the face's
/// outward normal velocity at the start of the step (lagged, so the operator stays
/// linear).
pub(crate) fn open_pressure(
    model: &FluidModel,
    rho: &[f64],
    cell: usize,
    a: usize,
    max_side: bool,
    outward: f64,
) -> f64 {
    let g = &model.grid;
    let mut x = g.centre(g.coords(cell));
    x[a] += if max_side { 0.5 } else { -0.5 } * g.h[a];
    let dynamic = if outward < 0.0 {
        0.5 * model.mixture(vof::INLET_ALPHA).0 * outward * outward
    } else {
        0.0
    };
    rho[cell] * model.gravity.dot(&(x - model.x_top)) - dynamic
}

/// Whether the fluid enters through the open face normal to `d` (side `up`) next to the
/// `a`-face at lattice position `f`: the mean outward normal velocity of the one or two
/// boundary faces beside it is negative.
pub(crate) fn inflow_at(
    g: &Grid,
    u: &[Vec<f64>; 3],
    a: usize,
    f: [usize; 3],
    d: usize,
    up: bool,
) -> bool {
    let mut c = f;
    c[d] = if up { g.n[d] } else { 0 };
    let mut sum = 0.0;
    for side in [0usize, 1] {
        if (side == 0 && f[a] == 0) || (side == 1 && f[a] == g.n[a]) {
            continue;
        }
        let mut x = c;
        x[a] = f[a] - (side == 0) as usize;
        sum += u[d][g.fidx(d, x)];
    }
    if up {
        sum < 0.0
    } else {
        sum > 0.0
    }
}
