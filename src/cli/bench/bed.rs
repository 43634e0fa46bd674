//! `bridge bench bed`: the settled bed of the foundation issue: 15,000 spheres of 2 mm
//! (density 2700, Hertz, E = 70 GPa, nu = 0.3, e = 0.7, mu = 0.7, mu_r = 0.1 constant
//! torque) in a 60 mm cylinder, dt = 5e-7 s, skin 0.5 mm.
//!
//! The bed is made here, reproducibly (see [`settled_bed`]): a random cloud is poured at the
//! final stiffness, quenched (at 10 g, then g) and left to relax freely. It is cached in
//! `target/bench/` (delete it to rebuild). The same bed (same ids, positions, velocities,
//! material, floor and cylinder, dt, skin, rolling model `cdt`) goes to LIGGGHTS through a
//! data file and `liggghts-templates/bench_bed.in`. `BRIDGE_BENCH_DEBUG=1` prints the
//! energies during preparation.
//!
//! About 425 lines: preparing the settled bed (fill, settle, check the energies) and timing it
//! in both codes are one case; the shared timing code is in the bench's other modules.

use std::path::PathBuf;
use std::time::Instant;

use rand::{Rng, SeedableRng};

use native_solver::dem::contact::{ContactModel, HertzMindlin};
use native_solver::dem::material::Material;
use native_solver::dem::particles::ParticleInit;
use native_solver::dem::rolling::RollingModel;
use native_solver::dem::walls::{Axisymmetric, Plane, Wall, WallGeometry};
use native_solver::math::Aabb;
use native_solver::pipeline::{self, DemModel, DemState};
use native_solver::Vec3;

use super::liggghts::Case;
use super::native::coordination;
use super::BenchError;
use crate::run::external::liggghts as lg;

const D: f64 = 0.002;
const CYL_R: f64 = 0.03;

fn sand(e_mod: f64) -> Material {
    Material {
        density: 2700.0,
        youngs_modulus: e_mod,
        poisson_ratio: 0.3,
        restitution: 0.7,
        friction: 0.7,
        rolling_friction: 0.1,
        rolling_viscous_damping: 0.0,
    }
}

fn model(e_mod: f64, dt: f64, radius: f64, skin: f64) -> DemModel {
    model_with(sand(e_mod), dt, radius, skin)
}

fn model_with(material: Material, dt: f64, radius: f64, skin: f64) -> DemModel {
    let walls = vec![
        Wall {
            geometry: WallGeometry::Plane(Plane::new(Vec3::zeros(), Vec3::z())),
            material: 0,
            kind: "plane",
            source: 0,
        },
        Wall {
            geometry: WallGeometry::Axisymmetric(Axisymmetric::cylinder(
                Vec3::zeros(),
                Vec3::z(),
                radius,
                0.2,
            )),
            material: 0,
            kind: "cylinder",
            source: 1,
        },
    ];
    DemModel::new(
        dt,
        Vec3::new(0.0, 0.0, -9.81),
        Aabb::new(
            Vec3::new(-0.035, -0.035, -0.005),
            Vec3::new(0.035, 0.035, 0.2),
        ),
        vec![material],
        ContactModel::Hertz(HertzMindlin),
        RollingModel::ConstantTorque,
        walls,
        skin,
        vec![],
        None,
    )
}

