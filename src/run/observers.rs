//! The observers every run has ([`super::engine::Observer`]): the output files, the
//! recording, the scene's analysis, the finite-value watchdog and the progress display.
//! They see frames, not engines, so each is written once for every mode.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use indicatif::{HumanDuration, ProgressBar, ProgressDrawTarget, ProgressStyle};

use super::engine::{Control, ExchangeNeeds, Observer};
use super::error::RunError;
use super::ProgressMode;
use crate::analysis::{self, Analyser, Snapshot};
use crate::output::frame::{ExchangeFrame, Frame};
use crate::output::record::Recorder;
use crate::output::summary::Summary;

mod files;
pub use files::{Files, FilesSpec};

/// run.mcap.
pub struct Recording {
    dir: PathBuf,
    rec: Option<Recorder>,
}

impl Recording {
    pub fn new(rec: Recorder, out: &Path) -> Self {
        Self {
            dir: out.to_path_buf(),
            rec: Some(rec),
        }
    }

    /// The count of messages a checkpoint's state of this observer says were written (the
    /// next segment's `resumed.previous_messages`).
    pub fn messages_of(state: &[u8]) -> Option<u64> {
        crate::run::checkpoint::from_bytes(state).ok()
    }
}

impl Observer for Recording {
    fn output(&mut self, f: &Frame) -> Result<Control, RunError> {
        if let Some(r) = &mut self.rec {
            r.output(f).map_err(RunError::output(&self.dir))?;
        }
        Ok(Control::Continue)
    }

    fn needs(&self) -> ExchangeNeeds {
        ExchangeNeeds {
            frames: self.rec.is_some(),
            fields: self.rec.as_ref().is_some_and(|r| r.wants_exchange_fields()),
        }
    }

    fn exchange(&mut self, x: &ExchangeFrame) -> Result<(), RunError> {
        if let Some(r) = &mut self.rec {
            r.exchange(x).map_err(RunError::output(&self.dir))?;
        }
        Ok(())
    }

    /// At a checkpoint: every message so far goes to the file (a run killed after it keeps
    /// them), and their count is what a resumed run's segment takes over from.
    fn save(&mut self) -> Result<Option<Vec<u8>>, RunError> {
        match &mut self.rec {
            Some(r) => {
                r.flush().map_err(RunError::output(&self.dir))?;
                Ok(Some(crate::run::checkpoint::to_bytes(&r.messages())))
            }
            None => Ok(None),
        }
    }

    fn finish(&mut self, _s: &mut Summary, _out: &Path) -> Result<(), RunError> {
        match self.rec.take() {
            Some(r) => r.finish().map_err(RunError::output(&self.dir)),
            None => Ok(()),
        }
    }
}

/// The scene's benchmark analysis: it watches every output and adds its metrics and
/// reference files at the end.
pub struct Analysis(pub Box<dyn Analyser>);

impl Observer for Analysis {
    fn output(&mut self, f: &Frame) -> Result<Control, RunError> {
        self.0.observe(&Snapshot {
            time: f.time,
            ids: f.particles.id,
            pos: f.particles.pos,
            vel: f.particles.vel,
            radius: f.particles.radius,
            beta: f.beta,
            p: f.fluid.and_then(|fl| fl.cells).map(|(c, _)| c.p.as_slice()),
            eps: f.void_fraction,
        });
        Ok(Control::Continue)
    }

    fn save(&mut self) -> Result<Option<Vec<u8>>, RunError> {
        Ok(Some(self.0.save()))
    }

    fn restore(&mut self, state: &[u8]) -> Result<(), RunError> {
        self.0
            .restore(state)
            .map_err(|e| RunError::Unsupported(format!("the checkpoint's analysis: {e}")))
    }

    fn finish(&mut self, s: &mut Summary, out: &Path) -> Result<(), RunError> {
        analysis::finish(self.0.as_ref(), &mut s.metrics, out).map_err(RunError::output(out))
    }
}

/// The progress display: a bar redrawn in place with the simulated time, the steps per
/// second and the time left ([`ProgressMode::Bar`]), or a plain line every
/// [`LINE_EVERY`] ([`ProgressMode::Lines`], for logs), both on stderr; updated at outputs.
pub struct Progress {
    bar: ProgressBar,
    end: f64,
    t0: Instant,
    lines: Option<Lines>,
}

