//! The coupling physics both modes share (paper sections 2.2 and 2.4): void fraction,
//! drag, buoyancy and the bookkeeping of the exchange. `bridge run --external` calls the
//! same functions with the particle state from LIGGGHTS and the fluid from OpenFOAM, so a
//! difference between the modes points at an engine, not at two copies of a formula.

// Per-particle loops index several particle arrays at once.
#![allow(clippy::needless_range_loop)]

pub mod buoyancy;
pub mod drag;
pub mod exchange;
pub mod single_particle;
pub mod void_fraction;

pub use drag::DragModel;
pub use void_fraction::VoidFractionMethod;

/// How the drag enters the two phases.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DragTreatment {
    /// The force of the exchange is held for the coupling interval on the particle and
    /// given to the fluid as an explicit source (CFDEMcoupling's default). Unstable once
    /// the fluid step exceeds about the particle relaxation time m / beta.
    Explicit,
    /// The coefficient beta is held: the particle integrator and the fluid momentum
    /// equation both apply beta (u_f - u_p) implicitly in their own velocity.
    SemiImplicit,
}

impl DragTreatment {
    pub fn name(&self) -> &'static str {
        match self {
            DragTreatment::Explicit => "explicit",
            DragTreatment::SemiImplicit => "semi_implicit",
        }
    }
}

/// The coupling a scene asked for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CouplingModel {
    /// DEM steps per fluid step and exchange.
    pub interval: u64,
    pub void_fraction: VoidFractionMethod,
    pub drag: DragModel,
    pub buoyancy: bool,
    pub treatment: DragTreatment,
    /// Floor of the void fraction of nearly full cells.
    pub void_fraction_min: f64,
    /// false: the fluid does not feel the particles (its void fraction stays 1).
    pub two_way: bool,
    /// Keep d(eps)/dt in the continuity equation. Without it the fluid takes each new void
    /// fraction as if it had always been there (no displacement flow; the water volume
    /// eps alpha V then follows the particles instead of being conserved).
    pub ddt_void_fraction: bool,
}

impl CouplingModel {
    pub fn modules(&self) -> Vec<String> {
        let mut m = vec![
            format!("void_fraction:{}", self.void_fraction.name()),
            format!("drag:{}", self.drag.name()),
            format!("drag_treatment:{}", self.treatment.name()),
        ];
        if self.buoyancy {
            m.push("buoyancy".into());
        }
        m.push(if self.two_way { "two_way" } else { "one_way" }.into());
        if self.two_way && !self.ddt_void_fraction {
            m.push("no_ddt_void_fraction".into());
        }
        m
    }
}
