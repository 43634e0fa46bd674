//! A lone particle settling through fluid at rest, with the same drag law, void fraction
//! and buoyancy as the coupled solver: the reference of the settling benchmark.

use super::drag::{DragModel, FluidAt};
use std::f64::consts::PI;

/// Terminal speed (m/s) of a sphere of diameter `d` and density `rho_p` in a fluid at rest
/// with void fraction `fluid.eps`, under gravity `g` (m/s^2, magnitude), from the force
/// balance beta(u) u = (rho_p - rho_f) V_p g solved by bisection to 1e-13 relative.
/// Returns 0 when the particle is not heavier than the fluid.
pub fn terminal_velocity(drag: DragModel, fluid: &FluidAt, rho_p: f64, d: f64, g: f64) -> f64 {
    let v_p = PI / 6.0 * d * d * d;
    let weight = (rho_p - fluid.density) * v_p * g;
    if weight <= 0.0 || drag == DragModel::None {
        return if weight <= 0.0 { 0.0 } else { f64::INFINITY };
    }
    let f = |u: f64| drag.beta(fluid, d, u) * u - weight;
    let mut hi = 1e-6;
    while f(hi) < 0.0 {
        hi *= 2.0;
        if hi > 1e6 {
            return f64::INFINITY;
        }
    }
    let mut lo = 0.0;
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo <= 1e-13 * hi {
            break;
        }
    }
    0.5 * (lo + hi)
}

/// The fluid and void fraction a lone particle reads at height z.
pub trait Surroundings {
    fn at(&self, z: f64) -> FluidAt;
}

/// One sample of a settling trajectory (z up, w vertical velocity).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    pub t: f64,
    pub z: f64,
    pub w: f64,
}

/// Integrates m dw/dt = -m g + rho_f V_p g + beta (0 - w) for a particle starting at
/// (z0, w0), by RK4 with step `dt`, until `t_end` or until z reaches `z_stop`.
/// The fluid is at rest; the surroundings may vary with height (air above water, the
/// void fraction of the cell the centre is in).
#[allow(clippy::too_many_arguments)]
pub fn trajectory(
    drag: DragModel,
    around: &dyn Surroundings,
    rho_p: f64,
    d: f64,
    g: f64,
    z0: f64,
    w0: f64,
    dt: f64,
    t_end: f64,
    z_stop: f64,
) -> Vec<Sample> {
    let v_p = PI / 6.0 * d * d * d;
    let m = rho_p * v_p;
    let acc = |z: f64, w: f64| {
        let f = around.at(z);
        let beta = drag.beta(&f, d, w.abs());
        (-m * g + f.density * v_p * g - beta * w) / m
    };
    let mut out = vec![Sample {
        t: 0.0,
        z: z0,
        w: w0,
    }];
    let (mut t, mut z, mut w) = (0.0, z0, w0);
    while t < t_end && z > z_stop {
        let (k1z, k1w) = (w, acc(z, w));
        let (k2z, k2w) = (
            w + 0.5 * dt * k1w,
            acc(z + 0.5 * dt * k1z, w + 0.5 * dt * k1w),
        );
        let (k3z, k3w) = (
            w + 0.5 * dt * k2w,
            acc(z + 0.5 * dt * k2z, w + 0.5 * dt * k2w),
        );
        let (k4z, k4w) = (w + dt * k3w, acc(z + dt * k3z, w + dt * k3w));
        z += dt / 6.0 * (k1z + 2.0 * k2z + 2.0 * k3z + k4z);
        w += dt / 6.0 * (k1w + 2.0 * k2w + 2.0 * k3w + k4w);
        t += dt;
        out.push(Sample { t, z, w });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stokes_terminal_velocity() {
        // (rho_p - rho_f) d^2 g / (18 mu) for Stokes drag.
        let f = FluidAt {
            density: 10.0,
            viscosity: 1.5e-5,
            eps: 1.0,
        };
        let u = terminal_velocity(DragModel::Stokes, &f, 3000.0, 1e-5, 9.81);
        let exact = (3000.0 - 10.0) * 1e-10 * 9.81 / (18.0 * 1.5e-5);
        assert!((u - exact).abs() < 1e-11 * exact, "{u} {exact}");
    }
}
