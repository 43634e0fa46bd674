//! The scene in the solver's terms: the one translation from a validated [`Scene`] to the
//! native solver's models, used by the native run, by external mode (the coupling code it
//! shares with the native solver, the wall geometry of its contact output) and by reports.
//!
//! Materials are numbered in the order of their names (the `BTreeMap` order), the same
//! number everywhere (`summary.json`, recordings, LIGGGHTS' particle types by name).

use std::collections::HashMap;

use native_solver::cfd::grid::{Boundary, Grid};
use native_solver::cfd::{FluidModel, Phase, PressureSolver};
use native_solver::coupling::{CouplingModel, DragTreatment, VoidFractionMethod};
use native_solver::dem::contact::{ContactModel, HertzMindlin, HookeStiffness};
use native_solver::dem::insertion::{PourSpec, Region, SizeDistribution};
use native_solver::dem::particles::ParticleInit;
use native_solver::dem::rolling::RollingModel;
use native_solver::dem::walls::{Axisymmetric, Plane, Wall, WallGeometry};
use native_solver::math::Aabb;
use native_solver::pipeline::coupled::FluidCoupling;
use native_solver::pipeline::{DemModel, Load};
use native_solver::Vec3;

use super::format::*;

/// A scene vector as the solver's.
pub fn v3(a: &V3) -> Vec3 {
    Vec3::new(a[0], a[1], a[2])
}

/// The material names in index order (the scene's `materials` keys, sorted).
pub fn material_names(scene: &Scene) -> Vec<String> {
    scene.materials.keys().cloned().collect()
}

/// Material name to index.
fn material_index(scene: &Scene) -> HashMap<&str, usize> {
    scene
        .materials
        .keys()
        .enumerate()
        .map(|(k, n)| (n.as_str(), k))
        .collect()
}

/// The solver's model and initial particles for a validated scene, and the material names
/// in index order.
pub fn build_model(scene: &Scene) -> (DemModel, Vec<ParticleInit>, Vec<String>) {
    let index = material_index(scene);
    let mat = |n: &str| index[n];
    let domain = Aabb::new(v3(&scene.domain.min), v3(&scene.domain.max));
    let particles: Vec<ParticleInit> = scene
        .particles
        .iter()
        .map(|p| ParticleInit {
            id: p.id,
            position: v3(&p.position),
            velocity: v3(&p.velocity),
            angular_velocity: v3(&p.angular_velocity),
            diameter: p.diameter,
            material: mat(&p.material),
        })
        .collect();
    let pour = pour(scene, &mat);
    let dmax = particles
        .iter()
        .map(|p| p.diameter)
        .chain(pour.as_ref().map(|p| p.sizes.max_diameter()))
        .fold(0.0, f64::max);
    let contact = match scene.contact.model {
        ContactModelName::Hertz => ContactModel::Hertz(HertzMindlin),
        ContactModelName::Hooke => ContactModel::Hooke(HookeStiffness {
            kn: scene.contact.normal_stiffness.unwrap_or(0.0),
            kt: scene.contact.tangential_stiffness.unwrap_or(0.0),
        }),
    };
    let rolling = match scene.contact.rolling {
        RollingName::ConstantTorque => RollingModel::ConstantTorque,
        RollingName::Epsd => RollingModel::Epsd,
    };
    let loads = scene
        .loads
        .iter()
        .map(|l| Load {
            particle: l.particle,
            force: v3(&l.force),
            from: l.from,
        })
        .collect();
    let model = DemModel::new(
        scene.time.dt,
        v3(&scene.gravity),
        domain,
        scene.materials.values().cloned().collect(),
        contact,
        rolling,
        walls(scene, &mat, &domain),
        scene.contact.skin * dmax,
        loads,
        pour,
    );
    (model, particles, material_names(scene))
}

/// The walls, each with the index of the scene wall it comes from (a `domain` wall is six
/// planes).
pub fn walls(scene: &Scene, mat: &dyn Fn(&str) -> usize, domain: &Aabb) -> Vec<Wall> {
    let mut walls = Vec::new();
    for (source, w) in scene.walls.iter().enumerate() {
        let material = mat(w.material()) as u16;
        for (geometry, kind) in geometries(w, domain) {
            walls.push(Wall {
                geometry,
                material,
                kind,
                source,
            });
        }
    }
    walls
}

