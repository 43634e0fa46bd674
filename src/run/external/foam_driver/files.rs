//! The files of the exchange with bridgeInterFoam (openfoam-case-templates/PROTOCOL.md):
//! raw native-endian float64 fields, one per field or one per rank's cells when decomposed,
//! and the two FIFOs. A child of [`super`], the driver.

use std::path::{Path, PathBuf};

use native_solver::Vec3;

use super::super::error::EngineError;
use super::super::mpi::Decomposition;

pub(super) fn write_f64(path: &Path, values: impl Iterator<Item = f64>) -> std::io::Result<()> {
    let mut bytes = Vec::new();
    for v in values {
        bytes.extend_from_slice(&v.to_ne_bytes());
    }
    let tmp = path.with_extension("tmp");
    std::fs::write(&tmp, &bytes)?;
    std::fs::rename(tmp, path)
}

pub(super) fn read_f64(path: &Path, n: usize) -> Result<Vec<f64>, EngineError> {
    let bytes = std::fs::read(path).map_err(EngineError::file(path))?;
    if bytes.len() != 8 * n {
        return Err(EngineError::FieldSize {
            path: path.to_path_buf(),
            got: bytes.len(),
            expected: 8 * n,
        });
    }
    Ok(bytes
        .chunks_exact(8)
        .map(|c| f64::from_ne_bytes(c.try_into().expect("8 bytes")))
        .collect())
}

/// Writes a global field of `width` values per cell into `exchange`: one file, or each rank's
/// part into its processor folder.
pub(super) fn put(
    exchange: &Path,
    decomposition: Option<&Decomposition>,
    name: &str,
    global: &[f64],
    width: usize,
) -> std::io::Result<()> {
    let Some(d) = decomposition else {
        return write_f64(&exchange.join(name), global.iter().copied());
    };
    for (r, part) in d.scatter(global, width).into_iter().enumerate() {
        let dir = exchange.join(format!("processor{r}"));
        std::fs::create_dir_all(&dir)?;
        write_f64(&dir.join(name), part.into_iter())?;
    }
    Ok(())
}

pub(super) fn flat(v: &[Vec3]) -> Vec<f64> {
    v.iter().flat_map(|x| [x.x, x.y, x.z]).collect()
}

/// The exchange folder with both FIFOs made afresh.
pub(super) fn make_fifos(case: &Path) -> Result<PathBuf, EngineError> {
    let exchange = case.join("exchange");
    std::fs::create_dir_all(&exchange).map_err(EngineError::file(&exchange))?;
    for fifo in ["to_foam", "from_foam"] {
        let p = exchange.join(fifo);
        let _ = std::fs::remove_file(&p);
        nix::unistd::mkfifo(&p, nix::sys::stat::Mode::S_IRWXU)
            .map_err(|source| EngineError::Fifo { path: p, source })?;
    }
    Ok(exchange)
}
