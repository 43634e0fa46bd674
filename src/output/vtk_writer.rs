//! Writing VTK frames while the run goes on.
//!
//! Encoding a frame (vtkio's XML: base64 and escaping) cost about a seventh of a settling
//! run's CPU on the paper's mesh, all on the thread that steps the solver. On more than one
//! thread a [`FrameWriter`] hands each frame (the data already copied out of the solver)
//! to a thread of its own, which writes it and then the `.pvd` index, in order, so the
//! solver goes on stepping meanwhile (as OpenFOAM's threaded writing does). At most
//! [`QUEUED`] frames wait; the solver waits beyond that. On one thread, frames are written
//! at once, as before.
//!
//! Nothing is lost: [`FrameWriter::flush`] waits until every frame handed over is on disk
//! (a checkpoint calls it before recording the frames, and the run's end), and dropping
//! the writer (a run ended by an error) also waits for them. A failed write is reported,
//! with the file it was writing, by the next call.

use std::path::PathBuf;
use std::sync::mpsc::{sync_channel, Receiver, SyncSender};
use std::thread::JoinHandle;

use vtkio::model::Vtk;

/// Frames that may wait for the writing thread.
const QUEUED: usize = 2;

/// One frame to write: the file, then the index listing every frame so far.
pub struct Job {
    pub vtk: Vtk,
    pub file: PathBuf,
    pub index: PathBuf,
    pub frames: Vec<(f64, String)>,
}

impl Job {
    fn write(self) -> std::io::Result<()> {
        let name = self.file.display().to_string();
        self.vtk
            .export(&self.file)
            .map_err(|e| std::io::Error::other(format!("writing {name}: {e:?}")))?;
        super::vtk::write_pvd(&self.index, &self.frames)
    }
}

enum Message {
    Frame(Box<Job>),
    /// Answered once every frame before it is written.
    Flush(SyncSender<()>),
}

struct Thread {
    tx: SyncSender<Message>,
    /// The first failure, reported by the next call.
    failed: Receiver<std::io::Error>,
    handle: JoinHandle<()>,
}

/// Writes frames now (one thread) or on a thread of its own.
pub struct FrameWriter {
    thread: Option<Thread>,
}

fn serve(rx: Receiver<Message>, failed: SyncSender<std::io::Error>) {
    let mut ok = true;
    for m in rx {
        match m {
            Message::Frame(job) if ok => {
                if let Err(e) = job.write() {
                    ok = false;
                    let _ = failed.try_send(e);
                }
            }
            Message::Frame(_) => {}
            Message::Flush(done) => {
                let _ = done.send(());
            }
        }
    }
}

impl FrameWriter {
    /// On a thread of its own when the run has more than one.
    pub fn new() -> Self {
        if rayon::current_num_threads() <= 1 {
            return Self { thread: None };
        }
        let (tx, rx) = sync_channel(QUEUED);
        let (fail_tx, failed) = sync_channel(1);
        let handle = std::thread::Builder::new()
            .name("vtk-writer".into())
            .spawn(move || serve(rx, fail_tx));
        match handle {
            Ok(handle) => Self {
                thread: Some(Thread { tx, failed, handle }),
            },
            // No thread to be had: write at once.
            Err(_) => Self { thread: None },
        }
    }

    fn failure(&self) -> std::io::Result<()> {
        match self.thread.as_ref().map(|t| t.failed.try_recv()) {
            Some(Ok(e)) => Err(e),
            _ => Ok(()),
        }
    }

    /// Writes `job`, now or on the writing thread.
    pub fn write(&mut self, job: Job) -> std::io::Result<()> {
        self.failure()?;
        match &self.thread {
            None => job.write(),
            Some(t) => {
                t.tx.send(Message::Frame(Box::new(job)))
                    .map_err(|_| std::io::Error::other("the VTK writing thread stopped"))
            }
        }
    }

    /// Waits until every frame handed over is written.
    pub fn flush(&mut self) -> std::io::Result<()> {
        if let Some(t) = &self.thread {
            let (done, wait) = sync_channel(1);
            if t.tx.send(Message::Flush(done)).is_ok() {
                let _ = wait.recv();
            }
        }
        self.failure()
    }
}

impl Default for FrameWriter {
    fn default() -> Self {
        Self::new()
    }
}

impl Drop for FrameWriter {
    /// Waits for the frames handed over (a run ended by an error keeps them).
    fn drop(&mut self) {
        if let Some(Thread { tx, handle, .. }) = self.thread.take() {
            drop(tx);
            let _ = handle.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use vtkio::model::{ByteOrder, DataSet, Version};

    fn job(dir: &std::path::Path, k: usize) -> Job {
        let frames: Vec<(f64, String)> = (0..=k).map(|j| (j as f64, format!("f{j}.vtu"))).collect();
        Job {
            vtk: Vtk {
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
            },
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
            assert!(w.thread.is_some(), "two threads: a writing thread");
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
