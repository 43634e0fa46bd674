//! `bridge run --external` for dry scenes: LIGGGHTS runs the DEM, bridge drives it one
//! output interval at a time and writes the same outputs as the native mode.

use std::collections::HashMap;
use std::path::Path;
use std::time::Instant;

use serde_json::{json, Map};

use native_solver::dem::particles::{ParticleInit, Particles};
use native_solver::Vec3;

use super::driver::Driver;
use super::input;
use crate::output::csv::{self, ParticleRow, TraceRow, TraceWriter};
use crate::output::summary::{Status, Summary};
use crate::output::vtk::VtkSeries;
use crate::run::{interrupted, Mode, RunOptions};
use crate::scene::format::*;

/// One particle read back from a `write_dump` file.
#[derive(Clone, Debug)]
pub struct Atom {
    pub id: u64,
    pub kind: usize,
    pub pos: Vec3,
    pub vel: Vec3,
    pub omega: Vec3,
    pub radius: f64,
}

pub const DUMP_COLUMNS: &str = "id type x y z vx vy vz omegax omegay omegaz radius";
pub const DUMP_FORMAT: &str = "%d %d %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g";

/// Reads a `write_dump ... custom` file with [`DUMP_COLUMNS`]: (timestep, atoms).
pub fn read_dump(path: &Path) -> Result<(u64, Vec<Atom>), String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut lines = text.lines();
    let mut step = 0;
    let mut atoms = Vec::new();
    while let Some(l) = lines.next() {
        if l.starts_with("ITEM: TIMESTEP") {
            step = lines
                .next()
                .and_then(|s| s.trim().parse().ok())
                .ok_or("dump: bad timestep")?;
        } else if l.starts_with("ITEM: ATOMS") {
            for row in lines.by_ref() {
                let v: Vec<f64> = row
                    .split_whitespace()
                    .map(|x| x.parse::<f64>())
                    .collect::<Result<_, _>>()
                    .map_err(|e| format!("dump {}: {e} in '{row}'", path.display()))?;
                if v.len() != 12 {
                    return Err(format!("dump {}: bad row '{row}'", path.display()));
                }
                atoms.push(Atom {
                    id: (v[0] as u64).saturating_sub(super::input::ID_OFFSET),
                    kind: v[1] as usize,
                    pos: Vec3::new(v[2], v[3], v[4]),
                    vel: Vec3::new(v[5], v[6], v[7]),
                    omega: Vec3::new(v[8], v[9], v[10]),
                    radius: v[11],
                });
            }
        }
    }
    Ok((step, atoms))
}

pub(crate) fn modules(scene: &Scene) -> Vec<String> {
    let mut m = vec![
        "dem".to_string(),
        "engine:liggghts".to_string(),
        format!(
            "contact:{}",
            match scene.contact.model {
                ContactModelName::Hertz => "hertz",
                ContactModelName::Hooke => "hooke",
            }
        ),
        "integrator:velocity_verlet".to_string(),
    ];
    if scene.materials.values().any(|x| x.rolling_friction > 0.0) {
        m.push(
            match scene.contact.rolling {
                RollingName::ConstantTorque => "rolling:constant_torque",
                RollingName::Epsd => "rolling:epsd",
            }
            .into(),
        );
    }
    if !scene.walls.is_empty() {
        m.push("walls".into());
    }
    if scene.pour.is_some() {
        m.push("insertion:pour".into());
    }
    if !scene.loads.is_empty() {
        m.push("loads".into());
    }
    m
}

/// The trace rows of an output: the listed ids (None: every particle).
pub(crate) fn trace_rows(state: &State, ids: &Option<Vec<u64>>) -> Vec<TraceRow> {
    let row = |a: &Atom| TraceRow {
        time: state.time,
        id: a.id,
        pos: a.pos,
        vel: a.vel,
        omega: a.omega,
    };
    match ids {
        None => state.atoms.iter().map(row).collect(),
        Some(ids) => {
            let index: HashMap<u64, &Atom> = state.atoms.iter().map(|a| (a.id, a)).collect();
            ids.iter()
                .filter_map(|i| index.get(i))
                .map(|a| row(a))
                .collect()
        }
    }
}

