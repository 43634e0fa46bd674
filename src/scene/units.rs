//! Values far outside any physical range of a granular or fluid scene, nearly always a unit
//! slip (g/cm^3 for kg/m^3, GPa for Pa, mm/s^2 for m/s^2). Each error names the field, the
//! unit the scene uses and a likely intended value. The bounds are wide: the lightest solid
//! grains (expanded polystyrene beads, about 15 kg/m^3), the softest DEM contacts (gels,
//! about 1e3 Pa) and surface gravities up to Jupiter's (25 m/s^2) pass with room to spare.

use super::error::SceneError;
use super::format::*;
use super::names;

/// kg/m^3: below this a density is taken as g/cm^3.
const DENSITY_MIN: f64 = 5.0;
/// Pa: below this a Young's modulus is taken as given in MPa or GPa.
const YOUNGS_MIN: f64 = 100.0;
/// m/s^2: above this gravity is taken as given in mm/s^2 or cm/s^2.
const GRAVITY_MAX: f64 = 1000.0;

pub fn check(scene: &Scene) -> Vec<SceneError> {
    let mut errors = Vec::new();
    for (name, m) in &scene.materials {
        // As validate names materials: a key that is not a plain name is shown quoted.
        let key = match names::check("", name, names::Kind::Key) {
            Ok(()) => name.clone(),
            Err(_) => names::shown(name),
        };
        if m.density > 0.0 && m.density < DENSITY_MIN {
            errors.push(SceneError::new(
                format!("materials.{key}.density"),
                format!(
                    "units? {} kg/m^3 is lighter than any solid grain; densities are in kg/m^3 ({} g/cm^3 is {})",
                    m.density,
                    m.density,
                    m.density * 1000.0
                ),
            ));
        }
        if m.youngs_modulus > 0.0 && m.youngs_modulus < YOUNGS_MIN {
            errors.push(SceneError::new(
                format!("materials.{key}.youngs_modulus"),
                format!(
                    "units? {} Pa is softer than any granular contact; moduli are in Pa ({} GPa is {:e}, {} MPa is {:e})",
                    m.youngs_modulus,
                    m.youngs_modulus,
                    m.youngs_modulus * 1e9,
                    m.youngs_modulus,
                    m.youngs_modulus * 1e6
                ),
            ));
        }
    }
    let g = scene.gravity.iter().map(|x| x * x).sum::<f64>().sqrt();
    if g > GRAVITY_MAX {
        errors.push(SceneError::new(
            "gravity",
            format!(
                "units? |g| = {g} m/s^2; gravity is in m/s^2 (9.81 on Earth, {:.4} if this was mm/s^2)",
                g / 1000.0
            ),
        ));
    }
    if let Some(f) = &scene.fluid {
        for (name, ph) in [("water", &f.phases.water), ("air", &f.phases.air)] {
            let Some(ph) = ph else { continue };
            // Air is about 1.2 kg/m^3: only liquids are held to the solid bound.
            if name == "water" && ph.density > 0.0 && ph.density < DENSITY_MIN {
                errors.push(SceneError::new(
                    format!("fluid.phases.{name}.density"),
                    format!(
                        "units? {} kg/m^3 is lighter than any liquid; densities are in kg/m^3 (water is 998.2)",
                        ph.density
                    ),
                ));
            }
        }
    }
    errors
}
