//! The scene's pour in the LIGGGHTS input. As `run --external` has it ([`PourBy::Bridge`]):
//! only the count `bridge_inserted`, bridge creating the particles at each event
//! ([`super::placement`]). As `bridge bench pile` has it ([`PourBy::Liggghts`], it measures
//! LIGGGHTS' own pour): the insertion region, the size templates ([`super::pour_sizes`]) and
//! the `insert/rate/region` fixes with the native schedule.

use std::fmt::Write as _;

use super::error::SceneError;
use super::input::{axis_of, next_prime, Types, AXES};
use crate::scene::format::*;

/// Who places a pour's particles.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PourBy {
    /// bridge, with the native placement ([`super::placement`]).
    Bridge,
    /// LIGGGHTS' own `insert/rate/region`.
    Liggghts,
}

/// The pour's commands ("# none" without one): with [`PourBy::Liggghts`] its region, size
/// templates and insertion fixes.
pub(super) fn pour_section(scene: &Scene, ty: &Types, by: PourBy) -> Result<String, SceneError> {
    let (ptype, mats) = (|name: &str| ty.ptype(name), &ty.mats);
    let mut pour = String::new();
    if let Some(p) = &scene.pour {
        let t = ptype(&p.material);
        let region = region_command(&p.region)?;
        let every = ((p.interval / scene.time.dt).round() as u64).max(1);
        if p.start > 0.0 {
            return Err(SceneError::PourStart);
        }
        if by == PourBy::Bridge {
            let _ = writeln!(
                pour,
                "# the pour: bridge creates its particles at each event (run/external/placement.rs)\nvariable {} equal 0",
                super::counts::INSERTED
            );
            return Ok(pour);
        }
        let v = &p.velocity;
        // LIGGGHTS wants prime seeds above 10000; each pour.seed gives its own three.
        let seed = |salt: u64| next_prime(10_000 + 1_000 * (p.seed % 2_000_000) + salt);
        let _ = writeln!(pour, "{region}");
        pour.push_str(&super::pour_sizes::templates(
            p,
            t,
            mats[t - 1].density,
            seed(600),
        ));
        let _ = writeln!(
            pour,
            "# the pour's sizes as constant-radius templates (run/external/pour_sizes.rs)"
        );
        // The native schedule (native-solver/src/dem/insertion.rs): at t = k interval the
        // pour owes floor(rate t) + 1 particles, so one at t = 0, then rate * interval per
        // event. LIGGGHTS' insert/rate/region puts rate * interval in at its first event:
        // one fix for the first particle at the first step, one for the rest from the
        // second event on. `all_in yes`: spheres wholly inside the region, as natively.
        let common = format!(
            "distributiontemplate pdd particlerate {:e} insert_every {every} overlapcheck yes all_in yes vel constant {:e} {:e} {:e} region pour",
            p.rate, v[0], v[1], v[2]
        );
        let _ = writeln!(
            pour,
            "fix ins0 all insert/rate/region seed {} nparticles 1 {common}",
            seed(900)
        );
        let mut inserted = "f_ins0[1]".to_string();
        if p.count > 1 {
            let _ = writeln!(
                pour,
                "fix ins all insert/rate/region seed {} nparticles {} start {every} {common}",
                seed(0),
                p.count - 1
            );
            inserted.push_str("+f_ins[1]");
        }
        // The number inserted so far, for summary.json's `inserted` and `removed`.
        let _ = writeln!(
            pour,
            "variable {} equal {inserted}",
            super::counts::INSERTED
        );
    } else {
        pour.push_str("# none");
    }

    Ok(pour)
}

/// The LIGGGHTS region `pour` of a pour region: a block, or a cylinder along x, y or z.
fn region_command(region: &RegionSpec) -> Result<String, SceneError> {
    Ok(match region {
        RegionSpec::Box { min, max } => format!(
            "region pour block {:e} {:e} {:e} {:e} {:e} {:e} units box",
            min[0], max[0], min[1], max[1], min[2], max[2]
        ),
        RegionSpec::Cylinder {
            center,
            axis,
            radius,
            height,
        } => {
            let (ax, sign) = axis_of(axis).ok_or(SceneError::PourAxis)?;
            let (a, b) = ((ax + 1) % 3, (ax + 2) % 3);
            let (a, b) = (a.min(b), a.max(b));
            let (lo, hi) = if sign > 0.0 {
                (center[ax], center[ax] + height)
            } else {
                (center[ax] - height, center[ax])
            };
            format!(
                "region pour cylinder {} {:e} {:e} {:e} {:e} {:e} units box",
                AXES[ax], center[a], center[b], radius, lo, hi
            )
        }
    })
}
