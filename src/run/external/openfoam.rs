//! The OpenFOAM side of external mode: the case made from `openfoam-case-templates/`
//! (meshed, and decomposed for MPI ranks), the setup `bridge setup external` builds, and the
//! solver's driver ([`FoamDriver`], in foam_driver.rs).

use std::fs::File;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use native_solver::cfd::grid::Boundary;
use native_solver::pipeline::coupled::FluidCoupling;

use super::error::EngineError;
pub use super::foam_driver::FoamDriver;
use super::liggghts::tail_lines;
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
) -> Result<(), EngineError> {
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
        let filled = render_at(path, text, &values)?;
        let p = dir.join(path);
        let folder = p.parent().expect("a folder");
        std::fs::create_dir_all(folder).map_err(EngineError::file(folder))?;
        std::fs::write(&p, filled).map_err(EngineError::file(&p))?;
    }
    for tool in ["blockMesh", "setAlphaField"] {
        run_tool(setup, dir, tool, &[])?;
    }
    Ok(())
}

/// `@NAME@` substitution of the template `path`; every placeholder must be known.
fn render_at(
    path: &'static str,
    text: &str,
    values: &[(&str, String)],
) -> Result<String, EngineError> {
    let mut out = text.to_string();
    for (k, v) in values {
        out = out.replace(&format!("@{k}@"), v);
    }
    if let Some(i) = out.find('@') {
        let rest = &out[i + 1..];
        if let Some(j) = rest.find('@') {
            let name = &rest[..j];
            if !name.is_empty() && name.chars().all(|c| c.is_ascii_uppercase() || c == '_') {
                return Err(EngineError::Placeholder {
                    path,
                    name: name.to_string(),
                });
            }
        }
    }
    Ok(out)
}

/// decomposePar on a meshed case for `ranks` subdomains (system/decomposeParDict from the
/// grid, [`super::mpi::decompose_par_dict`]).
pub fn decompose(
    setup: &FoamSetup,
    dir: &Path,
    cells: [usize; 3],
    ranks: usize,
) -> Result<(), EngineError> {
    let dict = dir.join("system/decomposeParDict");
    std::fs::write(&dict, super::mpi::decompose_par_dict(ranks, cells))
        .map_err(EngineError::file(&dict))?;
    run_tool(setup, dir, "decomposePar", &["-force"])
}

/// decomposePar of the fields of the time `name` into a case decomposed already (a resume
/// on another count of ranks than the checkpoint's).
pub fn decompose_time(setup: &FoamSetup, dir: &Path, name: &str) -> Result<(), EngineError> {
    run_tool(setup, dir, "decomposePar", &["-fields", "-time", name])
}

/// An OpenFOAM tool on the case `dir`, its output in `dir`/log.TOOL.
pub(super) fn run_tool(
    setup: &FoamSetup,
    dir: &Path,
    tool: &str,
    args: &[&str],
) -> Result<(), EngineError> {
    let log = dir.join(format!("log.{tool}"));
    let out = File::create(&log).map_err(EngineError::file(&log))?;
    let err = out.try_clone().map_err(EngineError::file(&log))?;
    let status = Command::new(tool)
        .arg("-case")
        .arg(dir)
        .args(args)
        .envs(setup.env.iter().map(|(k, v)| (k.as_str(), v.as_str())))
        .stdout(out)
        .stderr(Stdio::from(err))
        .status()
        .map_err(|source| EngineError::ToolSpawn {
            tool: tool.to_string(),
            source,
        })?;
    if !status.success() {
        return Err(EngineError::Tool {
            tool: tool.to_string(),
            status,
            tail: tail_lines(&log, 8),
            log,
        });
    }
    Ok(())
}
