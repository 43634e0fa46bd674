//! External mode: LIGGGHTS for the particles and an interFoam-derived OpenFOAM solver for the
//! fluid, with bridge exchanging void fractions and forces between them.
//!
//! Dry scenes (no `fluid`) run now: [`dry`] drives the stock `liggghts` binary over its
//! stdin ([`driver`]) with an input generated from the scene ([`input`]). Scenes with a fluid
//! still stop with [`NOT_YET`].

pub mod contacts;
pub mod counts;
pub mod coupled;
pub mod driver;
pub mod dry;
pub mod input;
pub mod liggghts;
pub mod mesh_deviation;
pub mod openfoam;
pub mod wall_mesh;

pub const NOT_YET: &str =
    "external mode (LIGGGHTS + OpenFOAM) is not available in this build yet: \
run the scene with --native (the default) for now";

/// The `liggghts` binary for external mode, or the message saying how to install it.
pub fn liggghts_or_hint() -> Result<std::path::PathBuf, String> {
    liggghts::find_liggghts().ok_or_else(|| liggghts::INSTALL_HINT.to_string())
}
