//! Momentum predictor on the staggered faces (paper Eq. 3 without the pressure gradient):
//!
//! (eps rho / dt + K) u* = eps rho / dt u^n - eps rho (U.grad) u + eps mu lap(u)
//!                         + eps rho g + K U_p - f_p,
//!
//! with face values of eps, rho, mu, K, K U_p and f_p the means of the two cells. The
//! implicit K keeps the drag stable for any fluid step. The face coefficient
//! b = 1 / (eps rho / dt + K) is what the pressure correction uses: u = u* - b grad p.
//! Advection is first-order upwind; ghost values at walls give no slip (wall), zero
//! stress (slip), and on open faces zero gradient where the fluid leaves and no
//! tangential velocity where it enters (interFoam's `pressureInletOutletVelocity`).

use super::grid::{Boundary, Grid};
use super::open_boundary::inflow_at;
use super::{face_cells, par, FluidModel, FluidState, Sources};

pub struct Predicted {
    pub u: [Vec<f64>; 3],
    pub b: [Vec<f64>; 3],
}

/// Value of component `a` at lattice face `f` moved by one along axis `d` (sign `s`),
/// with the ghost rule of the boundary crossed.
#[inline]
#[allow(clippy::too_many_arguments)]
fn neighbour(
    g: &Grid,
    model: &FluidModel,
    u: &[Vec<f64>; 3],
    a: usize,
    f: [usize; 3],
    d: usize,
    up: bool,
    here: f64,
) -> f64 {
    let ua = &u[a];
    let limit = if d == a { g.n[d] } else { g.n[d] - 1 };
    if up && f[d] < limit {
        let mut x = f;
        x[d] += 1;
        ua[g.fidx(a, x)]
    } else if !up && f[d] > 0 {
        let mut x = f;
        x[d] -= 1;
        ua[g.fidx(a, x)]
    } else if d == a {
        // Beyond a boundary face of the same component: zero gradient.
        here
    } else {
        match model.boundaries[2 * d + up as usize] {
            Boundary::Wall => -here,
            Boundary::Slip => here,
            // interFoam's pressureInletOutletVelocity: zero gradient where the fluid
            // leaves, no tangential velocity where it enters.
            Boundary::Open if inflow_at(g, u, a, f, d, up) => -here,
            Boundary::Open => here,
        }
    }
}

/// Component `b` of the velocity at face `f` of component `a` (the mean of the four
/// b-faces around it).
#[inline]
fn transverse(g: &Grid, u: &[f64], a: usize, b: usize, f: [usize; 3]) -> f64 {
    let mut s = 0.0;
    let mut k = 0.0;
    for side in [0usize, 1] {
        // Cells on both sides of the a-face.
        if (side == 0 && f[a] == 0) || (side == 1 && f[a] == g.n[a]) {
            continue;
        }
        let mut c = f;
        if side == 0 {
            c[a] -= 1;
        }
        let lo = g.fidx(b, c);
        let mut c2 = c;
        c2[b] += 1;
        let hi = g.fidx(b, c2);
        s += u[lo] + u[hi];
        k += 2.0;
    }
    if k > 0.0 {
        s / k
    } else {
        0.0
    }
}

/// The predicted velocity and coefficient b of every face, row by row of faces in parallel
/// chunks (each face's value is computed alone, so the thread count changes nothing).
pub fn predict(
    model: &FluidModel,
    state: &FluidState,
    eps: &[f64],
    rho: &[f64],
    mu: &[f64],
    src: &Sources,
    dt: f64,
) -> Predicted {
    let g = &model.grid;
    let cells = Cells { eps, rho, mu, src };
    let mut out_u: [Vec<f64>; 3] = [Vec::new(), Vec::new(), Vec::new()];
    let mut out_b: [Vec<f64>; 3] = [Vec::new(), Vec::new(), Vec::new()];
    for a in 0..3 {
        let mut m = g.n;
        m[a] += 1;
        let lattice = Lattice::new(g, a);
        let rows = Rows {
            model,
            state,
            cells: &cells,
            lat: &lattice,
            dt,
        };
        let (un, bn) = par::collect_rows2(m, |row, j, k, ru, rb| match a {
            0 => rows.predict::<0>(row, j, k, ru, rb),
            1 => rows.predict::<1>(row, j, k, ru, rb),
            _ => rows.predict::<2>(row, j, k, ru, rb),
        });
        out_u[a] = un;
        out_b[a] = bn;
    }
    Predicted { u: out_u, b: out_b }
}

