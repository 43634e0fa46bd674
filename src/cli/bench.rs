//! `bridge bench`: speed of the native solver in particle-steps per second.
//!
//! `bridge bench bed`: the settled bed of the foundation issue: 15,000 spheres of 2 mm
//! (density 2700, Hertz, E = 70 GPa, nu = 0.3, e = 0.7, mu = 0.7, mu_r = 0.1 constant
//! torque) in a 60 mm cylinder, dt = 5e-7 s, skin 0.5 mm, timed on 1 and 2 threads.
//!
//! The bed is made here, reproducibly (see [`settled_bed`]): a jittered lattice settles with
//! soft contacts, then the modulus is raised continuously to 70 GPa under a global viscous
//! damping, which is then switched off and the bed left to relax. It is cached in
//! `target/bench/` (delete it to rebuild). The same bed (same ids, positions, velocities,
//! material, floor and cylinder, dt, skin, rolling model `cdt`) is then timed in LIGGGHTS,
//! serial and under `mpirun -np 2`, when `liggghts` is installed (inputs and logs in
//! `target/bench/liggghts-np*/`). Kinetic energy and coordination number are printed before
//! and after the timed steps of every run: the bed must stay at rest.
//! `BRIDGE_BENCH_DEBUG=1` prints the energies during preparation and timing.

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
    /// Fluid cell-steps per second, native against interFoam on the same meshes.
    Fluid {
        /// Fluid steps on the settling mesh.
        #[arg(long, default_value_t = 200)]
        steps: usize,
        /// Fluid steps on the 100^3 box.
        #[arg(long, default_value_t = 5)]
        big_steps: usize,
    },
    /// Wall time of coupled scenes, native against external.
    Coupled {
        /// Scenes to run in both modes.
        #[arg(long, value_delimiter = ',', default_value = "settling,consolidation")]
        scenes: Vec<String>,
    },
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

