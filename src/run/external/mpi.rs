//! The engines on MPI: how many ranks each gets (`--np`, `--np-dem`, `--np-cfd`, `--hostfile`),
//! the `mpirun` command line, the processor grids chosen from the domain's shape, and the
//! OpenFOAM decomposition as bridge sees it (which global cell each rank's local cell is).
//!
//! One rank is the serial run of before: no `mpirun`, no `processors` line, no
//! decomposeParDict, so a serial run's inputs stay byte for byte what they were.
//!
//! Open MPI's idle ranks poll: while LIGGGHTS works, bridgeInterFoam's non-master ranks wait
//! in a broadcast, and the other way round. `mpi_yield_when_idle` makes them yield the core
//! and `--bind-to none` lets the kernel move them, so two engines of N ranks each share N
//! cores instead of spinning against each other.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde::{Deserialize, Serialize};

use super::error::{AddressingError, EngineError};

/// Ranks per engine and the hosts they run on (saved with a checkpoint, for its resume).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Ranks {
    /// LIGGGHTS ranks.
    pub dem: usize,
    /// bridgeInterFoam ranks (subdomains of decomposePar).
    pub cfd: usize,
    /// `mpirun --hostfile`: the run folder must then be on a file system every host shares.
    pub hostfile: Option<PathBuf>,
}

impl Default for Ranks {
    fn default() -> Self {
        Self {
            dem: 1,
            cfd: 1,
            hostfile: None,
        }
    }
}

/// `mpirun`: `$BRIDGE_MPIRUN` if set, else the first on PATH.
pub fn find_mpirun() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("BRIDGE_MPIRUN") {
        let p = PathBuf::from(p);
        return p.is_file().then_some(p);
    }
    super::liggghts::find_on_path("mpirun")
}

/// The most ranks `mpirun` starts here without a hostfile: Open MPI's slots default to the
/// processor cores (hardware threads are not counted).
pub fn largest_local_np() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// The command that runs `exe` on `n` ranks: `exe` itself for one rank, else `mpirun` with
/// the host file, the environment variables `env` exported to every rank (`-x`), and the
/// polling settings of the module doc.
pub fn command(exe: &Path, n: usize, hostfile: Option<&Path>, env: &[&str]) -> Command {
    if n <= 1 {
        return Command::new(exe);
    }
    let mpirun = find_mpirun().unwrap_or_else(|| PathBuf::from("mpirun"));
    let mut c = Command::new(mpirun);
    if nix::unistd::geteuid().is_root() {
        c.arg("--allow-run-as-root");
    }
    c.args(["-np", &n.to_string(), "--bind-to", "none"]);
    c.args(["--mca", "mpi_yield_when_idle", "1"]);
    if let Some(h) = hostfile {
        c.arg("--hostfile").arg(h);
    }
    for v in env {
        c.args(["-x", v]);
    }
    c.arg(exe);
    c
}

/// The processor grid (a, b, c), a*b*c = `n`, that cuts the fewest faces of a box of `cells`
/// (cells, or lengths for a particle box) with at most `max[d]` parts along d. Ties go to
/// the grid listed first (fewer parts along z, then y).
pub fn grid(n: usize, cells: [f64; 3], max: [usize; 3]) -> Option<[usize; 3]> {
    let mut best: Option<([usize; 3], f64)> = None;
    for c in (1..=n).filter(|c| n.is_multiple_of(*c) && *c <= max[2]) {
        for b in (1..=n / c).filter(|b| (n / c).is_multiple_of(*b) && *b <= max[1]) {
            let a = n / c / b;
            if a > max[0] {
                continue;
            }
            let [x, y, z] = cells;
            let cut = (a - 1) as f64 * y * z + (b - 1) as f64 * x * z + (c - 1) as f64 * x * y;
            if best.as_ref().is_none_or(|(_, k)| cut < *k) {
                best = Some(([a, b, c], cut));
            }
        }
    }
    best.map(|(g, _)| g)
}

/// LIGGGHTS' `processors` line for `n` ranks: the domain split in x and y only (a bed lies
/// on the floor; a split along z leaves one rank with every particle), the split that cuts
/// the smallest area.
pub fn liggghts_processors(n: usize, lo: [f64; 3], hi: [f64; 3]) -> Option<String> {
    if n <= 1 {
        return None;
    }
    let l = [hi[0] - lo[0], hi[1] - lo[1], 1.0];
    let g = grid(n, l, [n, n, 1])?;
    Some(format!("processors {} {} 1\n", g[0], g[1]))
}

