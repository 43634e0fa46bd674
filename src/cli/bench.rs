//! `bridge bench`: speed of the native solver in particle-steps per second.
//!
//! `bridge bench bed`: the settled bed of the foundation issue: 15,000 spheres of 2 mm
//! (density 2700, Hertz, E = 70 GPa, nu = 0.3, e = 0.7, mu = 0.7, mu_r = 0.1 constant
//! torque) in a 60 mm cylinder, dt = 5e-7 s, skin 0.5 mm, timed on 1 and 2 threads.
//!
//! The bed is made here, reproducibly: a jittered lattice settles with soft contacts
//! (E = 5 MPa, dt = 2e-5 s), then the material is stiffened in stages (5e7, 5e8, 5e9,
//! 7e10 Pa, 3000 steps each at a quarter of the Rayleigh time) so that the bed stays
//! settled and keeps its contacts (with viscous relaxation while stiffening). The bed is cached in
//! `target/bench/` (delete it to rebuild). The coordination number at timing is printed:
//! LIGGGHTS' reference bed had about 3.8 contacts per particle.
//! `BRIDGE_BENCH_DEBUG=1` prints the kinetic and elastic energy during warm-up and timing.

use std::path::PathBuf;
use std::time::Instant;

use clap::{Args, Subcommand};
use rand::{Rng, SeedableRng};

use native_solver::dem::contact::{ContactModel, HertzMindlin};
use native_solver::dem::material::Material;
use native_solver::dem::particles::ParticleInit;
use native_solver::dem::rolling::RollingModel;
use native_solver::dem::walls::{Axisymmetric, Plane, Wall, WallGeometry};
use native_solver::math::Aabb;
use native_solver::pipeline::{self, DemModel, DemState};
use native_solver::Vec3;

#[derive(Args, Debug)]
pub struct BenchArgs {
    #[command(subcommand)]
    pub which: Option<Which>,
}

#[derive(Subcommand, Debug)]
pub enum Which {
    /// The settled 15,000-sphere bed (default).
    Bed {
        /// Number of spheres.
        #[arg(long, default_value_t = 15_000)]
        particles: usize,
        /// Timed steps per thread count.
        #[arg(long, default_value_t = 4_000)]
        steps: u64,
        /// Thread counts to time.
        #[arg(long, value_delimiter = ',', default_value = "1,2")]
        threads: Vec<usize>,
    },
}

const D: f64 = 0.002;
const CYL_R: f64 = 0.03;
/// LIGGGHTS 3.8 on this kind of machine, same bed (../shared/notes/external-engines.md).
const LIGGGHTS_SERIAL: f64 = 5.7e6;
const LIGGGHTS_MPI2: f64 = 1.1e7;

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
        vec![sand(e_mod)],
        ContactModel::Hertz(HertzMindlin),
        RollingModel::ConstantTorque,
        walls,
        skin,
        vec![],
        None,
    )
}

fn lattice(n: usize) -> Vec<ParticleInit> {
    let mut rng = rand_pcg::Pcg64::seed_from_u64(7);
    let a = 2.1e-3;
    let mut out = Vec::with_capacity(n);
    let m = (CYL_R / a) as i64;
    'outer: for k in 0.. {
        for i in -m..=m {
            for j in -m..=m {
                let (x, y) = (i as f64 * a, j as f64 * a);
                if (x * x + y * y).sqrt() > CYL_R - 0.6 * a {
                    continue;
                }
                let jitter = |r: &mut rand_pcg::Pcg64| (r.gen::<f64>() - 0.5) * 0.04 * a;
                out.push(ParticleInit {
                    id: out.len() as u64 + 1,
                    position: Vec3::new(
                        x + jitter(&mut rng),
                        y + jitter(&mut rng),
                        0.5 * a + k as f64 * a,
                    ),
                    velocity: Vec3::zeros(),
                    angular_velocity: Vec3::zeros(),
                    diameter: D,
                    material: 0,
                });
                if out.len() == n {
                    break 'outer;
                }
            }
        }
    }
    out
}

