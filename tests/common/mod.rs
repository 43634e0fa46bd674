//! Helpers for the integration tests: run the `bridge` binary on a scene, read its outputs.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

pub mod walls;

pub fn bridge() -> Command {
    Command::new(env!("CARGO_BIN_EXE_bridge"))
}

pub struct Run {
    pub dir: tempfile::TempDir,
    pub output: Output,
}

impl Run {
    pub fn out(&self) -> PathBuf {
        self.dir.path().join("out")
    }
    pub fn stderr(&self) -> String {
        String::from_utf8_lossy(&self.output.stderr).into_owned()
    }
    pub fn code(&self) -> i32 {
        self.output.status.code().unwrap_or(-1)
    }
    pub fn summary(&self) -> Value {
        let text = std::fs::read_to_string(self.out().join("summary.json")).expect("summary.json");
        serde_json::from_str(&text).expect("summary parses")
    }
    pub fn csv(&self, name: &str) -> Csv {
        Csv::read(&self.out().join(name))
    }
}

/// Writes `scene` to a temporary folder and runs `bridge run` on it (extra args appended).
pub fn run_scene(scene: &Value, extra: &[&str]) -> Run {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("scene.json");
    std::fs::write(&path, serde_json::to_string_pretty(scene).unwrap()).unwrap();
    let out = dir.path().join("out");
    let output = bridge()
        .arg("run")
        .arg(&path)
        .arg("--out")
        .arg(&out)
        .args(extra)
        .output()
        .expect("bridge runs");
    Run { dir, output }
}

/// Runs and asserts success.
pub fn run_ok(scene: &Value, extra: &[&str]) -> Run {
    let r = run_scene(scene, extra);
    assert_eq!(r.code(), 0, "bridge run failed: {}", r.stderr());
    r
}

pub struct Csv {
    pub header: Vec<String>,
    pub rows: Vec<Vec<String>>,
}

impl Csv {
    pub fn read(path: &Path) -> Csv {
        let text =
            std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let mut lines = text.lines();
        let header = lines
            .next()
            .unwrap_or("")
            .split(',')
            .map(String::from)
            .collect();
        let rows = lines
            .map(|l| l.split(',').map(String::from).collect())
            .collect();
        Csv { header, rows }
    }
    pub fn col(&self, name: &str) -> usize {
        self.header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("no column {name}"))
    }
    pub fn f(&self, row: usize, name: &str) -> f64 {
        self.rows[row][self.col(name)].parse().unwrap()
    }
    /// Rows of the trace for one particle id.
    pub fn of_id(&self, id: u64) -> Vec<usize> {
        let c = self.col("id");
        (0..self.rows.len())
            .filter(|&k| self.rows[k][c] == id.to_string())
            .collect()
    }
}

/// Density, E, nu, e, mu, mu_r as a scene material.
/// Sets the value at a dotted path of a scene (`"particles.1.position"`: object keys, and
/// array indices where a part is a number).
pub fn set_path(v: &mut Value, path: &str, x: Value) {
    let mut cur = v;
    let parts: Vec<&str> = path.split('.').collect();
    for p in &parts[..parts.len() - 1] {
        cur = match p.parse::<usize>() {
            Ok(i) => &mut cur[i],
            Err(_) => &mut cur[*p],
        };
    }
    let last = parts[parts.len() - 1];
    match last.parse::<usize>() {
        Ok(i) => cur[i] = x,
        Err(_) => cur[last] = x,
    }
}

/// The processes (pid and command line) whose command line mentions `dir` or whose working
/// folder lies under it, other than this test process, after giving exiting ones up to 3 s
/// to go (a process being torn down has an empty command line).
pub fn processes_mentioning(dir: &Path) -> Vec<String> {
    let t0 = std::time::Instant::now();
    loop {
        let found = processes_now(dir);
        if found.is_empty() || t0.elapsed() > std::time::Duration::from_secs(3) {
            return found;
        }
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
}

/// [`processes_mentioning`] at once, without waiting.
pub fn processes_now(dir: &Path) -> Vec<String> {
    let canonical = std::fs::canonicalize(dir).unwrap_or(dir.to_path_buf());
    let names = [dir, canonical.as_path()].map(|d| d.to_string_lossy().to_string());
    let me = std::process::id().to_string();
    let mut found = Vec::new();
    for e in std::fs::read_dir("/proc").into_iter().flatten().flatten() {
        let pid = e.file_name().to_string_lossy().to_string();
        let cmd = std::fs::read(e.path().join("cmdline")).unwrap_or_default();
        let cmd = String::from_utf8_lossy(&cmd).replace('\0', " ");
        let cwd = std::fs::read_link(e.path().join("cwd")).unwrap_or_default();
        let mentions = names.iter().any(|d| cmd.contains(d.as_str()));
        let inside = cwd.starts_with(dir) || cwd.starts_with(&canonical);
        if (mentions || inside) && pid != me && !cmd.trim().is_empty() {
            found.push(format!("{pid} {cmd}"));
        }
    }
    found
}

pub fn material(density: f64, e_mod: f64, nu: f64, e: f64, mu: f64, mu_r: f64) -> Value {
    serde_json::json!({
        "density": density, "youngs_modulus": e_mod, "poisson_ratio": nu,
        "restitution": e, "friction": mu, "rolling_friction": mu_r
    })
}

/// Least-squares slope of y against x.
pub fn slope(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx).powi(2)).sum();
    sxy / sxx
}

/// True when `liggghts` is on the PATH; false (after printing why) when the test must skip.
/// With BRIDGE_REQUIRE_EXTERNAL=1 a missing LIGGGHTS fails the test instead.
/// False (after saying so) when this machine cannot run two ranks.
pub fn two_ranks_possible() -> bool {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    if cores >= 2 {
        return true;
    }
    let msg = "skipped: Open MPI needs 2 cores for 2 ranks, this machine has 1";
    assert!(
        std::env::var("BRIDGE_REQUIRE_EXTERNAL").as_deref() != Ok("1"),
        "BRIDGE_REQUIRE_EXTERNAL=1 but {msg}"
    );
    println!("{msg}");
    false
}

pub fn need_liggghts(test: &str) -> bool {
    let found = std::env::var_os("PATH")
        .map(|p| std::env::split_paths(&p).any(|d| d.join("liggghts").is_file()))
        .unwrap_or(false);
    if found {
        return true;
    }
    if std::env::var("BRIDGE_REQUIRE_EXTERNAL").as_deref() == Ok("1") {
        panic!("{test}: liggghts is not installed but BRIDGE_REQUIRE_EXTERNAL=1 (apt-get install liggghts)");
    }
    println!("skipping {test}: liggghts is not installed (apt-get install liggghts; set BRIDGE_REQUIRE_EXTERNAL=1 to make this a failure)");
    false
}

/// True when external mode is set up (LIGGGHTS and OpenFOAM, `bridge setup --check`);
/// false (after printing why) when the test must skip, a failure with
/// BRIDGE_REQUIRE_EXTERNAL=1.
pub fn need_external(test: &str) -> bool {
    let out = bridge().args(["setup", "--check"]).output().unwrap();
    if out.status.success() {
        return true;
    }
    if std::env::var("BRIDGE_REQUIRE_EXTERNAL").as_deref() == Ok("1") {
        panic!("{test}: external mode is not set up but BRIDGE_REQUIRE_EXTERNAL=1");
    }
    println!("skipping {test}: external mode is not set up (run `bridge setup external`; BRIDGE_REQUIRE_EXTERNAL=1 makes this a failure)");
    false
}
