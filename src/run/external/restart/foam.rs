//! The OpenFOAM side of an external checkpoint: the case's time folders saved into the
//! checkpoint folder and put back, serial or decomposed (each rank's `processorN/TIME`
//! too), and the case set to start from the kept time ([`super`] has the whole picture).

use std::path::{Path, PathBuf};

use super::{companion, io_error, RestartError, OPENFOAM};
use crate::run::error::RunError;

/// The sub-folders of `dir` (none if it cannot be read): (name, path).
fn folders(dir: &Path) -> impl Iterator<Item = (String, PathBuf)> {
    std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .filter(|e| e.path().is_dir())
        .map(|e| (e.file_name().to_string_lossy().to_string(), e.path()))
}

/// The case's time folders (numeric names), by time.
fn times(case: &Path) -> Vec<(f64, String)> {
    let mut t: Vec<(f64, String)> = folders(case)
        .filter_map(|(n, _)| n.parse::<f64>().ok().map(|v| (v, n)))
        .collect();
    t.sort_by(|a, b| a.0.total_cmp(&b.0));
    t
}

/// The newest time folder of the case.
pub fn latest_time(case: &Path) -> Result<String, RunError> {
    times(case)
        .pop()
        .map(|t| t.1)
        .ok_or_else(|| RunError::Engine(RestartError::NoTimeFolder(case.to_path_buf()).into()))
}

/// Copies the folder `from` to `to`, leaving out the sub-folders named as `skip` says.
fn copy_dir(from: &Path, to: &Path, skip: fn(&str) -> bool) -> std::io::Result<()> {
    std::fs::create_dir_all(to)?;
    for e in std::fs::read_dir(from)? {
        let e = e?;
        let (p, q) = (e.path(), to.join(e.file_name()));
        if p.is_dir() {
            if !skip(&e.file_name().to_string_lossy()) {
                copy_dir(&p, &q, |_| false)?;
            }
        } else {
            std::fs::copy(&p, &q)?;
        }
    }
    Ok(())
}

/// `processorN` (a decomposed case's rank folder).
fn is_processor(name: &str) -> bool {
    name.strip_prefix("processor")
        .is_some_and(|n| !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()))
}

/// The `processorN` folders in `dir`, by N.
fn processors(dir: &Path) -> Vec<(usize, PathBuf)> {
    let mut p: Vec<(usize, PathBuf)> = folders(dir)
        .filter_map(|(n, path)| {
            let k = n.strip_prefix("processor")?.parse().ok()?;
            is_processor(&n).then_some((k, path))
        })
        .collect();
    p.sort();
    p
}

/// Copies the case's time folder `name` into the checkpoint folder as `STEP.openfoam`, and
/// of a decomposed case each rank's `processorN/name` into its `processorN`.
pub fn save_time_folder(case: &Path, dir: &Path, step: u64, name: &str) -> Result<(), RunError> {
    let tmp = dir.join(format!(".writing.{step}.openfoam"));
    let to = companion(dir, step, OPENFOAM);
    let _ = std::fs::remove_dir_all(&tmp);
    copy_dir(&case.join(name), &tmp, is_processor).map_err(io_error(&tmp))?;
    for (k, p) in processors(case)
        .into_iter()
        .filter(|p| p.1.join(name).is_dir())
    {
        let q = tmp.join(format!("processor{k}"));
        copy_dir(&p.join(name), &q, |_| false).map_err(io_error(&q))?;
    }
    let _ = std::fs::remove_dir_all(&to);
    std::fs::rename(&tmp, &to).map_err(io_error(&to))
}