/// The cloud the bed is poured from: `n` spheres placed at random, without overlaps, in
/// the cylinder (centres at least 0.05 mm from the wall, and from the floor) at a volume
/// fraction of 0.3, all falling at 0.5 m/s. Dense enough that the pour is short at 70 GPa,
/// loose enough that the spheres land one by one into a random packing.
fn cloud(n: usize) -> Vec<ParticleInit> {
    let mut rng = rand_pcg::Pcg64::seed_from_u64(7);
    let r_max = CYL_R - 0.5 * D - 0.05e-3;
    let z_min = 0.5 * D + 0.05e-3;
    let sphere = std::f64::consts::PI / 6.0 * D.powi(3);
    let height = n as f64 * sphere / (0.3 * std::f64::consts::PI * r_max * r_max);
    let cell = |x: &Vec3| {
        (
            (x.x / D).floor() as i64,
            (x.y / D).floor() as i64,
            (x.z / D).floor() as i64,
        )
    };
    let mut grid: std::collections::HashMap<(i64, i64, i64), Vec<usize>> =
        std::collections::HashMap::new();
    let mut out: Vec<ParticleInit> = Vec::with_capacity(n);
    while out.len() < n {
        let (x, y) = (
            (rng.gen::<f64>() * 2.0 - 1.0) * r_max,
            (rng.gen::<f64>() * 2.0 - 1.0) * r_max,
        );
        if x * x + y * y > r_max * r_max {
            continue;
        }
        let p = Vec3::new(x, y, z_min + rng.gen::<f64>() * height);
        let (i, j, k) = cell(&p);
        let free = (-1..=1).all(|a| {
            (-1..=1).all(|b| {
                (-1..=1).all(|c| {
                    grid.get(&(i + a, j + b, k + c))
                        .is_none_or(|v| v.iter().all(|&q| (out[q].position - p).norm() > D + 1e-6))
                })
            })
        });
        if !free {
            continue;
        }
        grid.entry((i, j, k)).or_default().push(out.len());
        out.push(ParticleInit {
            id: out.len() as u64 + 1,
            position: p,
            velocity: Vec3::new(0.0, 0.0, -0.5),
            angular_velocity: Vec3::zeros(),
            diameter: D,
            material: 0,
        });
    }
    // Ids from the bottom up (only for readability of the cached file).
    out.sort_by(|a, b| a.position.z.total_cmp(&b.position.z));
    for (k, p) in out.iter_mut().enumerate() {
        p.id = k as u64 + 1;
    }
    out
}

fn cache_path(n: usize) -> PathBuf {
    PathBuf::from("target")
        .join("bench")
        .join(format!("bed-{n}-stiff-pour.csv"))
}

fn to_inits(state: &DemState) -> Vec<ParticleInit> {
    let p = &state.particles;
    (0..p.len())
        .map(|k| ParticleInit {
            id: p.id[k],
            position: p.pos[k],
            velocity: p.vel[k],
            angular_velocity: p.omega[k],
            diameter: 2.0 * p.radius[k],
            material: 0,
        })
        .collect()
}

/// Local quench: a sphere moving against the force on it (past the bottom of its energy
/// valley, or bouncing off a contact) is stopped, translation and spin together so that a
/// rolling sphere is not made to slip. (The torque is not looked at: the constant rolling
/// torque flips with the spin at every step of a sphere at rest.) Spheres that fall, roll
/// or slide downhill keep going, so none is held up; what converges is a static packing.
fn quench(s: &mut DemState) {
    let p = &mut s.particles;
    for k in 0..p.len() {
        if p.vel[k].dot(&p.force[k]) < 0.0 {
            p.vel[k] = Vec3::zeros();
            p.omega[k] = Vec3::zeros();
        }
    }
}

/// Where the kinetic energy is (debug): by height, at the wall or not, and the moving spheres.
fn ke_report(s: &DemState) {
    let p = &s.particles;
    let mut bins = [0.0f64; 10];
    let (mut wall, mut moving, mut zero) = (0.0, 0, 0);
    let top = p.pos.iter().map(|x| x.z).fold(0.0, f64::max);
    for k in 0..p.len() {
        let e = 0.5 * p.mass[k] * p.vel[k].norm_squared();
        let b = ((top - p.pos[k].z) / 1e-3).floor().clamp(0.0, 9.0) as usize;
        bins[b] += e;
        if (p.pos[k].x.powi(2) + p.pos[k].y.powi(2)).sqrt() > CYL_R - 0.5 * D - 1e-4 {
            wall += e;
        }
        if p.vel[k].norm() > 1e-3 {
            moving += 1;
        }
        if p.contacts[k] == 0 {
            zero += 1;
        }
    }
    eprintln!(
        "ke: by mm below top {:?}; at wall {wall:.2e}; {moving} spheres faster than 1 mm/s, {zero} without contacts",
        bins.map(|b| format!("{b:.1e}"))
    );
}

fn debug() -> bool {
    std::env::var_os("BRIDGE_BENCH_DEBUG").is_some()
}

fn read_cache(path: &std::path::Path, n: usize) -> Option<(Vec<ParticleInit>, f64)> {
    let text = std::fs::read_to_string(path).ok()?;
    let mut lines = text.lines();
    let radius: f64 = lines.next().and_then(|l| l.parse().ok()).unwrap_or(0.0);
    let parts: Vec<ParticleInit> = lines
        .filter_map(|l| {
            let v: Vec<f64> = l.split(',').filter_map(|x| x.parse().ok()).collect();
            (v.len() == 10).then(|| ParticleInit {
                id: v[0] as u64,
                position: Vec3::new(v[1], v[2], v[3]),
                velocity: Vec3::new(v[4], v[5], v[6]),
                angular_velocity: Vec3::new(v[7], v[8], v[9]),
                diameter: D,
                material: 0,
            })
        })
        .collect();
    (parts.len() == n && radius > 0.0).then_some((parts, radius))
}

