//! Fluid-particle drag laws. Each gives the drag coefficient beta (N s/m) of one particle,
//! so that the drag force is F_d = beta (U_f - U_p); beta depends on |U_f - U_p| through
//! the particle Reynolds number. Both modes use these functions.

pub mod di_felice_1994;
pub mod schiller_naumann_1933;
pub mod stokes;

pub use di_felice_1994::DiFelice1994;
pub use schiller_naumann_1933::SchillerNaumann1933;
pub use stokes::Stokes;

/// The fluid a particle reads from the cell holding its centre (paper section 2.4).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FluidAt {
    /// Mixture density (kg/m^3).
    pub density: f64,
    /// Mixture dynamic viscosity (Pa s).
    pub viscosity: f64,
    /// Void fraction of the cell.
    pub eps: f64,
}

pub trait DragLaw {
    /// Drag coefficient beta (N s/m) for a sphere of diameter `d` (m) moving at relative
    /// speed `u_rel` (m/s) through `fluid`.
    fn beta(&self, fluid: &FluidAt, d: f64, u_rel: f64) -> f64;
}

/// The drag laws a scene can name.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DragModel {
    DiFelice,
    SchillerNaumann,
    Stokes,
    None,
}

impl DragModel {
    pub fn name(&self) -> &'static str {
        match self {
            DragModel::DiFelice => "di_felice_1994",
            DragModel::SchillerNaumann => "schiller_naumann_1933",
            DragModel::Stokes => "stokes",
            DragModel::None => "none",
        }
    }

    #[inline]
    pub fn beta(&self, fluid: &FluidAt, d: f64, u_rel: f64) -> f64 {
        match self {
            DragModel::DiFelice => DiFelice1994.beta(fluid, d, u_rel),
            DragModel::SchillerNaumann => SchillerNaumann1933.beta(fluid, d, u_rel),
            DragModel::Stokes => Stokes.beta(fluid, d, u_rel),
            DragModel::None => 0.0,
        }
    }
}
