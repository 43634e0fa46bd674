//! The particle watchdog: stops a run at the first non-finite value or particle energy
//! blow-up it sees, at every exchange (runs with a fluid) and every output, naming the
//! quantity, the DEM step and the particle or cell. Outputs written before stay on disk (it
//! is the first observer: a bad frame never reaches the files).
//!
//! **Energy bound.** A scene's particles and fluid form a closed, dissipative system: their
//! kinetic energy can only come from the kinetic energy they start with, the potential
//! energy they release, the work of the loads and the kinetic energy of poured particles.
//! None can fall further than the domain's diagonal L, nor a load push further, so
//!
//!   K(t) <= K_0 + (M_p + M_pour + M_water) g L + sum |F_load| L + M_pour v_pour^2 / 2
//!
//! holds for any stable run (the particles' elastic energy starts at zero: initial
//! particles may not overlap). The watchdog allows [`ENERGY_FACTOR`] times that: a blow-up
//! grows geometrically and passes any fixed factor within a few steps, while a legitimate
//! run never comes near the bound (it releases a fraction of its potential energy).

use std::f64::consts::PI;

use super::engine::{Control, Observer};
use super::error::RunError;
use crate::output::frame::{ExchangeFrame, Frame, ParticlesView};
use crate::scene::Scene;

/// Allowed factor over the energy bound (module doc).
pub const ENERGY_FACTOR: f64 = 2.0;

/// Stops a run at the first non-finite particle or fluid value, or particle kinetic
/// energy above [`energy_bound`].
pub struct Finite {
    /// What to change, for the message ("reduce time.dt ...").
    pub hint: &'static str,
    /// The largest particle kinetic energy allowed (J).
    pub energy_limit: f64,
}

impl Finite {
    pub fn new(scene: &Scene, hint: &'static str) -> Self {
        Self {
            hint,
            energy_limit: ENERGY_FACTOR * energy_bound(scene),
        }
    }

    /// The first particle with a non-finite position, velocity or force, or the fastest one
    /// when the kinetic energy `ke` is over the limit.
    fn particles(
        &self,
        p: &ParticlesView,
        ke: Option<f64>,
        step: u64,
        t: f64,
    ) -> Result<(), RunError> {
        for k in 0..p.len() {
            let what = if !p.pos[k].iter().all(|x| x.is_finite()) {
                "position"
            } else if !p.vel[k].iter().all(|x| x.is_finite()) {
                "velocity"
            } else if p.force.is_some_and(|f| !f[k].iter().all(|x| x.is_finite())) {
                "force"
            } else {
                continue;
            };
            return Err(RunError::Unstable(format!(
                "watchdog: particle {} has a non-finite {what} at DEM step {step} (t = {t:.6e} s): the run became unstable ({})",
                p.id[k], self.hint
            )));
        }
        let Some(ke) = ke else { return Ok(()) };
        if ke.is_finite() && ke <= self.energy_limit {
            return Ok(());
        }
        let fastest = (0..p.len()).max_by(|&a, &b| p.vel[a].norm().total_cmp(&p.vel[b].norm()));
        let who = fastest.map_or(String::new(), |k| {
            format!(
                "; fastest particle {} at {:.4e} m/s",
                p.id[k],
                p.vel[k].norm()
            )
        });
        Err(RunError::Unstable(format!(
            "watchdog: the particle kinetic energy reached {ke:.4e} J at DEM step {step} (t = {t:.6e} s), above {:.4e} J ({ENERGY_FACTOR} x what the scene can release: its initial kinetic energy, the fall of every particle and the water through the domain, the loads' work and the pour){who}: the run became unstable ({})",
            self.energy_limit, self.hint
        )))
    }
}

impl Observer for Finite {
    fn output(&mut self, f: &Frame) -> Result<Control, RunError> {
        if let Some((c, _)) = f.fluid.and_then(|fl| fl.cells) {
            let fl = f.fluid.expect("a fluid");
            for k in 0..c.p.len() {
                let what = if !c.p[k].is_finite() {
                    "pressure"
                } else if !c.u[k].iter().all(|x| x.is_finite()) {
                    "velocity"
                } else {
                    continue;
                };
                return Err(RunError::Unstable(format!(
                    "watchdog: the fluid {what} became non-finite at DEM step {} (t = {:.6e} s) in cell {:?}: the run became unstable (`bridge check` gives the safe coupling interval and time step)",
                    f.step,
                    f.time,
                    fl.grid.coords(k)
                )));
            }
        }
        let ke = f.energy.map(|e| e.kinetic());
        self.particles(&f.particles, ke, f.step, f.time)?;
        Ok(Control::Continue)
    }

    fn needs(&self) -> super::engine::ExchangeNeeds {
        super::engine::ExchangeNeeds {
            frames: true,
            fields: false,
        }
    }

    fn exchange(&mut self, x: &ExchangeFrame) -> Result<(), RunError> {
        let s = &x.scalars;
        for (what, v) in [
            ("kinetic energy", s.fluid_kinetic_energy),
            ("water volume", Some(s.water_volume)),
        ] {
            if v.is_some_and(|v| !v.is_finite()) {
                return Err(RunError::Unstable(format!(
                    "watchdog: the fluid {what} became non-finite at DEM step {} (t = {:.6e} s, exchange {}): the run became unstable (`bridge check` gives the safe coupling interval and time step)",
                    x.step, x.time, x.exchange
                )));
            }
        }
        let ke = Some(s.particle_kinetic_energy);
        self.particles(&x.particles, ke, x.step, x.time)
    }
}

/// The most kinetic energy the scene's particles can gain (J), the bound of the module doc.
pub fn energy_bound(scene: &Scene) -> f64 {
    let d = &scene.domain;
    let l = (0..3)
        .map(|k| (d.max[k] - d.min[k]).powi(2))
        .sum::<f64>()
        .sqrt();
    let g = scene.gravity.iter().map(|x| x * x).sum::<f64>().sqrt();
    let density = |m: &str| scene.materials.get(m).map_or(0.0, |m| m.density);
    let ball = |dia: f64| PI / 6.0 * dia.powi(3);
    let mut mass = 0.0;
    let mut kinetic = 0.0;
    for p in &scene.particles {
        let m = density(&p.material) * ball(p.diameter);
        mass += m;
        kinetic += 0.5 * m * p.velocity.iter().map(|v| v * v).sum::<f64>();
    }
    if let Some(pour) = &scene.pour {
        let dmax = pour.largest_diameter();
        let m = pour.count as f64 * density(&pour.material) * ball(dmax);
        mass += m;
        kinetic += 0.5 * m * pour.velocity.iter().map(|v| v * v).sum::<f64>();
    }
    if let Some(f) = &scene.fluid {
        let area = (d.max[0] - d.min[0]) * (d.max[1] - d.min[1]);
        let height = d.max[2] - d.min[2];
        let depth = match (&f.phases.water, f.water_level) {
            (Some(_), Some(z)) => (z - d.min[2]).clamp(0.0, height),
            (Some(_), None) => height,
            _ => 0.0,
        };
        let water = f.phases.water.as_ref().map_or(0.0, |w| w.density);
        let air = f.phases.air.as_ref().map_or(0.0, |a| a.density);
        mass += area * (water * depth + air * (height - depth));
    }
    let loads: f64 = scene
        .loads
        .iter()
        .map(|l| l.force.iter().map(|x| x * x).sum::<f64>().sqrt())
        .sum();
    // A floor for scenes at rest without gravity: a particle at a millimetre per second.
    let floor = 0.5 * mass * 1e-6;
    kinetic + mass * g * l + loads * l + floor
}
