//! What a run leaves in its folder. Every writer appends and flushes as the run goes, so a
//! killed run keeps what it computed.

pub mod csv;
pub mod fluid;
pub mod frame;
pub mod record;
pub mod summary;
pub mod vtk;

use std::fs;
use std::io::Write;
use std::path::Path;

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