/// The solver geometries of one scene wall, with its kind.
fn geometries(w: &WallSpec, domain: &Aabb) -> Vec<(WallGeometry, &'static str)> {
    let axisymmetric = |a: Axisymmetric, kind| vec![(WallGeometry::Axisymmetric(a), kind)];
    match w {
        WallSpec::Plane { point, normal, .. } => vec![(
            WallGeometry::Plane(Plane::new(v3(point), v3(normal))),
            "plane",
        )],
        WallSpec::Domain { .. } => (0..3)
            .flat_map(|k| {
                let mut n = Vec3::zeros();
                n[k] = 1.0;
                [
                    (WallGeometry::Plane(Plane::new(domain.min, n)), "domain"),
                    (WallGeometry::Plane(Plane::new(domain.max, -n)), "domain"),
                ]
            })
            .collect(),
        WallSpec::Cylinder {
            center,
            axis,
            radius,
            height,
            ..
        } => axisymmetric(
            Axisymmetric::cylinder(v3(center), v3(axis), *radius, *height),
            "cylinder",
        ),
        WallSpec::Ring {
            center,
            axis,
            radius,
            height,
            ..
        } => axisymmetric(
            Axisymmetric::cylinder(v3(center), v3(axis), *radius, *height),
            "ring",
        ),
        WallSpec::Cone {
            center,
            axis,
            radius_bottom,
            radius_top,
            height,
            ..
        } => axisymmetric(
            Axisymmetric::cone(v3(center), v3(axis), *radius_bottom, *radius_top, *height),
            "cone",
        ),
        WallSpec::Disc {
            center,
            normal,
            radius,
            ..
        } => axisymmetric(Axisymmetric::disc(v3(center), v3(normal), *radius), "disc"),
    }
}

fn pour(scene: &Scene, mat: &dyn Fn(&str) -> usize) -> Option<PourSpec> {
    scene.pour.as_ref().map(|p| PourSpec {
        region: match &p.region {
            RegionSpec::Box { min, max } => Region::Box {
                min: v3(min),
                max: v3(max),
            },
            RegionSpec::Cylinder {
                center,
                axis,
                radius,
                height,
            } => Region::Cylinder {
                center: v3(center),
                axis: v3(axis),
                radius: *radius,
                height: *height,
            },
        },
        count: p.count,
        rate: p.rate,
        start: p.start,
        interval: p.interval,
        sizes: match (&p.diameter, &p.size_distribution) {
            (Some(d), _) => SizeDistribution::Mono(*d),
            (None, Some(points)) => SizeDistribution::Cumulative {
                points: points.iter().map(|x| (x[0], x[1])).collect(),
                by_mass: p.distribution_basis == DistributionBasis::Mass,
            },
            (None, None) => SizeDistribution::Mono(0.0),
        },
        material: mat(&p.material),
        velocity: v3(&p.velocity),
        seed: p.seed,
        max_attempts: p.max_attempts,
    })
}

/// The fluid and coupling of a validated scene (None for a dry scene).
pub fn build_fluid(scene: &Scene) -> Option<FluidCoupling> {
    let f = scene.fluid.as_ref()?;
    let cp = scene.coupling.clone().unwrap_or_default();
    let domain = Aabb::new(v3(&scene.domain.min), v3(&scene.domain.max));
    let phase = |p: &Option<PhaseSpec>| {
        p.map(|p| Phase {
            density: p.density,
            viscosity: p.viscosity,
        })
    };
    let faces = f.boundaries.faces().map(|b| match b {
        BoundaryName::Wall => Boundary::Wall,
        BoundaryName::Slip => Boundary::Slip,
        BoundaryName::Open => Boundary::Open,
    });
    let fluid = FluidModel {
        grid: Grid::new(&domain, f.cells),
        water: phase(&f.phases.water),
        air: phase(&f.phases.air),
        boundaries: faces,
        gravity: v3(&scene.gravity),
        tolerance: f.pressure_tolerance,
        pressure_solver: match f.pressure_solver {
            PressureSolverName::Multigrid => PressureSolver::Multigrid,
            PressureSolverName::PcgDic => PressureSolver::PcgDic,
        },
        max_courant: f.max_courant,
        compression: f.interface_compression,
        x_top: domain.max,
    };
    let coupling = CouplingModel {
        interval: cp.interval,
        void_fraction: match cp.void_fraction {
            VoidFractionName::Centre => VoidFractionMethod::Centre,
            VoidFractionName::Divided => VoidFractionMethod::Divided,
        },
        drag: super::fluid_stability::drag_model(cp.drag),
        buoyancy: cp.buoyancy,
        treatment: match cp.drag_treatment {
            DragTreatmentName::Explicit => DragTreatment::Explicit,
            DragTreatmentName::SemiImplicit => DragTreatment::SemiImplicit,
        },
        void_fraction_min: cp.void_fraction_min,
        two_way: cp.two_way,
        ddt_void_fraction: cp.void_fraction_ddt,
    };
    Some(FluidCoupling {
        fluid,
        coupling,
        water_level: f.water_level,
    })
}
