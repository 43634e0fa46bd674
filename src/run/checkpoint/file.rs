//! Checkpoint files on disk: `RUN/checkpoint/STEP.ckpt`, the newest two kept, with their
//! companions `STEP.*` (an engine's own restart files, [`companion`]).
//!
//! A file is a 24-byte header and a payload: the magic `BRIDGECK`, the format version
//! (u32 LE), the payload length (u64 LE) and the payload's CRC-32 (u32 LE). It is written to
//! a temporary file, synced, renamed into place and the folder synced, so a crash leaves
//! either the whole new file or none; a file whose length or checksum does not match (a
//! disk that lost the tail, a copy cut short) is skipped and the previous one used.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

const MAGIC: &[u8; 8] = b"BRIDGECK";
/// The payload's format; a checkpoint of another version is refused with a message.
/// 2: the pair slots in the column order of the lists, with `Lists::col_slot` (session 15).
/// 3: the pairs' touching flags of the force buffers no longer kept (zero between steps).
/// 4: the lists keep each pair's particles (`Lists::first`, `Lists::col_second`).
/// 5: and each wall candidate's (`Lists::wall_particle`).
/// 6: the fluid's pressure a sub-step earlier (`FluidState::p_previous`, session 19).
pub const VERSION: u32 = 6;
const HEADER: usize = 24;
/// Checkpoints kept in the folder (the newest, and the one before in case it is damaged).
pub const KEEP: usize = 2;

/// The folder of a run's checkpoints.
pub fn dir(run: &Path) -> PathBuf {
    run.join("checkpoint")
}

fn name(step: u64) -> String {
    format!("{step:012}.ckpt")
}

/// A companion of the checkpoint at `step` in the checkpoint folder `dir`: an engine's own
/// restart file or folder (`STEP.what`), removed with the checkpoint.
pub fn companion(dir: &Path, step: u64, what: &str) -> PathBuf {
    dir.join(format!("{step:012}.{what}"))
}

/// The step of a checkpoint folder entry named `STEP.anything` (a checkpoint or a
/// companion; None for other names).
fn step_of(name: &str) -> Option<u64> {
    let (step, _) = name.split_once('.')?;
    (step.len() == 12).then(|| step.parse().ok()).flatten()
}

/// Removes the companions whose checkpoint is not among `kept` (those of removed
/// checkpoints, and those of one that was never completed).
fn prune_companions(d: &Path, kept: &[u64]) {
    for e in fs::read_dir(d).into_iter().flatten().flatten() {
        let n = e.file_name().to_string_lossy().to_string();
        let stale = match step_of(&n) {
            Some(s) => !n.ends_with(".ckpt") && !kept.contains(&s),
            // What a killed run left half-written.
            None => n.starts_with(".writing."),
        };
        if stale {
            let p = e.path();
            let _ = if p.is_dir() {
                fs::remove_dir_all(&p)
            } else {
                fs::remove_file(&p)
            };
        }
    }
}

/// Writes the payload of the checkpoint at `step` atomically, then removes all but the
/// newest [`KEEP`].
pub fn write(run: &Path, step: u64, payload: &[u8]) -> std::io::Result<PathBuf> {
    let d = dir(run);
    fs::create_dir_all(&d)?;
    let tmp = d.join(".writing.tmp");
    let path = d.join(name(step));
    {
        let mut f = fs::File::create(&tmp)?;
        f.write_all(&header(payload))?;
        f.write_all(payload)?;
        f.sync_all()?;
    }
    fs::rename(&tmp, &path)?;
    // The rename itself is durable once the folder is synced.
    fs::File::open(&d)?.sync_all()?;
    let all = list(run)?;
    for (_, old) in all.iter().skip(KEEP) {
        let _ = fs::remove_file(old);
    }
    let kept: Vec<u64> = all.iter().take(KEEP).map(|x| x.0).collect();
    prune_companions(&d, &kept);
    Ok(path)
}

fn header(payload: &[u8]) -> [u8; HEADER] {
    let mut h = [0u8; HEADER];
    h[..8].copy_from_slice(MAGIC);
    h[8..12].copy_from_slice(&VERSION.to_le_bytes());
    h[12..20].copy_from_slice(&(payload.len() as u64).to_le_bytes());
    h[20..24].copy_from_slice(&crc32fast::hash(payload).to_le_bytes());
    h
}

/// The run's checkpoint files, newest (highest step) first.
pub fn list(run: &Path) -> std::io::Result<Vec<(u64, PathBuf)>> {
    let d = dir(run);
    if !d.is_dir() {
        return Ok(Vec::new());
    }
    let mut v: Vec<(u64, PathBuf)> = fs::read_dir(&d)?
        .filter_map(|e| e.ok())
        .filter_map(|e| {
            let p = e.path();
            let step = p
                .file_name()?
                .to_str()?
                .strip_suffix(".ckpt")?
                .parse()
                .ok()?;
            Some((step, p))
        })
        .collect();
    v.sort_by_key(|x| std::cmp::Reverse(x.0));
    Ok(v)
}

