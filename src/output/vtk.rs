//! `vtk/`: one XML unstructured-grid file of particles (vertices) per output, and the
//! `particles.pvd` time index ParaView opens directly. The index is rewritten after every
//! frame, so it is valid even if the run is killed.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use vtkio::model::{
    Attribute, Attributes, ByteOrder, CellType, Cells, DataSet, UnstructuredGridPiece, Version,
    VertexNumbers, Vtk,
};

use super::frame::ParticlesView;
use super::vtk_writer::{Frame, FrameWriter, Job};

pub struct VtkSeries {
    dir: PathBuf,
    /// The frames written (time, file): a checkpoint keeps them, a resumed run goes on.
    pub frames: Vec<(f64, String)>,
    writer: FrameWriter,
}

impl VtkSeries {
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

    /// One frame; the force array only where the engine reports forces.
    pub fn write_frame(&mut self, time: f64, p: &ParticlesView) -> std::io::Result<()> {
        let n = p.len();
        let flat = |v: &[native_solver::Vec3]| -> Vec<f64> {
            v.iter().flat_map(|x| [x.x, x.y, x.z]).collect()
        };
        let mut point = vec![
            Attribute::scalars("id", 1).with_data(p.id.to_vec()),
            Attribute::scalars("diameter", 1)
                .with_data(p.radius.iter().map(|r| 2.0 * r).collect::<Vec<f64>>()),
            Attribute::scalars("material", 1)
                .with_data(p.material.iter().map(|&m| m as u32).collect::<Vec<u32>>()),
            Attribute::vectors("velocity").with_data(flat(p.vel)),
            Attribute::vectors("angular_velocity").with_data(flat(p.omega)),
        ];
        if let Some(f) = p.force {
            point.push(Attribute::vectors("force").with_data(flat(f)));
        }
        let piece = UnstructuredGridPiece {
            points: flat(p.pos).into(),
            cells: Cells {
                cell_verts: VertexNumbers::XML {
                    connectivity: (0..n as u64).collect(),
                    offsets: (1..=n as u64).collect(),
                },
                types: vec![CellType::Vertex; n],
            },
            data: Attributes {
                point,
                cell: vec![],
            },
        };
        let name = format!("particles_{:06}.vtu", self.frames.len());
        let vtk = Vtk {
            version: Version::new((1, 0)),
            title: format!("bridge particles t = {time}"),
            byte_order: ByteOrder::LittleEndian,
            data: DataSet::inline(piece),
            file_path: None,
        };
        let file = self.dir.join(&name);
        self.frames.push((time, name));
        self.writer.write(Job {
            frame: Frame::Vtk(vtk),
            file,
            index: self.dir.join("particles.pvd"),
            frames: self.frames.clone(),
        })
    }

    pub fn write_index(&self) -> std::io::Result<()> {
        write_pvd(&self.dir.join("particles.pvd"), &self.frames)
    }
}

/// A ParaView time index of `frames` (time, file name relative to the index).
pub fn write_pvd(path: &Path, frames: &[(f64, String)]) -> std::io::Result<()> {
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n",
    );
    for (t, f) in frames {
        let _ = writeln!(
            s,
            "    <DataSet timestep=\"{t}\" group=\"\" part=\"0\" file=\"{f}\"/>"
        );
    }
    s.push_str("  </Collection>\n</VTKFile>\n");
    super::write_atomic(path, s.as_bytes())
}
