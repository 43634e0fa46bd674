//! The one run loop every mode goes through: summary.json at the start and the end, the
//! observers at every output, the stop criteria, interruption, and the final state on disk
//! whatever happened. An [`Engine`] only steps and shows its state.

use std::path::Path;

use serde_json::json;

use super::checkpoint::{self, Checkpoint};
use super::engine::{Advance, Control, Engine, Observer, Observers};
use super::error::RunError;
use super::finite::Finite;
use super::observers::{Analysis, Files, Progress, Recording};
use super::{interrupted, RunOptions};
use crate::analysis;
use crate::output::record::{self, RecordOptions, Recorder};
use crate::output::summary::{Status, Summary};
use crate::scene::Scene;

/// A run to do: the validated scene, where it came from, and the run's options.
pub struct RunSpec<'a> {
    pub scene: &'a Scene,
    pub source: &'a str,
    pub opts: &'a RunOptions,
    pub record: Option<RecordOptions>,
    /// Observers the caller adds after the standard ones (stop criteria, studies).
    pub extra: Vec<Box<dyn Observer>>,
    /// The analysis context the engine's models give (fluid, gravity, stiffness).
    pub analysis: Option<Box<dyn analysis::Analyser>>,
    /// The checkpoint a resumed run continues from (`bridge resume`).
    pub resume: Option<Checkpoint>,
}

/// Runs `engine` through the scene; returns the final summary (also on failure: its status
/// says what happened, and the outputs so far are on disk).
pub fn run(engine: &mut dyn Engine, mut spec: RunSpec) -> Summary {
    let out = spec.opts.out.clone();
    let mut summary = Summary {
        scene: spec.scene.name.clone(),
        source: spec.source.to_string(),
        mode: engine.mode().name().into(),
        status: Status::Running,
        ended_by: None,
        error: None,
        wall_seconds: 0.0,
        simulated_time: 0.0,
        dem_steps: 0,
        cfd_steps: 0,
        exchanges: 0,
        particles: spec.scene.particles.len(),
        removed: 0,
        modules: engine.modules(),
        metrics: Default::default(),
        threads: engine.threads(),
        bridge_version: env!("CARGO_PKG_VERSION").into(),
    };
    let mut observers = Observers::default();
    let setup = (
        spec.source,
        engine.mode().name(),
        engine.threads(),
        spec.record,
    );
    let mut ckpt = checkpoint::Writer::new(spec.scene, &out, setup, spec.resume.as_ref());
    let result = begin(engine, &mut spec, &summary, &mut observers, ckpt.segment())
        .and_then(|()| drive(engine, &spec, &mut observers, &mut ckpt));
    match result {
        Ok((status, ended_by)) => {
            summary.status = status;
            summary.ended_by = Some(ended_by);
        }
        Err(e) => {
            summary.status = Status::Failed;
            summary.ended_by = Some("error".into());
            summary.error = Some(e.to_string());
        }
    }
    conclude(engine, &mut summary, &mut observers, &out);
    summary.wall_seconds = ckpt.wall_seconds();
    if let Err(e) = summary.write(&out) {
        summary.status = Status::Failed;
        summary
            .error
            .get_or_insert(format!("writing summary.json: {e}"));
    }
    summary
}

/// scene.json, the first summary.json, the observers, the engine's start, the first output.
fn begin(
    engine: &mut dyn Engine,
    spec: &mut RunSpec,
    summary: &Summary,
    observers: &mut Observers,
    segment: u32,
) -> Result<(), RunError> {
    let out = spec.opts.out.as_path();
    let io = RunError::output(out);
    let scene_json = serde_json::to_string_pretty(spec.scene).expect("scene serialises");
    crate::output::write_atomic(&out.join("scene.json"), scene_json.as_bytes()).map_err(&io)?;
    summary.write(out).map_err(&io)?;
    let scene = spec.scene;
    let o = &mut observers.0;
    o.push(Box::new(Finite::new(
        scene,
        match engine.mode() {
            super::Mode::Native => "reduce time.dt; `bridge check` gives the safe value",
            super::Mode::External => "LIGGGHTS; reduce time.dt",
        },
    )));
    let resume = spec.resume.take();
    // A resumed run's files continue at the checkpoint's lengths (observer 1: Files).
    let files = resume
        .as_ref()
        .and_then(|c| c.observers.get(1).cloned().flatten());
    o.push(Box::new(Files::create(
        scene,
        engine.grid(),
        out,
        files.as_deref(),
    )?));
    if let Some(r) = spec.record {
        let mut info = record::run_info(
            scene,
            spec.source,
            engine.mode().name(),
            engine.grid(),
            engine.materials(),
            r.fields,
        );
        // A resumed run's segment says where it takes over (observer 2: Recording).
        info.resumed = resume.as_ref().map(|c| record::ResumedInfo {
            segment,
            step: c.step,
            time: c.time,
            previous_messages: c
                .observers
                .get(2)
                .and_then(|s| s.as_deref())
                .and_then(Recording::messages_of),
        });
        record::remove_segments_after(out, segment).map_err(&io)?;
        let name = record::segment_name(segment);
        let rec = Recorder::create(&out.join(name), &info, &scene_json, r).map_err(&io)?;
        o.push(Box::new(Recording::new(rec, out)));
    }
    if let Some(a) = spec.analysis.take() {
        o.push(Box::new(Analysis(a)));
    }
    o.append(&mut spec.extra);
    o.push(Box::new(Progress::new(
        &scene.name,
        total_steps(scene),
        scene.time.end,
        spec.opts.progress,
    )));
    match &resume {
        Some(c) => {
            engine.restore(&c.engine)?;
            observers.restore(&c.observers)?;
            engine.start(out, observers)?;
        }
        None => {
            engine.start(out, observers)?;
            observers.output(&engine.frame())?;
        }
    }
    Ok(())
}