/// The payload of a checkpoint file, or why it is not a whole one.
pub fn read(path: &Path) -> Result<Vec<u8>, String> {
    let bytes = fs::read(path).map_err(|e| format!("cannot read: {e}"))?;
    if bytes.len() < HEADER || &bytes[..8] != MAGIC {
        return Err("not a bridge checkpoint (no header)".into());
    }
    let version = u32::from_le_bytes(bytes[8..12].try_into().expect("4 bytes"));
    if version != VERSION {
        return Err(format!(
            "checkpoint format {version}, this bridge reads format {VERSION} (written by \
             another version of bridge: resume it with that version, or run the scene again)"
        ));
    }
    let len = u64::from_le_bytes(bytes[12..20].try_into().expect("8 bytes"));
    let payload = &bytes[HEADER..];
    if payload.len() as u64 != len {
        return Err(format!(
            "written half-way: {} of {len} payload bytes",
            payload.len()
        ));
    }
    let crc = u32::from_le_bytes(bytes[20..24].try_into().expect("4 bytes"));
    if crc32fast::hash(payload) != crc {
        return Err("checksum mismatch (damaged)".into());
    }
    Ok(payload.to_vec())
}

/// The newest whole checkpoint of a run: its step, path and payload; the damaged ones
/// skipped are named in `skipped`.
pub fn newest(run: &Path, skipped: &mut Vec<String>) -> Option<(u64, PathBuf, Vec<u8>)> {
    for (step, path) in list(run).ok()? {
        match read(&path) {
            Ok(p) => return Some((step, path, p)),
            Err(e) => skipped.push(format!("{}: {e}", path.display())),
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cut_or_damaged_checkpoint_is_skipped_for_the_previous_one() {
        let d = tempfile::tempdir().unwrap();
        for step in [10u64, 20, 30] {
            write(d.path(), step, &vec![step as u8; 1000]).unwrap();
        }
        // The oldest is gone, two are kept.
        let l = list(d.path()).unwrap();
        assert_eq!(l.iter().map(|x| x.0).collect::<Vec<_>>(), vec![30, 20]);
        let p30 = l[0].1.clone();
        // Cut half-way: the length check finds it.
        let full = fs::read(&p30).unwrap();
        fs::write(&p30, &full[..full.len() / 2]).unwrap();
        let mut skipped = Vec::new();
        let (step, _, payload) = newest(d.path(), &mut skipped).unwrap();
        assert_eq!((step, payload), (20, vec![20u8; 1000]));
        assert!(skipped[0].contains("half-way"), "{skipped:?}");
        // One flipped bit at full length: the checksum finds it.
        let mut bad = full.clone();
        bad[HEADER + 7] ^= 1;
        fs::write(&p30, &bad).unwrap();
        let mut skipped = Vec::new();
        assert_eq!(newest(d.path(), &mut skipped).unwrap().0, 20);
        assert!(skipped[0].contains("checksum"), "{skipped:?}");
    }

    #[test]
    fn a_checkpoint_of_another_format_is_refused_with_both_formats_named() {
        let d = tempfile::tempdir().unwrap();
        let p = write(d.path(), 10, b"payload").unwrap();
        let mut bytes = fs::read(&p).unwrap();
        bytes[8..12].copy_from_slice(&(VERSION - 1).to_le_bytes());
        fs::write(&p, &bytes).unwrap();
        let e = read(&p).unwrap_err();
        let want = format!("format {}, this bridge reads format {VERSION}", VERSION - 1);
        assert!(e.contains(&want), "{e}");
        assert!(e.contains("another version of bridge"), "{e}");
    }

    #[test]
    fn companions_go_with_their_checkpoint() {
        let d = tempfile::tempdir().unwrap();
        let c = dir(d.path());
        for step in [10u64, 20, 30] {
            fs::create_dir_all(companion(&c, step, "openfoam")).unwrap();
            fs::write(companion(&c, step, "liggghts"), b"x").unwrap();
            write(d.path(), step, b"payload").unwrap();
        }
        // One never completed: its restart file, no checkpoint, and one cut half-way.
        fs::write(companion(&c, 40, "liggghts"), b"x").unwrap();
        fs::write(c.join(".writing.45.liggghts"), b"x").unwrap();
        write(d.path(), 50, b"payload").unwrap();
        let mut left: Vec<String> = fs::read_dir(&c)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
            .collect();
        left.sort();
        assert_eq!(
            left,
            [
                "000000000030.ckpt",
                "000000000030.liggghts",
                "000000000030.openfoam",
                "000000000050.ckpt"
            ]
        );
    }
}
