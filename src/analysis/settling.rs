//! A particle settling through air into water (paper section 3.1).
//!
//! The reference is the same physics for a lone particle in fluid at rest: the drag law,
//! the void fraction the particle makes in the cell holding its centre (as the grid and
//! the void fraction method give it at each height), and the buoyancy and drag read from
//! that cell's initial mixture, integrated by RK4 ([`single_particle::trajectory`]).
//!
//! Metrics:
//! - `terminal_velocity`: the mean settling speed over the steady window, (z_hi - z_lo)
//!   over the time taken between the two heights; z_hi is three relaxation lengths
//!   (3 tau_p u_t) below the water surface (or the start), z_lo is two cells plus a
//!   diameter above the floor;
//! - `terminal_velocity_reference`: the same mean for the lone-particle trajectory;
//! - `terminal_velocity_balance`: the force balance beta(u) u = (rho_p - rho_w) V_p g in
//!   water with the void fraction of a cell holding the whole particle;
//! - `self_induced_error`: terminal_velocity / reference - 1 (the error of the unresolved
//!   method when the fluid feels the particle; about zero for one-way coupling);
//! - `water_entry_time`: when the centre crosses the water level;
//! - `bounce_velocity`: the largest upward speed after reaching the window's bottom.
//!
//! The reference trajectory goes to `reference.csv` (time, z, vz) in the run folder. It is
//! needed only at the end, so on more than one thread it is integrated on a thread of its
//! own while the run goes on ([`Reference`]): on half-diameter cells it computes the
//! sphere's overlap with a cell at every Runge-Kutta stage (in closed form; by quadrature,
//! before, that cost about as much as the fluid).

use std::sync::{Mutex, OnceLock};
use std::thread::JoinHandle;

use serde_json::{json, Value};

use native_solver::cfd::grid::Grid;
use native_solver::cfd::FluidModel;
use native_solver::coupling::drag::FluidAt;
use native_solver::coupling::single_particle::{self, Sample, Surroundings};
use native_solver::coupling::void_fraction::lone_particle_eps;
use native_solver::coupling::CouplingModel;
use native_solver::Vec3;

use super::{crossing_time, Analyser, Context, Snapshot};
use crate::scene::format::Scene;

pub struct Settling {
    id: u64,
    samples: Vec<(f64, f64, f64)>,
    reference: Reference,
    water_level: Option<f64>,
    z_hi: f64,
    z_lo: f64,
    balance: f64,
}

/// The lone-particle trajectory: integrating, or done.
struct Reference {
    pending: Mutex<Option<JoinHandle<Vec<Sample>>>>,
    done: OnceLock<Vec<Sample>>,
}

