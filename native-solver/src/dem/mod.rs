//! Discrete element method for spheres.
//!
//! Translational and rotational motion (paper Eq. 1) under contact forces from
//! [`contact`] laws, rolling resistance from [`rolling`] models, walls from [`walls`],
//! gravity and external loads; pairs found by [`neighbours`]; new particles from
//! [`insertion`]; advanced by the velocity-Verlet scheme of [`integrator`].

pub mod contact;
pub mod energy;
pub mod forces;
pub mod insertion;
pub mod integrator;
pub mod material;
pub mod neighbours;
pub mod parallel;
pub mod particles;
pub mod phases;
pub mod rolling;
pub mod stability;
pub mod walls;