/// Leaves in `dir` (a case or one rank's folder) only the time folders "0" and `keep`, and
/// gives `keep` the files only "0" has.
fn keep_only(dir: &Path, keep: &str) -> Result<(), RunError> {
    for (_, n) in times(dir) {
        if n != "0" && n != keep {
            let p = dir.join(&n);
            std::fs::remove_dir_all(&p).map_err(io_error(&p))?;
        }
    }
    let (initial, kept) = (dir.join("0"), dir.join(keep));
    // A rank's folder without `keep`: a serial run's leftover or one decomposed later.
    if !kept.is_dir() {
        return Ok(());
    }
    let Ok(files) = std::fs::read_dir(&initial) else {
        return Ok(()); // a rank decomposed at `keep` only (decomposePar -time)
    };
    for e in files.flatten() {
        let to = kept.join(e.file_name());
        if e.path().is_file() && !to.exists() {
            std::fs::copy(e.path(), &to).map_err(io_error(&to))?;
        }
    }
    Ok(())
}

/// Leaves in the case, and in each rank's folder of a decomposed one, only the time folders
/// "0" and `keep`, and makes the solver start from the latest (`keep`). The coupling
/// inputs the solver reads from its exchange files at every step (Ksl, Us, fExp: not
/// written to time folders) come from "0".
pub fn start_from(case: &Path, keep: &str) -> Result<(), RunError> {
    keep_only(case, keep)?;
    for (_, p) in processors(case) {
        keep_only(&p, keep)?;
    }
    let dict = case.join("system/controlDict");
    let text = std::fs::read_to_string(&dict).map_err(io_error(&dict))?;
    let text: Vec<String> = text
        .lines()
        .map(|l| {
            if l.trim_start().starts_with("startFrom") {
                "startFrom       latestTime;".to_string()
            } else {
                l.to_string()
            }
        })
        .collect();
    std::fs::write(&dict, text.join("\n") + "\n").map_err(io_error(&dict))
}

/// How a resumed case gets the checkpoint's time on `ranks` fluid ranks.
#[derive(Debug, PartialEq, Eq)]
pub enum Restored {
    /// Serial, or each rank's own files put back (the same count of ranks).
    Ready,
    /// Decomposed on another count (or none) of ranks: `decomposePar -fields -time` the
    /// reconstructed time into the case's (already decomposed) rank folders.
    Decompose,
}