/// LIGGGHTS' atoms as native particles (for the VTK writer); `density` per material in the
/// input's material order.
pub(crate) fn particles_of(atoms: &[Atom], density: &[f64]) -> Particles {
    let m = density.len();
    let mut p = Particles::default();
    for a in atoms {
        p.push(
            &ParticleInit {
                id: a.id,
                position: a.pos,
                velocity: a.vel,
                angular_velocity: a.omega,
                diameter: 2.0 * a.radius,
                material: (a.kind - 1) % m,
            },
            density[(a.kind - 1) % m],
        );
    }
    p
}

pub(crate) struct State {
    pub time: f64,
    pub steps: u64,
    pub atoms: Vec<Atom>,
}

/// Runs a validated dry scene on LIGGGHTS (`exe`), writing every output into `opts.out`.
pub fn run(scene: &Scene, source: &str, opts: &RunOptions, exe: &Path) -> Summary {
    let t0 = Instant::now();
    let mut summary = Summary {
        scene: scene.name.clone(),
        source: source.to_string(),
        mode: Mode::External.name().into(),
        status: Status::Running,
        error: None,
        wall_seconds: 0.0,
        simulated_time: 0.0,
        dem_steps: 0,
        cfd_steps: 0,
        exchanges: 0,
        particles: scene.particles.len(),
        removed: 0,
        modules: modules(scene),
        metrics: Map::new(),
        threads: 1,
        bridge_version: env!("CARGO_PKG_VERSION").into(),
    };
    let mut names: Vec<String> = scene.materials.keys().cloned().collect();
    let mut state = State {
        time: 0.0,
        steps: 0,
        atoms: Vec::new(),
    };
    let mut lig_inserted = None;
    let result = (|| -> Result<Status, String> {
        let out = &opts.out;
        let io = |e: std::io::Error| format!("writing outputs in {}: {e}", out.display());
        let scene_json = serde_json::to_string_pretty(scene).expect("scene serialises");
        crate::output::write_atomic(&out.join("scene.json"), scene_json.as_bytes()).map_err(io)?;
        summary.write(out).map_err(io)?;
        let inp = input::build(scene)?;
        names = inp.names.clone();
        let work = out.join("liggghts");
        std::fs::create_dir_all(&work).map_err(io)?;
        std::fs::write(work.join("in.liggghts"), &inp.script).map_err(io)?;
        std::fs::write(work.join("particles.data"), &inp.data).map_err(io)?;
        for (f, stl) in &inp.meshes {
            std::fs::write(work.join(f), stl).map_err(io)?;
        }
        let log = std::fs::canonicalize(out).map_err(io)?.join("liggghts.log");
        let mut lg = Driver::start(exe, &work, &log)?;
        let mut trace = TraceWriter::create(&out.join("trace.csv")).map_err(io)?;
        let trace_ids: Option<Vec<u64>> = match &scene.trace {
            None => Some(Vec::new()),
            Some(Trace::All(_)) => None,
            Some(Trace::Ids(ids)) => Some(ids.clone()),
        };
        let mut vtk = if scene.output.vtk {
            Some(VtkSeries::create(out).map_err(io)?)
        } else {
            None
        };
        let density: Vec<f64> = names.iter().map(|n| scene.materials[n].density).collect();
        let dt = scene.time.dt;
        let steps = (scene.time.end / dt).round() as u64;
        let every = ((scene.time.output_interval / dt).round() as u64).max(1);
        let dump = |k: u64| format!("dump.{k}.txt");
        let write_dump = |k: u64| {
            format!(
                "write_dump all custom {} {DUMP_COLUMNS} modify sort id format \"{DUMP_FORMAT}\"",
                dump(k)
            )
        };
        let mut write = |state: &State| -> std::io::Result<()> {
            trace.append(&trace_rows(state, &trace_ids))?;
            if let Some(v) = &mut vtk {
                v.write_frame(state.time, &particles_of(&state.atoms, &density))?;
            }
            Ok(())
        };
        let read = |k: u64, state: &mut State| -> Result<(), String> {
            let path = work.join(dump(k));
            let (step, atoms) = read_dump(&path)?;
            let _ = std::fs::remove_file(&path);
            state.steps = step;
            state.time = step as f64 * dt;
            state.atoms = atoms;
            Ok(())
        };
        lg.command(
            &format!("include in.liggghts\nrun 0\n{}", write_dump(0)),
            "@bridge 0",
        )?;
        read(0, &mut state)?;
        write(&state).map_err(io)?;
        let mut status = Status::Completed;
        let mut k = 0;
        while state.steps < steps {
            if interrupted() {
                status = Status::Interrupted;
                break;
            }
            k += 1;
            let n = every.min(steps - state.steps);
            lg.command(
                &format!("run {n} pre no post no\n{}", write_dump(k)),
                &format!("@bridge {k}"),
            )?;
            read(k, &mut state)?;
            summary.exchanges = k;
            write(&state).map_err(io)?;
            if !state
                .atoms
                .iter()
                .all(|a| a.pos.iter().chain(a.vel.iter()).all(|x| x.is_finite()))
            {
                return Err(format!(
                    "a particle has a non-finite position or velocity at t = {:.6e} s (LIGGGHTS): the run became unstable (reduce time.dt)",
                    state.time
                ));
            }
            summary.dem_steps = state.steps;
            summary.simulated_time = state.time;
        }
        let contacts = super::contacts::final_contacts(&mut lg, &work, scene, &inp, &state.atoms)?;
        crate::output::csv::write_contacts(&out.join("contacts_final.csv"), &contacts)
            .map_err(io)?;
        lig_inserted = super::counts::inserted(&mut lg, scene)?;
        lg.finish();
        Ok(status)
    })();
    summary.status = match &result {
        Ok(s) => *s,
        Err(_) => Status::Failed,
    };
    summary.error = result.err();
    let density: Vec<f64> = names.iter().map(|n| scene.materials[n].density).collect();
    if let Err(e) = write_final(&opts.out, &state, &names, &density) {
        summary.status = Status::Failed;
        summary
            .error
            .get_or_insert(format!("writing final outputs: {e}"));
    }
    summary.wall_seconds = t0.elapsed().as_secs_f64();
    summary.simulated_time = state.time;
    summary.dem_steps = state.steps;
    summary.particles = state.atoms.len();
    let (removed, inserted) = super::counts::tally(scene, &state.atoms, lig_inserted);
    summary.removed = removed;
    let m = density.len().max(1);
    let (mut kin, mut vmax) = (0.0, 0.0f64);
    for a in &state.atoms {
        let mass = density[(a.kind - 1) % m] * 4.0 / 3.0 * std::f64::consts::PI * a.radius.powi(3);
        kin += 0.5 * mass * a.vel.norm_squared()
            + 0.5 * 0.4 * mass * a.radius.powi(2) * a.omega.norm_squared();
        vmax = vmax.max(a.vel.norm());
    }
    summary.metrics.insert("kinetic_energy".into(), json!(kin));
    summary.metrics.insert("max_speed".into(), json!(vmax));
    if let Some(n) = inserted {
        summary.metrics.insert("inserted".into(), json!(n));
    }
    if let Err(e) = summary.write(&opts.out) {
        summary.status = Status::Failed;
        summary
            .error
            .get_or_insert(format!("writing summary.json: {e}"));
    }
    summary
}

pub(crate) fn write_final(
    out: &Path,
    state: &State,
    names: &[String],
    _density: &[f64],
) -> std::io::Result<()> {
    let m = names.len().max(1);
    let rows: Vec<ParticleRow> = state
        .atoms
        .iter()
        .map(|a| ParticleRow {
            id: a.id,
            pos: a.pos,
            vel: a.vel,
            diameter: 2.0 * a.radius,
            material: &names[(a.kind - 1) % m],
        })
        .collect();
    csv::write_particles(&out.join("particles_final.csv"), &rows)
}