/// Index offsets around the faces of one component `a`, for the faces whose stencil stays
/// inside the grid ([`Lattice::interior`]): there `face`'s boundary rules never apply, and
/// [`interior_face`] computes the same expressions from fixed strides.
struct Lattice {
    a: usize,
    n: [usize; 3],
    /// Stride of the cells along axis a (the cells below and above an a-face).
    cell_a: usize,
    /// The strides of every component's face lattice along each axis (`faces[a]` the
    /// a-faces' own, `faces[d]` for the transverse velocities).
    faces: [[usize; 3]; 3],
}

impl Lattice {
    fn new(g: &Grid, a: usize) -> Self {
        let strides = |c: usize| {
            let mut m = g.n;
            m[c] += 1;
            [1, m[0], m[0] * m[1]]
        };
        Self {
            a,
            n: g.n,
            cell_a: [1, g.n[0], g.n[0] * g.n[1]][a],
            faces: [strides(0), strides(1), strides(2)],
        }
    }

    /// The faces i of row (y, z) of the a-faces that are inside the grid with all six
    /// neighbours of their stencil (0 < fc[a] < n[a], and 0 < fc[d] < n[d] - 1 across),
    /// as a range (empty where the row lies on the grid's side).
    #[inline]
    fn interior(&self, y: usize, z: usize) -> std::ops::Range<usize> {
        let top = |d: usize| {
            if d == self.a {
                self.n[d]
            } else {
                self.n[d] - 1
            }
        };
        let inside = |d: usize, v: usize| v > 0 && v < top(d);
        if inside(1, y) && inside(2, z) {
            1..top(0).max(1)
        } else {
            0..0
        }
    }
}

/// What the predictor of one row of faces reads.
struct Rows<'a> {
    model: &'a FluidModel,
    state: &'a FluidState,
    cells: &'a Cells<'a>,
    lat: &'a Lattice,
    dt: f64,
}

impl Rows<'_> {
    /// (u*, b) of the faces of row `row` = (y, z) of the A-faces (A = lat.a, a constant
    /// here so that [`interior_face`]'s loop over the axes resolves which is A).
    #[inline(always)]
    fn predict<const A: usize>(
        &self,
        row: usize,
        y: usize,
        z: usize,
        ru: &mut [par::Slot],
        rb: &mut [par::Slot],
    ) {
        let m0 = ru.len();
        let inner = self.lat.interior(y, z);
        for (i, (u, b)) in ru.iter_mut().zip(rb.iter_mut()).enumerate() {
            let (f, fc) = (i + m0 * row, [i, y, z]);
            let (uf, bf) = if inner.contains(&i) {
                interior_face::<A>(self.model, self.state, self.cells, self.lat, f, fc, self.dt)
            } else {
                face(self.model, self.state, self.cells, A, f, fc, self.dt)
            };
            u.write(uf);
            b.write(bf);
        }
    }
}

/// [`face`] for an interior face (Lattice::interior): the same sums in the same order,
/// so the same bits, from strides instead of the boundary-aware lookups.
#[inline(always)]
fn interior_face<const A: usize>(
    model: &FluidModel,
    state: &FluidState,
    cells: &Cells,
    lat: &Lattice,
    f: usize,
    fc: [usize; 3],
    dt: f64,
) -> (f64, f64) {
    let g = &model.grid;
    let a = A;
    let src = cells.src;
    // The cells below and above the face.
    let hi = g.idx(fc);
    let lo = hi - lat.cell_a;
    let mean = |x: &[f64]| 0.5 * (x[lo] + x[hi]);
    let (eps_f, rho_f, mu_f) = (mean(cells.eps), mean(cells.rho), mean(cells.mu));
    let pick = |v: &Vec<crate::math::Vec3>| 0.5 * (v[lo][a] + v[hi][a]);
    let (k_f, kup_f) = if src.k.is_empty() {
        (0.0, 0.0)
    } else {
        (mean(&src.k), pick(&src.k_up))
    };
    let fp_f = if src.f_particles.is_empty() {
        0.0
    } else {
        pick(&src.f_particles)
    };
    let ua = &state.u[a];
    let here = ua[f];
    let mut adv = 0.0;
    let mut lap = 0.0;
    for d in 0..3 {
        let vel = if d == a {
            here
        } else {
            // transverse(): the d-faces below and above the cells on both sides.
            let sd = &lat.faces[d];
            let ud = &state.u[d];
            let base = fc[0] + sd[1] * fc[1] + sd[2] * fc[2];
            let below = base - sd[a];
            let mut s = 0.0;
            s += ud[below] + ud[below + sd[d]];
            s += ud[base] + ud[base + sd[d]];
            s / 4.0
        };
        let step = lat.faces[a][d];
        let (plus, minus) = (ua[f + step], ua[f - step]);
        let (da, dl) = upwind_and_laplacian(vel, here, plus, minus, g.h[d]);
        adv += da;
        lap += dl;
    }
    let means = [eps_f, rho_f, mu_f, k_f, kup_f, fp_f];
    balance(means, here, adv, lap, model.gravity[a], dt)
}