/// Puts the checkpoint's time folder back into the case as `name`, and on `ranks` > 1 each
/// rank's folder when the checkpoint has as many (a case decomposed for `ranks`).
pub fn restore_time_folder(
    case: &Path,
    dir: &Path,
    step: u64,
    name: &str,
    ranks: usize,
) -> Result<Restored, RunError> {
    let from = companion(dir, step, OPENFOAM);
    if !from.is_dir() {
        return Err(RunError::Unsupported(format!(
            "the checkpoint of step {step} lacks its OpenFOAM time folder {}",
            from.display()
        )));
    }
    let to = case.join(name);
    let _ = std::fs::remove_dir_all(&to);
    copy_dir(&from, &to, is_processor).map_err(io_error(&to))?;
    let saved = processors(&from);
    let restored = match ranks {
        0 | 1 => {
            // A serial resume of a decomposed run: the ranks' folders are not its own.
            for (_, p) in processors(case) {
                std::fs::remove_dir_all(&p).map_err(io_error(&p))?;
            }
            Restored::Ready
        }
        n if saved.len() == n && saved.iter().enumerate().all(|(k, p)| p.0 == k) => {
            for (k, p) in saved {
                let q = case.join(format!("processor{k}")).join(name);
                let _ = std::fs::remove_dir_all(&q);
                copy_dir(&p, &q, |_| false).map_err(io_error(&q))?;
            }
            Restored::Ready
        }
        _ => Restored::Decompose,
    };
    start_from(case, name)?;
    Ok(restored)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_case_keeps_the_initial_and_the_restored_time_only() {
        let d = tempfile::tempdir().unwrap();
        let case = d.path().join("case");
        for t in ["0", "0.001", "0.0125", "0.02"] {
            std::fs::create_dir_all(case.join(t).join("uniform")).unwrap();
            std::fs::write(case.join(t).join("U"), t).unwrap();
        }
        std::fs::create_dir_all(case.join("system")).unwrap();
        std::fs::write(
            case.join("system/controlDict"),
            "application x;\nstartFrom       startTime;\nstartTime 0;\n",
        )
        .unwrap();
        assert_eq!(latest_time(&case).unwrap(), "0.02");
        let ck = d.path().join("checkpoint");
        std::fs::create_dir_all(&ck).unwrap();
        save_time_folder(&case, &ck, 500, "0.0125").unwrap();
        assert_eq!(
            restore_time_folder(&case, &ck, 500, "0.0125", 1).unwrap(),
            Restored::Ready
        );
        let left: Vec<String> = times(&case).into_iter().map(|t| t.1).collect();
        assert_eq!(left, ["0", "0.0125"]);
        // A field only "0" has comes along (Ksl, Us, fExp in a real case).
        std::fs::write(case.join("0/Ksl"), "ksl").unwrap();
        start_from(&case, "0.0125").unwrap();
        assert_eq!(
            std::fs::read_to_string(case.join("0.0125/Ksl")).unwrap(),
            "ksl"
        );
        assert_eq!(
            std::fs::read_to_string(case.join("0.0125/U")).unwrap(),
            "0.0125"
        );
        let dict = std::fs::read_to_string(case.join("system/controlDict")).unwrap();
        assert!(dict.contains("startFrom       latestTime;\nstartTime 0;"));
        assert!(restore_time_folder(&case, &ck, 600, "0.02", 1).is_err());
    }

    #[test]
    fn a_decomposed_case_keeps_each_ranks_time_and_another_count_decomposes_again() {
        let d = tempfile::tempdir().unwrap();
        let case = d.path().join("case");
        for r in ["", "processor0/", "processor1/"] {
            for t in ["0", "0.001", "0.002"] {
                std::fs::create_dir_all(case.join(format!("{r}{t}"))).unwrap();
                std::fs::write(case.join(format!("{r}{t}/U")), format!("{r}{t}")).unwrap();
            }
            std::fs::write(case.join(format!("{r}0/Ksl")), "ksl").unwrap();
        }
        std::fs::create_dir_all(case.join("system")).unwrap();
        std::fs::write(case.join("system/controlDict"), "startFrom startTime;\n").unwrap();
        assert!(is_processor("processor12") && !is_processor("processor") && !is_processor("p1"));
        let ck = d.path().join("checkpoint");
        std::fs::create_dir_all(&ck).unwrap();
        save_time_folder(&case, &ck, 200, "0.002").unwrap();
        let saved = companion(&ck, 200, OPENFOAM);
        assert_eq!(processors(&saved).len(), 2);
        assert!(!saved.join("processor0/processor0").exists());
        // The run goes on: each rank keeps "0" and the restored time, with 0's Ksl.
        start_from(&case, "0.002").unwrap();
        for r in ["processor0", "processor1"] {
            let left: Vec<String> = times(&case.join(r)).into_iter().map(|t| t.1).collect();
            assert_eq!(left, ["0", "0.002"], "{r}");
            assert!(case.join(r).join("0.002/Ksl").is_file());
        }
        // A resume on 2 ranks puts each rank's own files back; on 3 it decomposes again.
        std::fs::remove_dir_all(case.join("processor1/0.002")).unwrap();
        let r = restore_time_folder(&case, &ck, 200, "0.002", 2).unwrap();
        assert_eq!(r, Restored::Ready);
        let u = std::fs::read_to_string(case.join("processor1/0.002/U")).unwrap();
        assert_eq!(u, "processor1/0.002");
        assert!(!case.join("0.002/processor0").exists());
        let r = restore_time_folder(&case, &ck, 200, "0.002", 3).unwrap();
        assert_eq!(r, Restored::Decompose);
    }
}
