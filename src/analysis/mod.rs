//! Benchmark analyses named by a scene's `analysis`: they watch the run at every output
//! and add their metrics and analytical references to summary.json.
//! - [`settling`]: one particle settling from air into water (paper section 3.1);
//! - [`consolidation`]: Terzaghi consolidation of a particle column (section 3.2).

pub mod consolidation;
pub mod settling;
pub mod terzaghi;

use native_solver::pipeline::coupled::{CoupledModel, CoupledState};
use serde_json::Value;

use crate::scene::format::{Analysis, Scene};

pub trait Analyser {
    /// Called at the start and at every output time.
    fn observe(&mut self, model: &CoupledModel, state: &CoupledState);
    /// Metrics at the end of the run.
    fn metrics(&self, model: &CoupledModel, state: &CoupledState) -> Vec<(String, Value)>;
    /// Files for the run folder (name, contents): analytical references.
    fn files(&self) -> Vec<(String, String)> {
        Vec::new()
    }
}

pub fn for_scene(scene: &Scene, model: &CoupledModel) -> Option<Box<dyn Analyser>> {
    match scene.analysis.as_ref()? {
        Analysis::Settling { particle } => {
            Some(Box::new(settling::Settling::new(scene, model, *particle)?))
        }
        Analysis::Consolidation {
            particle,
            surcharge,
        } => Some(Box::new(consolidation::Consolidation::new(
            scene, model, *particle, *surcharge,
        )?)),
    }
}

/// Linear interpolation of the time at which `z` first crosses `level` going down.
pub(crate) fn crossing_time(samples: &[(f64, f64)], level: f64) -> Option<f64> {
    samples.windows(2).find_map(|w| {
        let ((t0, z0), (t1, z1)) = (w[0], w[1]);
        (z0 > level && z1 <= level).then(|| t0 + (t1 - t0) * (z0 - level) / (z0 - z1))
    })
}
