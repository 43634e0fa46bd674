//! The fluid watchdog: fails a run whose fluid gains kinetic energy or speed that nothing
//! drives (issue 15: a native fluid that blew up at an open boundary ended "completed").
//!
//! It samples the run at every exchange and judges two things once no driver has acted
//! for a window `W` (a driver: particles inserted by a pour, or a load switched on):
//!
//! 1. **Energy.** Without a driver the fluid's kinetic energy can only come from what it
//!    had and from the mechanical energy the particles give up (kinetic, gravitational,
//!    elastic, and the potential of their loads; buoyancy and drag pass it to the fluid,
//!    dissipation only takes). So over the last window
//!
//!    K_f(t) <= max K_f[t - 2W, t - W] + (E_p(t - W) - E_p(t))
//!
//!    where the first term is the largest fluid kinetic energy of the window before (a
//!    whole sloshing period, so that a trough of an oscillation is never the reference).
//!    The watchdog allows twice that, plus a floor: the kinetic energy of the whole fluid
//!    at 1% of the free-fall speed. The factor 2 covers what the bound leaves out: the
//!    potential energy of a free surface raised by the drivers, which flows back into
//!    kinetic energy once they stop. The particle term over-counts (it uses their full
//!    weight; the water they displace takes back rho_w/rho_p of it), which only loosens it.
//! 2. **Speed.** Gravity cannot accelerate a fluid from rest beyond free fall over the
//!    domain's height, sqrt(2 g H), and particles cannot drag it much faster than they
//!    move: the bound is sqrt(2 g H) + 2 max|u_p| + 1 mm/s (the factor 2 for the fluid a
//!    moving particle displaces through the narrower gaps beside it).
//!
//! `W` is the period of the gravest sloshing mode of the water, 2 pi / sqrt(g k tanh(k d))
//! with k = pi / L (L the widest horizontal extent, d the water depth), and at least 20
//! fluid steps. A failed run names the quantity, the time and the fastest cell; its
//! outputs stay on disk.

use std::collections::VecDeque;

use native_solver::pipeline::coupled::{CoupledModel, CoupledState};

use super::error::RunError;

/// The bounds of one run.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Limits {
    /// sqrt(2 g H) (m/s), H the domain's extent along gravity.
    pub free_fall_speed: f64,
    /// W (s).
    pub window: f64,
    /// Kinetic energy below which growth is not judged (J).
    pub energy_floor: f64,
}

/// Allowed factor over the energy bound (module doc).
pub const ENERGY_FACTOR: f64 = 2.0;
/// Allowed factor on the particles' speed in the speed bound (module doc).
pub const PARTICLE_SPEED_FACTOR: f64 = 2.0;
/// Absolute slack of the speed bound (m/s).
pub const SPEED_SLACK: f64 = 1e-3;

impl Limits {
    /// For a domain `height` along gravity and `width` (widest horizontal extent), water
    /// `depth`, fluid mass `mass` (kg), gravity `g` and fluid step `dt_f`.
    pub fn new(g: f64, height: f64, width: f64, depth: f64, mass: f64, dt_f: f64) -> Self {
        let free_fall_speed = (2.0 * g * height).sqrt();
        let k = std::f64::consts::PI / width;
        let omega = (g * k * (k * depth).tanh()).sqrt();
        let slosh = if omega > 0.0 {
            2.0 * std::f64::consts::PI / omega
        } else {
            0.0
        };
        let u = (0.01 * free_fall_speed).max(SPEED_SLACK);
        Self {
            free_fall_speed,
            window: slosh.max(20.0 * dt_f),
            energy_floor: 0.5 * mass * u * u,
        }
    }
}

/// The run at one exchange.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Sample {
    pub time: f64,
    /// Fluid kinetic energy (J).
    pub fluid_kinetic: f64,
    pub fluid_max_speed: f64,
    /// The cell of the largest fluid speed (i, j, k).
    pub fastest_cell: [usize; 3],
    /// Particles' kinetic + gravitational + elastic energy + load potential (J).
    pub particle_energy: f64,
    pub particle_max_speed: f64,
    /// A driver acted since the previous sample (a pour inserted, a load switched on).
    pub driven: bool,
}

/// Why a run failed.
#[derive(Clone, Debug, PartialEq)]
pub struct Alarm {
    /// "fluid kinetic energy" or "fluid speed".
    pub quantity: &'static str,
    pub time: f64,
    pub value: f64,
    pub limit: f64,
    pub cell: [usize; 3],
    pub message: String,
}

#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct Watchdog {
    pub limits: Limits,
    history: VecDeque<Sample>,
    /// Time of the last driven sample (-inf: none yet).
    last_driver: f64,
}

impl Watchdog {
    pub fn new(limits: Limits) -> Self {
        Self {
            limits,
            history: VecDeque::new(),
            last_driver: f64::NEG_INFINITY,
        }
    }