/// How often the plain progress line is written.
pub const LINE_EVERY: Duration = Duration::from_secs(5);

struct Lines {
    name: String,
    steps: u64,
    end: f64,
    t0: Instant,
    last: Instant,
}

impl Progress {
    /// `steps`: the run's DEM steps to `end` (s, simulated).
    pub fn new(name: &str, steps: u64, end: f64, mode: ProgressMode) -> Self {
        let bar = if mode == ProgressMode::Bar {
            let b = ProgressBar::with_draw_target(Some(steps), ProgressDrawTarget::stderr());
            b.set_style(
                ProgressStyle::with_template("{msg} [{bar:30}] {percent:>3}% {prefix}, {eta} left")
                    .unwrap_or_else(|_| ProgressStyle::default_bar())
                    .progress_chars("=> "),
            );
            b.set_message(name.to_string());
            b.set_prefix(format!("t = 0/{end} s"));
            b
        } else {
            ProgressBar::hidden()
        };
        let now = Instant::now();
        let lines = (mode == ProgressMode::Lines).then(|| Lines {
            name: name.to_string(),
            steps,
            end,
            t0: now,
            last: now,
        });
        Self {
            bar,
            end,
            t0: now,
            lines,
        }
    }
}

impl Lines {
    /// The line at `step`, simulated time `t`, when it is due.
    fn due(&mut self, step: u64, t: f64, now: Instant) -> Option<String> {
        if now.duration_since(self.last) < LINE_EVERY {
            return None;
        }
        self.last = now;
        Some(line(
            &self.name,
            step,
            self.steps,
            t,
            self.end,
            now - self.t0,
        ))
    }
}

/// "NAME: t = 0.1200 of 0.4 s (30%), 870 steps/s, about 32 s left".
pub fn line(name: &str, step: u64, steps: u64, t: f64, end: f64, wall: Duration) -> String {
    let w = wall.as_secs_f64();
    let rate = if w > 0.0 { step as f64 / w } else { 0.0 };
    let left = if rate > 0.0 {
        format!(
            "about {} left",
            HumanDuration(Duration::from_secs_f64(
                steps.saturating_sub(step) as f64 / rate
            ))
        )
    } else {
        "time left unknown".into()
    };
    let pct = if steps > 0 {
        100.0 * step as f64 / steps as f64
    } else {
        100.0
    };
    format!("{name}: t = {t:.4} of {end} s ({pct:.0}%), {rate:.0} steps/s, {left}")
}

impl Observer for Progress {
    fn output(&mut self, f: &Frame) -> Result<Control, RunError> {
        self.bar.set_position(f.step);
        if let Some(l) = &mut self.lines {
            if let Some(text) = l.due(f.step, f.time, Instant::now()) {
                eprintln!("{text}");
            }
        } else {
            let w = self.t0.elapsed().as_secs_f64();
            let rate = if w > 0.0 { f.step as f64 / w } else { 0.0 };
            self.bar.set_prefix(format!(
                "t = {:.4}/{} s, {rate:.0} steps/s",
                f.time, self.end
            ));
        }
        Ok(Control::Continue)
    }

    fn finish(&mut self, _s: &mut Summary, _out: &Path) -> Result<(), RunError> {
        self.bar.finish_and_clear();
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_plain_line_gives_time_rate_and_time_left() {
        // 1000 of 4000 steps in 2 s: 500 steps/s, 3000 steps left = 6 s.
        let l = line("settling", 1000, 4000, 0.1, 0.4, Duration::from_secs(2));
        assert!(l.contains("t = 0.1000 of 0.4 s (25%)"), "{l}");
        assert!(l.contains("500 steps/s"), "{l}");
        assert!(l.contains("6 seconds left"), "{l}");
    }

    #[test]
    fn lines_come_at_most_every_few_seconds() {
        let t0 = Instant::now();
        let mut l = Lines {
            name: "x".into(),
            steps: 10,
            end: 1.0,
            t0,
            last: t0,
        };
        assert!(l.due(1, 0.1, t0 + Duration::from_secs(1)).is_none());
        assert!(l.due(2, 0.2, t0 + LINE_EVERY).is_some());
        assert!(l
            .due(3, 0.3, t0 + LINE_EVERY + Duration::from_secs(1))
            .is_none());
    }
}
