//! The fluid's part of a scene: phases, boundaries, probes, the solver's settings and the
//! coupling with the particles.

use serde::{Deserialize, Serialize};

use super::{yes, V3};

#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PhaseSpec {
    /// kg/m^3.
    pub density: f64,
    /// Dynamic viscosity (Pa s).
    pub viscosity: f64,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Phases {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub water: Option<PhaseSpec>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub air: Option<PhaseSpec>,
}

#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum BoundaryName {
    /// No slip.
    Wall,
    /// Free slip.
    Slip,
    /// Fixed pressure; flow may enter or leave.
    Open,
}

fn wall() -> BoundaryName {
    BoundaryName::Wall
}

fn open() -> BoundaryName {
    BoundaryName::Open
}

/// Per domain face; walls everywhere and an open top by default.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BoundarySpec {
    #[serde(default = "wall")]
    pub xmin: BoundaryName,
    #[serde(default = "wall")]
    pub xmax: BoundaryName,
    #[serde(default = "wall")]
    pub ymin: BoundaryName,
    #[serde(default = "wall")]
    pub ymax: BoundaryName,
    #[serde(default = "wall")]
    pub zmin: BoundaryName,
    #[serde(default = "open")]
    pub zmax: BoundaryName,
}

impl Default for BoundarySpec {
    fn default() -> Self {
        Self {
            xmin: wall(),
            xmax: wall(),
            ymin: wall(),
            ymax: wall(),
            zmin: wall(),
            zmax: open(),
        }
    }
}

impl BoundarySpec {
    /// In the order xmin, xmax, ymin, ymax, zmin, zmax.
    pub fn faces(&self) -> [BoundaryName; 6] {
        [
            self.xmin, self.xmax, self.ymin, self.ymax, self.zmin, self.zmax,
        ]
    }
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Probe {
    pub name: String,
    pub position: V3,
}

fn default_tolerance() -> f64 {
    1e-10
}

fn default_courant() -> f64 {
    0.5
}

fn one() -> f64 {
    1.0
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Fluid {
    /// Cells along x, y, z of a uniform grid over the domain.
    pub cells: [usize; 3],
    pub phases: Phases,
    /// Two-phase: water below this height (m), air above; the cell holding it gets the
    /// exact volume fraction.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub water_level: Option<f64>,
    #[serde(default)]
    pub boundaries: BoundarySpec,
    #[serde(default)]
    pub probes: Vec<Probe>,
    /// Relative residual of the pressure solve.
    #[serde(default = "default_tolerance")]
    pub pressure_tolerance: f64,
    /// Preconditioner of the native pressure solve's conjugate gradients.
    #[serde(default)]
    pub pressure_solver: PressureSolverName,
    /// Largest Courant number of a fluid sub-step; a fluid step is split when needed.
    #[serde(default = "default_courant")]
    pub max_courant: f64,
    /// Interface compression of the water fraction, 0 (central) to 1 (sharpest).
    #[serde(default = "one")]
    pub interface_compression: f64,
}

#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum PressureSolverName {
    /// Conjugate gradients preconditioned by a geometric multigrid V-cycle.
    #[default]
    Multigrid,
    /// Conjugate gradients preconditioned by diagonal incomplete Cholesky.
    PcgDic,
}

#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum VoidFractionName {
    Centre,
    #[default]
    Divided,
}

#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum DragName {
    #[default]
    DiFelice,
    SchillerNaumann,
    Stokes,
    None,
}

#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum DragTreatmentName {
    Explicit,
    #[default]
    SemiImplicit,
}

fn default_coupling_interval() -> u64 {
    100
}

fn default_eps_min() -> f64 {
    0.1
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Coupling {
    /// DEM steps per fluid step and per exchange; the fluid step is interval * time.dt.
    #[serde(default = "default_coupling_interval")]
    pub interval: u64,
    #[serde(default)]
    pub void_fraction: VoidFractionName,
    #[serde(default)]
    pub drag: DragName,
    #[serde(default = "yes")]
    pub buoyancy: bool,
    #[serde(default)]
    pub drag_treatment: DragTreatmentName,
    /// Floor of the void fraction of nearly full cells.
    #[serde(default = "default_eps_min")]
    pub void_fraction_min: f64,
    /// false: the fluid does not feel the particles.
    #[serde(default = "yes")]
    pub two_way: bool,
    /// d(eps)/dt in the continuity equation (the fluid displaced by moving particles).
    #[serde(default = "yes")]
    pub void_fraction_ddt: bool,
}

impl Default for Coupling {
    fn default() -> Self {
        Self {
            interval: default_coupling_interval(),
            void_fraction: VoidFractionName::default(),
            drag: DragName::default(),
            buoyancy: true,
            drag_treatment: DragTreatmentName::default(),
            void_fraction_min: default_eps_min(),
            two_way: true,
            void_fraction_ddt: true,
        }
    }
}
