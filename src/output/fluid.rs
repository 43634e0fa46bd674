//! Fluid outputs: `probes.csv` (one row per probe and output time), `fluid.csv` (fluid
//! totals and solver numbers per output), and `vtk/fluid_NNNNNN.vti` cell fields (U, p,
//! p_rgh, alpha, voidfraction) with the `fluid.pvd` time index for ParaView. The run and
//! `bridge replay` both write them through these writers, from [`FluidFrame`]s.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use native_solver::cfd::grid::Grid;
use native_solver::cfd::{FluidModel, FluidState};
use native_solver::coupling::exchange::CellFields;
use native_solver::Vec3;

use super::csv::opt;
use super::frame::{FluidFrame, FluidTotals};
use super::vti::{CellArray, ImageFrame};
use super::vtk_writer::{Frame, FrameWriter, Job};

pub const PROBES_HEADER: &str = "time,probe,ux,uy,uz,p,p_rgh,alpha,voidfraction";
pub const FLUID_HEADER: &str = "time,water_volume,kinetic_energy,max_speed,courant,substeps,pressure_iterations,pressure_residual,continuity_error,alpha_clipped,floored_cells,water_outflow";

/// A probe: its name and the cell it reads.
pub struct ProbeCell {
    pub name: String,
    pub cell: usize,
}

pub struct ProbeWriter {
    out: BufWriter<File>,
    probes: Vec<ProbeCell>,
}

/// The cells that probes at the given positions read.
pub fn probe_cells(g: &Grid, probes: &[(String, Vec3)]) -> Vec<ProbeCell> {
    probes
        .iter()
        .map(|(n, x)| ProbeCell {
            name: n.clone(),
            cell: g.idx(g.cell_of(x)),
        })
        .collect()
}

impl ProbeWriter {
    pub fn create(path: &Path, probes: Vec<ProbeCell>) -> std::io::Result<Self> {
        let mut out = BufWriter::new(File::create(path)?);
        writeln!(out, "{PROBES_HEADER}")?;
        out.flush()?;
        Ok(Self { out, probes })
    }

    /// Continues `path` at `len` bytes (a resumed run).
    pub fn resume(path: &Path, probes: Vec<ProbeCell>, len: u64) -> std::io::Result<Self> {
        let out = BufWriter::new(super::reopen_at(path, len)?);
        Ok(Self { out, probes })
    }

    /// The file's synced length (a checkpoint).
    pub fn synced_len(&mut self) -> std::io::Result<u64> {
        super::synced_len(&mut self.out)
    }

    pub fn append(&mut self, time: f64, fl: &FluidFrame) -> std::io::Result<()> {
        let Some((f, eps)) = fl.cells else {
            return Ok(());
        };
        for p in &self.probes {
            let u = f.u[p.cell];
            writeln!(
                self.out,
                "{},{},{},{},{},{},{},{},{}",
                time,
                p.name,
                u.x,
                u.y,
                u.z,
                f.p[p.cell],
                f.p_rgh[p.cell],
                f.alpha[p.cell],
                eps[p.cell]
            )?;
        }
        self.out.flush()
    }
}

pub struct FluidWriter {
    out: BufWriter<File>,
}

impl FluidWriter {
    pub fn create(path: &Path) -> std::io::Result<Self> {
        let mut out = BufWriter::new(File::create(path)?);
        writeln!(out, "{FLUID_HEADER}")?;
        out.flush()?;
        Ok(Self { out })
    }

    /// Continues `path` at `len` bytes (a resumed run).
    pub fn resume(path: &Path, len: u64) -> std::io::Result<Self> {
        Ok(Self {
            out: BufWriter::new(super::reopen_at(path, len)?),
        })
    }

    /// The file's synced length (a checkpoint).
    pub fn synced_len(&mut self) -> std::io::Result<u64> {
        super::synced_len(&mut self.out)
    }

    /// One row; the solver figures an engine does not report are empty.
    pub fn append(&mut self, time: f64, t: &FluidTotals) -> std::io::Result<()> {
        writeln!(
            self.out,
            "{},{},{},{},{},{},{},{},{},{},{},{}",
            time,
            t.water_volume,
            opt(t.kinetic_energy),
            t.max_speed,
            opt(t.courant),
            opt(t.substeps),
            opt(t.pressure_iterations),
            opt(t.pressure_residual),
            opt(t.continuity_error),
            opt(t.alpha_clipped),
            t.floored_cells,
            opt(t.water_outflow)
        )?;
        self.out.flush()
    }
}

