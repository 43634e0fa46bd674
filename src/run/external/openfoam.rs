//! The OpenFOAM side of external mode: the case made from `openfoam-case-templates/`, and
//! `bridgeInterFoam` as a child process stepped through two FIFOs with raw float64 files
//! (the protocol of openfoam-case-templates/PROTOCOL.md).
//!
//! The solver runs in a process group of its own; a crash (end of file on `from_foam`), an
//! `error` line, or silence beyond the timeout ends the exchange with an error that names
//! OpenFOAM and quotes its log; dropping the driver kills the group.

use std::fs::File;
use std::io::{BufRead, BufReader, Write};
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc::{channel, Receiver, RecvTimeoutError};
use std::time::{Duration, Instant};

use native_solver::cfd::grid::Boundary;
use native_solver::coupling::exchange::CellFields;
use native_solver::pipeline::coupled::FluidCoupling;
use native_solver::Vec3;

use super::liggghts::tail_lines;
use super::mpi::Decomposition;
use crate::scene::format::Scene;

/// The case templates, by path in the case folder.
pub const CASE_FILES: &[(&str, &str)] = &[
    (
        "0/Ksl",
        include_str!("../../../openfoam-case-templates/0/Ksl"),
    ),
    ("0/U", include_str!("../../../openfoam-case-templates/0/U")),
    (
        "0/Us",
        include_str!("../../../openfoam-case-templates/0/Us"),
    ),
    (
        "0/alpha.water",
        include_str!("../../../openfoam-case-templates/0/alpha.water"),
    ),
    (
        "0/fExp",
        include_str!("../../../openfoam-case-templates/0/fExp"),
    ),
    (
        "0/p_rgh",
        include_str!("../../../openfoam-case-templates/0/p_rgh"),
    ),
    (
        "0/voidfraction",
        include_str!("../../../openfoam-case-templates/0/voidfraction"),
    ),
    (
        "constant/g",
        include_str!("../../../openfoam-case-templates/constant/g"),
    ),
    (
        "constant/hRef",
        include_str!("../../../openfoam-case-templates/constant/hRef"),
    ),
    (
        "constant/transportProperties",
        include_str!("../../../openfoam-case-templates/constant/transportProperties"),
    ),
    (
        "constant/turbulenceProperties",
        include_str!("../../../openfoam-case-templates/constant/turbulenceProperties"),
    ),
    (
        "system/blockMeshDict",
        include_str!("../../../openfoam-case-templates/system/blockMeshDict"),
    ),
    (
        "system/controlDict",
        include_str!("../../../openfoam-case-templates/system/controlDict"),
    ),
    (
        "system/fvSchemes",
        include_str!("../../../openfoam-case-templates/system/fvSchemes"),
    ),
    (
        "system/fvSolution",
        include_str!("../../../openfoam-case-templates/system/fvSolution"),
    ),
    (
        "system/setAlphaFieldDict",
        include_str!("../../../openfoam-case-templates/system/setAlphaFieldDict"),
    ),
];

