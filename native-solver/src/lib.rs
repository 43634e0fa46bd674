//! `native-solver`: the built-in solver behind `bridge run --native`.
//!
//! The crate is split by concern, following the layout of the project:
//! - [`dem`]: discrete elements: particles, contact laws, rolling resistance, walls,
//!   neighbour search, insertion, time integration.
//! - [`pipeline`]: assembles only the models a scene names and advances them one step.
//!
//! Units are SI throughout (m, kg, s, N, Pa). Every model documents its parameters.
//! The fluid (`cfd`) and the coupling physics (`coupling`) join in later issues; a dry
//! scene never touches them.

pub mod cfd;
pub mod coupling;
pub mod dem;
pub mod math;
pub mod pipeline;
mod simd;

pub use math::Vec3;
