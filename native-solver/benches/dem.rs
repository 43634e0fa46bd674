//! `cargo bench -p native-solver`: the hot kernels of the DEM on a dense packing of 4000
//! spheres of 2 mm (a jittered cubic lattice squeezed to 1.96 mm spacing, so every sphere
//! touches its six neighbours, with rolling friction and a floor):
//! - `contact_forces`: one force evaluation (contacts, walls, sums; no integration);
//! - `neighbour_build`: one rebuild of the lists (cell sort, search, history transfer);
//! - `kick_drift`: the opening half kick and drift with the skin and domain checks (with a
//!   zero time step, so that every iteration starts from the same state), on the widest
//!   vectors the processor has;
//! - `void_fraction`: the divided void fraction of the packing on a 20 x 20 x 10 grid.
//!
//! Whole-run speeds against LIGGGHTS are `bridge bench` (BENCHMARKS.md).

use criterion::{criterion_group, criterion_main, Criterion};
use rand::{Rng, SeedableRng};

use native_solver::cfd::grid::Grid;
use native_solver::coupling::void_fraction::{self, VoidFractionMethod};
use native_solver::dem::contact::{ContactModel, HertzMindlin};
use native_solver::dem::integrator;
use native_solver::dem::material::Material;
use native_solver::dem::particles::ParticleInit;
use native_solver::dem::rolling::RollingModel;
use native_solver::dem::walls::{Plane, Wall, WallGeometry};
use native_solver::math::Aabb;
use native_solver::pipeline::{self, DemModel, DemState};
use native_solver::Vec3;

const SIDE: usize = 20;
const LAYERS: usize = 10;
const SPACING: f64 = 1.96e-3;

fn model() -> DemModel {
    let sand = Material {
        density: 2700.0,
        youngs_modulus: 5e6,
        poisson_ratio: 0.3,
        restitution: 0.7,
        friction: 0.7,
        rolling_friction: 0.1,
        rolling_viscous_damping: 0.0,
    };
    let floor = Wall {
        geometry: WallGeometry::Plane(Plane::new(Vec3::zeros(), Vec3::z())),
        material: 0,
        kind: "plane",
        source: 0,
    };
    let w = SIDE as f64 * SPACING;
    DemModel::new(
        2e-6,
        Vec3::new(0.0, 0.0, -9.81),
        Aabb::new(Vec3::new(0.0, 0.0, -0.001), Vec3::new(w, w, 0.03)),
        vec![sand],
        ContactModel::Hertz(HertzMindlin),
        RollingModel::ConstantTorque,
        vec![floor],
        0.5e-3,
        vec![],
        None,
    )
}

fn packing() -> Vec<ParticleInit> {
    let mut rng = rand_pcg::Pcg64::seed_from_u64(3);
    let mut out = Vec::new();
    for k in 0..LAYERS {
        for j in 0..SIDE {
            for i in 0..SIDE {
                let mut jitter = || (rng.gen::<f64>() - 0.5) * 0.02e-3;
                out.push(ParticleInit {
                    id: out.len() as u64,
                    position: Vec3::new(
                        (i as f64 + 0.5) * SPACING + jitter(),
                        (j as f64 + 0.5) * SPACING + jitter(),
                        0.98e-3 + k as f64 * SPACING,
                    ),
                    velocity: Vec3::new(jitter() * 100.0, jitter() * 100.0, 0.0),
                    angular_velocity: Vec3::zeros(),
                    diameter: 2e-3,
                    material: 0,
                });
            }
        }
    }
    out
}

/// A packing a few steps into its life (histories and contact counts set).
fn state(m: &DemModel) -> DemState {
    let mut s = DemState::new(m, &packing());
    for _ in 0..10 {
        pipeline::step(m, &mut s);
    }
    s
}

fn kernels(c: &mut Criterion) {
    // One thread for every kernel: the global pool, set before any parallel work (a pool's
    // `install` around the benches would need `&mut Criterion` to be Send).
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build_global()
        .expect("the global pool is not built before the benches");
    let m = model();
    let mut s = state(&m);
    c.bench_function("contact_forces (4000 spheres, 1 thread)", |b| {
        b.iter(|| pipeline::evaluate_forces(&m, &mut s))
    });
    c.bench_function("neighbour_build (4000 spheres, 1 thread)", |b| {
        b.iter(|| pipeline::rebuild_lists(&m, &mut s))
    });
    c.bench_function("kick_drift (4000 spheres, 1 thread)", |b| {
        b.iter(|| integrator::kick_drift(&mut s.particles, 0.0, &s.neighbours, &m.domain))
    });
    let w = SIDE as f64 * SPACING;
    let grid = Grid::new(
        &Aabb::new(Vec3::zeros(), Vec3::new(w, w, 0.5 * w)),
        [20, 20, 10],
    );
    let p = &s.particles;
    c.bench_function("void_fraction divided (4000 spheres, 1 thread)", |b| {
        b.iter(|| {
            void_fraction::compute(VoidFractionMethod::Divided, &grid, &p.pos, &p.radius, 0.01)
        })
    });
}

criterion_group!(benches, kernels);
criterion_main!(benches);