/// The terms of axis d in the advection and the Laplacian of u at a face: first-order
/// upwind with the advecting velocity `vel`, and the second difference, over spacing h.
#[inline(always)]
fn upwind_and_laplacian(vel: f64, here: f64, plus: f64, minus: f64, h: f64) -> (f64, f64) {
    let adv = if vel > 0.0 {
        vel * (here - minus)
    } else {
        vel * (plus - here)
    } / h;
    (adv, (plus - 2.0 * here + minus) / (h * h))
}

/// (u*, b) of a face from its means [eps, rho, mu, K, K U_p, f_p], its velocity, advection
/// and Laplacian: the predictor equation of the module doc solved for u*.
#[inline(always)]
fn balance(means: [f64; 6], here: f64, adv: f64, lap: f64, gravity: f64, dt: f64) -> (f64, f64) {
    let [eps_f, rho_f, mu_f, k_f, kup_f, fp_f] = means;
    let m = eps_f * rho_f;
    let diag = m / dt + k_f;
    let rhs = m / dt * here - m * adv + eps_f * mu_f * lap + m * gravity + kup_f - fp_f;
    (rhs / diag, 1.0 / diag)
}

/// The cell fields the predictor reads.
struct Cells<'a> {
    eps: &'a [f64],
    rho: &'a [f64],
    mu: &'a [f64],
    src: &'a Sources,
}

/// (u*, b) of face f normal to a; (0, 0) on closed boundary faces.
#[inline]
fn face(
    model: &FluidModel,
    state: &FluidState,
    cells: &Cells,
    a: usize,
    f: usize,
    fc: [usize; 3],
    dt: f64,
) -> (f64, f64) {
    let g = &model.grid;
    let src = cells.src;
    let has_k = !src.k.is_empty();
    let has_f = !src.f_particles.is_empty();
    let ua = &state.u[a];
    let (lo, hi) = face_cells(g, a, fc);
    let boundary = lo.is_none() || hi.is_none();
    if boundary {
        let side = 2 * a + hi.is_none() as usize;
        if model.boundaries[side] != Boundary::Open {
            return (0.0, 0.0); // zero normal velocity, no coefficient
        }
    }
    let mean = |x: &[f64]| super::face_mean(x, lo, hi);
    let (eps_f, rho_f, mu_f) = (mean(cells.eps), mean(cells.rho), mean(cells.mu));
    let pick = |v: &Vec<crate::math::Vec3>| match (lo, hi) {
        (Some(l), Some(r)) => 0.5 * (v[l][a] + v[r][a]),
        (Some(l), None) => v[l][a],
        (None, Some(r)) => v[r][a],
        (None, None) => 0.0,
    };
    let k_f = if has_k { mean(&src.k) } else { 0.0 };
    let kup_f = if has_k { pick(&src.k_up) } else { 0.0 };
    let fp_f = if has_f { pick(&src.f_particles) } else { 0.0 };
    let here = ua[f];
    let mut adv = 0.0;
    let mut lap = 0.0;
    if !boundary {
        for d in 0..3 {
            let vel = if d == a {
                here
            } else {
                transverse(g, &state.u[d], a, d, fc)
            };
            let plus = neighbour(g, model, &state.u, a, fc, d, true, here);
            let minus = neighbour(g, model, &state.u, a, fc, d, false, here);
            let (da, dl) = upwind_and_laplacian(vel, here, plus, minus, g.h[d]);
            adv += da;
            lap += dl;
        }
    }
    let means = [eps_f, rho_f, mu_f, k_f, kup_f, fp_f];
    balance(means, here, adv, lap, model.gravity[a], dt)
}
