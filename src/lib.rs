//! `bridge`: coupled CFD-DEM for geomechanics.
//!
//! - [`scene`]: the scene format, overrides, validation, built-ins, stability figures;
//! - [`run`]: runs a scene natively or (later) on LIGGGHTS and OpenFOAM;
//! - [`output`]: summary.json, CSV and VTK outputs;
//! - [`cli`]: one module per command.

pub mod analysis;
pub mod cli;
pub mod output;
pub mod report;
pub mod run;
pub mod scene;
