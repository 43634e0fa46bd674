//! A lone sphere settling from rest through a fluid at rest, written out from the paper's
//! Eqs. 4-8 (Di Felice drag, buoyancy rho_f V g) without the solver's code.

use std::f64::consts::PI;

#[derive(Clone, Copy, PartialEq)]
pub enum Law {
    DiFelice,
    Stokes,
}

pub struct Case {
    pub law: Law,
    pub rho_f: f64,
    pub mu: f64,
    pub rho_p: f64,
    pub d: f64,
    pub g: f64,
    /// Void fraction of the cell the centre is in (constant along the path).
    pub eps: f64,
}

impl Case {
    fn volume(&self) -> f64 {
        PI / 6.0 * self.d.powi(3)
    }

    /// Di Felice (1994): F = 1/8 C_d rho pi d^2 u^2 eps^(1 - chi), C_d = (0.63 +
    /// 4.8 / sqrt Re)^2, chi = 3.7 - 0.65 exp(-(1.5 - log10 Re)^2 / 2), Re = eps rho d u / mu;
    /// Stokes: F = 3 pi mu d u.
    pub fn drag(&self, u: f64) -> f64 {
        if self.law == Law::Stokes {
            return 3.0 * PI * self.mu * self.d * u;
        }
        if u == 0.0 {
            return 0.0;
        }
        let re = self.eps * self.rho_f * self.d * u / self.mu;
        let cd = (0.63 + 4.8 / re.sqrt()).powi(2);
        let chi = 3.7 - 0.65 * (-(1.5 - re.log10()).powi(2) / 2.0).exp();
        0.125 * cd * self.rho_f * PI * self.d * self.d * u * u * self.eps.powf(1.0 - chi)
    }

    /// Submerged weight (rho_p - rho_f) V g.
    fn weight(&self) -> f64 {
        (self.rho_p - self.rho_f) * self.volume() * self.g
    }

    /// Terminal speed: drag(u) = weight, by bisection (drag grows with u).
    pub fn terminal_velocity(&self) -> f64 {
        let (mut lo, mut hi) = (0.0, 1.0);
        while self.drag(hi) < self.weight() {
            hi *= 2.0;
        }
        for _ in 0..100 {
            let mid = 0.5 * (lo + hi);
            if self.drag(mid) < self.weight() {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }

    /// Relaxation time m / (dF/du) at the terminal speed.
    pub fn relaxation_time(&self) -> f64 {
        let u = self.terminal_velocity();
        let slope = (self.drag(1.001 * u) - self.drag(0.999 * u)) / (0.002 * u);
        self.rho_p * self.volume() / slope
    }

    /// Mean downward speed between heights z_hi > z_lo for a start from rest at z0:
    /// m dw/dt = weight - drag(w) (w downward), by the midpoint rule with 2000 steps per
    /// relaxation time (error of order 1e-7), crossing times interpolated linearly.
    pub fn window_speed(&self, z0: f64, z_hi: f64, z_lo: f64) -> f64 {
        let m = self.rho_p * self.volume();
        let dt = self.relaxation_time() / 2000.0;
        let acc = |w: f64| (self.weight() - self.drag(w)) / m;
        let (mut t, mut z, mut w) = (0.0, z0, 0.0);
        let mut t_hi = None;
        loop {
            let wm = w + 0.5 * dt * acc(w);
            let (z1, w1) = (z - dt * wm, w + dt * acc(wm));
            if t_hi.is_none() && z1 <= z_hi {
                t_hi = Some(t + dt * (z - z_hi) / (z - z1));
            }
            if z1 <= z_lo {
                let t_lo = t + dt * (z - z_lo) / (z - z1);
                return (z_hi - z_lo) / (t_lo - t_hi.expect("z_hi above z_lo"));
            }
            (t, z, w) = (t + dt, z1, w1);
        }
    }
}

/// The closed form of a sphere settling from rest under Stokes drag at height z0 - depth:
/// w = u_t (1 - exp(-t / tau)), depth = u_t (t - tau (1 - exp(-t / tau))), with
/// u_t = (rho_p - rho_f) d^2 g / (18 mu) and tau = rho_p d^2 / (18 mu) (the paper's Eq. 11
/// with its exponents corrected). Returns (u_t, tau, mean speed between two depths).
pub fn stokes_closed_form(rho_f: f64, mu: f64, rho_p: f64, d: f64, depths: (f64, f64)) -> [f64; 3] {
    let ut = (rho_p - rho_f) * d * d * 9.81 / (18.0 * mu);
    let tau = rho_p * d * d / (18.0 * mu);
    let depth = |t: f64| ut * (t - tau * (1.0 - (-t / tau).exp()));
    let time_at = |x: f64| {
        let (mut lo, mut hi) = (0.0, 1.0);
        while depth(hi) < x {
            hi *= 2.0;
        }
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if depth(mid) < x {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    };
    let (a, b) = depths;
    [ut, tau, (b - a) / (time_at(b) - time_at(a))]
}

#[test]
fn the_independent_lone_particle_is_the_closed_form_under_stokes_drag() {
    // The reference's own check: its force balance and integration against the closed form,
    // for Stokes drag (exact) and for Di Felice's at Re = 9e-6 (a 2 um sphere in water),
    // whose C_d is Dallavalle's 23.04 / Re there: terminal speed 24 / 23.04 times Stokes',
    // to the next term of C_d, 2 0.63 4.8 / sqrt(Re) against 23.04 / Re, 0.26 sqrt(Re) =
    // 7.9e-4 in the force and in u_t (measured 8.0e-4).
    for law in [Law::Stokes, Law::DiFelice] {
        let c = Case {
            law,
            rho_f: 998.2,
            mu: 9.982e-4,
            rho_p: 3000.0,
            d: 2e-6,
            g: 9.81,
            eps: 1.0,
        };
        let [ut, tau, _] = stokes_closed_form(998.2, 9.982e-4, 3000.0, 2e-6, (0.0, 1.0));
        let (scale, tol) = match law {
            Law::Stokes => (1.0, 1e-9),
            Law::DiFelice => (24.0 / 23.04, 1e-3),
        };
        let u = c.terminal_velocity();
        assert!((u / (ut * scale) - 1.0).abs() < tol, "{u} {ut}");
        let t = c.relaxation_time();
        assert!((t / (tau * scale) - 1.0).abs() < 2.0 * tol, "{t} {tau}");
        if law == Law::Stokes {
            // The window from 1 to 11 relaxation lengths below the start; the midpoint rule
            // with 2000 steps per tau is exact to about (dt / tau)^2 = 2.5e-7.
            let (a, b) = (ut * tau, 11.0 * ut * tau);
            let [_, _, exact] = stokes_closed_form(998.2, 9.982e-4, 3000.0, 2e-6, (a, b));
            let w = c.window_speed(0.0, -a, -b);
            assert!((w / exact - 1.0).abs() < 1e-6, "{w} {exact}");
        }
    }
}
