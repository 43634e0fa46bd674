//! The observers every run has ([`super::engine::Observer`]): the output files, the
//! recording, the scene's analysis, the finite-value watchdog and the progress display.
//! They see frames, not engines, so each is written once for every mode.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use indicatif::{HumanDuration, ProgressBar, ProgressDrawTarget, ProgressStyle};

use native_solver::cfd::grid::Grid;

use super::checkpoint;
use super::engine::{Control, ExchangeNeeds, Observer};
use super::error::RunError;
use super::ProgressMode;
use crate::analysis::{self, Analyser, Snapshot};
use crate::output::csv::{EnergyWriter, TraceWriter};
use crate::output::fluid::{probe_cells, FluidVtk, FluidWriter, ProbeCell, ProbeWriter};
use crate::output::frame::{ExchangeFrame, Frame};
use crate::output::record::Recorder;
use crate::output::summary::Summary;
use crate::output::vtk::VtkSeries;
use crate::scene::{v3, Scene};

/// trace.csv, energy.csv, the particle VTK series and, with a fluid, probes.csv, fluid.csv
/// and the fluid VTK series.
pub struct Files {
    dir: PathBuf,
    trace: TraceWriter,
    trace_ids: Option<Vec<u64>>,
    energy: EnergyWriter,
    vtk: Option<VtkSeries>,
    probes: Option<ProbeWriter>,
    totals: Option<FluidWriter>,
    fluid_vtk: Option<FluidVtk>,
}

/// Which files a [`Files`] writes.
pub struct FilesSpec {
    /// trace.csv's ids (None: every particle).
    pub trace_ids: Option<Vec<u64>>,
    /// The particle VTK series.
    pub vtk: bool,
    /// probes.csv, with these probes.
    pub probes: Option<Vec<ProbeCell>>,
    /// fluid.csv.
    pub fluid: bool,
    /// The fluid VTK series.
    pub fluid_vtk: bool,
}

impl Files {
    /// The files of a run of `scene` (`grid`: its fluid's); `resume`: a checkpoint's
    /// [`Observer::save`] of them, which they continue from.
    pub fn create(
        scene: &Scene,
        grid: Option<&Grid>,
        out: &Path,
        resume: Option<&[u8]>,
    ) -> Result<Self, RunError> {
        let probes: Vec<(String, native_solver::Vec3)> = scene
            .fluid
            .iter()
            .flat_map(|f| f.probes.iter().map(|p| (p.name.clone(), v3(&p.position))))
            .collect();
        let spec = FilesSpec {
            trace_ids: scene.traced_ids(),
            vtk: scene.output.vtk,
            probes: grid.map(|g| probe_cells(g, &probes)),
            fluid: grid.is_some(),
            fluid_vtk: scene.output.vtk && grid.is_some(),
        };
        match resume {
            None => Self::new(spec, out).map_err(RunError::output(out)),
            Some(b) => {
                let at: FilesState = checkpoint::from_bytes(b).map_err(|e| {
                    RunError::Unsupported(format!("the checkpoint's output lengths: {e}"))
                })?;
                Self::resume(spec, out, at).map_err(RunError::output(out))
            }
        }
    }

    /// Continues the files at the lengths and frames of a checkpoint.
    fn resume(s: FilesSpec, out: &Path, at: FilesState) -> std::io::Result<Self> {
        let need = |v: Option<u64>, name: &str| {
            v.ok_or_else(|| std::io::Error::other(format!("the checkpoint has no {name}")))
        };
        let mut vtk = s.vtk.then(|| VtkSeries::create(out)).transpose()?;
        if let Some(v) = &mut vtk {
            v.frames = at.vtk.clone().unwrap_or_default();
            v.write_index()?;
        }
        let mut fluid_vtk = s.fluid_vtk.then(|| FluidVtk::create(out)).transpose()?;
        if let Some(v) = &mut fluid_vtk {
            v.frames = at.fluid_vtk.clone().unwrap_or_default();
        }
        Ok(Self {
            dir: out.to_path_buf(),
            trace: TraceWriter::resume(&out.join("trace.csv"), at.trace)?,
            trace_ids: s.trace_ids,
            energy: EnergyWriter::resume(&out.join("energy.csv"), at.energy)?,
            vtk,
            probes: match s.probes {
                Some(p) => Some(ProbeWriter::resume(
                    &out.join("probes.csv"),
                    p,
                    need(at.probes, "probes.csv")?,
                )?),
                None => None,
            },
            totals: match s.fluid {
                true => Some(FluidWriter::resume(
                    &out.join("fluid.csv"),
                    need(at.fluid, "fluid.csv")?,
                )?),
                false => None,
            },
            fluid_vtk,
        })
    }

