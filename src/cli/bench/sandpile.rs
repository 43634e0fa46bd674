//! `bridge bench sandpile`: the paper's full sandpile (the built-in scenes
//! `sandpile-dry-mono-mr0` and `sandpile-wet-mono-mr0`: 15,000 spheres of 2 mm poured at
//! 2500/s, dt = 5e-7 s, 1.4e7 to 2e7 steps) is too long to run as a benchmark, so a segment
//! of it is timed at one or more stages of the pour and the whole run is projected.
//!
//! - Stages: the scene is run natively, by the engine `bridge run` uses
//!   ([`crate::run::native::NativeEngine`], the same model and stepping), from t = 0 to each
//!   `--prepare-to` time (one after the other: a later stage goes on from the one before).
//!   The engine's state there, the payload of a `bridge run` checkpoint, is cached in
//!   `--cache` (default `target/bench/sandpile/SCENE/STEP/checkpoint/`, the checkpoint file
//!   format with its checksum), keyed by the scene's JSON; delete it, or pass `--fresh`,
//!   after a change of the solver's physics.
//! - Segments: from each stage, `--segment` simulated seconds are timed on every
//!   `--threads` count, each from the same cached state: wall and on-core seconds (all the
//!   process's threads, /proc/self/stat), the engine's own DEM / fluid /
//!   exchange seconds, particle-steps (the particles present after each step, summed),
//!   list builds, exchanges and fluid steps. The end states of all thread counts are
//!   compared (particles and fluid, bit for bit).
//! - Projection ([`projection`]): N(t) from the scene's pour, the measured costs as
//!   functions of N, summed over the run to `stop.min_time` and to `time.end`, in hours
//!   with the breakdown, flat and linear beyond the last stage, on wall time per thread
//!   count and, for one thread, on on-core time (the figure that does not depend on the
//!   machine's load).
//!
//! `--quick` (stages 0.05 and 0.1 s, segments of 5 ms) checks the machinery in a minute.

mod projection;
mod report;
mod segment;

use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::Args;
use serde::{Deserialize, Serialize};

use crate::run::checkpoint::{self, file};
use crate::run::engine::{Engine, Observers};
use crate::run::native::NativeEngine;
use crate::run::RunError;
use crate::scene::{Scene, SceneErrors};
pub use segment::Segment;

#[derive(Args, Debug, Clone)]
pub struct SandpileArgs {
    /// Scenes (built-in names or files) with a pour.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "sandpile-dry-mono-mr0,sandpile-wet-mono-mr0"
    )]
    pub scenes: Vec<String>,
    /// Stages of the pour (simulated seconds from t = 0) at which a segment is timed.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "0.5,1.5",
        value_name = "SECONDS"
    )]
    pub prepare_to: Vec<f64>,
    /// Simulated seconds timed at each stage.
    #[arg(long, default_value_t = 0.02, value_name = "SECONDS")]
    pub segment: f64,
    /// Native thread counts to time.
    #[arg(long, value_delimiter = ',', default_value = "1,2")]
    pub threads: Vec<usize>,
    /// Stages 0.05 and 0.1 s, segments of 0.005 s (instead of --prepare-to and --segment).
    #[arg(long)]
    pub quick: bool,
    /// Where the prepared stages are cached.
    #[arg(long, default_value = "target/bench/sandpile", value_name = "DIR")]
    pub cache: PathBuf,
    /// Prepare the stages again, even when cached.
    #[arg(long)]
    pub fresh: bool,
    /// Also write the measurements and projections as JSON.
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
}

/// Why the sandpile bench could not run.
#[derive(Debug, thiserror::Error)]
pub enum SandpileError {
    /// An option out of range: the option and why.
    #[error("{field}: {reason}")]
    Option { field: &'static str, reason: String },
    #[error("{scene}: {errors}")]
    Scene { scene: String, errors: SceneErrors },
    #[error("{scene}: {source}")]
    Run { scene: String, source: RunError },
    #[error("cannot start {threads} threads: {source}")]
    Threads {
        threads: usize,
        source: rayon::ThreadPoolBuildError,
    },
    #[error("{}: {source}", path.display())]
    File {
        path: PathBuf,
        source: std::io::Error,
    },
}

fn bad(field: &'static str, reason: impl Into<String>) -> SandpileError {
    SandpileError::Option {
        field,
        reason: reason.into(),
    }
}

/// A cached stage: the engine's state at `step` of the scene whose JSON is `scene`.
#[derive(Serialize, Deserialize)]
struct Cached {
    scene: String,
    step: u64,
    engine: Vec<u8>,
}

pub(super) fn pool(threads: usize) -> Result<rayon::ThreadPool, SandpileError> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|source| SandpileError::Threads { threads, source })
}

/// The engine of `scene` at step 0 or from a state saved by [`Engine::save`].
pub(super) fn engine(
    scene: &Scene,
    from: Option<&[u8]>,
    dir: &Path,
) -> Result<NativeEngine, RunError> {
    let mut e = NativeEngine::new(scene);
    if let Some(bytes) = from {
        e.restore(bytes)?;
    }
    e.start(dir, &mut Observers::default())?;
    Ok(e)
}

fn stage_dir(cache: &Path, scene: &str, step: u64) -> PathBuf {
    cache
        .join(crate::scene::names::folder_stem(scene))
        .join(step.to_string())
}

