//! What a mode is to the run skeleton ([`super::skeleton`]): an [`Engine`] that steps and
//! shows its state as [`Frame`]s, and [`Observer`]s (outputs, recorder, analyses, watchdog,
//! stop criteria, progress) that see those frames. Each mode's own code is only how it
//! steps and how it reads its state; everything a run does around that is written once.

use std::path::Path;

use native_solver::cfd::grid::Grid;
use native_solver::pipeline::ContactRecord;
use serde_json::{Map, Value};

use super::error::RunError;
use super::Mode;
use crate::output::frame::{ExchangeFrame, Frame};
use crate::output::summary::Summary;

/// How far an [`Engine::advance`] got.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Advance {
    /// The target step.
    Reached,
    /// Ctrl-C or SIGTERM: stopped at a step before the target.
    Interrupted,
}

/// The counters of summary.json.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Counts {
    pub time: f64,
    pub steps: u64,
    pub cfd_steps: u64,
    pub exchanges: u64,
    pub particles: usize,
    /// Particles that left the domain.
    pub removed: u64,
    /// Particles a pour inserted so far (None without a pour).
    pub inserted: Option<u64>,
}

/// What the observers want of exchanges, so an engine builds no frame nobody reads.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ExchangeNeeds {
    /// An [`ExchangeFrame`] at every exchange.
    pub frames: bool,
    /// ... with the fluid's cell fields.
    pub fields: bool,
}

/// Where an engine hands its exchanges while it advances.
pub trait ExchangeSink {
    fn needs(&self) -> ExchangeNeeds;
    fn exchange(&mut self, x: &ExchangeFrame) -> Result<(), RunError>;
}

/// A mode's engine: the native solver, or LIGGGHTS with OpenFOAM.
pub trait Engine {
    fn mode(&self) -> Mode;
    /// The models that run, for summary.json.
    fn modules(&self) -> Vec<String>;
    /// Worker threads (native) or processes (external).
    fn threads(&self) -> usize;
    /// Material names by index (the order of [`Frame`] material indices).
    fn materials(&self) -> &[String];
    /// The fluid grid of a coupled run.
    fn grid(&self) -> Option<&Grid>;
    /// Brings the engine to step 0 in the run folder `out`: engines started, lists built,
    /// the first exchange done.
    fn start(&mut self, out: &Path, sink: &mut dyn ExchangeSink) -> Result<(), RunError>;
    /// Advances to DEM step `target`, exchanging on the way; returns early when interrupted.
    fn advance(&mut self, target: u64, sink: &mut dyn ExchangeSink) -> Result<Advance, RunError>;
    /// The state now.
    fn frame(&mut self) -> Frame<'_>;
    fn counts(&self) -> Counts;
    /// The contacts now (contacts_final.csv); None when the engine can no longer say (it
    /// failed). Called once, at the end: an engine may also read its last counters here.
    fn contacts(&mut self) -> Result<Option<Vec<ContactRecord>>, RunError>;
    /// The engine's own figures for summary.json (timings, solver figures).
    fn metrics(&mut self, m: &mut Map<String, Value>);
    /// Stops the engine's processes (a no-op natively); called once, whatever happened.
    fn close(&mut self);
    /// Writes the engine's own restart files for a checkpoint at the current step into the
    /// checkpoint folder `dir` ([`super::checkpoint::file::companion`]), just before
    /// [`Engine::save`]: external mode's LIGGGHTS restart file and OpenFOAM time folder.
    /// Nothing by default (the native state is all in [`Engine::save`]).
    fn write_restart(&mut self, _dir: &Path) -> Result<(), RunError> {
        Ok(())
    }
    /// Why this engine writes no checkpoints, where it does not (shown once, when the first
    /// one is due).
    fn no_checkpoints(&self) -> String {
        format!("{} mode writes no checkpoints", self.mode().name())
    }
    /// The whole state, for a checkpoint ([`super::checkpoint`]); None when this engine
    /// does not checkpoint. Reads only: the run goes on exactly as without it.
    fn save(&self) -> Option<Vec<u8>> {
        None
    }
    /// Takes the state of a checkpoint before [`Engine::start`], which then continues it.
    fn restore(&mut self, _state: &[u8]) -> Result<(), RunError> {
        Err(RunError::Unsupported(format!(
            "{} mode cannot resume from a checkpoint",
            self.mode().name()
        )))
    }
}