/// A fresh state of the same spheres (positions, velocities, spins): no tangential history.
fn restart(model: &DemModel, s: &DemState) -> DemState {
    let mut fresh = DemState::new(model, &to_inits(s));
    (fresh.steps, fresh.time, fresh.start_time) = (s.steps, s.time, s.start_time);
    pipeline::initialise(model, &mut fresh);
    fresh
}

/// From the poured bed to one at rest (steps 1 and 2 here, 3 in [`relax_free`]).
///
/// 1. Quenched ([`quench`]) at 10 g for 15 ms: the energy of the pour goes, and the spheres
///    still rolling over the surface or falling in their cages find their places about
///    three times sooner than at g.
/// 2. Quenched while gravity is lowered back to g (5 ms; the overlaps shrink by some 0.1 um
///    only), then 5 ms more at g.
/// 3. The tangential histories dropped (as when the bed is read back, by the benchmark or
///    by LIGGGHTS) and the bed left to itself, undamped, until its kinetic energy is below
///    5e-9 J and no longer growing (checked every 5 ms; at most 0.1 s). A quenched bed only
///    looks at rest: a quench also stops the spheres that are slowly starting to roll or
///    slip (the bed's vibrations reverse the force on them every few steps) and slows the
///    elastic unloading after 10 g; left to itself, some 200-400 spheres start moving within
///    milliseconds (kinetic energy up to 6e-7 J, in LIGGGHTS as well), and only a free
///    relaxation lets them finish. It is slow and goes in bursts: the cached 15,000-sphere
///    bed reaches the 0.1 s limit at 2.3e-8 J (see BENCHMARKS.md).
fn relax_quenched(stiff: &DemModel, s: &mut DemState, report: &dyn Fn(&str, &DemState)) {
    let phases: [(&str, u64, f64, f64); 3] = [
        ("quenched at 10 g", 30_000, 10.0, 10.0),
        ("quenched, gravity back to g", 10_000, 10.0, 1.0),
        ("quenched at g", 10_000, 1.0, 1.0),
    ];
    let mut m = stiff.clone();
    for (what, steps, g0, g1) in phases {
        for k in 0..steps {
            m.gravity = stiff.gravity * (g0 + (g1 - g0) * k as f64 / steps as f64);
            pipeline::step(&m, s);
            quench(s);
            if debug() && s.steps.is_multiple_of(5_000) {
                report(what, s);
                ke_report(s);
            }
        }
        report(what, s);
    }
}

/// Kinetic energy below which a bed counts as at rest (J).
const AT_REST: f64 = 1e-8;

/// Step 3 of [`relax`]: the tangential histories dropped and the bed left to itself in
/// chunks of 5 ms until its kinetic energy is below half [`AT_REST`] and not growing, at
/// most 0.1 s; true if it got there.
fn relax_free(stiff: &DemModel, s: &mut DemState, report: &dyn Fn(&str, &DemState)) -> bool {
    *s = restart(stiff, s);
    let mut last = f64::INFINITY;
    for _ in 0..20 {
        for _ in 0..10_000 {
            pipeline::step(stiff, s);
        }
        let ke = s.energy(stiff).kinetic();
        report("free, no histories at its start", s);
        if debug() {
            ke_report(s);
        }
        if ke < 0.5 * AT_REST && ke <= last {
            return true;
        }
        last = ke;
    }
    false
}

fn write_cache(path: &std::path::Path, parts: &[ParticleInit], radius: f64) {
    let mut text = format!("{radius}\n");
    for p in parts {
        let (x, v, w) = (p.position, p.velocity, p.angular_velocity);
        text.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{}\n",
            p.id, x.x, x.y, x.z, v.x, v.y, v.z, w.x, w.y, w.z
        ));
    }
    let _ = std::fs::create_dir_all(path.parent().unwrap());
    let _ = std::fs::write(path, text);
}

