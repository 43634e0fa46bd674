//! Checkpoints of a run and `bridge resume` (docs/howto/resume.md).
//!
//! A checkpoint is taken between two DEM steps, after the output of that step if it has
//! one, and holds everything a run needs to go on as if it had never stopped: the engine's
//! whole state ([`super::engine::Engine::save`]: particles in their order, contact
//! histories, neighbour lists and their build state, fluid and VOF fields, the pour and its
//! random stream, the exchange bookkeeping, the watchdog) and every observer's state
//! ([`super::engine::Observer::save`]: the byte lengths of the CSV files, the VTK frames,
//! the stop criterion, the analysis). Taking one reads the state and changes nothing, so a
//! run's results do not depend on when (or whether) checkpoints are taken.
//!
//! The payload is CBOR (serde): f64 values round-trip bit for bit, NaN and infinities
//! included. [`file`] writes it atomically behind a length and checksum header. An engine
//! that keeps its state in files of its own (external mode: LIGGGHTS' restart file,
//! OpenFOAM's time folder) writes them first ([`super::engine::Engine::write_restart`]) as
//! companions of the checkpoint, `checkpoint/STEP.*`, kept and removed with it.

pub mod file;

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use serde::{Deserialize, Serialize};

use super::engine::{Engine, Observers};
use super::error::RunError;
use crate::output::record::{FieldsEvery, RecordOptions};
use crate::scene::Scene;

/// Why a checkpoint setting, file or payload is refused.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    /// A scene field or the flag: the field and what would be valid.
    #[error("{field}: {reason}")]
    Setting { field: String, reason: String },
    /// The run folder holds no whole checkpoint.
    #[error("{} holds no whole checkpoint (checkpoint/*.ckpt); a run writes them with `checkpoint` in its scene, --checkpoint-every, or at an interruption", dir.display())]
    None { dir: PathBuf },
    /// A payload (or a part of one) that does not read.
    #[error("{0}")]
    Decode(String),
    /// A checkpoint file whose payload does not read.
    #[error("{}: {reason}", path.display())]
    File { path: PathBuf, reason: String },
    /// The checkpoint folder could not be listed.
    #[error("{}: {source}", dir.display())]
    Io {
        dir: PathBuf,
        source: std::io::Error,
    },
}

/// One checkpoint's payload.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Checkpoint {
    /// The DEM step and time the run is at.
    pub step: u64,
    pub time: f64,
    /// How the run was started: the scene's source, the mode, the thread count, the
    /// recording (None: not recorded; else the fields' setting).
    pub source: String,
    pub mode: String,
    pub threads: usize,
    pub record: Option<String>,
    /// The recording segment being written (0: run.mcap, k: run.k.mcap).
    pub segment: u32,
    /// Wall time spent before this checkpoint (all segments).
    pub wall_seconds: f64,
    /// [`super::engine::Engine::save`].
    pub engine: Vec<u8>,
    /// [`super::engine::Observer::save`] of each observer, in the run's order.
    pub observers: Vec<Option<Vec<u8>>>,
}

/// CBOR bytes of a value.
pub fn to_bytes<T: Serialize>(v: &T) -> Vec<u8> {
    let mut out = Vec::new();
    ciborium::into_writer(v, &mut out).expect("writing CBOR into memory does not fail");
    out
}

/// A value from CBOR bytes; the error says what did not read.
pub fn from_bytes<T: for<'de> Deserialize<'de>>(b: &[u8]) -> Result<T, CheckpointError> {
    ciborium::from_reader(b).map_err(|e| CheckpointError::Decode(e.to_string()))
}

/// The recording setting as a checkpoint stores it.
pub fn record_name(r: Option<RecordOptions>) -> Option<String> {
    r.map(|r| r.fields.name().to_string())
}

/// The recording setting of a checkpoint.
pub fn record_of(name: Option<&str>) -> Option<RecordOptions> {
    let fields = match name? {
        "exchange" => FieldsEvery::Exchange,
        "none" => FieldsEvery::None,
        _ => FieldsEvery::Output,
    };
    Some(RecordOptions { fields })
}

