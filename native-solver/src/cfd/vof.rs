//! Water fraction transport, d(eps alpha)/dt + div(phi alpha) = 0 with phi = eps U.n A the
//! volumetric fluxes of the projection, by flux-corrected transport (Zalesak 1979):
//! an upwind step (bounded, monotone) plus the largest share of an antidiffusive
//! correction towards a compressive face value that keeps every cell within the bounds
//! of its neighbourhood and within [0, 1]. The update is in flux form, so the water volume
//! sum eps alpha V changes only by what crosses open faces. Open faces are interFoam's
//! `inletOutlet` with inlet value 0: what leaves carries the water fraction of the cell
//! inside (upwind), what enters is air. (Taking the inside value in both directions, as
//! this module once did, let a circulation through the top of a full top layer bring in
//! water where air belongs: water was created at the top of the domain and the potential
//! energy it added drove the flow further, issue 15.)

use super::grid::Grid;
use super::{face_cells, face_coords, FluidModel};

/// The water fraction of what enters through an open face: air (interFoam's
/// `inletOutlet` with `inletValue 0`, as the external mode's alpha.water sets it).
pub const INLET_ALPHA: f64 = 0.0;

/// What one transport step moved across the domain's boundary and clipped.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Transported {
    /// Water volume changed by the final clip to [0, 1] (m^3, round-off).
    pub clipped: f64,
    /// Net water volume that left through open faces (m^3; negative: entered).
    pub outflow: f64,
}

/// Water fraction on a boundary face with outward volumetric flux `out` (m^3/s) next to
/// a cell of water fraction `inside`: upwind on outflow, [`INLET_ALPHA`] on inflow.
#[inline]
pub fn boundary_alpha(out: f64, inside: f64) -> f64 {
    if out > 0.0 {
        inside
    } else {
        INLET_ALPHA
    }
}

/// Advances `alpha` from void fraction `eps0` to `eps1` over `dt`.
pub fn transport(
    model: &FluidModel,
    alpha: &mut [f64],
    eps0: &[f64],
    eps1: &[f64],
    phi: &[Vec<f64>; 3],
    dt: f64,
) -> Transported {
    let g = &model.grid;
    let n = alpha.len();
    let vol = g.cell_volume();
    let lambda = 0.5 * (1.0 + model.compression.clamp(0.0, 1.0));
    let low = low_order(g, alpha, phi, lambda, dt);
    let td: Vec<f64> = (0..n)
        .map(|c| (eps0[c] * alpha[c] * vol - dt * low.net[c]) / (eps1[c] * vol))
        .collect();
    let (amax, amin) = local_bounds(g, alpha, &td, phi);
    let net = limited_antidiffusion(g, &low.anti, &td, &amax, &amin, eps1, vol, dt);
    let mut clipped = 0.0;
    for c in 0..n {
        let v = td[c] - dt * net[c] / (eps1[c] * vol);
        let b = v.clamp(0.0, 1.0);
        clipped += (b - v) * eps1[c] * vol;
        alpha[c] = b;
    }
    Transported {
        clipped,
        outflow: low.outflow,
    }
}

/// The upwind step's fluxes and what the high-order face values would add.
struct LowOrder {
    /// Net upwind water flux out of each cell (m^3/s).
    net: Vec<f64>,
    /// Antidiffusive flux per face (high - low, m^3/s; > 0 moves water towards +a).
    anti: [Vec<f64>; 3],
    /// Water volume that left through open faces over dt (m^3).
    outflow: f64,
}

