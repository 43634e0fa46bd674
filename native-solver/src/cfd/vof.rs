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
use super::{face_cells, par, FluidModel};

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

/// The two faces of cell `x` along axis a: (index of the -a face, is it inside the grid),
/// (index of the +a face, is it inside the grid).
#[inline]
fn faces_of(g: &Grid, x: [usize; 3], a: usize) -> ((usize, bool), (usize, bool)) {
    let mut xu = x;
    xu[a] += 1;
    ((g.fidx(a, x), x[a] > 0), (g.fidx(a, xu), x[a] + 1 < g.n[a]))
}

/// Advances `alpha` from void fraction `eps0` to `eps1` over `dt`. Face values are computed
/// face by face and gathered cell by cell (each cell adds its faces in the order of the
/// earlier face-by-face loop: -x, +x, -y, +y, -z, +z), in parallel chunks.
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
    let td: Vec<f64> = par::collect(n, |c| {
        (eps0[c] * alpha[c] * vol - dt * low.net[c]) / (eps1[c] * vol)
    });
    let (amax, amin) = local_bounds(g, alpha, &td);
    let net = limited_antidiffusion(g, &low.anti, &td, &amax, &amin, eps1, vol, dt);
    let v: Vec<f64> = par::collect(n, |c| td[c] - dt * net[c] / (eps1[c] * vol));
    let mut clipped = 0.0;
    for c in 0..n {
        let b = v[c].clamp(0.0, 1.0);
        clipped += (b - v[c]) * eps1[c] * vol;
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
    // Per face: the upwind water flux towards +a and the antidiffusive flux. Boundary faces
    // carry a flux only where they are open (phi = 0 on walls).
    let face = |a: usize, f: usize, fc: [usize; 3]| -> (f64, f64) {
        let ph = phi[a][f];
        match face_cells(g, a, fc) {
            (Some(l), Some(r)) => {
                let (up, dn) = if ph > 0.0 { (l, r) } else { (r, l) };
                let low = ph * alpha[up];
                let high = ph * (alpha[up] + lambda * (alpha[dn] - alpha[up]));
                (low, high - low)
            }
            (Some(l), None) => (ph * boundary_alpha(ph, alpha[l]), 0.0),
            (None, Some(r)) => (ph * boundary_alpha(-ph, alpha[r]), 0.0),
            (None, None) => (0.0, 0.0),
        }
    };
    let mut flux: [Vec<f64>; 3] = [Vec::new(), Vec::new(), Vec::new()];
    let mut anti: [Vec<f64>; 3] = [Vec::new(), Vec::new(), Vec::new()];
    for a in 0..3 {
        let mut m = g.n;
        m[a] += 1;
        let (fl, an) = par::collect_rows2(m, |row, j, k, rf, ra| {
            for (i, (x, y)) in rf.iter_mut().zip(ra.iter_mut()).enumerate() {
                let (low, high) = face(a, i + m[0] * row, [i, j, k]);
                x.write(low);
                y.write(high);
            }
        });
        flux[a] = fl;
        anti[a] = an;
    }
    let net = par::collect_grid(g.n, |_, x| {
        let mut v = 0.0;
        for a in 0..3 {
            let ((lo, _), (hi, _)) = faces_of(g, x, a);
            v -= flux[a][lo];
            v += flux[a][hi];
        }
        v
    });
    LowOrder {
        net,
        anti,
        outflow: outflow(g, &flux, dt),
    }
}

/// Water volume that left through the boundary faces over dt (m^3), added face by face in
/// index order (as the earlier face-by-face loop did) over the boundary faces only.
fn outflow(g: &Grid, flux: &[Vec<f64>; 3], dt: f64) -> f64 {
    let mut out = 0.0;
    for a in 0..3 {
        let mut m = g.n;
        m[a] += 1;
        let range = |d: usize| -> Vec<usize> {
            if d == a {
                vec![0, g.n[a]]
            } else {
                (0..m[d]).collect()
            }
        };
        for &k in &range(2) {
            for &j in &range(1) {
                for &i in &range(0) {
                    let f = [i, j, k];
                    let w = flux[a][g.fidx(a, f)];
                    // Outward: -flux on the -a side, +flux on the +a side.
                    let outward = if f[a] == 0 { -w } else { w };
                    out += outward * dt;
                }
            }
        }
    }
    out
}

/// Local bounds from the old and upwind values of each cell and its face neighbours: the
/// largest and the smallest, in one pass over the cells.
fn local_bounds(g: &Grid, alpha: &[f64], td: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let s = [1, g.n[0], g.n[0] * g.n[1]];
    let both = |c: usize| (alpha[c].max(td[c]), alpha[c].min(td[c]));
    par::collect_rows2(g.n, |row, y, z, rmax, rmin| {
        for (i, (hi, lo)) in rmax.iter_mut().zip(rmin.iter_mut()).enumerate() {
            let (c, x) = (i + g.n[0] * row, [i, y, z]);
            let (mut vmax, mut vmin) = both(c);
            for a in 0..3 {
                if x[a] > 0 {
                    let (h, l) = both(c - s[a]);
                    (vmax, vmin) = (vmax.max(h), vmin.min(l));
                }
                if x[a] + 1 < g.n[a] {
                    let (h, l) = both(c + s[a]);
                    (vmax, vmin) = (vmax.max(h), vmin.min(l));
                }
            }
            hi.write(vmax);
            lo.write(vmin);
        }
    })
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
    let ratio = |q: f64, p: f64| {
        if p > 0.0 {
            (q / p).clamp(0.0, 1.0)
        } else {
            1.0
        }
    };
    // The limiting ratios of the fluxes into and out of each cell, from the sums of the
    // antidiffusive fluxes into (p_in) and out of (p_out) it. x > 0 moves water towards +a.
    let ratios: Vec<(f64, f64)> = par::collect_grid(g.n, |c, x| {
        let (mut p_in, mut p_out) = (0.0, 0.0);
        for a in 0..3 {
            let ((lo, lo_in), (hi, hi_in)) = faces_of(g, x, a);
            let xl = if lo_in { anti[a][lo] } else { 0.0 };
            if xl > 0.0 {
                p_in += xl;
            } else if xl < 0.0 {
                p_out -= xl;
            }
            let xh = if hi_in { anti[a][hi] } else { 0.0 };
            if xh > 0.0 {
                p_out += xh;
            } else if xh < 0.0 {
                p_in -= xh;
            }
        }
        (
            ratio((amax[c].min(1.0) - td[c]) * eps1[c] * vol / dt, p_in),
            ratio((td[c] - amin[c].max(0.0)) * eps1[c] * vol / dt, p_out),
        )
    });
    // The limited flux of a face between cells l and r.
    let limited = |a: usize, f: usize, l: usize, r: usize| {
        let x = anti[a][f];
        let c = if x > 0.0 {
            ratios[r].0.min(ratios[l].1)
        } else {
            ratios[l].0.min(ratios[r].1)
        };
        c * x
    };
    let s = [1, g.n[0], g.n[0] * g.n[1]];
    par::collect_grid(g.n, |c, x| {
        let mut v = 0.0;
        for a in 0..3 {
            let ((lo, lo_in), (hi, hi_in)) = faces_of(g, x, a);
            if lo_in {
                v -= limited(a, lo, c - s[a], c);
            }
            if hi_in {
                v += limited(a, hi, c, c + s[a]);
            }
        }
        v
    })
}
