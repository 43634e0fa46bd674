//! One-dimensional consolidation of a column of spheres in water (paper section 3.2).
//!
//! The column is a chain of n equal spheres on the floor with Hooke contacts of
//! stiffness k_n, spacing s, in a fluid column of cross-section A drained at the top.
//! Derived here (the paper's Eq. 13 with its ingredients for this column):
//! - settlement under a surcharge force F on the top particle: n F / k_n (n contacts in
//!   series, the floor contact included);
//! - m_v = strain / stress = (delta / s) / (F / A) = A / (k_n s);
//! - permeability from the drag law: the fluid pushed up through the column carries
//!   the pressure gradient dp/dz = n_v beta (u_f - u_p) with n_v = 1 / (A s) particles per
//!   volume; with Darcy's q = eps (u_f - u_p) = -(k / gamma_w) dp/dz, k / gamma_w =
//!   eps / (n_v beta);
//! - so C_v = k / (gamma_w m_v) = eps k_n s^2 / beta. beta is the mean drag coefficient
//!   the run used over the consolidation (`cv`); `cv_low_re` takes the law's Re -> 0
//!   limit and `cv_kozeny_carman` the paper's k = d^2 eps^3 gamma_w / (150 mu (1-eps)^2).
//!
//! Degree of consolidation U = (z_top(t_load) - z_top(t)) / (z_top(t_load) - z_top(end)),
//! against Terzaghi's U(Tv), Tv = C_v (t - t_0) / H^2. The time origin t_0 is moved, as in
//! the paper, by the time the simulated pore pressure needs to build up (Terzaghi's starts
//! at p0 everywhere): to when the excess pore pressure at the bottom first reaches 90% of
//! its peak;
//! `terzaghi_rms` is the RMS of U_sim - U over 0 <= Tv <= 2 (or the end of the run).

use serde_json::{json, Value};

use native_solver::coupling::drag::FluidAt;
use native_solver::pipeline::coupled::FluidCoupling;

use super::terzaghi;
use super::{Analyser, Context, Snapshot};
use crate::scene::format::Scene;

pub struct Consolidation {
    fluid: FluidCoupling,
    kn: Option<f64>,
    /// Particles and their diameter (the last observation).
    n: usize,
    d: f64,
    id: u64,
    surcharge: f64,
    load: f64,
    t_load: f64,
    /// (t, z of the top particle, excess pore pressure at the bottom cell, mean beta).
    samples: Vec<(f64, f64, f64, f64)>,
    hydrostatic: Vec<f64>,
    /// (void fraction of the column, spacing, height) at the load.
    at_load: Option<(f64, f64, f64)>,
}

impl Consolidation {
    pub fn new(scene: &Scene, ctx: &Context, id: u64, surcharge: f64) -> Option<Self> {
        let fluid = ctx.fluid?.clone();
        let load = scene.loads.iter().find(|l| l.particle == id)?;
        let f = load.force.iter().map(|x| x * x).sum::<f64>().sqrt();
        Some(Self {
            fluid,
            kn: ctx.kn,
            n: scene.particles.len(),
            d: scene.particles.first().map_or(0.0, |p| p.diameter),
            id,
            surcharge,
            load: f,
            t_load: load.from,
            samples: Vec::new(),
            hydrostatic: Vec::new(),
            at_load: None,
        })
    }
}

impl Analyser for Consolidation {
    fn observe(&mut self, s: &Snapshot) {
        let Some(pressure) = s.p else {
            return;
        };
        if self.hydrostatic.is_empty() {
            self.hydrostatic = pressure.to_vec();
        }
        let Some(k) = s.ids.iter().position(|&i| i == self.id) else {
            return;
        };
        self.n = s.ids.len();
        self.d = 2.0 * s.radius[k];
        let g = &self.fluid.fluid.grid;
        let bottom = g.idx([g.n[0] / 2, g.n[1] / 2, 0]);
        let excess = pressure[bottom] - self.hydrostatic[bottom];
        let beta = if s.beta.is_empty() {
            0.0
        } else {
            s.beta.iter().sum::<f64>() / s.beta.len() as f64
        };
        let t = s.time;
        self.samples.push((t, s.pos[k].z, excess, beta));
        if self.at_load.is_none() && t + 1e-12 >= self.t_load {
            // Column void fraction: the mean over the cells below the top particle.
            if let Some(eps_cells) = s.eps {
                let top = s.pos[k].z + s.radius[k];
                let cells: Vec<f64> = (0..g.cells())
                    .filter(|&c| g.centre(g.coords(c)).z < top)
                    .map(|c| eps_cells[c])
                    .collect();
                let eps = cells.iter().sum::<f64>() / cells.len().max(1) as f64;
                let n = s.ids.len() as f64;
                let floor = g.origin.z;
                let height = top - floor;
                self.at_load = Some((eps, height / n, height));
            }
        }
    }