pub struct FluidVtk {
    dir: PathBuf,
    /// The frames written (time, file): a checkpoint keeps them, a resumed run goes on.
    pub frames: Vec<(f64, String)>,
    writer: FrameWriter,
}

impl FluidVtk {
    pub fn create(run_dir: &Path) -> std::io::Result<Self> {
        let dir = run_dir.join("vtk");
        std::fs::create_dir_all(&dir)?;
        Ok(Self {
            dir,
            frames: Vec::new(),
            writer: FrameWriter::new(),
        })
    }

    /// Waits until every frame is on disk ([`FrameWriter::flush`]).
    pub fn flush(&mut self) -> std::io::Result<()> {
        self.writer.flush()
    }

    pub fn write_frame(&mut self, time: f64, fl: &FluidFrame) -> std::io::Result<()> {
        let g = fl.grid;
        let Some((f, eps)) = fl.cells else {
            return Ok(());
        };
        let u: Vec<f64> = f.u.iter().flat_map(|v| [v.x, v.y, v.z]).collect();
        let array = |name: &'static str, components: usize, values: Vec<f64>| CellArray {
            name,
            components,
            values,
        };
        let image = ImageFrame {
            n: g.n,
            origin: [g.origin.x, g.origin.y, g.origin.z],
            spacing: g.h,
            scalars: "p",
            vectors: "U",
            arrays: vec![
                array("U", 3, u),
                array("p", 1, f.p.clone()),
                array("p_rgh", 1, f.p_rgh.clone()),
                array("alpha", 1, f.alpha.clone()),
                array("voidfraction", 1, eps.to_vec()),
            ],
        };
        let name = format!("fluid_{:06}.vti", self.frames.len());
        let file = self.dir.join(&name);
        self.frames.push((time, name));
        self.writer.write(Job {
            frame: Frame::Image(image),
            file,
            index: self.dir.join("fluid.pvd"),
            frames: self.frames.clone(),
        })
    }
}

/// The native fluid's cell-centred fields.
pub fn native_cells(model: &FluidModel, s: &FluidState) -> CellFields {
    let n = model.grid.cells();
    CellFields {
        u: s.cell_velocities(&model.grid),
        p: s.p.clone(),
        p_rgh: (0..n).map(|c| s.p_rgh(model, c)).collect(),
        alpha: (0..n).map(|c| s.alpha_at(c)).collect(),
    }
}

/// The totals of the native fluid (fluid.csv, /output/fluid).
pub fn native_totals(model: &FluidModel, s: &FluidState, floored: usize) -> FluidTotals {
    let l = &s.last;
    FluidTotals {
        water_volume: s.water_volume(model),
        kinetic_energy: Some(s.kinetic_energy(model)),
        max_speed: s.max_speed(model),
        courant: Some(l.courant),
        substeps: Some(l.substeps),
        pressure_iterations: Some(l.pressure_iterations_total),
        pressure_residual: Some(l.pressure.relative_residual),
        continuity_error: Some(l.continuity_error),
        alpha_clipped: Some(l.alpha_clipped),
        floored_cells: floored,
        water_outflow: Some(s.water_outflow),
    }
}

/// Totals computed from cell fields an engine hands back (the external fluid): the water
/// volume sum(eps alpha V), the kinetic energy sum(1/2 rho eps |U|^2 V) with the mixture
/// density of each cell, and the largest cell speed; the solver's own figures are unknown.
pub fn totals_of_cells(
    model: &FluidModel,
    f: &CellFields,
    eps: &[f64],
    floored: usize,
) -> FluidTotals {
    let v = model.grid.cell_volume();
    let mut t = FluidTotals {
        floored_cells: floored,
        ..Default::default()
    };
    let mut kinetic = 0.0;
    for ((u, &a), &e) in f.u.iter().zip(&f.alpha).zip(eps) {
        let (rho, _) = model.mixture(a);
        t.water_volume += e * a * v;
        kinetic += 0.5 * rho * e * u.norm_squared() * v;
        t.max_speed = t.max_speed.max(u.norm());
    }
    t.kinetic_energy = Some(kinetic);
    t
}