fn cache_path(n: usize) -> PathBuf {
    PathBuf::from("target")
        .join("bench")
        .join(format!("bed-{n}.csv"))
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

/// The stiff, settled bed (and its cylinder radius), from the cache or built now.
fn settled_bed(n: usize) -> (Vec<ParticleInit>, f64) {
    let path = cache_path(n);
    if let Ok(text) = std::fs::read_to_string(&path) {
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
        if parts.len() == n && radius > 0.0 {
            eprintln!("bed: cached in {}", path.display());
            return (parts, radius);
        }
    }
    let t0 = Instant::now();
    eprintln!("bed: settling {n} spheres with soft contacts (E = 5 MPa, 0.25 s)...");
    let soft = model(5e6, 2e-5, CYL_R, 0.25 * D);
    let mut s = DemState::new(&soft, &lattice(n));
    while s.time < 0.25 {
        pipeline::step(&soft, &mut s);
    }
    let coordination = |s: &DemState| {
        2.0 * s.forces.pairs.iter().filter(|f| f.overlap > 0.0).count() as f64
            / s.particles.len() as f64
    };
    eprintln!(
        "bed: soft bed settled, coordination {:.2}",
        coordination(&s)
    );
    // Stiffen in stages: each multiplies the contact forces at the current overlaps by at
    // most ~14, a jolt that the restitution of 0.7 damps within the stage.
    let radius = CYL_R;
    for e_mod in [5e7f64, 5e8, 5e9, 70e9] {
        let t_rayleigh = 1.27e-4 * (5e6 / e_mod).sqrt();
        let dt = if e_mod == 70e9 {
            5e-7
        } else {
            0.25 * t_rayleigh
        };
        let m = model(e_mod, dt, radius, 0.5e-3);
        let mut next = DemState::new(&m, &to_inits(&s));
        for k in 0..3000 {
            pipeline::step(&m, &mut next);
            // Viscous relaxation (velocities times 0.98 each step, a 50-step time scale,
            // stopped for the last 500 steps): the bed settles into its static state under
            // the new stiffness instead of bouncing apart.
            if k < 2500 {
                next.particles.vel.iter_mut().for_each(|v| *v *= 0.98);
                next.particles.omega.iter_mut().for_each(|v| *v *= 0.98);
            }
        }
        s = next;
        eprintln!(
            "bed: E = {e_mod:.0e} Pa, coordination {:.2}",
            coordination(&s)
        );
    }
    let parts = to_inits(&s);
    let mut text = format!("{radius}\n");
    for p in &parts {
        let (x, v, w) = (p.position, p.velocity, p.angular_velocity);
        text.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{}\n",
            p.id, x.x, x.y, x.z, v.x, v.y, v.z, w.x, w.y, w.z
        ));
    }
    let _ = std::fs::create_dir_all(path.parent().unwrap());
    let _ = std::fs::write(&path, text);
    eprintln!(
        "bed: built in {:.1} s, cached in {}",
        t0.elapsed().as_secs_f64(),
        path.display()
    );
    (parts, radius)
}

pub fn main(a: BenchArgs) -> i32 {
    let Which::Bed {
        particles,
        steps,
        threads,
    } = a.which.unwrap_or(Which::Bed {
        particles: 15_000,
        steps: 4_000,
        threads: vec![1, 2],
    });
    let (bed, radius) = settled_bed(particles);
    let stiff = model(70e9, 5e-7, radius, 0.5e-3);
    println!(
        "bed: {} spheres of 2 mm, E = 70 GPa, dt = 5e-7 s, {steps} timed steps",
        bed.len()
    );
    let mut first: Option<f64> = None;
    for &t in &threads {
        let pool = match rayon::ThreadPoolBuilder::new().num_threads(t).build() {
            Ok(p) => p,
            Err(e) => {
                eprintln!("error: cannot start {t} threads: {e}");
                return 1;
            }
        };
        let (rate, coord, depth) = pool.install(|| {
            let mut s = DemState::new(&stiff, &bed);
            pipeline::initialise(&stiff, &mut s);
            for k in 0..200 {
                pipeline::step(&stiff, &mut s);
                if std::env::var_os("BRIDGE_BENCH_DEBUG").is_some() && k % 20 == 0 {
                    let e = s.energy(&stiff);
                    let c = s.forces.pairs.iter().filter(|f| f.overlap > 0.0).count();
                    eprintln!(
                        "warm-up step {k}: kinetic {:.3e} J, contacts {c}",
                        e.kinetic()
                    );
                }
            }
            let t0 = Instant::now();
            let debug = std::env::var_os("BRIDGE_BENCH_DEBUG").is_some();
            for k in 0..steps {
                pipeline::step(&stiff, &mut s);
                if debug && k % 500 == 0 {
                    let e = s.energy(&stiff);
                    eprintln!(
                        "step {k}: kinetic {:.3e} J, elastic {:.3e} J",
                        e.kinetic(),
                        e.elastic
                    );
                }
            }
            let secs = t0.elapsed().as_secs_f64();
            let contacts = s.forces.pairs.iter().filter(|f| f.overlap > 0.0).count();
            let depth = s.particles.pos.iter().map(|p| p.z).fold(0.0, f64::max);
            (
                (s.particles.len() as f64 * steps as f64) / secs,
                2.0 * contacts as f64 / s.particles.len() as f64,
                depth,
            )
        });
        let reference = if t == 1 {
            LIGGGHTS_SERIAL
        } else {
            LIGGGHTS_MPI2
        };
        println!(
            "threads {t}: {rate:.3e} particle-steps/s  ({:.2} x LIGGGHTS {} = {reference:.2e}; coordination {coord:.2}, bed top {:.1} mm)",
            rate / reference,
            if t == 1 { "serial" } else { "mpirun -np 2" },
            depth * 1e3
        );
        if let Some(r1) = first {
            println!("  speed-up over {} thread(s): {:.2}", threads[0], rate / r1);
        } else {
            first = Some(rate);
        }
    }
    0
}
