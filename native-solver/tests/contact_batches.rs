//! The force evaluation runs the contact kernel on batches of pairs and of wall contacts
//! (SIMD lanes) when every particle is of one material, and one contact at a time otherwise
//! (`dem/forces/batch.rs`, `dem/forces/walls.rs`). The two must give the same bits: the same
//! packing in a box of planes with a disc on its floor, once of one material and once of
//! two identical materials taken in turn, is stepped through impacts, sliding and rolling,
//! and every position, velocity, spin and force must be equal.

use rand::{Rng, SeedableRng};

use native_solver::dem::contact::{ContactModel, HertzMindlin, HookeStiffness};
use native_solver::dem::material::Material;
use native_solver::dem::particles::ParticleInit;
use native_solver::dem::rolling::RollingModel;
use native_solver::dem::walls::{Axisymmetric, Plane, Wall, WallGeometry};
use native_solver::math::Aabb;
use native_solver::pipeline::{self, DemModel, DemState};
use native_solver::Vec3;

const SIDE: usize = 8;
const LAYERS: usize = 6;
const SPACING: f64 = 1.9e-3;

fn sand() -> Material {
    Material {
        density: 2700.0,
        youngs_modulus: 5e6,
        poisson_ratio: 0.3,
        restitution: 0.6,
        friction: 0.5,
        rolling_friction: 0.1,
        rolling_viscous_damping: 0.3,
    }
}

fn model(materials: usize, contact: ContactModel, rolling: RollingModel) -> DemModel {
    // A closed box, so that the spheres stay pressed together.
    let w = SIDE as f64 * SPACING;
    let h = LAYERS as f64 * SPACING + 0.5e-3;
    let plane = |p: Vec3, n: Vec3| Wall {
        geometry: WallGeometry::Plane(Plane::new(p, n)),
        material: 0,
        kind: "plane",
        source: 0,
    };
    // A disc a little above the floor, on which the middle of the bottom layer rests: the
    // axisymmetric geometry, rim included, in the batches too.
    let c = Vec3::new(0.5 * w, 0.5 * w, 0.1e-3);
    let disc = Wall {
        geometry: WallGeometry::Axisymmetric(Axisymmetric::disc(c, Vec3::z(), 0.4 * w)),
        material: 0,
        kind: "disc",
        source: 1,
    };
    let walls = vec![
        disc,
        plane(Vec3::zeros(), Vec3::z()),
        plane(Vec3::new(0.0, 0.0, h), -Vec3::z()),
        plane(Vec3::zeros(), Vec3::x()),
        plane(Vec3::new(w, 0.0, 0.0), -Vec3::x()),
        plane(Vec3::zeros(), Vec3::y()),
        plane(Vec3::new(0.0, w, 0.0), -Vec3::y()),
    ];
    DemModel::new(
        2e-6,
        Vec3::new(0.0, 0.0, -9.81),
        Aabb::new(Vec3::new(0.0, 0.0, -0.001), Vec3::new(w, w, 0.03)),
        vec![sand(); materials],
        contact,
        rolling,
        walls,
        0.3e-3,
        vec![],
        None,
    )
}

/// A jittered lattice of spheres of 1.8 to 2.1 mm, close enough that most touch, thrown
/// about so that contacts open, close, stick and slide.
fn packing(materials: usize) -> Vec<ParticleInit> {
    let mut rng = rand_pcg::Pcg64::seed_from_u64(7);
    let mut out = Vec::new();
    for k in 0..LAYERS {
        for j in 0..SIDE {
            for i in 0..SIDE {
                let mut r = |a: f64| (rng.gen::<f64>() - 0.5) * a;
                let id = out.len();
                out.push(ParticleInit {
                    id: id as u64,
                    position: Vec3::new(
                        (i as f64 + 0.5) * SPACING + r(0.05e-3),
                        (j as f64 + 0.5) * SPACING + r(0.05e-3),
                        1.0e-3 + k as f64 * SPACING + r(0.05e-3),
                    ),
                    velocity: Vec3::new(r(0.1), r(0.1), r(0.1)),
                    angular_velocity: Vec3::new(r(100.0), r(100.0), r(100.0)),
                    diameter: 2.1e-3 - rng.gen::<f64>() * 0.3e-3,
                    material: id % materials,
                });
            }
        }
    }
    out
}

/// The states after 100 steps (the spheres pressed together) and after 1500 (moving about in
/// their box).
fn run(materials: usize, contact: ContactModel, rolling: RollingModel) -> [DemState; 2] {
    let m = model(materials, contact, rolling);
    let mut s = DemState::new(&m, &packing(materials));
    let mut at = |steps| {
        for _ in 0..steps {
            pipeline::step(&m, &mut s);
        }
        s.clone()
    };
    [at(100), at(1400)]
}

fn bits(v: &[Vec3]) -> Vec<[u64; 3]> {
    v.iter()
        .map(|x| [x.x.to_bits(), x.y.to_bits(), x.z.to_bits()])
        .collect()
}

fn check(contact: ContactModel, rolling: RollingModel) {
    let (one, two) = (run(1, contact, rolling), run(2, contact, rolling));
    // The kernel was at work: most spheres touch three others after 100 steps.
    let p = &one[0].particles;
    let touching = p.contacts.iter().filter(|&&c| c > 2).count();
    assert!(
        touching > p.len() / 2,
        "{touching} of {} touch three",
        p.len()
    );
    // And the walls: the box's six planes (about 200 contacts) and the disc (10 or more).
    for s in &one {
        let l = &s.neighbours.lists;
        let walls = l.wall_touching.iter().filter(|&&t| t != 0).count();
        let on_disc = (l.wall.iter().zip(&l.wall_touching)).filter(|(&w, &t)| w == 0 && t != 0);
        let on_disc = on_disc.count();
        assert!(
            walls > 150 && on_disc > 5,
            "{walls} wall contacts, {on_disc} on the disc"
        );
    }
    for (one, two) in one.iter().zip(&two) {
        same(one, two);
    }
}

fn same(one: &DemState, two: &DemState) {
    let (a, b) = (&one.particles, &two.particles);
    assert_eq!(a.len(), SIDE * SIDE * LAYERS, "spheres left");
    assert_eq!(bits(&a.pos), bits(&b.pos), "positions");
    assert_eq!(bits(&a.vel), bits(&b.vel), "velocities");
    assert_eq!(bits(&a.omega), bits(&b.omega), "spins");
    assert_eq!(bits(&a.force), bits(&b.force), "forces");
    assert_eq!(bits(&a.torque), bits(&b.torque), "torques");
    assert_eq!(a.contacts, b.contacts, "contact counts");
}

#[test]
fn batched_kernel_is_the_one_pair_kernel_to_the_bit_hertz_epsd() {
    check(ContactModel::Hertz(HertzMindlin), RollingModel::Epsd);
}

#[test]
fn batched_kernel_is_the_one_pair_kernel_to_the_bit_hooke_constant_torque() {
    let hooke = HookeStiffness {
        kn: 2e4,
        kt: 2e4 * 2.0 / 7.0,
    };
    check(ContactModel::Hooke(hooke), RollingModel::ConstantTorque);
}
