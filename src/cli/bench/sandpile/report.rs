//! What `bridge bench sandpile` prints (and writes with `--json`): the segments of each
//! stage, then the projections of the whole run.

use serde::Serialize;

use super::projection::{self, Costs, Growth, Projection};
use super::Segment;
use crate::run::native::NativeEngine;
use crate::scene::Scene;

/// The goal of issue 10 for the whole run (hours).
pub const GOAL_HOURS: f64 = 6.0;

#[derive(Serialize)]
pub struct StageReport {
    pub step: u64,
    pub time: f64,
    /// The particle-steps of the segment by the pour schedule (no removal).
    pub schedule_particle_steps: f64,
    /// All thread counts ended in the same state (particles and fluid, bit for bit).
    pub threads_agree: bool,
    pub segments: Vec<Segment>,
}

#[derive(Serialize)]
pub struct ProjectionReport {
    pub threads: usize,
    /// "wall" or "on-core".
    pub basis: &'static str,
    /// "stop.min_time" or "time.end".
    pub until: &'static str,
    pub until_seconds: f64,
    pub growth: Growth,
    pub projection: Projection,
    pub hours: f64,
}

#[derive(Serialize)]
pub struct SceneReport {
    pub scene: String,
    pub stages: Vec<StageReport>,
    pub projections: Vec<ProjectionReport>,
}

fn plural(n: usize) -> &'static str {
    if n == 1 {
        ""
    } else {
        "s"
    }
}

/// The costs of a segment, on wall time, or on-core time (wall figures scaled by the
/// segment's on-core over wall seconds).
fn costs(s: &Segment, on_core: bool) -> Costs {
    let scale = match (on_core, s.cpu_seconds) {
        (true, Some(c)) => c / s.wall_seconds,
        _ => 1.0,
    };
    let n = s.particle_steps / s.steps.max(1) as f64;
    let x = s.exchanges.max(1) as f64;
    Costs {
        particles: n,
        dem: scale * s.dem_seconds / s.particle_steps.max(1.0),
        exchange: scale * s.exchange_seconds / x,
        fluid: scale * s.fluid_seconds / x,
    }
}

fn segment_line(s: &Segment, one: Option<&Segment>) {
    let c = costs(s, false);
    let cpu = s
        .cpu_seconds
        .map_or(String::new(), |c| format!(" ({c:.1} s on a core)"));
    let mut fluid = String::new();
    if s.exchanges > 0 {
        fluid = format!(
            ", exchange {:.2} ms and fluid {:.2} ms per exchange ({} exchanges, {} fluid steps)",
            c.exchange * 1e3,
            c.fluid * 1e3,
            s.exchanges,
            s.fluid_steps
        );
    }
    let same = one.map_or(String::new(), |o| {
        let ok = if o.state_hash == s.state_hash {
            "identical"
        } else {
            "DIFFERENT"
        };
        format!("; end state {ok} to 1 thread's")
    });
    println!(
        "    native {} thread{:<2} {:>8.2} s{cpu}, {:.3e} particle-steps, DEM {:.1} ns/particle-step{fluid}, {} list builds{same}",
        s.threads,
        plural(s.threads),
        s.wall_seconds,
        s.particle_steps,
        c.dem * 1e9,
        s.list_builds,
    );
}

fn stage(step: u64, dt: f64, events: &[(u64, usize)], segs: Vec<Segment>) -> StageReport {
    let s0 = &segs[0];
    let scheduled = projection::particle_steps(events, step + 1, step + s0.steps);
    println!(
        "  stage t = {:.3} s: {} -> {} particles ({} inserted, {} removed), coordination {:.2}; {} steps timed, {:.4e} particle-steps ({:.4e} by the pour schedule)",
        step as f64 * dt,
        s0.particles_before,
        s0.particles_after,
        s0.inserted_after,
        s0.removed_after,
        s0.coordination,
        s0.steps,
        s0.particle_steps,
        scheduled
    );
    let one = segs.iter().find(|s| s.threads == 1);
    for s in &segs {
        segment_line(s, one.filter(|_| s.threads != 1));
    }
    StageReport {
        step,
        time: step as f64 * dt,
        schedule_particle_steps: scheduled,
        threads_agree: segs.iter().all(|s| s.state_hash == s0.state_hash),
        segments: segs,
    }
}