    fn save(&self) -> Vec<u8> {
        let s = (
            self.n,
            self.d,
            &self.samples,
            &self.hydrostatic,
            self.at_load,
        );
        crate::output::state::to_bytes(&s)
    }

    fn restore(&mut self, state: &[u8]) -> Result<(), crate::output::state::DecodeError> {
        (self.n, self.d, self.samples, self.hydrostatic, self.at_load) =
            crate::output::state::from_bytes(state)?;
        Ok(())
    }

    fn metrics(&self) -> Vec<(String, Value)> {
        let mut m = Vec::new();
        let f = &self.fluid;
        let n = self.n as f64;
        let kn = self.kn;
        let before: Vec<&(f64, f64, f64, f64)> = self
            .samples
            .iter()
            .filter(|s| s.0 <= self.t_load + 1e-12)
            .collect();
        let (Some(z0), Some(last)) = (before.last().map(|s| s.1), self.samples.last()) else {
            return m;
        };
        let settlement = z0 - last.1;
        m.push(("final_settlement".into(), json!(settlement)));
        m.push((
            "self_weight_settlement".into(),
            json!(self.samples.first().map(|s| s.1 - z0)),
        ));
        if let Some(kn) = kn {
            m.push(("settlement_reference".into(), json!(n * self.load / kn)));
        }
        let (Some(kn), Some((eps, s, h))) = (kn, self.at_load) else {
            return m;
        };
        let water = f.fluid.water.or(f.fluid.air).expect("a phase");
        let d = self.d;
        let after: Vec<&(f64, f64, f64, f64)> =
            self.samples.iter().filter(|x| x.0 > self.t_load).collect();
        let beta_run = after.iter().map(|x| x.3).sum::<f64>() / after.len().max(1) as f64;
        let at = FluidAt {
            density: water.density,
            viscosity: water.viscosity,
            eps,
        };
        let beta0 = f.coupling.drag.beta(&at, d, 0.0);
        let cv = eps * kn * s * s / beta_run;
        let cv0 = eps * kn * s * s / beta0;
        let area =
            f.fluid.grid.h[0] * f.fluid.grid.h[1] * (f.fluid.grid.n[0] * f.fluid.grid.n[1]) as f64;
        let m_v = area / (kn * s);
        let k_kc = d * d * eps.powi(3) / (150.0 * water.viscosity * (1.0 - eps).powi(2));
        let cv_kc = k_kc / m_v;
        m.push(("cv".into(), json!(cv)));
        m.push(("cv_low_re".into(), json!(cv0)));
        m.push(("cv_kozeny_carman".into(), json!(cv_kc)));
        m.push(("column_void_fraction".into(), json!(eps)));
        m.push(("column_height".into(), json!(h)));
        m.push(("m_v".into(), json!(m_v)));
        m.push(("surcharge".into(), json!(self.surcharge)));
        // Time origin: the peak of the bottom excess pore pressure after the load.
        let Some(peak) = after.iter().max_by(|a, b| a.2.total_cmp(&b.2)).copied() else {
            return m;
        };
        m.push(("peak_excess_pore_pressure".into(), json!(peak.2)));
        let t0 = after
            .iter()
            .find(|x| x.2 >= 0.9 * peak.2)
            .map_or(peak.0, |x| x.0);
        m.push(("time_shift".into(), json!(t0 - self.t_load)));
        let rms = |t0: f64| -> Option<f64> {
            let mut sum = 0.0;
            let mut k = 0;
            for x in after.iter().filter(|x| x.0 >= t0) {
                let tv = cv * (x.0 - t0) / (h * h);
                if tv > 2.0 {
                    break;
                }
                let u_sim = (z0 - x.1) / settlement;
                let diff = u_sim - terzaghi::degree(tv);
                sum += diff * diff;
                k += 1;
            }
            (k > 0).then(|| (sum / k as f64).sqrt())
        };
        m.push(("terzaghi_rms".into(), json!(rms(t0))));
        m.push(("terzaghi_rms_unshifted".into(), json!(rms(self.t_load))));
        m
    }
}