/// Whether the run goes on after an output.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Control {
    Continue,
    /// A stop criterion was met: the reason goes to summary.json (`stopped_by`).
    Stop(String),
}

/// Something that watches a run: an output file, the recorder, an analysis, the watchdog.
pub trait Observer {
    /// At the start and at every output time (and at an interruption).
    fn output(&mut self, f: &Frame) -> Result<Control, RunError>;
    fn needs(&self) -> ExchangeNeeds {
        ExchangeNeeds::default()
    }
    fn exchange(&mut self, _x: &ExchangeFrame) -> Result<(), RunError> {
        Ok(())
    }
    /// At the end, whatever happened: flush, close, add metrics and files.
    fn finish(&mut self, _summary: &mut Summary, _out: &Path) -> Result<(), RunError> {
        Ok(())
    }
    /// What this observer must remember across a resume (None: nothing), for a
    /// checkpoint; files are flushed and synced first.
    fn save(&mut self) -> Result<Option<Vec<u8>>, RunError> {
        Ok(None)
    }
    /// Takes what [`Observer::save`] gave, in a resumed run, before its first frame.
    fn restore(&mut self, _state: &[u8]) -> Result<(), RunError> {
        Ok(())
    }
}

/// The observers of one run, in the order they see each frame.
#[derive(Default)]
pub struct Observers(pub Vec<Box<dyn Observer>>);

impl ExchangeSink for Observers {
    fn needs(&self) -> ExchangeNeeds {
        self.0.iter().fold(ExchangeNeeds::default(), |a, o| {
            let n = o.needs();
            ExchangeNeeds {
                frames: a.frames || n.frames,
                fields: a.fields || n.fields,
            }
        })
    }

    fn exchange(&mut self, x: &ExchangeFrame) -> Result<(), RunError> {
        for o in &mut self.0 {
            o.exchange(x)?;
        }
        Ok(())
    }
}

impl Observers {
    /// Every observer sees the frame; the first stop asked for wins.
    pub fn output(&mut self, f: &Frame) -> Result<Control, RunError> {
        let mut control = Control::Continue;
        for o in &mut self.0 {
            if let Control::Stop(why) = o.output(f)? {
                if control == Control::Continue {
                    control = Control::Stop(why);
                }
            }
        }
        Ok(control)
    }

    /// Every observer sees the frame, whatever the others say (a failing run's last state).
    pub fn output_best_effort(&mut self, f: &Frame) {
        for o in &mut self.0 {
            let _ = o.output(f);
        }
    }

    /// Every observer's [`Observer::save`], in order.
    pub fn save(&mut self) -> Result<Vec<Option<Vec<u8>>>, RunError> {
        self.0.iter_mut().map(|o| o.save()).collect()
    }

    /// Every observer's [`Observer::restore`] from a checkpoint's states (the same scene
    /// gives the same observers in the same order).
    pub fn restore(&mut self, states: &[Option<Vec<u8>>]) -> Result<(), RunError> {
        if states.len() != self.0.len() {
            return Err(RunError::Unsupported(format!(
                "the checkpoint has {} observers and this run {}: resume with the same recording setting",
                states.len(),
                self.0.len()
            )));
        }
        for (o, s) in self.0.iter_mut().zip(states) {
            if let Some(s) = s {
                o.restore(s)?;
            }
        }
        Ok(())
    }

    /// Every observer finishes; the first error is kept.
    pub fn finish(&mut self, summary: &mut Summary, out: &Path) -> Result<(), RunError> {
        let mut first = Ok(());
        for o in &mut self.0 {
            let r = o.finish(summary, out);
            if first.is_ok() {
                first = r;
            }
        }
        first
    }
}