fn low_order(g: &Grid, alpha: &[f64], phi: &[Vec<f64>; 3], lambda: f64, dt: f64) -> LowOrder {
    let mut net_low = vec![0.0; alpha.len()];
    let mut outflow = 0.0;
    let mut anti: [Vec<f64>; 3] = [Vec::new(), Vec::new(), Vec::new()];
    for a in 0..3 {
        let mut af = vec![0.0; phi[a].len()];
        for (f, &ph) in phi[a].iter().enumerate() {
            if ph == 0.0 {
                continue;
            }
            let (lo, hi) = face_cells(g, a, face_coords(g, a, f));
            match (lo, hi) {
                (Some(l), Some(r)) => {
                    let (up, dn) = if ph > 0.0 { (l, r) } else { (r, l) };
                    let low = ph * alpha[up];
                    let high = ph * (alpha[up] + lambda * (alpha[dn] - alpha[up]));
                    net_low[l] += low;
                    net_low[r] -= low;
                    af[f] = high - low;
                }
                // Boundary faces carry a flux only where they are open.
                (Some(l), None) => {
                    let w = ph * boundary_alpha(ph, alpha[l]);
                    net_low[l] += w;
                    outflow += w * dt;
                }
                (None, Some(r)) => {
                    let w = -ph * boundary_alpha(-ph, alpha[r]);
                    net_low[r] += w;
                    outflow += w * dt;
                }
                (None, None) => {}
            }
        }
        anti[a] = af;
    }
    LowOrder {
        net: net_low,
        anti,
        outflow,
    }
}

/// Local bounds from the old and upwind values of each cell and its face neighbours.
fn local_bounds(g: &Grid, alpha: &[f64], td: &[f64], phi: &[Vec<f64>; 3]) -> (Vec<f64>, Vec<f64>) {
    let n = alpha.len();
    let mut amax: Vec<f64> = (0..n).map(|c| alpha[c].max(td[c])).collect();
    let mut amin: Vec<f64> = (0..n).map(|c| alpha[c].min(td[c])).collect();
    let own_max = amax.clone();
    let own_min = amin.clone();
    for a in 0..3 {
        for f in 0..phi[a].len() {
            if let (Some(l), Some(r)) = face_cells(g, a, face_coords(g, a, f)) {
                amax[l] = amax[l].max(own_max[r]);
                amax[r] = amax[r].max(own_max[l]);
                amin[l] = amin[l].min(own_min[r]);
                amin[r] = amin[r].min(own_min[l]);
            }
        }
    }
    (amax, amin)
}

/// Zalesak's limiter: the net limited antidiffusive flux out of each cell (m^3/s).
#[allow(clippy::too_many_arguments)]
fn limited_antidiffusion(
    g: &Grid,
    anti: &[Vec<f64>; 3],
    td: &[f64],
    amax: &[f64],
    amin: &[f64],
    eps1: &[f64],
    vol: f64,
    dt: f64,
) -> Vec<f64> {
    let n = td.len();
    // Sums of antidiffusive fluxes into (p) and out of (m) each cell.
    let mut p_in = vec![0.0; n];
    let mut p_out = vec![0.0; n];
    for a in 0..3 {
        for (f, &x) in anti[a].iter().enumerate() {
            if x == 0.0 {
                continue;
            }
            if let (Some(l), Some(r)) = face_cells(g, a, face_coords(g, a, f)) {
                // x > 0 moves water from l to r.
                if x > 0.0 {
                    p_out[l] += x;
                    p_in[r] += x;
                } else {
                    p_out[r] -= x;
                    p_in[l] -= x;
                }
            }
        }
    }
    let ratio = |q: f64, p: f64| {
        if p > 0.0 {
            (q / p).clamp(0.0, 1.0)
        } else {
            1.0
        }
    };
    let r_in: Vec<f64> = (0..n)
        .map(|c| ratio((amax[c].min(1.0) - td[c]) * eps1[c] * vol / dt, p_in[c]))
        .collect();
    let r_out: Vec<f64> = (0..n)
        .map(|c| ratio((td[c] - amin[c].max(0.0)) * eps1[c] * vol / dt, p_out[c]))
        .collect();
    let mut net = vec![0.0; n];
    for a in 0..3 {
        for (f, &x) in anti[a].iter().enumerate() {
            if x == 0.0 {
                continue;
            }
            if let (Some(l), Some(r)) = face_cells(g, a, face_coords(g, a, f)) {
                let c = if x > 0.0 {
                    r_in[r].min(r_out[l])
                } else {
                    r_in[l].min(r_out[r])
                };
                net[l] += c * x;
                net[r] -= c * x;
            }
        }
    }
    net
}