/// The setup script and the solver sources `bridge setup external` unpacks and runs.
pub const SETUP_FILES: &[(&str, &str)] = &[
    (
        "setup/setup-openfoam.sh",
        include_str!("../../../openfoam-case-templates/setup/setup-openfoam.sh"),
    ),
    (
        "solver/bridgeInterFoam/Make/files",
        include_str!("../../../openfoam-case-templates/solver/bridgeInterFoam/Make/files"),
    ),
    (
        "solver/bridgeInterFoam/Make/options",
        include_str!("../../../openfoam-case-templates/solver/bridgeInterFoam/Make/options"),
    ),
    (
        "solver/bridgeInterFoam/UEqn.H",
        include_str!("../../../openfoam-case-templates/solver/bridgeInterFoam/UEqn.H"),
    ),
    (
        "solver/bridgeInterFoam/alphaEqnEps.H",
        include_str!("../../../openfoam-case-templates/solver/bridgeInterFoam/alphaEqnEps.H"),
    ),
    (
        "solver/bridgeInterFoam/bridgeExchange.C",
        include_str!("../../../openfoam-case-templates/solver/bridgeInterFoam/bridgeExchange.C"),
    ),
    (
        "solver/bridgeInterFoam/bridgeExchange.H",
        include_str!("../../../openfoam-case-templates/solver/bridgeInterFoam/bridgeExchange.H"),
    ),
    (
        "solver/bridgeInterFoam/bridgeInterFoam.C",
        include_str!("../../../openfoam-case-templates/solver/bridgeInterFoam/bridgeInterFoam.C"),
    ),
    (
        "solver/bridgeInterFoam/createCouplingFields.H",
        include_str!(
            "../../../openfoam-case-templates/solver/bridgeInterFoam/createCouplingFields.H"
        ),
    ),
    (
        "solver/bridgeInterFoam/createFields.H",
        include_str!("../../../openfoam-case-templates/solver/bridgeInterFoam/createFields.H"),
    ),
    (
        "solver/bridgeInterFoam/pEqn.H",
        include_str!("../../../openfoam-case-templates/solver/bridgeInterFoam/pEqn.H"),
    ),
];

pub const INSTALL_HINT: &str = "the coupled OpenFOAM solver is not set up on this machine: run `bridge setup external` (installs liggghts and openfoam with apt and builds bridgeInterFoam, about a minute); `bridge setup --check` says what is missing";

/// The cache folder of the OpenFOAM build.
pub fn cache_dir() -> PathBuf {
    let base = std::env::var_os("BRIDGE_CACHE")
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cache/bridge")))
        .unwrap_or_else(|| PathBuf::from("/tmp/bridge-cache"));
    base.join("openfoam-v1912")
}

/// The built solver and the run-time environment from `env.sh`.
#[derive(Clone, Debug)]
pub struct FoamSetup {
    pub solver: PathBuf,
    pub env: Vec<(String, String)>,
}

/// The OpenFOAM setup if `bridge setup external` has built it (and OpenFOAM's tools are there).
pub fn find_setup() -> Option<FoamSetup> {
    let dir = cache_dir();
    let solver = dir.join("bin/bridgeInterFoam");
    let env_text = std::fs::read_to_string(dir.join("env.sh")).ok()?;
    if !solver.is_file() || super::liggghts::find_on_path("blockMesh").is_none() {
        return None;
    }
    let env = env_text
        .lines()
        .filter_map(|l| l.trim().strip_prefix("export "))
        .filter_map(|kv| kv.split_once('='))
        .map(|(k, v)| {
            (
                k.to_string(),
                v.trim_matches('"').trim_matches('\'').to_string(),
            )
        })
        .collect();
    Some(FoamSetup { solver, env })
}

fn word(b: Boundary) -> &'static str {
    match b {
        Boundary::Wall => "wall",
        Boundary::Slip => "slip",
        Boundary::Open => "open",
    }
}

