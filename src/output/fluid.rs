//! Fluid outputs: `probes.csv` (one row per probe and output time), `fluid.csv` (fluid
//! totals and solver numbers per output), and `vtk/fluid_NNNNNN.vti` cell fields (U, p,
//! p_rgh, alpha, voidfraction) with the `fluid.pvd` time index for ParaView.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use vtkio::model::{
    Attribute, Attributes, ByteOrder, DataSet, Extent, ImageDataPiece, Piece, Version, Vtk,
};

use native_solver::cfd::{FluidModel, FluidState};
use native_solver::coupling::exchange::CellFields;
use native_solver::Vec3;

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

impl ProbeWriter {
    pub fn create(
        path: &Path,
        model: &FluidModel,
        probes: &[(String, Vec3)],
    ) -> std::io::Result<Self> {
        let mut out = BufWriter::new(File::create(path)?);
        writeln!(out, "{PROBES_HEADER}")?;
        out.flush()?;
        let g = &model.grid;
        Ok(Self {
            out,
            probes: probes
                .iter()
                .map(|(n, x)| ProbeCell {
                    name: n.clone(),
                    cell: g.idx(g.cell_of(x)),
                })
                .collect(),
        })
    }

    pub fn append(&mut self, time: f64, f: &CellFields, eps: &[f64]) -> std::io::Result<()> {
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

    pub fn append(
        &mut self,
        time: f64,
        model: &FluidModel,
        s: &FluidState,
        floored: usize,
    ) -> std::io::Result<()> {
        let l = &s.last;
        writeln!(
            self.out,
            "{},{},{},{},{},{},{},{},{},{},{},{}",
            time,
            s.water_volume(model),
            s.kinetic_energy(model),
            s.max_speed(model),
            l.courant,
            l.substeps,
            l.pressure_iterations_total,
            l.pressure.relative_residual,
            l.continuity_error,
            l.alpha_clipped,
            floored,
            s.water_outflow
        )?;
        self.out.flush()
    }
}

pub struct FluidVtk {
    dir: PathBuf,
    frames: Vec<(f64, String)>,
}

impl FluidVtk {
    pub fn create(run_dir: &Path) -> std::io::Result<Self> {
        let dir = run_dir.join("vtk");
        std::fs::create_dir_all(&dir)?;
        Ok(Self {
            dir,
            frames: Vec::new(),
        })
    }

    pub fn write_frame(
        &mut self,
        time: f64,
        model: &FluidModel,
        f: &CellFields,
        eps: &[f64],
    ) -> std::io::Result<()> {
        let g = &model.grid;
        let u: Vec<f64> = f.u.iter().flat_map(|v| [v.x, v.y, v.z]).collect();
        let p_rgh = f.p_rgh.clone();
        let alpha = f.alpha.clone();
        let extent = Extent::Ranges([0..=g.n[0] as i32, 0..=g.n[1] as i32, 0..=g.n[2] as i32]);
        let piece = ImageDataPiece {
            extent: extent.clone(),
            data: Attributes {
                point: vec![],
                cell: vec![
                    Attribute::vectors("U").with_data(u),
                    Attribute::scalars("p", 1).with_data(f.p.clone()),
                    Attribute::scalars("p_rgh", 1).with_data(p_rgh),
                    Attribute::scalars("alpha", 1).with_data(alpha),
                    Attribute::scalars("voidfraction", 1).with_data(eps.to_vec()),
                ],
            },
        };
        let name = format!("fluid_{:06}.vti", self.frames.len());
        let vtk = Vtk {
            version: Version::new((1, 0)),
            title: format!("bridge fluid t = {time}"),
            byte_order: ByteOrder::LittleEndian,
            data: DataSet::ImageData {
                extent,
                origin: [g.origin.x as f32, g.origin.y as f32, g.origin.z as f32],
                spacing: [g.h[0] as f32, g.h[1] as f32, g.h[2] as f32],
                meta: None,
                pieces: vec![Piece::Inline(Box::new(piece))],
            },
            file_path: None,
        };
        vtk.export(self.dir.join(&name))
            .map_err(|e| std::io::Error::other(format!("writing {name}: {e:?}")))?;
        self.frames.push((time, name));
        super::vtk::write_pvd(&self.dir.join("fluid.pvd"), &self.frames)
    }
}

/// The native fluid's cell-centred fields.
pub fn native_cells(model: &FluidModel, s: &FluidState) -> CellFields {
    let n = model.grid.cells();
    CellFields {
        u: (0..n).map(|c| s.cell_velocity(&model.grid, c)).collect(),
        p: s.p.clone(),
        p_rgh: (0..n).map(|c| s.p_rgh(model, c)).collect(),
        alpha: (0..n).map(|c| s.alpha_at(c)).collect(),
    }
}
