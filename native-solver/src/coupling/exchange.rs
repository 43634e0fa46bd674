//! One exchange: particle forces from the fluid (Eqs. 4-9, read in the cell of the
//! centre), and the cell sources the fluid receives, spread by the weights of Eq. 10.
//! The bookkeeping is exact: sum_j f_j V_j = sum_i w_ij F_i summed = sum_i F_i, because
//! the weights of every particle sum to one.

use super::buoyancy::buoyancy;
use super::drag::FluidAt;
use super::void_fraction::VoidFraction;
use super::{CouplingModel, DragTreatment};
use crate::cfd::grid::Grid;
use crate::cfd::{FluidModel, FluidState, Sources};
use crate::math::Vec3;

/// The cell values of a fluid an exchange reads: the native solver's state, or the fields
/// OpenFOAM hands back in external mode.
pub trait CellFluid {
    /// Cell-centred (interstitial) velocity.
    fn velocity(&self, cell: usize) -> Vec3;
    /// Water fraction (1 for a water-only fluid).
    fn alpha(&self, cell: usize) -> f64;
}

/// The native fluid seen cell by cell.
pub struct NativeFluid<'a> {
    pub state: &'a FluidState,
    pub grid: &'a Grid,
}

impl CellFluid for NativeFluid<'_> {
    fn velocity(&self, cell: usize) -> Vec3 {
        self.state.cell_velocity(self.grid, cell)
    }
    fn alpha(&self, cell: usize) -> f64 {
        self.state.alpha_at(cell)
    }
}

/// Cell-centred fields (external mode).
#[derive(Clone, Debug, Default)]
pub struct CellFields {
    pub u: Vec<Vec3>,
    pub p: Vec<f64>,
    pub p_rgh: Vec<f64>,
    pub alpha: Vec<f64>,
}

impl CellFluid for CellFields {
    fn velocity(&self, cell: usize) -> Vec3 {
        self.u[cell]
    }
    fn alpha(&self, cell: usize) -> f64 {
        self.alpha[cell]
    }
}

/// Per particle (in the current particle order): what the fluid does to it.
#[derive(Clone, Debug, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ParticleForces {
    /// Drag coefficient (N s/m).
    pub beta: Vec<f64>,
    /// Fluid velocity at the particle: the mean of its cells' velocities, weighted as its
    /// volume is spread ([`read_velocity`]).
    pub u_fluid: Vec<Vec3>,
    /// Drag at the exchange, beta (u_f - u_p) (N).
    pub drag: Vec<Vec3>,
    pub buoyancy: Vec<Vec3>,
}

/// The particle state an exchange reads.
pub struct ParticleView<'a> {
    pub pos: &'a [Vec3],
    pub vel: &'a [Vec3],
    pub radius: &'a [f64],
}

/// Forces on the particles from the fluid state as it is.
pub fn particle_forces(
    coupling: &CouplingModel,
    fluid: &FluidModel,
    state: &dyn CellFluid,
    vf: &VoidFraction,
    p: &ParticleView,
) -> ParticleForces {
    let n = p.pos.len();
    let mut out = ParticleForces {
        beta: Vec::with_capacity(n),
        u_fluid: Vec::with_capacity(n),
        drag: Vec::with_capacity(n),
        buoyancy: Vec::with_capacity(n),
    };
    for k in 0..n {
        let c = vf.weights.centre_cell[k] as usize;
        let (rho, mu) = fluid.mixture(state.alpha(c));
        let at = FluidAt {
            density: rho,
            viscosity: mu,
            eps: vf.eps[c],
        };
        let uf = read_velocity(state, vf, k);
        let rel = uf - p.vel[k];
        let d = 2.0 * p.radius[k];
        let beta = coupling.drag.beta(&at, d, rel.norm());
        let volume = 4.0 / 3.0 * std::f64::consts::PI * p.radius[k].powi(3);
        out.beta.push(beta);
        out.u_fluid.push(uf);
        out.drag.push(beta * rel);
        out.buoyancy.push(if coupling.buoyancy {
            buoyancy(rho, volume, &fluid.gravity)
        } else {
            Vec3::zeros()
        });
    }
    out
}

