//! Checks of the fluid (cells, phases, the water level, probes, solver settings), of the
//! coupling and of the analyses that read the fluid.

use std::collections::HashSet;

use super::super::format::{Analysis, BoundaryName, Fluid};
use super::super::names::{self, Kind};
use super::Checker;

pub(super) fn check(c: &mut Checker, ids: &HashSet<u64>) {
    let scene = c.scene;
    let Some(f) = &scene.fluid else {
        if scene.coupling.is_some() {
            c.err(
                "coupling",
                "needs a 'fluid' to couple to; remove 'coupling' for a dry scene",
            );
        }
        if let Some(Analysis::Settling { .. } | Analysis::Consolidation { .. }) = &scene.analysis {
            c.err(
                "analysis",
                "settling and consolidation analyses need a 'fluid'",
            );
        }
        return;
    };
    cells_and_phases(c, f);
    probes(c, f);
    solver_settings(c, f);
    coupling(c);
    analysis(c, ids);
}

fn cells_and_phases(c: &mut Checker, f: &Fluid) {
    let scene = c.scene;
    for (k, n) in f.cells.iter().enumerate() {
        if *n == 0 {
            c.err(format!("fluid.cells[{k}]"), "must be at least 1");
        }
    }
    let total = f.cells.iter().map(|&n| n as u128).product::<u128>();
    if total > 50_000_000 {
        c.err(
            "fluid.cells",
            format!("{total} cells is more than this solver is meant for (50 million)"),
        );
    }
    for (name, ph) in [("water", &f.phases.water), ("air", &f.phases.air)] {
        if let Some(ph) = ph {
            c.positive(&format!("fluid.phases.{name}.density"), ph.density);
            c.positive(&format!("fluid.phases.{name}.viscosity"), ph.viscosity);
        }
    }
    let two = f.phases.water.is_some() && f.phases.air.is_some();
    if f.phases.water.is_none() && f.phases.air.is_none() {
        c.err("fluid.phases", "needs 'water', 'air' or both");
    }
    match (two, f.water_level) {
        (true, None) => c.err(
            "fluid.water_level",
            "is needed with two phases (water below it, air above)",
        ),
        (false, Some(_)) => c.err(
            "fluid.water_level",
            "only applies with both phases; remove it, or add the other phase",
        ),
        (true, Some(z)) => {
            if !z.is_finite() {
                c.err("fluid.water_level", "must be a number");
            }
            if scene.gravity[0] != 0.0 || scene.gravity[1] != 0.0 {
                c.err(
                    "fluid.water_level",
                    "is a height along z: two-phase scenes need gravity along z",
                );
            }
        }
        _ => {}
    }
}

fn probes(c: &mut Checker, f: &Fluid) {
    let scene = c.scene;
    for (k, pr) in f.probes.iter().enumerate() {
        c.name(&format!("fluid.probes[{k}].name"), &pr.name, Kind::Label);
        if !c.inside_domain(&pr.position) {
            c.err(
                format!("fluid.probes[{k}].position"),
                format!(
                    "{:?} must be inside the domain {:?}..{:?}",
                    pr.position, scene.domain.min, scene.domain.max
                ),
            );
        }
    }
    let mut names = HashSet::new();
    for (k, pr) in f.probes.iter().enumerate() {
        if !names.insert(pr.name.as_str()) {
            c.err(
                format!("fluid.probes[{k}].name"),
                format!("{} is used by another probe", names::quoted(&pr.name)),
            );
        }
    }
}

fn solver_settings(c: &mut Checker, f: &Fluid) {
    if !(f.pressure_tolerance > 0.0 && f.pressure_tolerance < 1e-2) {
        c.err(
            "fluid.pressure_tolerance",
            format!("must be in (0, 0.01) (got {})", f.pressure_tolerance),
        );
    }
    if !(f.max_courant > 0.0 && f.max_courant <= 1.0) {
        c.err(
            "fluid.max_courant",
            format!(
                "must be in (0, 1]: the water fraction stays bounded only below 1 (got {})",
                f.max_courant
            ),
        );
    }
    if !(0.0..=1.0).contains(&f.interface_compression) {
        c.err(
            "fluid.interface_compression",
            format!("must be between 0 and 1 (got {})", f.interface_compression),
        );
    }
    let faces = f.boundaries.faces();
    if faces.iter().all(|b| *b == BoundaryName::Open) {
        c.err(
            "fluid.boundaries",
            "at least one face must be a wall or slip",
        );
    }
}

fn coupling(c: &mut Checker) {
    let scene = c.scene;
    let cp = scene.coupling.clone().unwrap_or_default();
    if cp.interval == 0 {
        c.err("coupling.interval", "must be at least 1 DEM step");
    }
    if !(cp.void_fraction_min > 0.0 && cp.void_fraction_min < 1.0) {
        c.err(
            "coupling.void_fraction_min",
            format!("must be between 0 and 1 (got {})", cp.void_fraction_min),
        );
    }
}

fn analysis(c: &mut Checker, ids: &HashSet<u64>) {
    let scene = c.scene;
    match &scene.analysis {
        Some(Analysis::Settling { particle } | Analysis::Impact { particle })
            if !ids.contains(particle) =>
        {
            c.err(
                "analysis.particle",
                format!("no particle has id {particle}"),
            );
        }
        Some(Analysis::Consolidation {
            particle,
            surcharge,
        }) => {
            if !ids.contains(particle) {
                c.err(
                    "analysis.particle",
                    format!("no particle has id {particle}"),
                );
            }
            c.positive("analysis.surcharge", *surcharge);
            if !scene.loads.iter().any(|l| l.particle == *particle) {
                c.err(
                    "analysis.particle",
                    format!("particle {particle} carries no load; add one to 'loads' (the surcharge times the column's cross-section)"),
                );
            }
        }
        _ => {}
    }
}