impl Reference {
    /// `f` on a thread of its own when the run has more than one, else now.
    fn start(f: impl FnOnce() -> Vec<Sample> + Send + 'static) -> Self {
        let r = Self {
            pending: Mutex::new(None),
            done: OnceLock::new(),
        };
        if crate::output::background::spare_threads() {
            *r.lock() = Some(std::thread::spawn(f));
        } else {
            let _ = r.done.set(f());
        }
        r
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Option<JoinHandle<Vec<Sample>>>> {
        self.pending.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// The samples (waiting for the thread if it is still integrating). A thread that
    /// panicked leaves no samples: the reference metrics are then null.
    fn samples(&self) -> &[Sample] {
        self.done.get_or_init(|| {
            self.lock()
                .take()
                .and_then(|h| h.join().ok())
                .unwrap_or_default()
        })
    }
}

struct Around {
    fluid: FluidModel,
    coupling: CouplingModel,
    level: Option<f64>,
    x: f64,
    y: f64,
    r: f64,
}

impl Surroundings for Around {
    fn at(&self, z: f64) -> FluidAt {
        let g: &Grid = &self.fluid.grid;
        let p = Vec3::new(self.x, self.y, z);
        let k = g.cell_of(&p)[2];
        let alpha = match self.level {
            Some(l) if self.fluid.two_phase() => ((l - g.line(2, k)) / g.h[2]).clamp(0.0, 1.0),
            _ => 1.0,
        };
        let (density, viscosity) = self.fluid.mixture(alpha);
        FluidAt {
            density,
            viscosity,
            eps: lone_particle_eps(
                self.coupling.void_fraction,
                g,
                &p,
                self.r,
                self.coupling.void_fraction_min,
            ),
        }
    }
}

impl Settling {
    pub fn new(scene: &Scene, ctx: &Context, id: u64) -> Option<Self> {
        let f = ctx.fluid?;
        let p = scene.particles.iter().find(|p| p.id == id)?;
        let rho_p = scene.materials.get(&p.material)?.density;
        let d = p.diameter;
        let g = ctx.gravity.norm();
        let around = Around {
            fluid: f.fluid.clone(),
            coupling: f.coupling,
            level: f.water_level,
            x: p.position[0],
            y: p.position[1],
            r: 0.5 * d,
        };
        let dense = f.fluid.water.or(f.fluid.air)?;
        let vp = std::f64::consts::PI / 6.0 * d * d * d;
        let eps_full = (1.0 - vp / f.fluid.grid.cell_volume()).max(f.coupling.void_fraction_min);
        let at = FluidAt {
            density: dense.density,
            viscosity: dense.viscosity,
            eps: eps_full,
        };
        let ut = single_particle::terminal_velocity(f.coupling.drag, &at, rho_p, d, g);
        let tau = if ut.is_finite() && ut > 0.0 {
            rho_p * vp / f.coupling.drag.beta(&at, d, ut)
        } else {
            0.0
        };
        let floor = scene.domain.min[2];
        let top = f.water_level.unwrap_or(p.position[2]).min(p.position[2]);
        let z_hi = top - 3.0 * tau * ut;
        let z_lo = floor + 2.0 * f.fluid.grid.h[2] + d;
        let dt = (tau / 200.0).clamp(1e-7, 1e-5);
        let (drag, z0, w0, t_end) = (
            f.coupling.drag,
            p.position[2],
            p.velocity[2],
            scene.time.end,
        );
        let reference = Reference::start(move || {
            let z_stop = floor + 0.5 * d;
            single_particle::trajectory(drag, &around, rho_p, d, g, z0, w0, dt, t_end, z_stop)
        });
        Some(Self {
            id,
            samples: Vec::new(),
            reference,
            water_level: f.water_level,
            z_hi,
            z_lo,
            balance: ut,
        })
    }

    fn window_speed(&self, zs: &[(f64, f64)]) -> Option<f64> {
        let t_hi = crossing_time(zs, self.z_hi)?;
        let t_lo = crossing_time(zs, self.z_lo)?;
        (t_lo > t_hi).then(|| (self.z_hi - self.z_lo) / (t_lo - t_hi))
    }
}

impl Analyser for Settling {
    fn observe(&mut self, s: &Snapshot) {
        if let Some(k) = s.ids.iter().position(|&i| i == self.id) {
            self.samples.push((s.time, s.pos[k].z, s.vel[k].z));
        }
    }

    fn save(&self) -> Vec<u8> {
        crate::output::state::to_bytes(&self.samples)
    }

    fn restore(&mut self, state: &[u8]) -> Result<(), crate::output::state::DecodeError> {
        self.samples = crate::output::state::from_bytes(state)?;
        Ok(())
    }

    fn metrics(&self) -> Vec<(String, Value)> {
        let zs: Vec<(f64, f64)> = self.samples.iter().map(|s| (s.0, s.1)).collect();
        let zr: Vec<(f64, f64)> = self
            .reference
            .samples()
            .iter()
            .map(|s| (s.t, s.z))
            .collect();
        let sim = self.window_speed(&zs);
        let reference = self.window_speed(&zr);
        let mut m = vec![
            ("terminal_velocity".to_string(), json!(sim)),
            ("terminal_velocity_reference".to_string(), json!(reference)),
            ("terminal_velocity_balance".to_string(), json!(self.balance)),
            ("steady_window".to_string(), json!([self.z_lo, self.z_hi])),
        ];
        if let (Some(s), Some(r)) = (sim, reference) {
            m.push(("self_induced_error".into(), json!(s / r - 1.0)));
        }
        if let Some(level) = self.water_level {
            m.push(("water_entry_time".into(), json!(crossing_time(&zs, level))));
            m.push((
                "water_entry_time_reference".into(),
                json!(crossing_time(&zr, level)),
            ));
        }
        if let Some(t_lo) = crossing_time(&zs, self.z_lo) {
            let bounce = self
                .samples
                .iter()
                .filter(|s| s.0 > t_lo)
                .map(|s| s.2)
                .fold(0.0, f64::max);
            m.push(("bounce_velocity".into(), json!(bounce)));
        }
        m
    }

    fn files(&self) -> Vec<(String, String)> {
        let mut s = String::from("time,z,vz\n");
        let reference = self.reference.samples();
        let step = (reference.len() / 20_000).max(1);
        for r in reference.iter().step_by(step) {
            s.push_str(&format!("{},{},{}\n", r.t, r.z, r.w));
        }
        vec![("reference.csv".into(), s)]
    }
}