fn hours(p: &Projection) -> String {
    format!(
        "{:.2} h (DEM {:.2}, exchange {:.2}, fluid {:.2})",
        p.total() / 3600.0,
        p.dem / 3600.0,
        p.exchange / 3600.0,
        p.fluid / 3600.0
    )
}

fn verdict(flat: f64, linear: f64) -> &'static str {
    match (flat < GOAL_HOURS, linear < GOAL_HOURS) {
        (true, true) => "under the 6 h goal",
        (true, false) => "under 6 h flat, over it linear",
        _ => "OVER the 6 h goal",
    }
}

/// The runs to project: to the stop's min_time (if any) and to the end.
fn untils(scene: &Scene) -> Vec<(&'static str, f64)> {
    let mut v = Vec::new();
    if let Some(s) = scene.stop.as_ref().filter(|s| s.min_time > 0.0) {
        v.push(("stop.min_time", s.min_time.min(scene.time.end)));
    }
    v.push(("time.end", scene.time.end));
    v
}

/// Prints one scene's segments and projections.
pub fn scene(scene: &Scene, measured: Vec<(u64, Vec<Segment>)>) -> SceneReport {
    let engine = NativeEngine::new(scene);
    let model = engine.model();
    let dt = model.dem.dt;
    let interval = model.fluid.as_ref().map(|f| f.coupling.interval.max(1));
    let last = (scene.time.end / dt).round() as u64;
    let events = model
        .dem
        .pour
        .as_ref()
        .map_or_else(Vec::new, |p| projection::schedule(p, dt, last));
    let full = events.last().map_or(0, |e| e.1);
    println!(
        "{}: {full} particles poured by t = {:.2} s, dt = {dt} s{}",
        scene.name,
        events.last().map_or(0.0, |e| e.0 as f64 * dt),
        interval.map_or(String::new(), |i| format!(", an exchange every {i} steps")),
    );
    let mut out = SceneReport {
        scene: scene.name.clone(),
        stages: Vec::new(),
        projections: Vec::new(),
    };
    for (step, segs) in measured {
        out.stages.push(stage(step, dt, &events, segs));
    }
    println!("  projection: N(t) from the pour (all placed, none removed, {full} after the pour); DEM cost per particle-step through the stages by N, beyond the last flat or growing linearly in N; exchange and fluid seconds per exchange linear in N");
    let threads: Vec<usize> = out.stages[0].segments.iter().map(|s| s.threads).collect();
    for (until, t_end) in untils(scene) {
        let steps = (t_end / dt).round() as u64;
        let p = projection::project(&events, steps, interval, &[], Growth::Flat);
        println!(
            "  to t = {t_end} s ({until}): {steps} steps, {:.3e} particle-steps, {:.0} exchanges",
            p.particle_steps, p.exchanges
        );
        for (k, &t) in threads.iter().enumerate() {
            for on_core in [false, true] {
                if on_core && t != 1 {
                    continue;
                }
                let stages: Vec<Costs> = out
                    .stages
                    .iter()
                    .map(|s| costs(&s.segments[k], on_core))
                    .collect();
                let basis = if on_core { "on-core" } else { "wall" };
                let mut pair = Vec::new();
                for growth in [Growth::Flat, Growth::Linear] {
                    let p = projection::project(&events, steps, interval, &stages, growth);
                    pair.push(p.total() / 3600.0);
                    out.projections.push(ProjectionReport {
                        threads: t,
                        basis,
                        until,
                        until_seconds: t_end,
                        growth,
                        projection: p,
                        hours: p.total() / 3600.0,
                    });
                }
                let n = out.projections.len();
                println!(
                    "    native {t} thread{:<2} {basis:<8} flat {}; linear {}: {}",
                    plural(t),
                    hours(&out.projections[n - 2].projection),
                    hours(&out.projections[n - 1].projection),
                    verdict(pair[0], pair[1])
                );
            }
        }
    }
    out
}
