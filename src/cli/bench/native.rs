//! Timing the native DEM on a case: `warmup` steps, then `steps` timed steps on a rayon
//! pool of the given size. No outputs are written; the state is sampled before and after
//! the timed steps so that the runs can be compared with LIGGGHTS'.

use std::time::Instant;

use native_solver::dem::particles::ParticleInit;
use native_solver::dem::phases::{Phase, Phases};
use native_solver::pipeline::{self, DemModel, DemState};

use super::BenchError;

/// The state of a run at one instant.
#[derive(Clone, Copy, Debug, Default)]
pub struct Snapshot {
    pub particles: usize,
    /// Translational plus rotational (J).
    pub kinetic: f64,
    /// Contacts per particle (particle-particle contacts counted at both ends).
    pub coordination: f64,
}

/// One timed run (native or LIGGGHTS).
#[derive(Clone, Debug, Default)]
pub struct Timing {
    /// Wall time of the timed steps (s).
    pub seconds: f64,
    /// Sum over the timed steps of the particles present.
    pub particle_steps: f64,
    pub before: Snapshot,
    pub after: Snapshot,
    /// Neighbour-list builds during the timed steps (native only).
    pub builds: Option<u64>,
    /// Bytes held by the DEM state per particle at the end (native only).
    pub bytes_per_particle: Option<f64>,
    /// Time the calling thread spent on a core during the timed steps (native only, from
    /// /proc/thread-self/schedstat): with one thread, the run's own cost whatever else
    /// the machine does.
    pub cpu_seconds: Option<f64>,
    /// Wall seconds by phase of the timed steps: native's [`Phase`]s (a list build's parts
    /// named `lists.sort` and so on), LIGGGHTS' breakdown under its `Loop time`.
    pub phases: Vec<(String, f64)>,
}

/// Native's phases of the timed steps, by name.
fn phases(p: &Phases) -> Vec<(String, f64)> {
    Phase::ALL
        .iter()
        .map(|&ph| (ph.name().to_string(), p.seconds(ph)))
        .collect()
}

/// Seconds this thread has spent on a core (None where /proc does not say).
fn thread_cpu() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: f64 = s.split_whitespace().next()?.parse().ok()?;
    Some(ns * 1e-9)
}

impl Timing {
    pub fn rate(&self) -> f64 {
        self.particle_steps / self.seconds
    }
}

pub fn coordination(s: &DemState) -> f64 {
    2.0 * s.pair_contacts() as f64 / s.particles.len().max(1) as f64
}

pub fn snapshot(model: &DemModel, s: &DemState) -> Snapshot {
    Snapshot {
        particles: s.particles.len(),
        kinetic: s.energy(model).kinetic(),
        coordination: coordination(s),
    }
}

/// Runs `warmup` + `steps` steps of a fresh state on `threads` threads; times the last `steps`.
pub fn time(
    model: &DemModel,
    initial: &[ParticleInit],
    warmup: u64,
    steps: u64,
    threads: usize,
) -> Result<Timing, BenchError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|source| BenchError::Threads { threads, source })?;
    Ok(pool.install(|| {
        let mut s = DemState::new(model, initial);
        pipeline::initialise(model, &mut s);
        for _ in 0..warmup {
            pipeline::step(model, &mut s);
        }
        let before = snapshot(model, &s);
        let builds = s.neighbours.builds;
        let phases0 = s.phases;
        let mut particle_steps = 0.0;
        let cpu0 = thread_cpu();
        let t0 = Instant::now();
        for _ in 0..steps {
            pipeline::step(model, &mut s);
            particle_steps += s.particles.len() as f64;
        }
        let seconds = t0.elapsed().as_secs_f64();
        let cpu_seconds = thread_cpu().zip(cpu0).map(|(b, a)| b - a);
        Timing {
            seconds,
            particle_steps,
            before,
            after: snapshot(model, &s),
            builds: Some(s.neighbours.builds - builds),
            bytes_per_particle: Some(s.memory_bytes() as f64 / s.particles.len().max(1) as f64),
            cpu_seconds,
            phases: phases(&s.phases.since(&phases0)),
        }
    }))
}
