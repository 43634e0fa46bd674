//! The scene file format (JSON, SI units). Every field is documented in docs/scene-format.md.
//!
//! Unknown keys are errors (`deny_unknown_fields`); defaults are filled in on reading, so
//! serialising a [`Scene`] gives the scene exactly as run (`scene.json` in a run folder).
//!
//! By part: the particles, contacts, walls, pours and loads in [`dem`], the fluid and its
//! coupling in [`fluid`]; the scene itself, its domain, time, outputs, stop criterion,
//! checkpoints and analyses here.

use std::collections::BTreeMap;

use native_solver::dem::material::Material;
use serde::{Deserialize, Serialize};

mod dem;
mod fluid;

pub use dem::*;
pub use fluid::*;

pub type V3 = [f64; 3];

fn default_gravity() -> V3 {
    [0.0, 0.0, -9.81]
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    pub name: String,
    #[serde(default)]
    pub description: String,
    /// Gravitational acceleration (m/s^2).
    #[serde(default = "default_gravity")]
    pub gravity: V3,
    pub domain: Domain,
    pub time: Time,
    /// Named materials; walls, particles and pours refer to them by name.
    pub materials: BTreeMap<String, Material>,
    pub contact: Contact,
    #[serde(default)]
    pub walls: Vec<WallSpec>,
    #[serde(default)]
    pub particles: Vec<ParticleSpec>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pour: Option<Pour>,
    #[serde(default)]
    pub loads: Vec<LoadSpec>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub trace: Option<Trace>,
    #[serde(default)]
    pub output: Output,
    /// The fluid; absent means a dry scene (no fluid code runs).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fluid: Option<Fluid>,
    /// How particles and fluid exchange; defaults apply when a fluid is given without it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coupling: Option<Coupling>,
    /// A benchmark analysis whose metrics and references go into summary.json.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub analysis: Option<Analysis>,
    /// A criterion that ends the run before `time.end` (the pile at rest).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stop: Option<Stop>,
    /// When a native run writes checkpoints that `bridge resume` continues from.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub checkpoint: Option<Checkpoint>,
}

/// Checkpoints of a run (docs/howto/resume.md): every `every_steps` DEM steps and/or every
/// `every_wall_s` seconds of wall time; one is always written at an interruption.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Checkpoint {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub every_steps: Option<u64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub every_wall_s: Option<f64>,
}

impl Scene {
    /// The ids trace.csv follows: `None` every particle, else the listed ones (none when
    /// the scene has no `trace`).
    pub fn traced_ids(&self) -> Option<Vec<u64>> {
        match &self.trace {
            None => Some(Vec::new()),
            Some(Trace::All(_)) => None,
            Some(Trace::Ids(ids)) => Some(ids.clone()),
        }
    }
}

/// The simulation box; particles leaving it are removed and counted.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Domain {
    pub min: V3,
    pub max: V3,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Time {
    /// DEM time step (s).
    pub dt: f64,
    /// End time (s).
    pub end: f64,
    /// Seconds between outputs (trace rows, VTK frames).
    pub output_interval: f64,
}

/// Which particles go to trace.csv: a list of ids, or "all".
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum Trace {
    All(AllKeyword),
    Ids(Vec<u64>),
}

#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum AllKeyword {
    All,
}

fn yes() -> bool {
    true
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Output {
    /// Write vtk/ frames (one per output interval).
    #[serde(default = "yes")]
    pub vtk: bool,
}

impl Default for Output {
    fn default() -> Self {
        Self { vtk: true }
    }
}

/// Ends a run before `time.end` once the particles of a region are at rest: checked at
/// every output from `min_time` on (and not before a pour's last particle is due).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Stop {
    /// Translational + rotational kinetic energy (J) of the region's particles below which
    /// the run ends.
    pub kinetic_energy_below: f64,
    /// Whose kinetic energy: `"panel"`, `"all"` or a box or cylinder.
    pub region: StopRegion,
    /// No stop before this time (s).
    #[serde(default)]
    pub min_time: f64,
}

/// The particles a [`Stop`] measures.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum StopRegion {
    Named(StopRegionName),
    Shape(RegionSpec),
}

#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum StopRegionName {
    /// The centres over the first `disc` wall: above its plane, within its radius.
    Panel,
    /// Every particle.
    All,
}

/// Benchmark analyses (their metrics and analytical references).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum Analysis {
    /// One particle dropped onto the floor: impact speed, restitution, rebound apex.
    Impact {
        /// The particle followed.
        particle: u64,
    },
    /// One particle settling (paper section 3.1).
    Settling {
        /// The particle followed.
        particle: u64,
    },
    /// The sandpile analyses of the paper's section 4 on the final packing
    /// (`bridge analyze sandpile`), run when the run ends: sandpile.json, its figures, and
    /// the Table 2 quantities in summary.json.
    Sandpile,
    /// One-dimensional consolidation of a column (paper section 3.2).
    Consolidation {
        /// The top particle, which carries the surcharge load.
        particle: u64,
        /// Surcharge pressure (Pa) the load on `particle` stands for.
        surcharge: f64,
    },
}