fn read_stage(dir: &Path, key: &str, step: u64) -> Option<Vec<u8>> {
    let (_, _, payload) = file::newest(dir, &mut Vec::new())?;
    let c: Cached = checkpoint::from_bytes(&payload).ok()?;
    (c.scene == key && c.step == step).then_some(c.engine)
}

/// The engine states at `steps` (ascending), from the cache or run now (each stage from the
/// one before), on `threads` threads.
fn prepare(
    scene: &Scene,
    a: &SandpileArgs,
    steps: &[u64],
    threads: usize,
) -> Result<Vec<Vec<u8>>, SandpileError> {
    let key = serde_json::to_string(scene).unwrap_or_default();
    let run_err = |source| SandpileError::Run {
        scene: scene.name.clone(),
        source,
    };
    let mut out: Vec<Vec<u8>> = Vec::new();
    for &step in steps {
        let dir = stage_dir(&a.cache, &scene.name, step);
        if let Some(bytes) = (!a.fresh).then(|| read_stage(&dir, &key, step)).flatten() {
            eprintln!(
                "sandpile: {} at step {step}: cached in {}",
                scene.name,
                dir.display()
            );
            out.push(bytes);
            continue;
        }
        let t0 = Instant::now();
        let from = out.last().map(Vec::as_slice);
        let bytes = pool(threads)?.install(|| -> Result<Vec<u8>, RunError> {
            let mut e = engine(scene, from, &dir)?;
            let chunk = (0.05 / scene.time.dt).round().max(1.0) as u64;
            while e.counts().steps < step {
                let to = (e.counts().steps + chunk).min(step);
                e.advance(to, &mut Observers::default())?;
                let c = e.counts();
                eprintln!(
                    "sandpile: preparing {}: t = {:.3} s, {} particles ({:.0} s)",
                    scene.name,
                    c.time,
                    c.particles,
                    t0.elapsed().as_secs_f64()
                );
            }
            Ok(e.save().expect("the native engine saves its state"))
        });
        let bytes = bytes.map_err(run_err)?;
        let cached = Cached {
            scene: key.clone(),
            step,
            engine: bytes,
        };
        file::write(&dir, step, &checkpoint::to_bytes(&cached)).map_err(|source| {
            SandpileError::File {
                path: dir.clone(),
                source,
            }
        })?;
        out.push(cached.engine);
    }
    Ok(out)
}

/// The stages' steps and the segment's, checked against the scene.
fn plan(scene: &Scene, a: &SandpileArgs) -> Result<(Vec<u64>, u64), SandpileError> {
    let (times, seg) = if a.quick {
        (vec![0.05, 0.1], 0.005)
    } else {
        (a.prepare_to.clone(), a.segment)
    };
    let dt = scene.time.dt;
    let end = scene.time.end;
    if scene.pour.is_none() {
        return Err(bad(
            "--scenes",
            format!(
                "{} has no pour: the projection needs its schedule",
                scene.name
            ),
        ));
    }
    if !(seg.is_finite() && seg >= dt) {
        return Err(bad(
            "--segment",
            format!("{seg}: must be at least one step ({dt} s)"),
        ));
    }
    if a.threads.is_empty() || a.threads.contains(&0) {
        return Err(bad("--threads", "thread counts must be 1 or more"));
    }
    let mut steps = Vec::new();
    for &t in &times {
        if !(t.is_finite() && t > 0.0 && t + seg <= end) {
            return Err(bad(
                "--prepare-to",
                format!("{t}: a stage must be after t = 0 and leave the segment ({seg} s) before the scene's end ({end} s)"),
            ));
        }
        steps.push((t / dt).round() as u64);
    }
    steps.sort_unstable();
    steps.dedup();
    Ok((steps, ((seg / dt).round() as u64).max(1)))
}

/// One scene: stages prepared, segments timed, the projection printed.
fn bench_scene(name: &str, a: &SandpileArgs) -> Result<report::SceneReport, SandpileError> {
    let (scene, _) = crate::scene::prepare(name, &[]).map_err(|errors| SandpileError::Scene {
        scene: name.into(),
        errors,
    })?;
    let (stages, seg) = plan(&scene, a)?;
    let max_threads = a.threads.iter().copied().max().unwrap_or(1);
    let states = prepare(&scene, a, &stages, max_threads)?;
    let scratch = a.cache.join("segment");
    let mut measured = Vec::new();
    for (step, bytes) in stages.iter().zip(&states) {
        let mut runs = Vec::new();
        for &t in &a.threads {
            runs.push(segment::time(&scene, bytes, seg, t, &scratch)?);
        }
        measured.push((*step, runs));
    }
    Ok(report::scene(&scene, measured))
}

pub fn main(a: SandpileArgs) -> i32 {
    let mut reports = Vec::new();
    for name in &a.scenes {
        match bench_scene(name, &a) {
            Ok(r) => reports.push(r),
            Err(e) => {
                eprintln!("error: {e}");
                return 1;
            }
        }
    }
    if let Some(path) = &a.json {
        let text = serde_json::to_string_pretty(&reports).unwrap_or_default();
        if let Err(e) = std::fs::write(path, text) {
            eprintln!("error: {}: {e}", path.display());
            return 1;
        }
    }
    0
}
