//! Fluid settings: water level outside the domain, probes outside, cells that a particle
//! alone overfills with the centre method, phases and cells that make no fluid.

use serde_json::json;

use super::*;

pub fn cases() -> Vec<SceneCase> {
    vec![
        case(
            "water level above the domain",
            with(wet(), "fluid.water_level", json!(0.08)),
            &["fluid.water_level", "above the domain", "between them"],
        ),
        case(
            "water level below the domain",
            with(wet(), "fluid.water_level", json!(-0.01)),
            &["fluid.water_level", "below the domain"],
        ),
        case(
            "probe outside the domain",
            with(
                wet(),
                "fluid.probes",
                json!([{"name": "p", "position": [0.01, 0.01, 0.2]}]),
            ),
            &[
                "fluid.probes[0].position",
                "inside the domain [0.0, 0.0, 0.0]..[0.02, 0.02, 0.05]",
            ],
        ),
        case(
            "cells smaller than a particle with the centre method",
            with(
                with(wet(), "fluid.cells", json!([40, 40, 100])),
                "coupling.void_fraction",
                json!("centre"),
            ),
            &["fluid.cells", "larger than a cell", "\"divided\""],
        ),
        case(
            "water level with one phase",
            with(
                wet(),
                "fluid.phases",
                json!({"water": {"density": 998.2, "viscosity": 1e-3}}),
            ),
            &["fluid.water_level", "only applies with both phases"],
        ),
        case(
            "zero cells",
            with(wet(), "fluid.cells", json!([10, 0, 25])),
            &["fluid.cells[1]", "at least 1"],
        ),
        case(
            "negative viscosity",
            with(wet(), "fluid.phases.air.viscosity", json!(-1.8e-5)),
            &["fluid.phases.air.viscosity", "positive"],
        ),
    ]
}

#[test]
fn bad_fluid_settings_are_refused() {
    refuse_all(&cases());
}
