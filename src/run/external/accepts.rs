//! What external mode can take, checked before either engine starts (`bridge run
//! --external`, `bridge check --external`): a scene that the native checks accept must also
//! build as a LIGGGHTS input ([`super::input::build`] refuses what LIGGGHTS cannot do, such
//! as `pour.size_distribution`), and its fluid step must meet the Courant limit, as
//! OpenFOAM runs the fluid step unsplit where the native fluid sub-steps it.

use crate::scene::format::Scene;
use crate::scene::{fluid_stability, stability, SceneError, SceneErrors};

/// Ok where external mode can run a scene that has passed the native validation.
pub fn check(scene: &Scene) -> Result<(), SceneErrors> {
    let mut errors = Vec::new();
    if let Err(e) = super::input::build(scene) {
        errors.push(SceneError::new("external mode", e.to_string()));
    }
    let v_max = stability::analyse(scene).v_max;
    if let Some(e) = fluid_stability::analyse(scene, v_max).and_then(|f| f.external_courant_error) {
        errors.push(e);
    }
    if errors.is_empty() {
        Ok(())
    } else {
        Err(SceneErrors(errors))
    }
}
