//! Benchmark analyses named by a scene's `analysis`: they watch the run at every output
//! and add their metrics and analytical references to summary.json.
//! - [`settling`]: one particle settling from air into water (paper section 3.1);
//! - [`consolidation`]: Terzaghi consolidation of a particle column (section 3.2).

pub mod consolidation;
pub mod impact;
pub mod sandpile;
pub mod settling;
pub mod terzaghi;

use native_solver::pipeline::coupled::FluidCoupling;
use native_solver::Vec3;
use serde_json::Value;

use crate::scene::format::{Analysis, Scene};

/// What an analysis sees of a run at one output time (either mode).
pub struct Snapshot<'a> {
    pub time: f64,
    pub ids: &'a [u64],
    pub pos: &'a [Vec3],
    pub vel: &'a [Vec3],
    pub radius: &'a [f64],
    /// Drag coefficients of the last exchange (any order).
    pub beta: &'a [f64],
    /// Cell pressure and void fraction of the fluid.
    pub p: Option<&'a [f64]>,
    pub eps: Option<&'a [f64]>,
}

/// The fixed facts of the run an analysis needs.
pub struct Context<'a> {
    pub fluid: Option<&'a FluidCoupling>,
    pub gravity: Vec3,
    /// Hooke normal stiffness (N/m), when the contact law is Hooke.
    pub kn: Option<f64>,
}

pub trait Analyser {
    /// Called at the start and at every output time.
    fn observe(&mut self, s: &Snapshot);
    /// Metrics at the end of the run.
    fn metrics(&self) -> Vec<(String, Value)>;
    /// Files for the run folder (name, contents): analytical references.
    fn files(&self) -> Vec<(String, String)> {
        Vec::new()
    }
    /// What the analysis has gathered so far, for a checkpoint (CBOR).
    fn save(&self) -> Vec<u8>;
    /// Takes what [`Analyser::save`] gave, in a resumed run.
    fn restore(&mut self, state: &[u8]) -> Result<(), crate::output::state::DecodeError>;
}

/// Adds the analysis' metrics to `metrics` and writes its files into `out`; the error
/// names the file that could not be written.
pub fn finish(
    a: &dyn Analyser,
    metrics: &mut serde_json::Map<String, Value>,
    out: &std::path::Path,
) -> std::io::Result<()> {
    for (k, v) in a.metrics() {
        metrics.insert(k, v);
    }
    for (name, text) in a.files() {
        crate::output::write_atomic(&out.join(&name), text.as_bytes())
            .map_err(|e| std::io::Error::new(e.kind(), format!("writing {name}: {e}")))?;
    }
    Ok(())
}

/// The scene's analysis for a run with the fluid coupling `fluid` (either mode).
pub fn for_run(scene: &Scene, fluid: Option<&FluidCoupling>) -> Option<Box<dyn Analyser>> {
    let kn = match scene.contact.model {
        crate::scene::format::ContactModelName::Hooke => scene.contact.normal_stiffness,
        crate::scene::format::ContactModelName::Hertz => None,
    };
    let ctx = Context {
        fluid,
        gravity: crate::scene::v3(&scene.gravity),
        kn,
    };
    for_scene(scene, &ctx)
}

pub fn for_scene(scene: &Scene, ctx: &Context) -> Option<Box<dyn Analyser>> {
    match scene.analysis.as_ref()? {
        Analysis::Settling { particle } => {
            Some(Box::new(settling::Settling::new(scene, ctx, *particle)?))
        }
        Analysis::Impact { particle } => {
            Some(Box::new(impact::Impact::new(scene, ctx, *particle)?))
        }
        // At the end of the run, on the run folder: crate::run::sandpile_end.
        Analysis::Sandpile => None,
        Analysis::Consolidation {
            particle,
            surcharge,
        } => Some(Box::new(consolidation::Consolidation::new(
            scene, ctx, *particle, *surcharge,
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