    pub fn new(s: FilesSpec, out: &Path) -> std::io::Result<Self> {
        Ok(Self {
            dir: out.to_path_buf(),
            trace: TraceWriter::create(&out.join("trace.csv"))?,
            trace_ids: s.trace_ids,
            energy: EnergyWriter::create(&out.join("energy.csv"))?,
            vtk: s.vtk.then(|| VtkSeries::create(out)).transpose()?,
            probes: s
                .probes
                .map(|p| ProbeWriter::create(&out.join("probes.csv"), p))
                .transpose()?,
            totals: s
                .fluid
                .then(|| FluidWriter::create(&out.join("fluid.csv")))
                .transpose()?,
            fluid_vtk: s.fluid_vtk.then(|| FluidVtk::create(out)).transpose()?,
        })
    }

    /// Appends one frame to every file.
    pub fn write(&mut self, f: &Frame) -> std::io::Result<()> {
        self.trace.append(f, self.trace_ids.as_deref())?;
        if let Some(e) = &f.energy {
            self.energy.append(f.time, e)?;
        }
        if let Some(v) = &mut self.vtk {
            v.write_frame(f.time, &f.particles)?;
        }
        if let Some(fl) = &f.fluid {
            if let Some(p) = &mut self.probes {
                p.append(f.time, fl)?;
            }
            if let Some(t) = &mut self.totals {
                t.append(f.time, &fl.totals)?;
            }
            if let Some(v) = &mut self.fluid_vtk {
                v.write_frame(f.time, fl)?;
            }
        }
        Ok(())
    }
}

impl Observer for Files {
    fn output(&mut self, f: &Frame) -> Result<Control, RunError> {
        self.write(f).map_err(RunError::output(&self.dir))?;
        Ok(Control::Continue)
    }

    fn save(&mut self) -> Result<Option<Vec<u8>>, RunError> {
        let io = RunError::output(&self.dir);
        let at = FilesState {
            trace: self.trace.len().map_err(&io)?,
            energy: self.energy.len().map_err(&io)?,
            probes: self
                .probes
                .as_mut()
                .map(|p| p.len())
                .transpose()
                .map_err(&io)?,
            fluid: self
                .totals
                .as_mut()
                .map(|p| p.len())
                .transpose()
                .map_err(&io)?,
            vtk: self.vtk.as_ref().map(|v| v.frames.clone()),
            fluid_vtk: self.fluid_vtk.as_ref().map(|v| v.frames.clone()),
        };
        Ok(Some(checkpoint::to_bytes(&at)))
    }

    // Restored when created ([`Files::create`]): the files must not be recreated first.
}

/// Where a checkpoint found the files: the CSV lengths (bytes) and the VTK frames.
#[derive(serde::Serialize, serde::Deserialize)]
struct FilesState {
    trace: u64,
    energy: u64,
    probes: Option<u64>,
    fluid: Option<u64>,
    vtk: Option<Vec<(f64, String)>>,
    fluid_vtk: Option<Vec<(f64, String)>>,
}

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
        analysis::finish(self.0.as_ref(), &mut s.metrics, out).map_err(|e| RunError::Output {
            dir: out.to_path_buf(),
            source: std::io::Error::other(e),
        })
    }
}

/// Stops a run at the first non-finite particle position or velocity or fluid value, naming
/// the particle or cell and the time; outputs written before stay.
pub struct Finite {
    /// What to change, for the message ("reduce time.dt ...").
    pub hint: &'static str,
}

impl Observer for Finite {
    fn output(&mut self, f: &Frame) -> Result<Control, RunError> {
        if let Some((c, _)) = f.fluid.and_then(|fl| fl.cells) {
            let fl = f.fluid.expect("a fluid");
            let bad = (0..c.p.len())
                .find(|&k| !(c.p[k].is_finite() && c.u[k].iter().all(|x| x.is_finite())));
            if let Some(k) = bad {
                return Err(RunError::Unstable(format!(
                    "the fluid became non-finite at t = {:.6e} s in cell {:?}: the run became unstable (`bridge check` gives the safe coupling interval and time step)",
                    f.time,
                    fl.grid.coords(k)
                )));
            }
        }
        let p = &f.particles;
        for k in 0..p.len() {
            if !(p.pos[k].iter().all(|x| x.is_finite()) && p.vel[k].iter().all(|x| x.is_finite())) {
                return Err(RunError::Unstable(format!(
                    "particle {} has a non-finite position or velocity at t = {:.6e} s: the run became unstable ({})",
                    p.id[k], f.time, self.hint
                )));
            }
        }
        Ok(Control::Continue)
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
