//! The output files of a run ([`Files`]): appended at every output, continued by a
//! resumed run at the lengths its checkpoint recorded.

use std::path::{Path, PathBuf};

use native_solver::cfd::grid::Grid;

use super::super::checkpoint;
use super::super::engine::{Control, Observer};
use super::super::error::RunError;
use crate::output::csv::{EnergyWriter, TraceWriter};
use crate::output::fluid::{probe_cells, FluidVtk, FluidWriter, ProbeCell, ProbeWriter};
use crate::output::frame::Frame;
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

/// An I/O error that names the file it happened in (a full disk shows where).
fn named(file: &'static str) -> impl Fn(std::io::Error) -> std::io::Error {
    move |e| std::io::Error::new(e.kind(), format!("{file}: {e}"))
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
            trace: TraceWriter::create(&out.join("trace.csv")).map_err(named("trace.csv"))?,
            trace_ids: s.trace_ids,
            energy: EnergyWriter::create(&out.join("energy.csv")).map_err(named("energy.csv"))?,
            vtk: s.vtk.then(|| VtkSeries::create(out)).transpose()?,
            probes: s
                .probes
                .map(|p| ProbeWriter::create(&out.join("probes.csv"), p))
                .transpose()
                .map_err(named("probes.csv"))?,
            totals: s
                .fluid
                .then(|| FluidWriter::create(&out.join("fluid.csv")))
                .transpose()
                .map_err(named("fluid.csv"))?,
            fluid_vtk: s.fluid_vtk.then(|| FluidVtk::create(out)).transpose()?,
        })
    }

    /// Appends one frame to every file; an error names the file (a full disk shows where).
    pub fn write(&mut self, f: &Frame) -> std::io::Result<()> {
        self.trace
            .append(f, self.trace_ids.as_deref())
            .map_err(named("trace.csv"))?;
        if let Some(e) = &f.energy {
            self.energy.append(f.time, e).map_err(named("energy.csv"))?;
        }
        if let Some(v) = &mut self.vtk {
            v.write_frame(f.time, &f.particles)
                .map_err(named("vtk/ (particles)"))?;
        }
        if let Some(fl) = &f.fluid {
            if let Some(p) = &mut self.probes {
                p.append(f.time, fl).map_err(named("probes.csv"))?;
            }
            if let Some(t) = &mut self.totals {
                t.append(f.time, &fl.totals).map_err(named("fluid.csv"))?;
            }
            if let Some(v) = &mut self.fluid_vtk {
                v.write_frame(f.time, fl).map_err(named("vtk/ (fluid)"))?;
            }
        }
        Ok(())
    }

    /// Waits until the VTK frames handed to their writing threads are on disk.
    fn flush_vtk(&mut self) -> std::io::Result<()> {
        if let Some(v) = &mut self.vtk {
            v.flush().map_err(named("vtk/ (particles)"))?;
        }
        if let Some(v) = &mut self.fluid_vtk {
            v.flush().map_err(named("vtk/ (fluid)"))?;
        }
        Ok(())
    }
}

impl Observer for Files {
    fn output(&mut self, f: &Frame) -> Result<Control, RunError> {
        self.write(f).map_err(RunError::output(&self.dir))?;
        Ok(Control::Continue)
    }

    fn finish(&mut self, _summary: &mut Summary, _out: &Path) -> Result<(), RunError> {
        self.flush_vtk().map_err(RunError::output(&self.dir))
    }

    fn save(&mut self) -> Result<Option<Vec<u8>>, RunError> {
        // The checkpoint lists the frames: they must be on disk.
        self.flush_vtk().map_err(RunError::output(&self.dir))?;
        let io = RunError::output(&self.dir);
        let at = FilesState {
            trace: self.trace.synced_len().map_err(&io)?,
            energy: self.energy.synced_len().map_err(&io)?,
            probes: self
                .probes
                .as_mut()
                .map(|p| p.synced_len())
                .transpose()
                .map_err(&io)?,
            fluid: self
                .totals
                .as_mut()
                .map(|p| p.synced_len())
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
