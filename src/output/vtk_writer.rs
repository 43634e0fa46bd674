//! Writing VTK frames while the run goes on ([`super::background`]).
//!
//! Encoding a frame (vtkio's XML: base64 and escaping) cost about a seventh of a settling
//! run's CPU on the paper's mesh, all on the thread that steps the solver. On more than one
//! thread a [`FrameWriter`] hands each frame (the data already copied out of the solver)
//! to a thread of its own, which writes it and then the `.pvd` index, in order (as
//! OpenFOAM's threaded writing does). At most [`QUEUED`] frames wait. [`FrameWriter::flush`]
//! waits until every frame handed over is on disk (a checkpoint, the run's end); dropping
//! the writer (a run ended by an error) also waits for them.

use std::path::PathBuf;

use vtkio::model::Vtk;

use super::background::Background;
use super::vti::ImageFrame;

/// Frames that may wait for the writing thread.
const QUEUED: usize = 2;

/// What a frame holds: particles (vtkio's model) or the fluid's cells ([`ImageFrame`]).
pub enum Frame {
    Vtk(Vtk),
    Image(ImageFrame),
}

/// One frame to write: the file, then the index listing every frame so far.
pub struct Job {
    pub frame: Frame,
    pub file: PathBuf,
    pub index: PathBuf,
    pub frames: Vec<(f64, String)>,
}

impl Job {
    fn write(self) -> std::io::Result<()> {
        let name = self.file.display().to_string();
        match self.frame {
            Frame::Vtk(vtk) => vtk
                .export(&self.file)
                .map_err(|e| std::io::Error::other(format!("writing {name}: {e:?}")))?,
            Frame::Image(image) => image
                .write(&self.file)
                .map_err(|e| std::io::Error::other(format!("writing {name}: {e}")))?,
        }
        super::vtk::write_pvd(&self.index, &self.frames)
    }
}

/// Writes frames now (one thread) or on a thread of its own.
pub struct FrameWriter {
    writer: Background<()>,
}

impl FrameWriter {
    /// On a thread of its own when the run has more than one.
    pub fn new() -> Self {
        Self {
            writer: Background::new("vtk-writer", (), QUEUED),
        }
    }

    /// Writes `job`, now or on the writing thread; reports an earlier frame's failure.
    pub fn write(&mut self, job: Job) -> std::io::Result<()> {
        self.writer.run(Box::new(move |_: &mut ()| job.write()))
    }

    /// Waits until every frame handed over is written.
    pub fn flush(&mut self) -> std::io::Result<()> {
        self.writer.sync()
    }
}

impl Default for FrameWriter {
    fn default() -> Self {
        Self::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use vtkio::model::{ByteOrder, DataSet, Version};

    fn job(dir: &std::path::Path, k: usize) -> Job {
        let frames: Vec<(f64, String)> = (0..=k).map(|j| (j as f64, format!("f{j}.vtu"))).collect();
        Job {
            frame: Frame::Vtk(Vtk {
                version: Version::new((1, 0)),
                title: format!("frame {k}"),
                byte_order: ByteOrder::LittleEndian,
                data: DataSet::inline(vtkio::model::UnstructuredGridPiece {
                    points: vec![0.0f64, 0.0, k as f64].into(),
                    cells: vtkio::model::Cells {
                        cell_verts: vtkio::model::VertexNumbers::XML {
                            connectivity: vec![0],
                            offsets: vec![1],
                        },
                        types: vec![vtkio::model::CellType::Vertex],
                    },
                    data: vtkio::model::Attributes::new(),
                }),
                file_path: None,
            }),
            file: dir.join(format!("f{k}.vtu")),
            index: dir.join("all.pvd"),
            frames,
        }
    }

    #[test]
    fn every_frame_handed_over_is_on_disk_after_flush_and_after_drop() {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        pool.install(|| {
            let dir = tempfile::tempdir().unwrap();
            let mut w = FrameWriter::new();
            assert!(w.writer.threaded(), "two threads: a writing thread");
            for k in 0..5 {
                w.write(job(dir.path(), k)).unwrap();
            }
            w.flush().unwrap();
            assert!((0..5).all(|k| dir.path().join(format!("f{k}.vtu")).exists()));
            let index = std::fs::read_to_string(dir.path().join("all.pvd")).unwrap();
            assert!(index.contains("f4.vtu"), "the index lists the last frame");
            for k in 5..8 {
                w.write(job(dir.path(), k)).unwrap();
            }
            drop(w);
            assert!((5..8).all(|k| dir.path().join(format!("f{k}.vtu")).exists()));
        });
    }

    #[test]
    fn a_failed_write_is_reported_with_its_file() {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        pool.install(|| {
            let dir = tempfile::tempdir().unwrap();
            let gone = dir.path().join("missing-folder");
            let mut w = FrameWriter::new();
            w.write(job(&gone, 0)).unwrap();
            let e = w.flush().expect_err("the folder does not exist");
            assert!(e.to_string().contains("f0.vtu"), "{e}");
        });
    }
}
