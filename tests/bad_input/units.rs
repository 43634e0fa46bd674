//! Values clearly in the wrong units (mm for m, g/cm^3 for kg/m^3, GPa for Pa) and values
//! out of their range or of the wrong type.

use serde_json::json;

use super::*;

pub fn cases() -> Vec<SceneCase> {
    vec![
        case(
            "diameter in mm given as metres",
            with(
                with(good(), "domain.max", json!([0.01, 0.01, 0.01])),
                "particles",
                json!([{"id": 1, "position": [0.005, 0.005, 0.005], "diameter": 2, "material": "sand"}]),
            ),
            &[
                "particles[0].diameter",
                "units? a diameter of 2 m in a 0.01 m domain",
            ],
        ),
        case(
            "pour diameter in mm",
            with(
                good(),
                "pour",
                json!({"region": {"type": "box", "min": [0, 0, 0.04], "max": [0.02, 0.02, 0.05]},
                       "count": 10, "rate": 100, "material": "sand", "diameter": 2}),
            ),
            &["pour.diameter", "units?"],
        ),
        case(
            "density in g/cm^3",
            with(good(), "materials.sand.density", json!(2.65)),
            &["materials.sand.density", "units?", "2650"],
        ),
        case(
            "Young's modulus in GPa",
            with(good(), "materials.sand.youngs_modulus", json!(70)),
            &["materials.sand.youngs_modulus", "units?", "7e10"],
        ),
        case(
            "gravity in mm/s^2",
            with(good(), "gravity", json!([0, 0, -9810])),
            &["gravity", "units?", "9.81"],
        ),
        case(
            "water density in g/cm^3",
            with(wet(), "fluid.phases.water.density", json!(1.0)),
            &["fluid.phases.water.density", "units?", "998.2"],
        ),
        case(
            "negative diameter",
            with(good(), "particles.1.diameter", json!(-0.001)),
            &["particles[1].diameter", "positive"],
        ),
        case(
            "output interval shorter than dt",
            with(good(), "time.output_interval", json!(1e-6)),
            &["time.output_interval", "shorter than time.dt"],
        ),
        case(
            "wall of an unknown material",
            with(good(), "walls.0.material", json!("steel")),
            &["walls[0].material", "unknown material 'steel'"],
        ),
        case(
            "a number given as text",
            with(good(), "time.dt", json!("1e-5")),
            &["time.dt", "expected f64"],
        ),
    ]
}

#[test]
fn wrong_units_and_values_are_refused() {
    refuse_all(&cases());
}