/// When checkpoints are due: every `steps` DEM steps (at multiples of it), and once
/// `wall` of wall time has passed since the last one.
#[derive(Clone, Debug)]
pub struct Schedule {
    pub steps: Option<u64>,
    pub wall: Option<Duration>,
    last: Instant,
}

/// How often the run loop looks at the clock when checkpoints are timed (DEM steps).
pub const WALL_CHECK_EVERY: u64 = 256;

impl Schedule {
    /// The scene's schedule; `steps` overrides `checkpoint.every_steps`, `wall`
    /// `checkpoint.every_wall_s` (the `--checkpoint-every` flag).
    pub fn of(scene: &Scene) -> Self {
        let c = scene.checkpoint.as_ref();
        Self {
            steps: c.and_then(|c| c.every_steps).filter(|&n| n > 0),
            wall: c
                .and_then(|c| c.every_wall_s)
                .filter(|&s| s > 0.0)
                .map(Duration::from_secs_f64),
            last: Instant::now(),
        }
    }

    /// The step the run loop should stop at next for this schedule, after `now`.
    pub fn next_stop(&self, now: u64) -> Option<u64> {
        let by_steps = self.steps.map(|n| (now / n + 1) * n);
        let by_wall = self
            .wall
            .map(|_| (now / WALL_CHECK_EVERY + 1) * WALL_CHECK_EVERY);
        match (by_steps, by_wall) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        }
    }

    /// Whether a checkpoint is due at `step`.
    pub fn due(&self, step: u64) -> bool {
        self.steps.is_some_and(|n| step.is_multiple_of(n))
            || self.wall.is_some_and(|w| self.last.elapsed() >= w)
    }

    /// A checkpoint was written now.
    pub fn written(&mut self) {
        self.last = Instant::now();
    }
}

/// Checks the scene's `checkpoint` fields.
pub fn validate(scene: &Scene) -> Result<(), CheckpointError> {
    let Some(c) = &scene.checkpoint else {
        return Ok(());
    };
    if c.every_steps == Some(0) {
        return Err(CheckpointError::Setting {
            field: "checkpoint.every_steps".into(),
            reason: "must be at least 1 (DEM steps)".into(),
        });
    }
    if let Some(s) = c.every_wall_s {
        if !(s.is_finite() && s > 0.0) {
            return Err(CheckpointError::Setting {
                field: "checkpoint.every_wall_s".into(),
                reason: format!("{s} is not a positive number of seconds"),
            });
        }
    }
    Ok(())
}

/// `--checkpoint-every N` (steps) or `--checkpoint-every 30s` (wall seconds) into the
/// scene's `checkpoint`.
pub fn apply_flag(scene: &mut Scene, flag: &str) -> Result<(), CheckpointError> {
    let bad = || CheckpointError::Setting {
        field: format!("--checkpoint-every {flag}"),
        reason: "give DEM steps (e.g. 1000) or wall seconds (e.g. 30s)".into(),
    };
    let c = scene
        .checkpoint
        .get_or_insert(crate::scene::format::Checkpoint {
            every_steps: None,
            every_wall_s: None,
        });
    if let Some(s) = flag.strip_suffix('s') {
        let s: f64 = s.trim().parse().map_err(|_| bad())?;
        c.every_wall_s = Some(s);
    } else {
        c.every_steps = Some(flag.trim().parse().map_err(|_| bad())?);
    }
    validate(scene)
}

/// The checkpoint a run folder resumes from: the newest whole one. The damaged ones met on
/// the way are named on stderr.
pub fn load(run: &Path) -> Result<Checkpoint, CheckpointError> {
    let mut skipped = Vec::new();
    let found = file::newest(run, &mut skipped);
    for s in &skipped {
        eprintln!("warning: skipping checkpoint {s}");
    }
    let Some((_, path, payload)) = found else {
        return Err(CheckpointError::None {
            dir: run.to_path_buf(),
        });
    };
    // Newer files are damaged ones: the resumed run writes its own from here.
    let listed = file::list(run).map_err(|source| CheckpointError::Io {
        dir: file::dir(run),
        source,
    })?;
    for (_, p) in listed {
        if p != path
            && skipped
                .iter()
                .any(|s| s.starts_with(&p.display().to_string()))
        {
            let _ = std::fs::remove_file(&p);
        }
    }
    from_bytes(&payload).map_err(|e| CheckpointError::File {
        path,
        reason: e.to_string(),
    })
}