/// system/decomposeParDict for `n` subdomains of a `cells` grid: `simple` with the grid that
/// cuts the fewest faces; `scotch` when no grid fits (a prime n above every cell count).
pub fn decompose_par_dict(n: usize, cells: [usize; 3]) -> String {
    let f = cells.map(|c| c as f64);
    let method = match grid(n, f, cells) {
        Some([a, b, c]) => {
            format!("method          simple;\n\nsimpleCoeffs\n{{\n    n           ({a} {b} {c});\n    delta       0.001;\n}}\n")
        }
        None => "method          scotch;\n".to_string(),
    };
    format!(
        "/*--------------------------------*- C++ -*----------------------------------*\\\n  \
         written by bridge for {n} ranks\n\\*---------------------------------------------------------------------------*/\n\
         FoamFile\n{{\n    version     2.0;\n    format      ascii;\n    class       dictionary;\n    \
         location    \"system\";\n    object      decomposeParDict;\n}}\n\n\
         numberOfSubdomains {n};\n\n{method}"
    )
}

/// Which global cell each local cell of each rank is (decomposePar's cellProcAddressing).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Decomposition {
    pub cells: Vec<Vec<usize>>,
}

impl Decomposition {
    /// Reads `case`/processor*/constant/polyMesh/cellProcAddressing for `n` ranks of a mesh
    /// of `total` cells, and checks that every cell belongs to exactly one rank.
    pub fn read(case: &Path, n: usize, total: usize) -> Result<Self, EngineError> {
        let mut cells = Vec::with_capacity(n);
        let mut seen = vec![false; total];
        for r in 0..n {
            let p = case.join(format!("processor{r}/constant/polyMesh/cellProcAddressing"));
            let text = std::fs::read_to_string(&p).map_err(EngineError::file(&p))?;
            let bad = |reason| EngineError::Addressing {
                path: p.clone(),
                reason,
            };
            let list = parse_label_list(&text).map_err(bad)?;
            for &c in &list {
                if c >= total || std::mem::replace(&mut seen[c], true) {
                    return Err(bad(AddressingError::Cell(c)));
                }
            }
            cells.push(list);
        }
        if let Some(c) = seen.iter().position(|s| !s) {
            return Err(EngineError::Unassigned(c));
        }
        Ok(Self { cells })
    }

    /// A global field of `width` values per cell, cut into each rank's local order.
    pub fn scatter(&self, global: &[f64], width: usize) -> Vec<Vec<f64>> {
        self.cells
            .iter()
            .map(|list| {
                list.iter()
                    .flat_map(|&c| global[c * width..(c + 1) * width].iter().copied())
                    .collect()
            })
            .collect()
    }

    /// The ranks' local fields put back into one global field.
    pub fn gather(&self, parts: &[Vec<f64>], width: usize) -> Vec<f64> {
        let total: usize = self.cells.iter().map(Vec::len).sum();
        let mut g = vec![0.0; total * width];
        for (list, part) in self.cells.iter().zip(parts) {
            for (k, &c) in list.iter().enumerate() {
                g[c * width..(c + 1) * width].copy_from_slice(&part[k * width..(k + 1) * width]);
            }
        }
        g
    }
}

/// mpirun's line naming the rank that ended the job ("mpirun noticed that process rank 1
/// with PID ... exited on signal 9 (Killed)."), from an engine's output.
pub fn rank_note<'a>(lines: impl Iterator<Item = &'a str>) -> Option<String> {
    lines
        .filter(|l| l.contains("noticed that process rank"))
        .map(|l| l.trim().to_string())
        .last()
}

/// The rank a [`rank_note`] names.
fn rank_of_note(note: &str) -> Option<u32> {
    let after = note.split("process rank").nth(1)?;
    after.split_whitespace().next()?.parse().ok()
}

/// The failed rank and what an error message adds about the ranks: the `stopped` ranks
/// (found before the engine was killed), then mpirun's note among `lines`.
pub fn failed_ranks<'a>(
    stopped: &[(u32, u32)],
    lines: impl Iterator<Item = &'a str>,
) -> (Option<u32>, String) {
    let note = rank_note(lines);
    let rank = stopped
        .first()
        .map(|(r, _)| *r)
        .or_else(|| note.as_deref().and_then(rank_of_note));
    let mut text = String::new();
    if !stopped.is_empty() {
        let list: Vec<String> = stopped
            .iter()
            .map(|(r, p)| format!("rank {r} (pid {p})"))
            .collect();
        text = format!("; stopped: {}", list.join(", "));
    }
    if let Some(n) = note {
        text.push_str(&format!(" ({n})"));
    }
    (rank, text)
}

