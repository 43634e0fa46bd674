//! Checks of the scene's `stop` criterion and of the sandpile analysis (both need what the
//! run can measure: a region with a meaning, a panel to stand on).

use super::super::format::{Analysis, RegionSpec, StopRegion, StopRegionName, WallSpec};
use super::Checker;

pub(super) fn check(c: &mut Checker) {
    let scene = c.scene;
    let has_disc = scene
        .walls
        .iter()
        .any(|w| matches!(w, WallSpec::Disc { .. }));
    if scene.analysis == Some(Analysis::Sandpile) && !has_disc {
        c.err(
            "analysis",
            "the sandpile analysis needs a `disc` wall (the receiving panel)",
        );
    }
    let Some(stop) = &scene.stop else { return };
    c.positive("stop.kinetic_energy_below", stop.kinetic_energy_below);
    c.non_negative("stop.min_time", stop.min_time);
    // A min_time after time.end is allowed: a run shortened with --set time.end=... just
    // ends at time.end.
    match &stop.region {
        StopRegion::Named(StopRegionName::Panel) if !has_disc => c.err(
            "stop.region",
            "\"panel\" needs a `disc` wall (the receiving panel); give a box or a cylinder instead",
        ),
        StopRegion::Named(_) => {}
        StopRegion::Shape(RegionSpec::Box { min, max }) => {
            for k in 0..3 {
                let ordered = max[k] > min[k]; // false for NaN too
                if !ordered {
                    c.err(
                        format!("stop.region.max[{k}]"),
                        format!(
                            "must be greater than stop.region.min[{k}] ({} <= {})",
                            max[k], min[k]
                        ),
                    );
                }
            }
        }
        StopRegion::Shape(RegionSpec::Cylinder {
            axis,
            radius,
            height,
            ..
        }) => {
            c.nonzero_vec("stop.region.axis", axis);
            c.positive("stop.region.radius", *radius);
            c.positive("stop.region.height", *height);
        }
    }
}