/// Fills the case templates into `dir` and meshes it (blockMesh, setAlphaField).
pub fn make_case(
    setup: &FoamSetup,
    scene: &Scene,
    fc: &FluidCoupling,
    dir: &Path,
) -> Result<(), String> {
    let f = &fc.fluid;
    let dt_f = fc.coupling.interval as f64 * scene.time.dt;
    let water = f.water.or(f.air).expect("a phase");
    let air = f.air.unwrap_or(water);
    let level = match (f.water.is_some(), f.air.is_some()) {
        (true, true) => fc.water_level.unwrap_or(scene.domain.max[2]),
        (true, false) => scene.domain.max[2] + 1.0,
        _ => scene.domain.min[2] - 1.0,
    };
    let b = &f.boundaries;
    let values: Vec<(&str, String)> = vec![
        ("DOMAIN_XMIN", format!("{:e}", scene.domain.min[0])),
        ("DOMAIN_YMIN", format!("{:e}", scene.domain.min[1])),
        ("DOMAIN_ZMIN", format!("{:e}", scene.domain.min[2])),
        ("DOMAIN_XMAX", format!("{:e}", scene.domain.max[0])),
        ("DOMAIN_YMAX", format!("{:e}", scene.domain.max[1])),
        ("DOMAIN_ZMAX", format!("{:e}", scene.domain.max[2])),
        ("NX", f.grid.n[0].to_string()),
        ("NY", f.grid.n[1].to_string()),
        ("NZ", f.grid.n[2].to_string()),
        ("BC_XMIN", word(b[0]).into()),
        ("BC_XMAX", word(b[1]).into()),
        ("BC_YMIN", word(b[2]).into()),
        ("BC_YMAX", word(b[3]).into()),
        ("BC_ZMIN", word(b[4]).into()),
        ("BC_ZMAX", word(b[5]).into()),
        ("DELTA_T", format!("{dt_f:e}")),
        ("END_TIME", "1e9".into()),
        ("WRITE_INTERVAL", "1000000000".into()),
        ("WATER_LEVEL", format!("{level:e}")),
        ("RHO_WATER", format!("{:e}", water.density)),
        ("RHO_AIR", format!("{:e}", air.density)),
        ("NU_WATER", format!("{:e}", water.viscosity / water.density)),
        ("NU_AIR", format!("{:e}", air.viscosity / air.density)),
        // The native solver has no surface tension; neither does the comparison.
        ("SIGMA", "0".into()),
        ("GRAVITY", format!("{:e}", scene.gravity[2].abs())),
        ("P_TOL", "1e-9".into()),
        ("EPS_CONT_CORR", "yes".into()),
    ];
    for (path, text) in CASE_FILES {
        let filled =
            render_at(text, &values).map_err(|e| format!("OpenFOAM template {path}: {e}"))?;
        let p = dir.join(path);
        std::fs::create_dir_all(p.parent().expect("a folder")).map_err(|e| e.to_string())?;
        std::fs::write(&p, filled).map_err(|e| format!("{}: {e}", p.display()))?;
    }
    for tool in ["blockMesh", "setAlphaField"] {
        run_tool(setup, dir, tool, &[])?;
    }
    Ok(())
}

/// `@NAME@` substitution; every placeholder must be known.
fn render_at(text: &str, values: &[(&str, String)]) -> Result<String, String> {
    let mut out = text.to_string();
    for (k, v) in values {
        out = out.replace(&format!("@{k}@"), v);
    }
    if let Some(i) = out.find('@') {
        let rest = &out[i + 1..];
        if let Some(j) = rest.find('@') {
            let name = &rest[..j];
            if !name.is_empty() && name.chars().all(|c| c.is_ascii_uppercase() || c == '_') {
                return Err(format!("placeholder @{name}@ has no value"));
            }
        }
    }
    Ok(out)
}

enum Msg {
    Line(String),
    Eof,
}

/// bridgeInterFoam running on a case, one fluid step per exchange.
pub struct FoamDriver {
    child: Child,
    to_foam: Option<File>,
    lines: Receiver<Msg>,
    exchange: PathBuf,
    log: PathBuf,
    cells: usize,
    pub timeout: Duration,
    /// The ranks' cells of a decomposed case (None: serial).
    decomposition: Option<Decomposition>,
    case: PathBuf,
    env: Vec<(String, String)>,
    /// Seconds bridge spent writing and reading the exchange files (cutting the fields into
    /// the ranks' parts and joining them included).
    pub seconds_files: f64,
    /// The solver failed (and was killed): nothing to reconstruct.
    failed: bool,
}

/// decomposePar on a meshed case for `ranks` subdomains (system/decomposeParDict from the
/// grid, [`super::mpi::decompose_par_dict`]).
pub fn decompose(
    setup: &FoamSetup,
    dir: &Path,
    cells: [usize; 3],
    ranks: usize,
) -> Result<(), String> {
    let dict = dir.join("system/decomposeParDict");
    std::fs::write(&dict, super::mpi::decompose_par_dict(ranks, cells))
        .map_err(|e| format!("{}: {e}", dict.display()))?;
    run_tool(setup, dir, "decomposePar", &["-force"])
}

