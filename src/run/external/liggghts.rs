//! Helpers shared by the LIGGGHTS drivers (`bridge bench bed`, `bridge run --external`):
//! finding the binary, filling templates, writing data files, reading its log.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use native_solver::Vec3;

use super::error::SceneError;

/// How to get LIGGGHTS when it is missing.
pub const INSTALL_HINT: &str = "LIGGGHTS is not installed: run `bridge setup external` \
(when available) or, on Debian/Ubuntu, `apt-get install liggghts` (as root)";

/// The `liggghts` binary: `$BRIDGE_LIGGGHTS` if set, else the first `liggghts` on PATH.
pub fn find_liggghts() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("BRIDGE_LIGGGHTS") {
        let p = PathBuf::from(p);
        return p.is_file().then_some(p);
    }
    find_on_path("liggghts")
}

pub fn find_on_path(name: &str) -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|d| d.join(name))
        .find(|p| p.is_file())
}

/// Fills `{{KEY}}` placeholders; every placeholder must be given, every key must be used.
pub fn render(template: &str, values: &[(&str, String)]) -> Result<String, SceneError> {
    let mut out = template.to_string();
    for (k, v) in values {
        let key = format!("{{{{{k}}}}}");
        if !out.contains(&key) {
            return Err(SceneError::UnusedKey(key));
        }
        out = out.replace(&key, v);
    }
    if let Some(at) = out.find("{{") {
        let rest: String = out[at..].chars().take(40).collect();
        return Err(SceneError::Unfilled(rest));
    }
    Ok(out)
}

/// One sphere for a LIGGGHTS data file (`atom_style granular`).
pub struct DataAtom {
    pub id: u64,
    /// 1-based atom type.
    pub kind: usize,
    pub diameter: f64,
    pub density: f64,
    pub pos: Vec3,
    pub vel: Vec3,
    pub omega: Vec3,
}

/// A `read_data` file: box, atoms (id type diameter density x y z) and velocities
/// (id vx vy vz wx wy wz). Numbers in `{:e}` form: exact, and short (plain `{}` writes
/// 1e-20 as 22 digits, and LIGGGHTS crashes on long data lines).
pub fn data_file(lo: Vec3, hi: Vec3, types: usize, atoms: &[DataAtom]) -> String {
    let mut s = String::with_capacity(160 * atoms.len() + 256);
    let _ = writeln!(s, "LIGGGHTS data file written by bridge\n");
    let _ = writeln!(s, "{} atoms\n{types} atom types\n", atoms.len());
    let _ = writeln!(s, "{:e} {:e} xlo xhi", lo.x, hi.x);
    let _ = writeln!(s, "{:e} {:e} ylo yhi", lo.y, hi.y);
    let _ = writeln!(s, "{:e} {:e} zlo zhi\n", lo.z, hi.z);
    if atoms.is_empty() {
        return s;
    }
    s.push_str("Atoms\n\n");
    for a in atoms {
        let _ = writeln!(
            s,
            "{} {} {:e} {:e} {:e} {:e} {:e}",
            a.id, a.kind, a.diameter, a.density, a.pos.x, a.pos.y, a.pos.z
        );
    }
    s.push_str("\nVelocities\n\n");
    for a in atoms {
        let _ = writeln!(
            s,
            "{} {:e} {:e} {:e} {:e} {:e} {:e}",
            a.id, a.vel.x, a.vel.y, a.vel.z, a.omega.x, a.omega.y, a.omega.z
        );
    }
    s
}

/// A `Loop time of T on P procs for N steps with M atoms` line.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LoopTime {
    pub seconds: f64,
    pub procs: usize,
    pub steps: u64,
    pub atoms: u64,
}

pub fn parse_loop_times(log: &str) -> Vec<LoopTime> {
    log.lines()
        .filter_map(|l| {
            let w: Vec<&str> = l.split_whitespace().collect();
            // Loop time of T on P procs for N steps with M atoms[, ...]: words 0 to 12.
            match w.as_slice() {
                ["Loop", "time", "of", t, "on", p, "procs", "for", n, "steps", "with", m, ..] => {
                    Some(LoopTime {
                        seconds: t.parse().ok()?,
                        procs: p.parse().ok()?,
                        steps: n.parse().ok()?,
                        atoms: m.trim_end_matches(',').parse().ok()?,
                    })
                }
                _ => None,
            }
        })
        .collect()
}