    /// Takes the next sample (times increasing); an alarm when a bound is broken.
    pub fn observe(&mut self, s: Sample) -> Result<(), Alarm> {
        let w = self.limits.window;
        if s.driven {
            self.last_driver = s.time;
        }
        self.history.push_back(s);
        while self.history.len() > 2 && self.history[1].time < s.time - 2.0 * w {
            self.history.pop_front();
        }
        // Armed once a whole window has passed without a driver, and once there is
        // a window before it to take the reference from.
        let first = self.history[0].time;
        if s.time - self.last_driver <= w || s.time - first < w {
            return Ok(());
        }
        let cell = s.fastest_cell;
        let speed_limit = self.limits.free_fall_speed
            + PARTICLE_SPEED_FACTOR * s.particle_max_speed
            + SPEED_SLACK;
        if s.fluid_max_speed > speed_limit {
            return Err(Alarm {
                quantity: "fluid speed",
                time: s.time,
                value: s.fluid_max_speed,
                limit: speed_limit,
                cell,
                message: format!(
                    "the fluid speed reached {:.4} m/s in cell {cell:?} at t = {:.4} s with no pour or load acting since t = {:.4} s, above what gravity and the particles can drive (sqrt(2 g H) = {:.4} m/s + 2 x the fastest particle {:.4} m/s): the fluid is unstable",
                    s.fluid_max_speed, s.time, self.last_driver.max(0.0), self.limits.free_fall_speed, s.particle_max_speed
                ),
            });
        }
        // The sample at the start of the last window, and the reference before it.
        let start = self
            .history
            .iter()
            .rev()
            .find(|x| x.time <= s.time - w)
            .copied()
            .unwrap_or(self.history[0]);
        let reference = self
            .history
            .iter()
            .filter(|x| x.time <= start.time)
            .map(|x| x.fluid_kinetic)
            .fold(0.0, f64::max);
        let released = (start.particle_energy - s.particle_energy).max(0.0);
        let limit = ENERGY_FACTOR * (reference + released) + self.limits.energy_floor;
        if s.fluid_kinetic > limit {
            return Err(Alarm {
                quantity: "fluid kinetic energy",
                time: s.time,
                value: s.fluid_kinetic,
                limit,
                cell,
                message: format!(
                    "the fluid kinetic energy grew to {:.4e} J at t = {:.4} s with no pour or load acting since t = {:.4} s: at most {limit:.4e} J can come from the {reference:.4e} J it had before t = {:.4} s and the {released:.4e} J the particles gave up since (x {ENERGY_FACTOR}, plus {:.1e} J); fastest cell {cell:?} at {:.4} m/s: the fluid is unstable",
                    s.fluid_kinetic, s.time, self.last_driver.max(0.0), start.time, self.limits.energy_floor, s.fluid_max_speed
                ),
            });
        }
        Ok(())
    }
}

/// The watchdog of a native coupled run: samples at every exchange.
#[derive(serde::Serialize, serde::Deserialize)]
pub struct NativeWatch {
    dog: Watchdog,
    exchanges: u64,
    inserted: usize,
    time: f64,
}

impl NativeWatch {
    /// None for a dry scene (no fluid to watch).
    pub fn new(model: &CoupledModel, state: &CoupledState) -> Option<Self> {
        let f = model.fluid.as_ref()?;
        let fs = state.fluid.as_ref()?;
        let d = &model.dem.domain;
        let e = d.max - d.min;
        let g = model.dem.gravity.norm();
        // Extent along gravity, and the widest extent across it.
        let dir = if g > 0.0 {
            model.dem.gravity / g
        } else {
            native_solver::Vec3::new(0.0, 0.0, -1.0)
        };
        let height = e.x * dir.x.abs() + e.y * dir.y.abs() + e.z * dir.z.abs();
        let width = (0..3)
            .filter(|&a| dir[a].abs() < 0.5)
            .map(|a| e[a])
            .fold(0.0, f64::max);
        let depth = f
            .water_level
            .map_or(height, |l| (l - d.min.z).clamp(0.0, height));
        let fm = &f.fluid;
        let mass: f64 = (0..fm.grid.cells())
            .map(|c| fs.density(fm, c) * fm.grid.cell_volume())
            .sum();
        let dt_f = model.fluid_dt().unwrap_or(0.0);
        let limits = Limits::new(g, height, width.max(f64::MIN_POSITIVE), depth, mass, dt_f);
        Some(Self {
            dog: Watchdog::new(limits),
            exchanges: u64::MAX,
            inserted: 0,
            time: f64::NEG_INFINITY,
        })
    }

    pub fn limits(&self) -> Limits {
        self.dog.limits
    }

    /// After `coupled::initialise` or a step: judges the run if an exchange took place.
    pub fn after_step(
        &mut self,
        model: &CoupledModel,
        state: &CoupledState,
    ) -> Result<(), RunError> {
        if state.exchanges == self.exchanges {
            return Ok(());
        }
        self.exchanges = state.exchanges;
        let (Some(f), Some(fs)) = (&model.fluid, &state.fluid) else {
            return Ok(());
        };
        let dem = &state.dem;
        let p = &dem.particles;
        let inserted = dem.pour.as_ref().map_or(0, |q| q.inserted);
        let t = dem.time;
        let load_on = model
            .dem
            .loads
            .iter()
            .any(|l| l.from > self.time && l.from <= t + 1e-12);
        let driven = inserted != self.inserted || load_on;
        self.inserted = inserted;
        self.time = t;
        // The loads' potential, -F.x, for those acting.
        let index = if model.dem.loads.is_empty() {
            Default::default()
        } else {
            dem.index_of()
        };
        let load_potential: f64 = model
            .dem
            .loads
            .iter()
            .filter(|l| l.from <= t + 1e-12)
            .filter_map(|l| index.get(&l.particle).map(|&k| -l.force.dot(&p.pos[k])))
            .sum();
        let g = &f.fluid.grid;
        let (fastest, speed) = fs.fastest_cell(g);
        let s = Sample {
            time: t,
            fluid_kinetic: fs.kinetic_energy(&f.fluid),
            fluid_max_speed: speed,
            fastest_cell: g.coords(fastest),
            particle_energy: dem.energy(&model.dem).total() + load_potential,
            particle_max_speed: p.vel.iter().map(|v| v.norm()).fold(0.0, f64::max),
            driven,
        };
        self.dog
            .observe(s)
            .map_err(|a| RunError::Unstable(a.message))
    }
}

#[cfg(test)]
mod tests;
