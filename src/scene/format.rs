//! The scene file format (JSON, SI units). Every field is documented in docs/scene-format.md.
//!
//! Unknown keys are errors (`deny_unknown_fields`); defaults are filled in on reading, so
//! serialising a [`Scene`] gives the scene exactly as run (`scene.json` in a run folder).

use std::collections::BTreeMap;

use native_solver::dem::material::Material;
use serde::{Deserialize, Serialize};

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

#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum ContactModelName {
    Hertz,
    Hooke,
}

#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum RollingName {
    /// Zhou et al. (1999), the paper's Eq. 17.
    #[default]
    ConstantTorque,
    Epsd,
}

fn default_skin_ratio() -> f64 {
    0.25
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Contact {
    pub model: ContactModelName,
    /// Hooke only: k_n (N/m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub normal_stiffness: Option<f64>,
    /// Hooke only: k_t (N/m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tangential_stiffness: Option<f64>,
    #[serde(default)]
    pub rolling: RollingName,
    /// Verlet skin as a fraction of the largest particle diameter (LIGGGHTS `neighbor`).
    #[serde(default = "default_skin_ratio")]
    pub skin: f64,
}

fn default_z() -> V3 {
    [0.0, 0.0, 1.0]
}

/// Walls, by `type`.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum WallSpec {
    /// One-sided infinite plane; `normal` points to where particles are.
    Plane {
        point: V3,
        normal: V3,
        material: String,
    },
    /// The six faces of the domain box.
    Domain { material: String },
    /// Lateral surface of a finite cylinder from `center` (bottom centre) along `axis`.
    Cylinder {
        center: V3,
        #[serde(default = "default_z")]
        axis: V3,
        radius: f64,
        height: f64,
        material: String,
    },
    /// Cone frustum (hopper): radius `radius_bottom` at `center`, `radius_top` at `height`.
    Cone {
        center: V3,
        #[serde(default = "default_z")]
        axis: V3,
        radius_bottom: f64,
        radius_top: f64,
        height: f64,
        material: String,
    },
    /// Flat disc (receiving panel), two-sided.
    Disc {
        center: V3,
        #[serde(default = "default_z")]
        normal: V3,
        radius: f64,
        material: String,
    },
    /// Ring baffle: a band of `height` standing at `radius` on the plane through `center`
    /// normal to `axis` (the paper's 2 mm baffle round the panel).
    Ring {
        center: V3,
        #[serde(default = "default_z")]
        axis: V3,
        radius: f64,
        height: f64,
        material: String,
    },
}

impl WallSpec {
    pub fn material(&self) -> &str {
        match self {
            WallSpec::Plane { material, .. }
            | WallSpec::Domain { material }
            | WallSpec::Cylinder { material, .. }
            | WallSpec::Cone { material, .. }
            | WallSpec::Disc { material, .. }
            | WallSpec::Ring { material, .. } => material,
        }
    }
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ParticleSpec {
    pub id: u64,
    pub position: V3,
    #[serde(default)]
    pub velocity: V3,
    #[serde(default)]
    pub angular_velocity: V3,
    pub diameter: f64,
    pub material: String,
}

/// A region particles are poured into.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum RegionSpec {
    Box {
        min: V3,
        max: V3,
    },
    Cylinder {
        center: V3,
        #[serde(default = "default_z")]
        axis: V3,
        radius: f64,
        height: f64,
    },
}

#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum DistributionBasis {
    /// Cumulative fraction by mass (sieve curves).
    #[default]
    Mass,
    /// Cumulative fraction by number of particles.
    Number,
}

fn default_interval() -> f64 {
    0.005
}
fn default_attempts() -> usize {
    200
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Pour {
    pub region: RegionSpec,
    /// Total number of particles to insert.
    pub count: usize,
    /// Particles per second.
    pub rate: f64,
    pub material: String,
    /// Monosized pour: the diameter (m). Give this or `size_distribution`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub diameter: Option<f64>,
    /// Cumulative size distribution [[d (m), fraction passing], ...], ascending, ending at 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub size_distribution: Option<Vec<[f64; 2]>>,
    #[serde(default)]
    pub distribution_basis: DistributionBasis,
    #[serde(default)]
    pub velocity: V3,
    #[serde(default)]
    pub seed: u64,
    #[serde(default)]
    pub start: f64,
    /// Seconds between insertion events.
    #[serde(default = "default_interval")]
    pub interval: f64,
    /// Random placements tried per particle and event before it waits for the next event.
    #[serde(default = "default_attempts")]
    pub max_attempts: usize,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LoadSpec {
    pub particle: u64,
    /// Constant force (N).
    pub force: V3,
    /// Applied from this time on (s).
    #[serde(default)]
    pub from: f64,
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
