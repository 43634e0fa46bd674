//! The recording's messages (docs/recording.md). Their JSON Schemas, which MCAP readers such
//! as Foxglove use, are derived from these types by `schemars`; a field an engine does not
//! measure is left out of the message (never written as zero).

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use native_solver::Vec3;

#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Xyz {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

impl From<Vec3> for Xyz {
    fn from(v: Vec3) -> Self {
        Self {
            x: v.x,
            y: v.y,
            z: v.z,
        }
    }
}

impl From<Xyz> for Vec3 {
    fn from(v: Xyz) -> Self {
        Vec3::new(v.x, v.y, v.z)
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct GridInfo {
    pub n: [usize; 3],
    pub origin: Xyz,
    pub h: [f64; 3],
}

impl GridInfo {
    pub fn grid(&self) -> native_solver::cfd::grid::Grid {
        native_solver::cfd::grid::Grid {
            n: self.n,
            origin: self.origin.into(),
            h: self.h,
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct ProbeInfo {
    pub name: String,
    /// Linear index of the cell it reads (x fastest).
    pub cell: usize,
}

/// Once, at t = 0: what the run is.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct RunInfo {
    pub time: f64,
    pub scene: String,
    pub source: String,
    /// "native" or "external".
    pub mode: String,
    pub dt: f64,
    pub output_interval: f64,
    pub coupling_interval: Option<u64>,
    /// The traced ids; null: every particle.
    pub trace_ids: Option<Vec<u64>>,
    /// Material names by index.
    pub materials: Vec<String>,
    pub vtk: bool,
    pub grid: Option<GridInfo>,
    pub probes: Vec<ProbeInfo>,
    /// "output", "exchange" or "none".
    pub fields: String,
    /// In a segment written by `bridge resume` (run.1.mcap, ...): where it takes over from
    /// the segment before. Absent in run.mcap.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub resumed: Option<ResumedInfo>,
}

/// Where a resumed run's recording segment takes over (docs/howto/resume.md): the earlier
/// segment's first `previous_messages` messages are the run up to the checkpoint, and what
/// it holds after them (the run went on a little past the checkpoint before it stopped)
/// is replaced by this segment.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct ResumedInfo {
    /// This segment's number (1: run.1.mcap).
    pub segment: u32,
    /// The checkpoint's DEM step and time.
    pub step: u64,
    pub time: f64,
    /// How many messages the earlier segment had written at the checkpoint (absent: cut
    /// at the checkpoint's time instead).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub previous_messages: Option<u64>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct ParticleMsg {
    pub id: u64,
    pub position: Xyz,
    pub velocity: Xyz,
    pub angular_velocity: Xyz,
    pub radius: f64,
    pub material: u16,
    /// The total force on the particle (N) at that time, where the engine reports it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub force: Option<Xyz>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct ParticlesMsg {
    pub time: f64,
    pub step: u64,
    /// The exchange number (1 = the first), on /exchange/particles.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub exchange: Option<u64>,
    /// In the engine's storage order.
    pub particles: Vec<ParticleMsg>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct EnergyMsg {
    pub time: f64,
    pub translational: f64,
    pub rotational: f64,
    pub gravitational: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub elastic: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub total: Option<f64>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct FluidTotalsMsg {
    pub time: f64,
    pub water_volume: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kinetic_energy: Option<f64>,
    pub max_speed: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub courant: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub substeps: Option<usize>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pressure_iterations: Option<usize>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pressure_residual: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub continuity_error: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha_clipped: Option<f64>,
    pub floored_cells: usize,
    /// Net water volume that has left through open faces since the start (m^3); absent in
    /// external recordings (OpenFOAM's patch fluxes are not read back).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub water_outflow: Option<f64>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct FluidFieldsMsg {
    pub time: f64,
    pub n: [usize; 3],
    /// Cell-centred velocity, [ux, uy, uz] per cell, cells x fastest.
    #[serde(rename = "U")]
    pub u: Vec<f64>,
    pub p: Vec<f64>,
    pub p_rgh: Vec<f64>,
    pub alpha: Vec<f64>,
    pub voidfraction: Vec<f64>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct ForceMsg {
    pub id: u64,
    pub beta: f64,
    pub u_fluid: Xyz,
    pub drag: Xyz,
    pub buoyancy: Xyz,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct ForcesMsg {
    pub time: f64,
    pub exchange: u64,
    pub semi_implicit: bool,
    pub forces: Vec<ForceMsg>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct VoidFractionMsg {
    pub time: f64,
    pub exchange: u64,
    pub method: String,
    pub min: f64,
    pub floored: usize,
    /// The cells with a void fraction below 1 and their void fractions.
    pub cells: Vec<usize>,
    pub eps: Vec<f64>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct ExchangeScalarsMsg {
    pub time: f64,
    pub exchange: u64,
    pub step: u64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pressure_iterations: Option<usize>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pressure_iterations_total: Option<usize>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pressure_residual: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub substeps: Option<usize>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub courant: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub continuity_error: Option<f64>,
    pub particle_kinetic_energy: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fluid_kinetic_energy: Option<f64>,
    pub water_volume: f64,
    /// As in [`FluidTotalsMsg`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub water_outflow: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub balance_error: Option<f64>,
    pub seconds_dem: f64,
    pub seconds_fluid: f64,
    pub seconds_exchange: f64,
    pub wall_seconds: f64,
}