/// Writes a run's checkpoints: when the [`Schedule`] says and at an interruption.
pub struct Writer {
    pub schedule: Schedule,
    out: PathBuf,
    /// The fields every checkpoint of this run shares.
    base: Checkpoint,
    t0: Instant,
    /// Whether the scene asked for checkpoints (an engine that cannot is then named once).
    asked: bool,
}

impl Writer {
    /// `resumed`: the checkpoint this run continues (its wall time and segment go on).
    pub fn new(
        scene: &Scene,
        out: &Path,
        setup: (&str, &str, usize, Option<RecordOptions>),
        resumed: Option<&Checkpoint>,
    ) -> Self {
        let (source, mode, threads, record) = setup;
        let schedule = Schedule::of(scene);
        let asked = schedule.steps.is_some() || schedule.wall.is_some();
        Self {
            schedule,
            out: out.to_path_buf(),
            base: Checkpoint {
                step: 0,
                time: 0.0,
                source: source.to_string(),
                mode: mode.to_string(),
                threads,
                record: record_name(record),
                segment: resumed.map_or(0, |c| c.segment + u32::from(record.is_some())),
                wall_seconds: resumed.map_or(0.0, |c| c.wall_seconds),
                engine: Vec::new(),
                observers: Vec::new(),
            },
            t0: Instant::now(),
            asked,
        }
    }

    /// The recording segment this run writes.
    pub fn segment(&self) -> u32 {
        self.base.segment
    }

    /// Wall seconds of the run so far, earlier segments included.
    pub fn wall_seconds(&self) -> f64 {
        self.base.wall_seconds + self.t0.elapsed().as_secs_f64()
    }

    /// Writes a checkpoint of the run now (nothing when the engine cannot checkpoint).
    pub fn write(&mut self, engine: &mut dyn Engine, obs: &mut Observers) -> Result<(), RunError> {
        let dir = file::dir(&self.out);
        std::fs::create_dir_all(&dir).map_err(RunError::output(&self.out))?;
        engine.write_restart(&dir)?;
        let Some(state) = engine.save() else {
            if std::mem::take(&mut self.asked) {
                eprintln!(
                    "warning: {}; `checkpoint` is ignored",
                    engine.no_checkpoints()
                );
            }
            return Ok(());
        };
        let c = engine.counts();
        let ck = Checkpoint {
            step: c.steps,
            time: c.time,
            wall_seconds: self.wall_seconds(),
            engine: state,
            observers: obs.save()?,
            ..self.base.clone()
        };
        file::write(&self.out, c.steps, &to_bytes(&ck)).map_err(RunError::output(&self.out))?;
        self.schedule.written();
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn step_checkpoints_fall_on_multiples_and_the_flag_reads_steps_or_seconds() {
        let mut s = Schedule {
            steps: Some(1000),
            wall: None,
            last: Instant::now(),
        };
        assert_eq!(s.next_stop(0), Some(1000));
        assert_eq!(s.next_stop(1000), Some(2000));
        assert_eq!(s.next_stop(1999), Some(2000));
        assert!(s.due(3000) && !s.due(3001));
        // Timed: the loop looks at the clock every WALL_CHECK_EVERY steps.
        s.wall = Some(Duration::from_secs(3600));
        // The next multiple of WALL_CHECK_EVERY (1024) comes before step 2000.
        assert_eq!(s.next_stop(1000), Some(1024));
        assert!(!s.due(1001));
        s.wall = Some(Duration::ZERO);
        assert!(s.due(1001));
        let (mut scene, _) = crate::scene::prepare("settling", &[]).unwrap();
        apply_flag(&mut scene, "500").unwrap();
        apply_flag(&mut scene, "2.5s").unwrap();
        let c = scene.checkpoint.clone().unwrap();
        assert_eq!((c.every_steps, c.every_wall_s), (Some(500), Some(2.5)));
        assert!(apply_flag(&mut scene, "0")
            .unwrap_err()
            .to_string()
            .contains("every_steps"));
        assert!(apply_flag(&mut scene, "soon")
            .unwrap_err()
            .to_string()
            .contains("--checkpoint-every"));
    }
}
