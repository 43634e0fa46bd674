//! What a run leaves in its folder. Every writer appends and flushes as the run goes, so a
//! killed run keeps what it computed.

pub mod background;
pub mod csv;
pub mod fluid;
pub mod frame;
pub mod record;
pub mod state;
pub mod summary;
pub mod vti;
pub mod vtk;
pub mod vtk_writer;

use std::fs;
use std::io::Write;
use std::path::Path;

/// Opens an output file that a resumed run continues: cut back to `len` bytes (what the
/// checkpoint saw), positioned at its end. A file shorter than that lost rows the
/// checkpoint counted: an error.
pub fn reopen_at(path: &Path, len: u64) -> std::io::Result<fs::File> {
    use std::io::{Seek, SeekFrom};
    let mut f = fs::OpenOptions::new().read(true).write(true).open(path)?;
    let have = f.metadata()?.len();
    if have < len {
        return Err(std::io::Error::other(format!(
            "{} has {have} bytes, fewer than the {len} of the checkpoint",
            path.display()
        )));
    }
    f.set_len(len)?;
    f.seek(SeekFrom::End(0))?;
    Ok(f)
}

/// The length of an appended output after flushing it, synced to disk: what a checkpoint
/// records.
pub fn synced_len(w: &mut std::io::BufWriter<fs::File>) -> std::io::Result<u64> {
    w.flush()?;
    w.get_ref().sync_data()?;
    Ok(w.get_ref().metadata()?.len())
}

/// Writes `path` through a temporary file and a rename: readers never see half a file.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let tmp = path.with_extension("tmp");
    {
        let mut f = fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_data()?;
    }
    fs::rename(tmp, path)
}