/// The fluid velocity particle `k` reads: sum_j w_j U_j / sum_j w_j over the cells its
/// volume is spread over (the centre cell alone with the `centre` method). Reading the
/// cells it is spread over is what balances semi-implicit drag: the cells take
/// sum_j w_j beta (U_j - u_p), the particle beta (U_read - u_p), equal for this U_read.
/// With the centre cell's velocity alone a particle spread over cells moving differently
/// left up to 45% of the exchange unbalanced (cells of half a diameter, docs/extremes.md).
pub fn read_velocity(state: &dyn CellFluid, vf: &VoidFraction, k: usize) -> Vec3 {
    let (mut sum, mut weight) = (Vec3::zeros(), 0.0);
    for (c, w) in vf.weights.of(k) {
        sum += w * state.velocity(c);
        weight += w;
    }
    if weight > 0.0 {
        sum / weight
    } else {
        state.velocity(vf.weights.centre_cell[k] as usize)
    }
}

/// Cell sources for the fluid (empty for one-way coupling).
pub fn cell_sources(
    coupling: &CouplingModel,
    fluid: &FluidModel,
    vf: &VoidFraction,
    forces: &ParticleForces,
    vel: &[Vec3],
) -> Sources {
    if !coupling.two_way {
        return Sources::default();
    }
    let cells = fluid.grid.cells();
    let inv_v = 1.0 / fluid.grid.cell_volume();
    let mut s = Sources {
        k: Vec::new(),
        k_up: Vec::new(),
        f_particles: vec![Vec3::zeros(); cells],
    };
    let semi = coupling.treatment == DragTreatment::SemiImplicit;
    if semi {
        s.k = vec![0.0; cells];
        s.k_up = vec![Vec3::zeros(); cells];
    }
    for k in 0..forces.beta.len() {
        let explicit = if semi {
            forces.buoyancy[k]
        } else {
            forces.buoyancy[k] + forces.drag[k]
        };
        for (c, w) in vf.weights.of(k) {
            s.f_particles[c] += (w * inv_v) * explicit;
            if semi {
                s.k[c] += w * inv_v * forces.beta[k];
                s.k_up[c] += (w * inv_v * forces.beta[k]) * vel[k];
            }
        }
    }
    s
}

/// Totals of one exchange, for the conservation check: the force the particles are given
/// and the force the cells are given (both as forces on the particles, N).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Balance {
    pub on_particles: Vec3,
    pub from_cells: Vec3,
}

impl Balance {
    /// |difference| over the larger magnitude (0 when both vanish).
    pub fn relative_error(&self) -> f64 {
        let scale = self.on_particles.norm().max(self.from_cells.norm());
        if scale == 0.0 {
            0.0
        } else {
            (self.on_particles - self.from_cells).norm() / scale
        }
    }
}

/// The balance of an exchange: what the particles are given against what the cell
/// sources amount to, sum_j V_j (f_j + K_j U_j - (K U_p)_j) with U_j the cell velocity.
/// Equal to round-off for both treatments: with semi-implicit drag because every particle
/// reads the velocity of the cells it is spread over ([`read_velocity`]).
pub fn balance(
    fluid: &FluidModel,
    state: &dyn CellFluid,
    src: &Sources,
    forces: &ParticleForces,
) -> Balance {
    let v = fluid.grid.cell_volume();
    let mut b = Balance::default();
    for k in 0..forces.beta.len() {
        b.on_particles += forces.buoyancy[k] + forces.drag[k];
    }
    for c in 0..src.f_particles.len() {
        let mut f = src.f_particles[c];
        // A cell without drag coefficient adds K U - (K U_p) = +-0 per component, and one
        // without force adds +-0 to the sum: the sum starts at +0 and so is never -0,
        // and +-0 leaves it as it is. Such cells (most, around a few particles) are
        // skipped without reading their velocity: the same sum to the bit.
        let drag = !src.k.is_empty() && (src.k[c] != 0.0 || src.k_up[c] != Vec3::zeros());
        if drag {
            f += src.k[c] * state.velocity(c) - src.k_up[c];
        } else if f == Vec3::zeros() {
            continue;
        }
        b.from_cells += f * v;
    }
    b
}