/// The time breakdown under the last `Loop time` line: (category, seconds) for each
/// `Pair  time (%) = 35.4 (46.6)` line (Pair, Neigh, Comm, Outpt, Modify, Other: the
/// categories LIGGGHTS 3.8 prints), in its order; empty without one.
pub fn parse_last_breakdown(log: &str) -> Vec<(String, f64)> {
    let Some(at) = log.rfind("Loop time of") else {
        return Vec::new();
    };
    log[at..]
        .lines()
        .skip(1)
        .map(|l| l.split_whitespace().collect::<Vec<_>>())
        .skip_while(|w| w.is_empty())
        .map_while(|w| match w.as_slice() {
            [name, "time", "(%)", "=", secs, ..] => Some((name.to_string(), secs.parse().ok()?)),
            _ => None,
        })
        .collect()
}

/// Thermo rows under a header starting with `Step`: (step, the other columns). A block
/// ends at its `Loop time` line; other lines inside it (the `INFO:` lines of a pour's
/// insertions, warnings) are skipped, not taken as its end.
pub fn parse_thermo(log: &str) -> Vec<(u64, Vec<f64>)> {
    let mut rows = Vec::new();
    let mut columns = 0;
    for l in log.lines() {
        let w: Vec<&str> = l.split_whitespace().collect();
        if w.first() == Some(&"Step") {
            columns = w.len();
            continue;
        }
        if columns > 0 && w.len() == columns {
            let step = w[0].parse::<u64>();
            let vals: Result<Vec<f64>, _> = w[1..].iter().map(|x| x.parse::<f64>()).collect();
            if let (Ok(s), Ok(v)) = (step, vals) {
                rows.push((s, v));
            }
        }
        if l.trim_start().starts_with("Loop time") {
            columns = 0;
        }
    }
    rows
}

/// The last `n` lines of a file (for error messages quoting LIGGGHTS' log).
pub fn tail_lines(path: &Path, n: usize) -> String {
    let text = std::fs::read_to_string(path).unwrap_or_default();
    let lines: Vec<&str> = text.lines().filter(|l| !l.trim().is_empty()).collect();
    lines[lines.len().saturating_sub(n)..].join("\n")
}

/// Kills a child started in a process group of its own, and everything in that group
/// (mpirun's ranks too), then reaps it.
pub fn kill_group(child: &mut std::process::Child) {
    if let Ok(None) = child.try_wait() {
        kill_group_of(child.id());
        let _ = child.kill();
    }
    let _ = child.wait();
}

/// SIGKILL to the process group led by `pid` (a child started with `process_group(0)`) and
/// to every process below it: Open MPI 4 starts each rank in a process group of its own, so
/// the ranks of an `mpirun` are not in its group, and would outlive it.
pub fn kill_group_of(pid: u32) {
    use nix::sys::signal::{kill, killpg, Signal};
    use nix::unistd::Pid;
    let below = descendants(pid);
    if let Ok(p) = i32::try_from(pid) {
        let _ = killpg(Pid::from_raw(p), Signal::SIGKILL);
    }
    for d in below {
        if let Ok(p) = i32::try_from(d) {
            let _ = kill(Pid::from_raw(p), Signal::SIGKILL);
        }
    }
}

/// The processes below `pid` (children, their children, ...), from /proc.
pub fn descendants(pid: u32) -> Vec<u32> {
    let mut parent_of: Vec<(u32, u32)> = Vec::new();
    for e in std::fs::read_dir("/proc").into_iter().flatten().flatten() {
        let Ok(p) = e.file_name().to_string_lossy().parse::<u32>() else {
            continue;
        };
        let stat = std::fs::read_to_string(e.path().join("stat")).unwrap_or_default();
        // pid (comm) state ppid ...: the fields after the last ')'.
        let after = stat.rsplit_once(')').map_or("", |(_, r)| r);
        if let Some(pp) = after.split_whitespace().nth(1).and_then(|w| w.parse().ok()) {
            parent_of.push((p, pp));
        }
    }
    let mut found = vec![pid];
    let mut k = 0;
    while k < found.len() {
        let up = found[k];
        found.extend(
            parent_of
                .iter()
                .filter(|(_, pp)| *pp == up)
                .map(|(p, _)| *p),
        );
        k += 1;
    }
    found.remove(0);
    found
}

