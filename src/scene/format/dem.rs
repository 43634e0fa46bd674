//! The particles' part of a scene: contact model, walls, particles, pour and loads.

use serde::{Deserialize, Serialize};

use super::V3;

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

impl Pour {
    /// The smallest diameter the pour inserts (m): its `diameter`, or the first point of its
    /// `size_distribution`; 0 when it gives neither.
    pub fn smallest_diameter(&self) -> f64 {
        self.diameter
            .or_else(|| self.size_distribution.as_ref()?.first().map(|x| x[0]))
            .unwrap_or(0.0)
    }

    /// The largest diameter the pour inserts (m): its `diameter`, or the last point of its
    /// `size_distribution`; 0 when it gives neither.
    pub fn largest_diameter(&self) -> f64 {
        self.diameter
            .or_else(|| self.size_distribution.as_ref()?.last().map(|x| x[0]))
            .unwrap_or(0.0)
    }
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