/// An OpenFOAM tool on the case `dir`, its output in `dir`/log.TOOL.
fn run_tool(setup: &FoamSetup, dir: &Path, tool: &str, args: &[&str]) -> Result<(), String> {
    let log = dir.join(format!("log.{tool}"));
    let status = Command::new(tool)
        .arg("-case")
        .arg(dir)
        .args(args)
        .envs(setup.env.iter().map(|(k, v)| (k.as_str(), v.as_str())))
        .stdout(File::create(&log).map_err(|e| e.to_string())?)
        .stderr(Stdio::from(
            File::options()
                .append(true)
                .open(&log)
                .map_err(|e| e.to_string())?,
        ))
        .status()
        .map_err(|e| format!("cannot run OpenFOAM's {tool}: {e}"))?;
    if !status.success() {
        return Err(format!(
            "OpenFOAM's {tool} failed ({status}); last lines of {}:\n{}",
            log.display(),
            tail_lines(&log, 8)
        ));
    }
    Ok(())
}

fn write_f64(path: &Path, values: impl Iterator<Item = f64>) -> std::io::Result<()> {
    let mut bytes = Vec::new();
    for v in values {
        bytes.extend_from_slice(&v.to_ne_bytes());
    }
    let tmp = path.with_extension("tmp");
    std::fs::write(&tmp, &bytes)?;
    std::fs::rename(tmp, path)
}

fn read_f64(path: &Path, n: usize) -> Result<Vec<f64>, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
    if bytes.len() != 8 * n {
        return Err(format!(
            "{} has {} bytes, expected {}",
            path.display(),
            bytes.len(),
            8 * n
        ));
    }
    Ok(bytes
        .chunks_exact(8)
        .map(|c| f64::from_ne_bytes(c.try_into().expect("8 bytes")))
        .collect())
}

/// Writes a global field of `width` values per cell into `exchange`: one file, or each rank's
/// part into its processor folder.
fn put(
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

fn flat(v: &[Vec3]) -> impl Iterator<Item = f64> + '_ {
    v.iter().flat_map(|x| [x.x, x.y, x.z])
}