/// Waits up to `secs` for a child asked to end, then kills its group.
pub fn wait_or_kill(child: &mut std::process::Child, secs: u64) {
    let until = std::time::Instant::now() + std::time::Duration::from_secs(secs);
    while std::time::Instant::now() < until {
        if let Ok(Some(_)) = child.try_wait() {
            return;
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    kill_group(child);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn loop_time_and_thermo() {
        let log = "    Step    Atoms         KinEng            rke          cnavg \n\
                   1000        3  5.1137294e-08              0              0 \n\
                   2000        3  4.5998021e-08              0              0 \n\
                   Loop time of 0.000758944 on 1 procs for 2000 steps with 3 atoms, finish time Sat\n";
        let t = parse_loop_times(log);
        assert_eq!(t.len(), 1);
        assert_eq!(t[0].steps, 2000);
        assert_eq!(t[0].atoms, 3);
        assert_eq!(t[0].procs, 1);
        let th = parse_thermo(log);
        assert_eq!(th.len(), 2);
        assert_eq!(th[1].0, 2000);
        assert_eq!(th[1].1[1], 4.5998021e-08);
    }

    #[test]
    fn breakdown_of_the_last_loop() {
        // As LIGGGHTS 3.8 writes it (bench pile, serial): two loops, the timed one last.
        let log = "Loop time of 2.4e-07 on 1 procs for 0 steps with 0 atoms\n\n\n\
                   Pair  time (%) = 0 (0)\n\
                   Other time (%) = 2.4e-07 (100)\n\n\
                   Loop time of 75.9394 on 1 procs for 135000 steps with 2190 atoms, finish\n\n\n\
                   Pair  time (%) = 35.4135 (46.6338)\n\
                   Neigh time (%) = 6.53844 (8.61006)\n\
                   Comm  time (%) = 0.0847008 (0.111537)\n\
                   Outpt time (%) = 0.000521929 (0.000687296)\n\
                   Other time (%) = 33.9023 (44.6439)\n\n\
                   Nlocal:    2190 ave 2190 max 2190 min\n";
        let b = parse_last_breakdown(log);
        let names: Vec<&str> = b.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names, ["Pair", "Neigh", "Comm", "Outpt", "Other"]);
        assert_eq!(b[0].1, 35.4135);
        assert_eq!(b[4].1, 33.9023);
        assert!(parse_last_breakdown("no loop here").is_empty());
    }

    #[test]
    fn thermo_rows_go_on_past_a_pours_info_lines() {
        // As LIGGGHTS 3.8 prints a run during `fix insert/rate/region`: INFO lines between
        // the thermo rows; a line after `Loop time` with as many numbers is no row.
        let log = "Step Atoms KinEng
                   0 0 0
                   INFO: Particle insertion ins: 41.666667 particles every 2000 steps
                   INFO: Particle insertion ins: inserted 41 particle templates (mass 1.7e-05) at step 1
                   1000 41 2.5e-06
                   INFO: Particle insertion ins: inserted 42 particle templates (mass 1.8e-05) at step 2001
                   2000 83 4.0e-06
                   Loop time of 0.5 on 1 procs for 2000 steps with 83 atoms
                   3 4 5
";
        let th = parse_thermo(log);
        let steps: Vec<u64> = th.iter().map(|r| r.0).collect();
        assert_eq!(steps, [0, 1000, 2000]);
        assert_eq!(th[2].1, [83.0, 4.0e-6]);
    }

    #[test]
    fn loop_time_lines_short_and_malformed() {
        // Two lines as LIGGGHTS 3.8 writes them (copied from the screen output of `run 100`
        // and `run 0` of a one-atom input), then short and malformed ones: none may panic.
        let log = "Loop time of 2.7514e-05 on 1 procs for 100 steps with 1 atoms, finish time Tue Dec 15 01:35:04 2026\n\
                   Loop time of 6.3e-07 on 2 procs for 0 steps with 3200 atoms, finish time Tue Dec 15 01:35:04 2026\n\
                   Loop time of 0.5 on 1 procs for 10 steps with\n\
                   Loop time of 0.5 on 1 procs for 10 steps\n\
                   Loop time of\n\
                   Loop time\n\
                   Loop time of x on 1 procs for 10 steps with 5 atoms\n\
                   Loop time of 0.5 on 1 procs for -3 steps with 5 atoms\n\
                   Loop time of 0.5 at 1 procs for 10 steps with 5 atoms\n\
                   Loop\n";
        let t = parse_loop_times(log);
        assert_eq!(
            t,
            vec![
                LoopTime {
                    seconds: 2.7514e-5,
                    procs: 1,
                    steps: 100,
                    atoms: 1
                },
                LoopTime {
                    seconds: 6.3e-7,
                    procs: 2,
                    steps: 0,
                    atoms: 3200
                },
            ]
        );
    }

    #[test]
    fn render_checks_placeholders() {
        assert_eq!(render("a {{X}} b", &[("X", "1".into())]).unwrap(), "a 1 b");
        assert!(render("a {{X}} {{Y}}", &[("X", "1".into())]).is_err());
        assert!(render("a", &[("X", "1".into())]).is_err());
    }
}
