//! External mode: LIGGGHTS for the particles and an interFoam-derived OpenFOAM solver for the
//! fluid, with bridge exchanging void fractions and forces between them ([`engine`]).
//!
//! - [`accepts`]: what external mode can run, checked before either engine starts;
//! - [`restart`]: checkpoints of an external run from the engines' own restart files;
//! - [`input`]: the LIGGGHTS input, data file and wall meshes generated from a scene (its
//!   walls section in [`walls_input`]);
//! - [`driver`]: the stock `liggghts` binary driven over its stdin;
//! - [`error`]: why an engine failed, naming the engine, the rank and quoting its log;
//! - [`dump`]: its particle state read back;
//! - [`exchange`]: the coupling step between the two engines, with the native coupling code;
//! - [`openfoam`]: the OpenFOAM case (decomposed for MPI), and [`foam_driver`], the FIFO
//!   driver of bridgeInterFoam;
//! - [`mpi`]: ranks, `mpirun`, processor grids and the OpenFOAM decomposition;
//! - [`wall_mesh`]: bounded walls as triangle meshes with their true extent, and
//!   [`mesh_deviation`], how far each mesh is from its exact surface;
//! - [`contacts`]: contacts_final.csv from LIGGGHTS' local computes;
//! - [`groups`]: the engines' process groups, killed when a second signal ends bridge;
//! - [`placement`]: a scene's pour placed by bridge, with the native placement, at each event;
//! - [`counts`]: particles inserted and removed, from the pour's count variable;
//! - [`liggghts`]: finding the binary, templates, data files, log parsing.

pub mod accepts;
pub mod contacts;
pub mod counts;
pub mod driver;
pub mod dump;
pub mod engine;
pub mod error;
pub mod exchange;
pub mod foam_driver;
pub mod groups;
pub mod input;
pub mod liggghts;
pub mod mesh_deviation;
pub mod mpi;
pub mod openfoam;
pub mod placement;
pub mod pour;
pub mod pour_sizes;
pub mod restart;
pub mod wall_mesh;
mod walls_input;

pub use engine::ExternalEngine;
pub use error::EngineError;

use crate::scene::format::Scene;
use crate::scene::solver::build_model;

/// The `liggghts` binary for external mode, or the message saying how to install it.
pub fn liggghts_or_hint() -> Result<std::path::PathBuf, EngineError> {
    liggghts::find_liggghts().ok_or(EngineError::Missing(liggghts::INSTALL_HINT))
}

/// The engines external mode needs for `scene` (LIGGGHTS, and bridgeInterFoam where it has a
/// fluid) on `ranks`; Err says how to install what is missing.
pub fn engines(scene: &Scene, ranks: mpi::Ranks) -> Result<crate::run::Engines, EngineError> {
    let liggghts = liggghts_or_hint()?;
    let openfoam = match scene.fluid {
        Some(_) => {
            Some(openfoam::find_setup().ok_or(EngineError::Missing(openfoam::INSTALL_HINT))?)
        }
        None => None,
    };
    Ok(crate::run::Engines {
        liggghts,
        openfoam,
        ranks,
    })
}

/// The DEM models that run in LIGGGHTS: the native list of the same scene, with the engine
/// named and without bridge's own neighbour search.
pub(crate) fn modules(scene: &Scene) -> Vec<String> {
    let (model, _, _) = build_model(scene);
    let mut m: Vec<String> = model
        .modules()
        .into_iter()
        .filter(|x| !x.starts_with("neighbours:"))
        .collect();
    m.insert(1, "engine:liggghts".into());
    m
}