impl FoamDriver {
    /// Starts the solver on `case` with the initial void fraction `eps0`, on `ranks` MPI
    /// ranks (a case [`decompose`]d for as many) on the hosts of `hostfile`.
    pub fn start(
        setup: &FoamSetup,
        case: &Path,
        log: &Path,
        eps0: &[f64],
        ranks: usize,
        hostfile: Option<&Path>,
    ) -> Result<Self, String> {
        let exchange = case.join("exchange");
        std::fs::create_dir_all(&exchange).map_err(|e| e.to_string())?;
        for fifo in ["to_foam", "from_foam"] {
            let p = exchange.join(fifo);
            let _ = std::fs::remove_file(&p);
            nix::unistd::mkfifo(&p, nix::sys::stat::Mode::S_IRWXU)
                .map_err(|e| format!("mkfifo {}: {e}", p.display()))?;
        }
        let decomposition = match ranks {
            0 | 1 => None,
            n => Some(Decomposition::read(case, n, eps0.len())?),
        };
        put(
            &exchange,
            decomposition.as_ref(),
            "voidfraction.bin",
            eps0,
            1,
        )
        .map_err(|e| format!("writing the exchange files: {e}"))?;
        let logf = File::create(log).map_err(|e| format!("{}: {e}", log.display()))?;
        let names: Vec<&str> = setup.env.iter().map(|(k, _)| k.as_str()).collect();
        let mut cmd = super::mpi::command(&setup.solver, ranks, hostfile, &names);
        cmd.arg("-case")
            .arg(case)
            .arg("-exchangeDir")
            .arg(&exchange);
        if decomposition.is_some() {
            cmd.arg("-parallel");
        }
        let mut d = Self {
            child: cmd
                .envs(setup.env.iter().map(|(k, v)| (k.as_str(), v.as_str())))
                .stdin(Stdio::null())
                .stdout(Stdio::from(logf.try_clone().map_err(|e| e.to_string())?))
                .stderr(Stdio::from(logf))
                .process_group(0)
                .spawn()
                .map_err(|e| format!("cannot start OpenFOAM ({}): {e}", setup.solver.display()))?,
            to_foam: None,
            lines: channel().1,
            exchange: exchange.clone(),
            log: log.to_path_buf(),
            cells: eps0.len(),
            timeout: super::driver::default_timeout(),
            decomposition,
            case: case.to_path_buf(),
            env: setup.env.clone(),
            seconds_files: 0.0,
            failed: false,
        };
        // Opening a FIFO blocks until the other end opens: do it in threads, and watch the
        // child meanwhile.
        let (tx_w, rx_w) = channel();
        let to = exchange.join("to_foam");
        std::thread::spawn(move || {
            let _ = tx_w.send(File::options().write(true).open(to));
        });
        let start = Instant::now();
        let file = loop {
            match rx_w.recv_timeout(Duration::from_millis(50)) {
                Ok(r) => break r.map_err(|e| format!("opening to_foam: {e}"))?,
                Err(_) => {
                    if let Ok(Some(s)) = d.child.try_wait() {
                        return Err(d.fail(format!("exited while starting ({s})")));
                    }
                    if start.elapsed() > d.timeout {
                        return Err(d.fail("did not open its exchange pipe (timeout)".into()));
                    }
                }
            }
        };
        d.to_foam = Some(file);
        let (tx, rx) = channel();
        let from = exchange.join("from_foam");
        std::thread::spawn(move || {
            let Ok(f) = File::open(from) else {
                let _ = tx.send(Msg::Eof);
                return;
            };
            for l in BufReader::new(f).lines().map_while(Result::ok) {
                if tx.send(Msg::Line(l)).is_err() {
                    return;
                }
            }
            let _ = tx.send(Msg::Eof);
        });
        d.lines = rx;
        Ok(d)
    }

    pub fn pid(&self) -> u32 {
        self.child.id()
    }

    fn fail(&mut self, what: String) -> String {
        std::thread::sleep(Duration::from_millis(100));
        let hang = super::mpi::hang_note(self.child.id());
        self.failed = true;
        self.kill();
        let log = std::fs::read_to_string(&self.log).unwrap_or_default();
        let rank = super::mpi::rank_note(log.lines())
            .map(|n| format!(" ({n})"))
            .unwrap_or_default();
        format!(
            "OpenFOAM (bridgeInterFoam) {what}{hang}{rank}; last lines of {}:\n{}",
            self.log.display(),
            tail_lines(&self.log, 8)
        )
    }