fn total_steps(scene: &Scene) -> u64 {
    (scene.time.end / scene.time.dt).round() as u64
}

/// Steps from output to output until the end time, a stop criterion or an interruption,
/// writing checkpoints on the way; returns the status and what ended the run.
///
/// A checkpoint follows the output of its step, if it has one; at an interruption between
/// outputs it comes before the output of the interrupted state, which a resumed run
/// truncates, so the resumed files hold exactly the rows of a run that never stopped. An
/// external run interrupted mid-chunk stays at its last dump, which may be the step just
/// output: that output is not written twice.
fn drive(
    engine: &mut dyn Engine,
    spec: &RunSpec,
    observers: &mut Observers,
    ckpt: &mut checkpoint::Writer,
) -> Result<(Status, String), RunError> {
    let scene = spec.scene;
    let steps = total_steps(scene);
    let every = ((scene.time.output_interval / scene.time.dt).round() as u64).max(1);
    // The step of the last output in the files: the start's (a fresh run's step 0, or a
    // resumed run's checkpoint on an output step, which follows that step's output).
    let mut output_step = Some(engine.counts().steps).filter(|s| s % every == 0);
    loop {
        let now = engine.counts().steps;
        if now >= steps {
            return Ok((Status::Completed, "time.end".into()));
        }
        let output_at = ((now / every + 1) * every).min(steps);
        let target = ckpt
            .schedule
            .next_stop(now)
            .map_or(output_at, |c| c.min(output_at));
        let reached = match engine.advance(target, observers) {
            Ok(r) => r,
            Err(e @ RunError::Unstable(_)) => {
                // The state that tripped the watchdog goes to every output that takes it.
                observers.output_best_effort(&engine.frame());
                return Err(e);
            }
            Err(e) => return Err(e),
        };
        let at_output = reached == Advance::Reached && target == output_at;
        if !at_output && (reached == Advance::Interrupted || interrupted()) {
            ckpt.write(engine, observers)?;
            if output_step != Some(engine.counts().steps) {
                observers.output(&engine.frame())?;
            }
            return Ok((Status::Interrupted, "interrupt".into()));
        }
        if at_output {
            output_step = Some(engine.counts().steps);
            if let Control::Stop(why) = observers.output(&engine.frame())? {
                return Ok((Status::Completed, why));
            }
        }
        if interrupted() {
            ckpt.write(engine, observers)?;
            return Ok((Status::Interrupted, "interrupt".into()));
        }
        if ckpt.schedule.due(engine.counts().steps) {
            ckpt.write(engine, observers)?;
        }
    }
}

/// The final state and figures, whatever happened: particles_final.csv, contacts_final.csv,
/// the counters and metrics, the observers' last words; then the engine stops.
fn conclude(engine: &mut dyn Engine, summary: &mut Summary, observers: &mut Observers, out: &Path) {
    let ok = summary.status != Status::Failed;
    let fail = |summary: &mut Summary, e: String| {
        summary.status = Status::Failed;
        summary.error.get_or_insert(e);
    };
    let materials = engine.materials().to_vec();
    {
        let f = engine.frame();
        let path = out.join("particles_final.csv");
        if let Err(e) = crate::output::csv::write_particles(&path, &f.particles, &materials) {
            fail(summary, format!("writing final outputs: {e}"));
        }
        let m = &mut summary.metrics;
        if let Some(e) = &f.energy {
            m.insert("kinetic_energy".into(), json!(e.kinetic()));
            if let Some(t) = e.total() {
                m.insert("total_energy".into(), json!(t));
            }
        }
        let vmax = f.particles.vel.iter().map(|v| v.norm()).fold(0.0, f64::max);
        m.insert("max_speed".into(), json!(vmax));
    }
    match engine.contacts() {
        Ok(Some(c)) => {
            let path = out.join("contacts_final.csv");
            if let Err(e) = crate::output::csv::write_contacts(&path, &c) {
                fail(summary, format!("writing final outputs: {e}"));
            }
        }
        Ok(None) => {}
        Err(e) if ok => fail(summary, e.to_string()),
        Err(_) => {}
    }
    let c = engine.counts();
    summary.simulated_time = c.time;
    summary.dem_steps = c.steps;
    summary.cfd_steps = c.cfd_steps;
    summary.exchanges = c.exchanges;
    summary.particles = c.particles;
    summary.removed = c.removed;
    if let Some(n) = c.inserted {
        summary.metrics.insert("inserted".into(), json!(n));
    }
    engine.metrics(&mut summary.metrics);
    if let Err(e) = observers.finish(summary, out) {
        fail(summary, e.to_string());
    }
    engine.close();
}
