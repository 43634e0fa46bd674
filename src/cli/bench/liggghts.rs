//! Timing LIGGGHTS 3.8 on a bench case: serial, or under `mpirun -np P` with
//! `processors * * 1` (split sideways only: every case is a layer on a floor, and a split
//! along z can leave one rank with every particle). The speed is LIGGGHTS' own `Loop time`
//! of the timed run, so start-up and input reading are not counted; kinetic energy and
//! coordination come from its thermo output at the start and end of the timed run.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use super::native::{Snapshot, Timing};
use super::BenchError;
use crate::run::external::liggghts as lg;

/// Thermo output the timing reads: atoms, translational and rotational kinetic energy and
/// the mean contacts per particle.
pub const THERMO: &str = "compute bench_rke all erotate/sphere\n\
compute bench_cn all contact/atom\n\
compute bench_cnavg all reduce ave c_bench_cn\n\
thermo_style custom step atoms ke c_bench_rke c_bench_cnavg\n\
thermo_modify norm no lost ignore\n";

/// A case for LIGGGHTS: its input script (without `run` commands) and the files it reads.
pub struct Case {
    pub name: String,
    pub script: String,
    pub files: Vec<(String, String)>,
}

/// Where the inputs and logs of a case go: `target/bench/liggghts-NAME-npP/`.
fn folder(name: &str, procs: usize) -> PathBuf {
    PathBuf::from("target")
        .join("bench")
        .join(format!("liggghts-{name}-np{procs}"))
}

/// The script with `processors * * 1` before the box is made and the timed runs appended.
pub fn timed_script(script: &str, warmup: u64, steps: u64) -> String {
    let mut s = String::with_capacity(script.len() + 512);
    for line in script.lines() {
        s.push_str(line);
        s.push('\n');
        if line.trim() == "units si" {
            s.push_str("processors * * 1\n");
        }
    }
    s.push_str(THERMO);
    s.push_str(&format!(
        "thermo {}\nrun {warmup}\nrun {steps}\n",
        (steps / 4).max(1)
    ));
    s
}

/// Runs the case on `procs` processes (`warmup` then `steps` steps) and times the last run.
pub fn time(
    exe: &Path,
    case: &Case,
    procs: usize,
    warmup: u64,
    steps: u64,
) -> Result<Timing, BenchError> {
    let dir = folder(&case.name, procs);
    write_inputs(&dir, case, warmup, steps)?;
    let out = command(exe, procs)?
        .args(["-in", "in.bench", "-log", "liggghts.log"])
        .current_dir(&dir)
        .stdin(Stdio::null())
        .stderr(Stdio::null())
        .output()
        .map_err(|source| BenchError::Start {
            exe: exe.to_path_buf(),
            source,
        })?;
    let text = String::from_utf8_lossy(&out.stdout);
    if let Some(l) = text.lines().find(|l| l.starts_with("ERROR")) {
        return Err(BenchError::Liggghts {
            line: l.to_string(),
            dir,
        });
    }
    let loops = lg::parse_loop_times(&text);
    let timed = match loops.as_slice() {
        [.., last] if loops.len() >= 2 && last.steps == steps => *last,
        _ => {
            return Err(BenchError::NoLoopTime {
                status: out.status,
                tail: lg::tail_lines(&dir.join("liggghts.log"), 8),
            })
        }
    };
    let thermo = lg::parse_thermo(&text);
    let mut particle_steps = particle_steps(&thermo, warmup);
    if particle_steps == 0.0 {
        particle_steps = timed.atoms as f64 * steps as f64;
    }
    Ok(Timing {
        seconds: timed.seconds,
        particle_steps,
        before: snapshot(&thermo, warmup),
        after: snapshot(&thermo, warmup + steps),
        builds: None,
        bytes_per_particle: None,
        cpu_seconds: None,
        phases: lg::parse_last_breakdown(&text),
    })
}

/// The case's files and its timed script `in.bench` in `dir`.
fn write_inputs(dir: &Path, case: &Case, warmup: u64, steps: u64) -> Result<(), BenchError> {
    std::fs::create_dir_all(dir).map_err(BenchError::file(dir))?;
    for (name, text) in &case.files {
        std::fs::write(dir.join(name), text).map_err(BenchError::file(name))?;
    }
    let script = timed_script(&case.script, warmup, steps);
    let path = dir.join("in.bench");
    std::fs::write(&path, script).map_err(BenchError::file(&path))
}

/// LIGGGHTS serial, or under `mpirun -np procs`.
fn command(exe: &Path, procs: usize) -> Result<Command, BenchError> {
    if procs == 1 {
        return Ok(Command::new(exe));
    }
    let mpirun = lg::find_on_path("mpirun").ok_or(BenchError::NoMpirun)?;
    let mut c = Command::new(mpirun);
    c.args(["--allow-run-as-root", "-np", &procs.to_string()])
        .arg(exe);
    Ok(c)
}

/// The state at `step` from the thermo rows (the last row of that step).
fn snapshot(thermo: &[(u64, Vec<f64>)], step: u64) -> Snapshot {
    thermo
        .iter()
        .rev()
        .find(|(s, v)| *s == step && v.len() == 4)
        .map(|(_, v)| Snapshot {
            particles: v[0] as usize,
            kinetic: v[1] + v[2],
            coordination: v[3],
        })
        .unwrap_or_default()
}

/// Particle-steps from the thermo rows of the timed run (the count changes in a pour); 0
/// without two rows.
fn particle_steps(thermo: &[(u64, Vec<f64>)], warmup: u64) -> f64 {
    let rows: Vec<(u64, f64)> = thermo
        .iter()
        .filter(|(s, v)| *s >= warmup && v.len() == 4)
        .map(|(s, v)| (*s, v[0]))
        .collect();
    let mut sum = 0.0;
    for w in rows.windows(2) {
        sum += (w[1].0 - w[0].0) as f64 * 0.5 * (w[0].1 + w[1].1);
    }
    sum
}