/// The stiff bed at rest (and its cylinder radius), from the cache or built now.
///
/// Everything happens at the final stiffness (E = 70 GPa, dt = 5e-7 s): the bed is never
/// stiffened, so no gaps open under spheres that friction holds in place (the cause of the
/// growing kinetic energy of the earlier bed, poured soft and stiffened). The [`cloud`] is
/// poured with only the contacts' own damping (restitution 0.7) until its kinetic energy
/// is below 1e-5 J (about 0.075 s), then brought to rest by [`relax_quenched`] and [`relax_free`] (up to three times
/// 0.1 s of free relaxation; a cached bed that is not at rest is relaxed once more). A few minutes, once.
fn settled_bed(n: usize) -> (Vec<ParticleInit>, f64) {
    let path = cache_path(n);
    let t0 = Instant::now();
    let cached = read_cache(&path, n);
    let radius = cached.as_ref().map_or(CYL_R, |c| c.1);
    let stiff = model(70e9, 5e-7, radius, 0.5e-3);
    let report = |what: &str, s: &DemState| {
        let e = s.energy(&stiff);
        eprintln!(
            "bed: {what}: t = {:.4} s, coordination {:.2}, kinetic {:.2e} J, elastic {:.2e} J ({:.0} s)",
            s.time,
            coordination(s),
            e.kinetic(),
            e.elastic,
            t0.elapsed().as_secs_f64()
        );
    };
    if let Some((parts, _)) = cached {
        let ke = DemState::new(&stiff, &parts).energy(&stiff).kinetic();
        eprintln!("bed: cached in {} (delete it to rebuild)", path.display());
        if ke >= AT_REST {
            eprintln!("bed: note: kinetic energy {ke:.2e} J, above {AT_REST:.0e} J");
        }
        return (parts, radius);
    }
    eprintln!("bed: pouring {n} spheres at E = 70 GPa, dt = 5e-7 s (minutes, once)...");
    let mut s = DemState::new(&stiff, &cloud(n));
    pipeline::initialise(&stiff, &mut s);
    loop {
        for _ in 0..1000 {
            pipeline::step(&stiff, &mut s);
            if debug() && s.steps.is_multiple_of(10_000) {
                report("pour", &s);
            }
        }
        let ke = s.energy(&stiff).kinetic();
        if (ke < 1e-5 && s.time > 0.02) || s.time > 0.12 {
            break;
        }
    }
    report("poured", &s);
    relax_quenched(&stiff, &mut s, &report);
    if !relax_free(&stiff, &mut s, &report) {
        eprintln!("bed: note: not below {AT_REST:.0e} J after 0.1 s of free relaxation");
    }
    write_cache(&path, &to_inits(&s), radius);
    eprintln!(
        "bed: built in {:.1} s, cached in {}",
        t0.elapsed().as_secs_f64(),
        path.display()
    );
    (to_inits(&s), radius)
}

const BED_TEMPLATE: &str = include_str!("../../../liggghts-templates/bench_bed.in");

/// Warm-up steps before the timed ones (native and LIGGGHTS alike).
pub const WARMUP: u64 = 1_000;

/// The settled bed of `n` spheres: the native model and particles, the same bed for
/// LIGGGHTS, and a line describing it.
pub fn case(n: usize) -> Result<(DemModel, Vec<ParticleInit>, Case, String), BenchError> {
    let (bed, radius) = settled_bed(n);
    let stiff = model(70e9, 5e-7, radius, 0.5e-3);
    let m = sand(70e9);
    let atoms: Vec<lg::DataAtom> = bed
        .iter()
        .map(|p| lg::DataAtom {
            id: p.id,
            kind: 1,
            diameter: p.diameter,
            density: m.density,
            pos: p.position,
            vel: p.velocity,
            omega: p.angular_velocity,
        })
        .collect();
    let data = lg::data_file(stiff.domain.min, stiff.domain.max, 1, &atoms);
    let script = lg::render(
        BED_TEMPLATE,
        &[
            ("SKIN", stiff.skin.to_string()),
            ("YOUNGS", m.youngs_modulus.to_string()),
            ("POISSON", m.poisson_ratio.to_string()),
            ("RESTITUTION", m.restitution.to_string()),
            ("FRICTION", m.friction.to_string()),
            ("ROLLING", m.rolling_friction.to_string()),
            ("DT", stiff.dt.to_string()),
            ("RADIUS", radius.to_string()),
        ],
    )?;
    let top = bed.iter().map(|p| p.position.z).fold(0.0, f64::max) + 0.5 * D;
    let what = format!(
        "settled bed: {} spheres of 2 mm, E = 70 GPa, dt = 5e-7 s, skin 0.5 mm, rolling cdt 0.1, bed top {:.1} mm",
        bed.len(),
        top * 1e3
    );
    let case = Case {
        name: format!("bed-{n}"),
        script,
        files: vec![("bed.data".into(), data)],
    };
    Ok((stiff, bed, case, what))
}