/// The MPI ranks (rank, pid) below the process `top` (an engine's `mpirun`) that are stopped
/// (a rank that hangs on a signal): the processes in state T, their rank from Open MPI's
/// `OMPI_COMM_WORLD_RANK`.
pub fn stopped_ranks(top: u32) -> Vec<(u32, u32)> {
    let mut found = Vec::new();
    for pid in super::liggghts::descendants(top) {
        let dir = PathBuf::from(format!("/proc/{pid}"));
        let stat = std::fs::read_to_string(dir.join("stat")).unwrap_or_default();
        // pid (comm) state ...: the state is the first field after the last ')'.
        let after = stat.rsplit_once(')').map_or("", |(_, r)| r);
        if !matches!(after.split_whitespace().next(), Some("T" | "t")) {
            continue;
        }
        let env = std::fs::read(dir.join("environ")).unwrap_or_default();
        let rank = env
            .split(|b| *b == 0)
            .filter_map(|kv| std::str::from_utf8(kv).ok())
            .find_map(|kv| kv.strip_prefix("OMPI_COMM_WORLD_RANK="))
            .and_then(|r| r.parse().ok());
        if let Some(r) = rank {
            found.push((r, pid));
        }
    }
    found.sort();
    found
}

/// An ASCII OpenFOAM labelList: `N ( a b c ... )` after the FoamFile header.
fn parse_label_list(text: &str) -> Result<Vec<usize>, AddressingError> {
    let body = match text.find("FoamFile") {
        Some(i) => &text[i + text[i..].find('}').ok_or(AddressingError::Header)? + 1..],
        None => text,
    };
    let body: String = body
        .lines()
        .map(|l| l.split("//").next().unwrap_or(""))
        .collect::<Vec<_>>()
        .join("\n");
    let open = body.find('(').ok_or(AddressingError::NoOpen)?;
    let n: usize = body[..open]
        .split_whitespace()
        .last()
        .and_then(|w| w.parse().ok())
        .ok_or(AddressingError::NoCount)?;
    let close = body.rfind(')').ok_or(AddressingError::NoClose)?;
    let list: Result<Vec<usize>, _> = body[open + 1..close]
        .split_whitespace()
        .map(str::parse)
        .collect();
    let list = list.map_err(AddressingError::Label)?;
    if list.len() != n {
        return Err(AddressingError::Count {
            got: list.len(),
            count: n,
        });
    }
    Ok(list)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grids_follow_the_shape() {
        // A long box in x is cut across x; a square one on 4 ranks 2 x 2.
        assert_eq!(grid(2, [4.0, 1.0, 1.0], [2, 2, 1]), Some([2, 1, 1]));
        assert_eq!(grid(2, [1.0, 4.0, 1.0], [2, 2, 1]), Some([1, 2, 1]));
        assert_eq!(grid(4, [1.0, 1.0, 1.0], [4, 4, 1]), Some([2, 2, 1]));
        // 20 x 10 x 30 cells on 2 ranks: the cut across z (200 faces) is smallest.
        assert_eq!(grid(2, [20.0, 10.0, 30.0], [20, 10, 30]), Some([1, 1, 2]));
        // One cell in y (a 2D case) is never cut; 3 ranks of a 2-cell grid: none.
        assert_eq!(grid(2, [10.0, 1.0, 10.0], [10, 1, 10]), Some([2, 1, 1]));
        assert_eq!(grid(3, [2.0, 1.0, 1.0], [2, 1, 1]), None);
        assert!(decompose_par_dict(3, [2, 1, 1]).contains("scotch"));
        assert!(decompose_par_dict(2, [20, 10, 30]).contains("n           (1 1 2);"));
        assert_eq!(
            liggghts_processors(2, [0.0; 3], [0.06, 0.02, 0.1]).as_deref(),
            Some("processors 2 1 1\n")
        );
        assert_eq!(liggghts_processors(1, [0.0; 3], [1.0; 3]), None);
    }

    #[test]
    fn decomposition_scatter_gather_round_trip() {
        let text = "FoamFile\n{\n    class labelList;\n}\n// comment\n\n3\n(\n2\n0\n4\n)\n";
        assert_eq!(parse_label_list(text).unwrap(), vec![2, 0, 4]);
        assert!(parse_label_list("FoamFile { }\n2\n(\n1\n)\n").is_err());
        let d = Decomposition {
            cells: vec![vec![2, 0, 4], vec![1, 3]],
        };
        let g: Vec<f64> = (0..10).map(f64::from).collect();
        let parts = d.scatter(&g, 2);
        assert_eq!(parts[0], vec![4.0, 5.0, 0.0, 1.0, 8.0, 9.0]);
        assert_eq!(d.gather(&parts, 2), g);
    }

    #[test]
    fn the_failed_rank_from_proc_or_mpirun() {
        let line = "mpirun noticed that process rank 1 with PID 4242 on node x exited on signal 9 (Killed).";
        let (r, text) = failed_ranks(&[], [line, "other"].into_iter());
        assert_eq!(r, Some(1));
        assert_eq!(text, format!(" ({line})"));
        let (r, text) = failed_ranks(&[(3, 77)], std::iter::empty());
        assert_eq!((r, text.as_str()), (Some(3), "; stopped: rank 3 (pid 77)"));
        assert_eq!(
            failed_ranks(&[], ["no rank here"].into_iter()),
            (None, String::new())
        );
    }
}