/// A loose, randomised cloud to pour the bed from: a cubic lattice of pitch 2.6 mm (0.6 mm
/// gaps), each sphere moved by up to +-0.25 mm and given a random velocity of up to
/// 0.2 m/s per component, so the spheres mix as they fall and settle into a random packing.
/// (A lattice of touching spheres with small jitter settles into stacked columns: a
/// metastable, nearly cubic packing of volume fraction 0.5 that slowly buckles.)
fn lattice(n: usize) -> Vec<ParticleInit> {
    let mut rng = rand_pcg::Pcg64::seed_from_u64(7);
    let a = 2.6e-3;
    let mut out = Vec::with_capacity(n);
    let m = (CYL_R / a) as i64;
    'outer: for k in 0.. {
        for i in -m..=m {
            for j in -m..=m {
                let (x, y) = (i as f64 * a, j as f64 * a);
                if (x * x + y * y).sqrt() > CYL_R - 0.5 * D - 0.3e-3 {
                    continue;
                }
                let mut jitter = |s: f64| (rng.gen::<f64>() - 0.5) * 2.0 * s;
                let position = Vec3::new(
                    x + jitter(0.25e-3),
                    y + jitter(0.25e-3),
                    0.5 * a + k as f64 * a + jitter(0.25e-3),
                );
                let velocity = Vec3::new(jitter(0.2), jitter(0.2), jitter(0.2));
                out.push(ParticleInit {
                    id: out.len() as u64 + 1,
                    position,
                    velocity,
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
        .join(format!("bed-{n}-at-rest.csv"))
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

/// Rayleigh time of the 2 mm spheres at Young's modulus `e_mod` (1.27e-4 s at 5 MPa).
fn rayleigh_time(e_mod: f64) -> f64 {
    1.27e-4 * (5e6 / e_mod).sqrt()
}

fn coordination(s: &DemState) -> f64 {
    2.0 * s.forces.pairs.iter().filter(|f| f.overlap > 0.0).count() as f64
        / s.particles.len().max(1) as f64
}

/// Viscous damping of the spheres in contact: their velocities times exp(-dt / tau).
/// Spheres without contacts (rattlers in their cages) fall freely onto their supports:
/// damping them too would hold them up in the air, to fall once the damping stops.
fn damp(s: &mut DemState, dt: f64, tau: f64) {
    let f = (-dt / tau).exp();
    let p = &mut s.particles;
    for k in 0..p.len() {
        if p.contacts[k] > 0 {
            p.vel[k] *= f;
            p.omega[k] *= f;
        }
    }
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

/// The stiff bed at rest (and its cylinder radius), from the cache or built now.
///
/// 1. A loose random cloud ([`lattice`]) is poured with soft contacts (E = 5 MPa, dt = 2e-5 s,
///    0.45 s, the last 0.1 s with global damping).
/// 2. The modulus is raised continuously, 2 % every 25 steps at 0.3 Rayleigh times, up to
///    70 GPa, with a global viscous damping of time scale 50 Rayleigh times: each increment
///    unbalances the contact forces by about 1 %, so the bed follows quasi-statically,
///    sinking as its overlaps shrink, instead of being thrown apart by a jump in stiffness.
///    (Staged jumps by 10x left the bed dilated and held up only by the damping: once it
///    stopped, the spheres fell into the gaps and the bed kept moving.)
/// 3. At 70 GPa and dt = 5e-7 s: 8,000 damped steps, 10,000 free ones, 4,000 damped and a
///    last 4,000 free: the bed ends relaxed on its own, with the damping off.
///
/// The damping acts only on spheres in contact ([`damp`]).
fn settled_bed(n: usize) -> (Vec<ParticleInit>, f64) {
    let path = cache_path(n);
    if let Some(bed) = read_cache(&path, n) {
        eprintln!("bed: cached in {} (delete it to rebuild)", path.display());
        return bed;
    }
    let t0 = Instant::now();
    eprintln!("bed: pouring {n} spheres with soft contacts (E = 5 MPa, 0.45 s)...");
    let radius = CYL_R;
    let soft = model(5e6, 2e-5, radius, 0.5e-3);
    let mut s = DemState::new(&soft, &lattice(n));
    while s.time < 0.45 {
        pipeline::step(&soft, &mut s);
        // The last 0.1 s with global damping (time scale 10 ms): the settled bed comes to rest.
        if s.time > 0.35 {
            damp(&mut s, soft.dt, 0.01);
        }
        if debug() && s.steps.is_multiple_of(2500) {
            eprintln!(
                "bed: pour t = {:.2} s, coordination {:.2}, kinetic {:.2e} J",
                s.time,
                coordination(&s),
                s.energy(&soft).kinetic()
            );
        }
    }
    eprintln!(
        "bed: soft bed settled, coordination {:.2}, kinetic {:.2e} J",
        coordination(&s),
        s.energy(&soft).kinetic()
    );
    let mut e_mod = 5e6f64;
    let mut k: u64 = 0;
    while e_mod < 70e9 {
        e_mod = (e_mod * 1.02).min(70e9);
        let t_r = rayleigh_time(e_mod);
        let m = model(e_mod, 0.3 * t_r, radius, 0.5e-3);
        for _ in 0..25 {
            pipeline::step(&m, &mut s);
            damp(&mut s, m.dt, 50.0 * t_r);
        }
        k += 1;
        if debug() && k.is_multiple_of(50) {
            let e = s.energy(&m);
            eprintln!(
                "bed: ramp E = {e_mod:.2e} Pa, coordination {:.2}, kinetic {:.2e} J, elastic {:.2e} J",
                coordination(&s),
                e.kinetic(),
                e.elastic
            );
        }
    }
    let stiff = model(70e9, 5e-7, radius, 0.5e-3);
    let tau = 50.0 * rayleigh_time(70e9);
    // (steps, damped): the free phases let the spheres left hanging under the neighbours
    // they touch (gaps of up to some 20 um open below them as the bed stiffens) fall
    // and land; the damped ones take out the energy of their landing.
    let phases = [
        (8_000, true),
        (10_000, false),
        (4_000, true),
        (4_000, false),
    ];
    let mut k: u64 = 0;
    for (n, damped) in phases {
        for _ in 0..n {
            pipeline::step(&stiff, &mut s);
            if damped {
                damp(&mut s, stiff.dt, tau);
            }
            if debug() && k.is_multiple_of(1000) {
                let e = s.energy(&stiff);
                eprintln!(
                    "bed: final {} step {k}: coordination {:.2}, kinetic {:.2e} J, elastic {:.2e} J",
                    if damped { "damped" } else { "free" },
                    coordination(&s),
                    e.kinetic(),
                    e.elastic
                );
            }
            k += 1;
        }
    }
    eprintln!(
        "bed: E = 70 GPa, at rest: coordination {:.2}, kinetic {:.2e} J",
        coordination(&s),
        s.energy(&stiff).kinetic()
    );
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

/// One timed run: speed and the state before and after the timed steps.
struct Timing {
    rate: f64,
    ke_before: f64,
    ke_after: f64,
    coord_before: f64,
    coord_after: f64,
}

const WARMUP: u64 = 200;

fn time_native(stiff: &DemModel, bed: &[ParticleInit], steps: u64) -> Timing {
    let mut s = DemState::new(stiff, bed);
    pipeline::initialise(stiff, &mut s);
    for _ in 0..WARMUP {
        pipeline::step(stiff, &mut s);
    }
    let (ke_before, coord_before) = (s.energy(stiff).kinetic(), coordination(&s));
    let t0 = Instant::now();
    for k in 0..steps {
        pipeline::step(stiff, &mut s);
        if debug() && k.is_multiple_of(500) {
            let e = s.energy(stiff);
            let n = s.particles.len() as f64;
            let vz = s.particles.vel.iter().map(|v| v.z).sum::<f64>() / n;
            let z = s.particles.pos.iter().map(|v| v.z).sum::<f64>() / n;
            let zmin = s.particles.pos.iter().map(|v| v.z).fold(1.0, f64::min);
            let w = s.forces.walls.iter().filter(|f| f.overlap > 0.0).count();
            let fz: f64 = s.forces.walls.iter().map(|f| f.force.z).sum();
            eprintln!(
                "step {k}: kinetic {:.3e} J, elastic {:.3e} J, coordination {:.2}, mean vz {vz:.3e} z {z:.6e} zmin {zmin:.6e} wall contacts {w} wall fz {fz:.3e}",
                e.kinetic(),
                e.elastic,
                coordination(&s)
            );
        }
    }
    let secs = t0.elapsed().as_secs_f64();
    if debug() {
        let p = &s.particles;
        let mut order: Vec<usize> = (0..p.len()).collect();
        order.sort_by(|&a, &b| p.vel[b].norm().total_cmp(&p.vel[a].norm()));
        for &k in order.iter().take(8) {
            let r = (p.pos[k].x.powi(2) + p.pos[k].y.powi(2)).sqrt();
            eprintln!(
                "fastest: id {} at r {:.5} m, z {:.5} m, v ({:.3e}, {:.3e}, {:.3e}) m/s, {} contacts",
                p.id[k], r, p.pos[k].z, p.vel[k].x, p.vel[k].y, p.vel[k].z, p.contacts[k]
            );
        }
        let n = p.len() as f64;
        eprintln!(
            "mean vz {:.3e}, mean speed {:.3e}",
            p.vel.iter().map(|v| v.z).sum::<f64>() / n,
            p.vel.iter().map(|v| v.norm()).sum::<f64>() / n
        );
    }
    Timing {
        rate: (s.particles.len() as f64 * steps as f64) / secs,
        ke_before,
        ke_after: s.energy(stiff).kinetic(),
        coord_before,
        coord_after: coordination(&s),
    }
}

const BED_TEMPLATE: &str = include_str!("../../liggghts-templates/bench_bed.in");

/// The same bed, material, walls, dt and skin in LIGGGHTS (`procs` > 1: under mpirun), the
/// same warm-up and timed steps; the speed is from LIGGGHTS' own loop time of the timed run.
fn time_liggghts(
    exe: &std::path::Path,
    bed: &[ParticleInit],
    radius: f64,
    steps: u64,
    procs: usize,
) -> Result<Timing, String> {
    use crate::run::external::liggghts as lg;
    let dir = PathBuf::from("target")
        .join("bench")
        .join(format!("liggghts-np{procs}"));
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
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
    let stiff = model(70e9, 5e-7, radius, 0.5e-3);
    let data = lg::data_file(stiff.domain.min, stiff.domain.max, 1, &atoms);
    std::fs::write(dir.join("bed.data"), data).map_err(|e| e.to_string())?;
    let input = lg::render(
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
            ("THERMO", (steps / 4).max(1).to_string()),
            ("WARMUP", WARMUP.to_string()),
            ("STEPS", steps.to_string()),
        ],
    )?;
    std::fs::write(dir.join("in.bed"), input).map_err(|e| e.to_string())?;
    let mut cmd = if procs > 1 {
        let mut c = std::process::Command::new("mpirun");
        c.args(["--allow-run-as-root", "-np", &procs.to_string()])
            .arg(exe);
        c
    } else {
        std::process::Command::new(exe)
    };
    let out = cmd
        .args(["-in", "in.bed", "-log", "liggghts.log"])
        .current_dir(&dir)
        .stdin(std::process::Stdio::null())
        .output()
        .map_err(|e| format!("cannot start {}: {e}", exe.display()))?;
    let text = String::from_utf8_lossy(&out.stdout);
    if let Some(l) = text.lines().find(|l| l.starts_with("ERROR")) {
        return Err(format!("LIGGGHTS: {l} (see {})", dir.display()));
    }
    let loops = lg::parse_loop_times(&text);
    let timed = loops
        .iter()
        .find(|l| l.steps == steps && loops.len() >= 2)
        .copied()
        .ok_or_else(|| {
            format!(
                "LIGGGHTS gave no loop time for the timed run (exit {}); last lines:\n{}",
                out.status,
                lg::tail_lines(&dir.join("liggghts.log"), 8)
            )
        })?;
    let thermo = lg::parse_thermo(&text);
    let at = |step: u64| {
        thermo
            .iter()
            .rev()
            .find(|(s, _)| *s == step)
            .map(|(_, v)| (v[1] + v[2], v[3]))
            .unwrap_or((f64::NAN, f64::NAN))
    };
    let (ke_before, coord_before) = at(WARMUP);
    let (ke_after, coord_after) = at(WARMUP + steps);
    Ok(Timing {
        rate: timed.atoms as f64 * steps as f64 / timed.seconds,
        ke_before,
        ke_after,
        coord_before,
        coord_after,
    })
}

pub fn main(a: BenchArgs) -> i32 {
    match &a.which {
        Some(Which::Fluid { steps, big_steps }) => {
            return super::bench_fluid::fluid(*steps, (*big_steps).max(2))
        }
        Some(Which::Coupled { scenes }) => return super::bench_fluid::coupled(scenes),
        _ => {}
    }
    let Some(Which::Bed {
        particles,
        steps,
        threads,
    }) = a.which.or(Some(Which::Bed {
        particles: 15_000,
        steps: 4_000,
        threads: vec![1, 2],
    }))
    else {
        return 2;
    };
    let (bed, radius) = settled_bed(particles);
    let stiff = model(70e9, 5e-7, radius, 0.5e-3);
    let top = bed.iter().map(|p| p.position.z).fold(0.0, f64::max) + 0.5 * D;
    println!(
        "bed: {} spheres of 2 mm, E = 70 GPa, dt = 5e-7 s, skin 0.5 mm, rolling cdt 0.1, bed top {:.1} mm; {WARMUP} warm-up + {steps} timed steps",
        bed.len(),
        top * 1e3
    );
    let line = |name: &str, t: &Timing| {
        println!(
            "{name:<24} {:.3e} particle-steps/s   kinetic {:.2e} -> {:.2e} J, coordination {:.2} -> {:.2}",
            t.rate, t.ke_before, t.ke_after, t.coord_before, t.coord_after
        );
    };
    let mut native = Vec::new();
    for &t in &threads {
        let pool = match rayon::ThreadPoolBuilder::new().num_threads(t).build() {
            Ok(p) => p,
            Err(e) => {
                eprintln!("error: cannot start {t} threads: {e}");
                return 1;
            }
        };
        let timing = pool.install(|| time_native(&stiff, &bed, steps));
        line(
            &format!("native {t} thread{}", if t == 1 { "" } else { "s" }),
            &timing,
        );
        native.push((t, timing));
    }
    let Some(exe) = crate::run::external::liggghts::find_liggghts() else {
        println!(
            "LIGGGHTS: not installed, native timed only ({})",
            crate::run::external::liggghts::INSTALL_HINT
        );
        return 0;
    };
    let mut failed = false;
    for (t, n) in &native {
        if *t > 1 && crate::run::external::liggghts::find_on_path("mpirun").is_none() {
            println!("LIGGGHTS -np {t}: mpirun not found (apt-get install openmpi-bin)");
            continue;
        }
        match time_liggghts(&exe, &bed, radius, steps, *t) {
            Ok(l) => {
                line(
                    &if *t == 1 {
                        "LIGGGHTS serial".to_string()
                    } else {
                        format!("LIGGGHTS mpirun -np {t}")
                    },
                    &l,
                );
                println!(
                    "  ratio native {t} thread{} / LIGGGHTS {} proc{}: {:.2}",
                    if *t == 1 { "" } else { "s" },
                    t,
                    if *t == 1 { "" } else { "s" },
                    n.rate / l.rate
                );
            }
            Err(e) => {
                eprintln!("error: LIGGGHTS on {t} process(es): {e}");
                failed = true;
            }
        }
    }
    i32::from(failed)
}