    /// One fluid step with the given cell fields; returns U, p, p_rgh, alpha.
    pub fn step(
        &mut self,
        k: u64,
        eps: &[f64],
        ksl: &[f64],
        us: &[Vec3],
        f_exp: &[Vec3],
    ) -> Result<CellFields, String> {
        let io = |e: std::io::Error| format!("writing the exchange files: {e}");
        let t = Instant::now();
        self.put("voidfraction.bin", eps, 1).map_err(io)?;
        self.put("Ksl.bin", ksl, 1).map_err(io)?;
        self.put("Us.bin", &flat(us).collect::<Vec<_>>(), 3)
            .map_err(io)?;
        self.put("fExp.bin", &flat(f_exp).collect::<Vec<_>>(), 3)
            .map_err(io)?;
        self.seconds_files += t.elapsed().as_secs_f64();
        let sent = self.to_foam.as_mut().map(|f| {
            f.write_all(format!("step {k}\n").as_bytes())
                .and_then(|_| f.flush())
        });
        if !matches!(sent, Some(Ok(()))) {
            // A solver that died between two steps closes its end of the FIFO: the same
            // failure as one that dies within a step, and named so.
            let why = match self.child.try_wait().ok().flatten() {
                Some(s) => format!("exited unexpectedly ({s})"),
                None => "stopped taking steps".into(),
            };
            return Err(self.fail(why));
        }
        let start = Instant::now();
        loop {
            match self.lines.recv_timeout(Duration::from_millis(100)) {
                Ok(Msg::Line(l)) => {
                    let l = l.trim();
                    if l == format!("done {k}") {
                        break;
                    }
                    if let Some(e) = l.strip_prefix("error") {
                        return Err(self.fail(format!("reported an error:{e}")));
                    }
                }
                Ok(Msg::Eof) | Err(RecvTimeoutError::Disconnected) => {
                    let status = self.child.wait().ok();
                    return Err(self.fail(format!(
                        "exited unexpectedly ({})",
                        status
                            .map(|s| s.to_string())
                            .unwrap_or_else(|| "unknown status".into())
                    )));
                }
                Err(RecvTimeoutError::Timeout) => {
                    if let Ok(Some(s)) = self.child.try_wait() {
                        return Err(self.fail(format!("exited unexpectedly ({s})")));
                    }
                    if start.elapsed() > self.timeout {
                        return Err(self.fail(format!(
                            "was silent for {:.0} s (timeout; set BRIDGE_EXTERNAL_TIMEOUT to change it) and was stopped",
                            self.timeout.as_secs_f64()
                        )));
                    }
                }
            }
        }
        let t = Instant::now();
        let u = self.get("U.bin", 3)?;
        let fields = CellFields {
            u: u.chunks_exact(3)
                .map(|c| Vec3::new(c[0], c[1], c[2]))
                .collect(),
            p: self.get("p.bin", 1)?,
            p_rgh: self.get("p_rgh.bin", 1)?,
            alpha: self.get("alpha.bin", 1)?,
        };
        self.seconds_files += t.elapsed().as_secs_f64();
        Ok(fields)
    }

    fn put(&self, name: &str, global: &[f64], width: usize) -> std::io::Result<()> {
        put(
            &self.exchange,
            self.decomposition.as_ref(),
            name,
            global,
            width,
        )
    }

    /// Reads a global field of `width` values per cell, joining the ranks' parts.
    fn get(&self, name: &str, width: usize) -> Result<Vec<f64>, String> {
        let Some(d) = &self.decomposition else {
            return read_f64(&self.exchange.join(name), width * self.cells);
        };
        let parts: Result<Vec<Vec<f64>>, String> = d
            .cells
            .iter()
            .enumerate()
            .map(|(r, c)| {
                let p = self.exchange.join(format!("processor{r}/{name}"));
                read_f64(&p, width * c.len())
            })
            .collect();
        Ok(d.gather(&parts?, width))
    }

    /// Ends the solver (`stop`), killing it if it does not exit within 10 s.
    /// A decomposed case is then reconstructed (reconstructPar, the fields of the last time
    /// in `case`/TIME as a serial run writes them); Err says why that failed.
    pub fn finish(mut self) -> Result<(), String> {
        if let Some(mut f) = self.to_foam.take() {
            let _ = f.write_all(b"stop\n");
        }
        super::liggghts::wait_or_kill(&mut self.child, 10);
        if self.decomposition.is_none() || self.failed {
            return Ok(());
        }
        let setup = FoamSetup {
            solver: PathBuf::new(),
            env: std::mem::take(&mut self.env),
        };
        run_tool(&setup, &self.case, "reconstructPar", &["-latestTime"])
    }

    fn kill(&mut self) {
        self.to_foam.take();
        super::liggghts::kill_group(&mut self.child);
    }
}

impl Drop for FoamDriver {
    fn drop(&mut self) {
        self.kill();
    }
}
