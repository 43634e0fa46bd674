//! One timed segment of `bridge bench sandpile`: steps from a cached stage on a pool of
//! threads, with the engine's counters before and after.

use std::path::Path;
use std::time::Instant;

use serde::Serialize;

use super::{engine, pool, SandpileError};
use crate::run::checkpoint;
use crate::run::engine::{Engine, Observers};
use crate::run::RunError;
use crate::scene::Scene;

/// One timed segment.
#[derive(Clone, Debug, Default, Serialize)]
pub struct Segment {
    pub threads: usize,
    pub from_step: u64,
    pub steps: u64,
    pub particles_before: usize,
    pub particles_after: usize,
    pub inserted_after: u64,
    pub removed_after: u64,
    /// Sum over the segment's steps of the particles present after the step.
    pub particle_steps: f64,
    pub wall_seconds: f64,
    /// On a core, all the process's threads (None where /proc does not say).
    pub cpu_seconds: Option<f64>,
    pub dem_seconds: f64,
    pub fluid_seconds: f64,
    pub exchange_seconds: f64,
    pub exchanges: u64,
    pub fluid_steps: u64,
    pub list_builds: u64,
    pub coordination: f64,
    /// FNV-1a of the particles and the fluid at the end (CBOR bytes).
    pub state_hash: String,
}

/// Seconds on a core of this process, all its threads, exited ones included (user plus
/// system time of /proc/self/stat, in ticks of 10 ms; None where /proc does not say).
fn process_cpu() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/stat").ok()?;
    // The fields after the command name, which is in parentheses and may hold spaces.
    let rest = &s[s.rfind(')')? + 1..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    // utime and stime are fields 14 and 15 of the line, 12 and 13 after the name.
    let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    // USER_HZ is 100 on every Linux architecture bridge builds for.
    Some(ticks / 100.0)
}

fn fnv(bytes: &[u8]) -> String {
    let h = bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x100_0000_01b3)
    });
    format!("{h:016x}")
}

/// Times `steps` steps from the saved state `from` on `threads` threads.
pub fn time(
    scene: &Scene,
    from: &[u8],
    steps: u64,
    threads: usize,
    dir: &Path,
) -> Result<Segment, SandpileError> {
    let timed = pool(threads)?.install(|| -> Result<Segment, RunError> {
        let mut e = engine(scene, Some(from), dir)?;
        let sink = &mut Observers::default();
        let s0 = counters(e.state());
        let first = e.counts().steps;
        let mut particle_steps = 0.0;
        let cpu0 = process_cpu();
        let t0 = Instant::now();
        for k in 1..=steps {
            e.advance(first + k, sink)?;
            particle_steps += e.counts().particles as f64;
        }
        let wall_seconds = t0.elapsed().as_secs_f64();
        let cpu_seconds = process_cpu().zip(cpu0).map(|(b, a)| b - a);
        let s = e.state();
        let c = e.counts();
        let d = counters(s);
        let cbor = checkpoint::to_bytes(&(&s.dem.particles, &s.fluid));
        Ok(Segment {
            threads,
            from_step: first,
            steps,
            particles_before: s0.particles,
            particles_after: c.particles,
            inserted_after: c.inserted.unwrap_or(0),
            removed_after: c.removed,
            particle_steps,
            wall_seconds,
            cpu_seconds,
            dem_seconds: d.dem - s0.dem,
            fluid_seconds: d.fluid - s0.fluid,
            exchange_seconds: d.exchange - s0.exchange,
            exchanges: d.exchanges - s0.exchanges,
            fluid_steps: d.fluid_steps - s0.fluid_steps,
            list_builds: d.builds - s0.builds,
            coordination: super::super::native::coordination(&s.dem),
            state_hash: fnv(&cbor),
        })
    });
    timed.map_err(|source| SandpileError::Run {
        scene: scene.name.clone(),
        source,
    })
}

/// The counters of a state a segment takes the difference of.
struct Counters {
    particles: usize,
    dem: f64,
    fluid: f64,
    exchange: f64,
    exchanges: u64,
    fluid_steps: u64,
    builds: u64,
}

fn counters(s: &native_solver::pipeline::coupled::CoupledState) -> Counters {
    Counters {
        particles: s.dem.particles.len(),
        dem: s.timings.dem,
        fluid: s.timings.fluid,
        exchange: s.timings.exchange,
        exchanges: s.exchanges,
        fluid_steps: s.fluid.as_ref().map_or(0, |f| f.steps),
        builds: s.dem.neighbours.builds,
    }
}
