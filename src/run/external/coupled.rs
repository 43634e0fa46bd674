//! `bridge run --external` for scenes with a fluid: LIGGGHTS (particles) and bridgeInterFoam
//! (fluid) as child processes, with bridge in the middle the way CFDEMcoupling sits between
//! them. Every `coupling.interval` DEM steps:
//! 1. LIGGGHTS' particle state comes back through `write_dump ... sort id`;
//! 2. bridge computes the void fraction, the particle forces and the cell sources with the
//!    same coupling code as the native solver (native_solver::coupling);
//! 3. bridgeInterFoam advances one fluid step with eps, Ksl, Us and fExp, and hands back U,
//!    p, p_rgh and alpha (FIFO handshake, raw float64 files);
//! 4. the forces go to LIGGGHTS as per-atom sets appended to atomfile variables (`next`):
//!    F = F_explicit + beta (u_f - v), evaluated by `fix addforce` every DEM step with the
//!    particle's current velocity (semi-implicit drag; beta = 0 for explicit drag).
//!
//! The exchange order is the native one (the fluid catches up to the particles' time,
//! then the particles get the forces for the next interval), so the two modes differ only
//! in their engines.

use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

use serde_json::{json, Map};

use native_solver::cfd::FluidState;
use native_solver::coupling::exchange::{self, CellFields, ParticleForces, ParticleView};
use native_solver::coupling::void_fraction::{self, VoidFraction};
use native_solver::coupling::DragTreatment;
use native_solver::Vec3;

use super::driver::Driver;
use super::dry::{self, read_dump, Atom, State, DUMP_COLUMNS, DUMP_FORMAT};
use super::input;
use super::openfoam::{self, FoamDriver, FoamSetup};
use crate::analysis;
use crate::output::csv::TraceWriter;
use crate::output::fluid::{FluidVtk, ProbeWriter};
use crate::output::record::{
    self, ExchangeScalarsMsg, FieldsEvery, FluidFieldsMsg, ForceMsg, ForcesMsg, ParticleMsg,
    ParticlesMsg, RecordOptions, Recorder, VoidFractionMsg,
};
use crate::output::summary::{Status, Summary};
use crate::output::vtk::VtkSeries;
use crate::run::{interrupted, Mode, RunOptions};
use crate::scene::format::*;

/// The per-atom quantities handed to LIGGGHTS, in the order of the atomfile variables.
const COUPLING_VARS: [&str; 7] = ["cb", "cux", "cuy", "cuz", "cfx0", "cfy0", "cfz0"];

/// The coupling section appended to the LIGGGHTS input.
fn coupling_section() -> String {
    let mut s = String::from(
        "\n# bridge coupling: per-atom fluid forces, one set appended per exchange (next)\n",
    );
    for v in COUPLING_VARS {
        let _ = writeln!(s, "variable {v} atomfile coupling/{v}.txt");
    }
    for (a, c) in ["x", "y", "z"].iter().zip(["cux", "cuy", "cuz"]) {
        let _ = writeln!(s, "variable cf{a} atom v_cf{a}0+v_cb*(v_{c}-v{a})");
    }
    s.push_str("fix bridge_fluid all addforce v_cfx v_cfy v_cfz\n");
    s
}

/// Appends one set of per-atom values to each atomfile.
fn append_sets(dir: &Path, ids: &[u64], values: [&[f64]; 7]) -> std::io::Result<()> {
    use std::io::Write;
    for (name, vals) in COUPLING_VARS.iter().zip(values) {
        let mut text = format!("{}\n", ids.len());
        for (id, v) in ids.iter().zip(vals) {
            let _ = writeln!(text, "{} {v:e}", id + input::ID_OFFSET);
        }
        let mut f = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(dir.join(format!("coupling/{name}.txt")))?;
        f.write_all(text.as_bytes())?;
        f.flush()?;
    }
    Ok(())
}

struct Timing {
    liggghts: f64,
    openfoam: f64,
    exchange: f64,
}

/// Runs a validated scene with a fluid on LIGGGHTS and bridgeInterFoam, recording into
/// `run.mcap` when `recording` is given (per exchange the particles from LIGGGHTS, the forces
/// handed over, the void fraction and the exchange scalars with each engine's time; per output
/// the particles and the fluid fields OpenFOAM handed back).
pub fn run(
    scene: &Scene,
    source: &str,
    opts: &RunOptions,
    exe: &Path,
    foam: &FoamSetup,
    recording: Option<RecordOptions>,
) -> Summary {
    let t0 = Instant::now();
    let fc = crate::run::native::build_fluid(scene).expect("a scene with a fluid");
    let mut modules = dry::modules(scene);
    modules.push("engine:openfoam:bridgeInterFoam".into());
    modules.extend(fc.fluid.modules());
    modules.extend(fc.coupling.modules());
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
        modules,
        metrics: Map::new(),
        threads: 1,
        bridge_version: env!("CARGO_PKG_VERSION").into(),
    };
    let kn = match scene.contact.model {
        ContactModelName::Hooke => scene.contact.normal_stiffness,
        ContactModelName::Hertz => None,
    };
    let mut analyser = analysis::for_scene(
        scene,
        &analysis::Context {
            fluid: Some(&fc),
            gravity: Vec3::new(scene.gravity[0], scene.gravity[1], scene.gravity[2]),
            kn,
        },
    );
    let mut names: Vec<String> = scene.materials.keys().cloned().collect();
    let mut state = State {
        time: 0.0,
        steps: 0,
        atoms: Vec::new(),
    };
    let mut timing = Timing {
        liggghts: 0.0,
        openfoam: 0.0,
        exchange: 0.0,
    };
    let grid = fc.fluid.grid.clone();
    let mut last_vf: Option<VoidFraction> = None;
    let mut fields = {
        let native = FluidState::new(&fc.fluid, fc.water_level);
        crate::output::fluid::native_cells(&fc.fluid, &native)
    };
    let mut cfd_steps = 0u64;
    let result = (|| -> Result<Status, String> {
        let out = &opts.out;
        let io = |e: std::io::Error| format!("writing outputs in {}: {e}", out.display());
        let scene_json = serde_json::to_string_pretty(scene).expect("scene serialises");
        crate::output::write_atomic(&out.join("scene.json"), scene_json.as_bytes()).map_err(io)?;
        summary.write(out).map_err(io)?;
        let mut rec = match recording {
            Some(r) => {
                let (dem, _, mats) = crate::run::native::build_model(scene);
                let model =
                    native_solver::pipeline::coupled::CoupledModel::new(dem, Some(fc.clone()));
                let mut info = record::run_info(scene, source, &model, &mats, r.fields);
                info.mode = Mode::External.name().into();
                Some(Recorder::create(&out.join("run.mcap"), &info, &scene_json, r).map_err(io)?)
            }
            None => None,
        };
        let fields_every = recording.map(|r| r.fields);
        // LIGGGHTS: the dry input plus the coupling section.
        let inp = input::build(scene)?;
        names = inp.names.clone();
        let work = std::fs::canonicalize(out).map_err(io)?.join("liggghts");
        // The atomfiles are appended to: start them afresh (an overwritten run folder).
        let _ = std::fs::remove_dir_all(work.join("coupling"));
        std::fs::create_dir_all(work.join("coupling")).map_err(io)?;
        std::fs::write(
            work.join("in.liggghts"),
            format!("{}{}", inp.script, coupling_section()),
        )
        .map_err(io)?;
        std::fs::write(work.join("particles.data"), &inp.data).map_err(io)?;
        for (f, stl) in &inp.meshes {
            std::fs::write(work.join(f), stl).map_err(io)?;
        }
        let ids0: Vec<u64> = scene.particles.iter().map(|p| p.id).collect();
        let zeros = vec![0.0; ids0.len()];
        append_sets(&work, &ids0, [&zeros; 7]).map_err(io)?;
        // OpenFOAM: the case, meshed, and the solver started at the particles' void fraction.
        let case = std::fs::canonicalize(out).map_err(io)?.join("openfoam");
        std::fs::create_dir_all(&case).map_err(io)?;
        openfoam::make_case(foam, scene, &fc, &case)?;
        let log = std::fs::canonicalize(out).map_err(io)?.join("liggghts.log");
        let mut lg = Driver::start(exe, &work, &log)?;
        let dump = |k: u64| format!("dump.{k}.txt");
        let write_dump = |k: u64| {
            format!(
                "write_dump all custom {} {DUMP_COLUMNS} modify sort id format \"{DUMP_FORMAT}\"",
                dump(k)
            )
        };
        let read = |k: u64, state: &mut State| -> Result<(), String> {
            let path = work.join(dump(k));
            let (step, atoms) = read_dump(&path)?;
            let _ = std::fs::remove_file(&path);
            state.steps = step;
            state.time = step as f64 * scene.time.dt;
            state.atoms = atoms;
            Ok(())
        };
        let mut chunk = 0u64;
        let t = Instant::now();
        lg.command(
            &format!("include in.liggghts\nrun 0\n{}", write_dump(chunk)),
            &format!("@bridge {chunk}"),
        )?;
        timing.liggghts += t.elapsed().as_secs_f64();
        read(chunk, &mut state)?;
        let view_of = |atoms: &[Atom]| -> (Vec<Vec3>, Vec<Vec3>, Vec<f64>) {
            (
                atoms.iter().map(|a| a.pos).collect(),
                atoms.iter().map(|a| a.vel).collect(),
                atoms.iter().map(|a| a.radius).collect(),
            )
        };
        let (pos, _, rad) = view_of(&state.atoms);
        let vf0 = void_fraction::compute(
            fc.coupling.void_fraction,
            &grid,
            &pos,
            &rad,
            fc.coupling.void_fraction_min,
        );
        // The fluid's void fraction field: the same function as the native pipeline's.
        let fluid_field = |pos: &[Vec3], rad: &[f64], vf: &VoidFraction| {
            void_fraction::fluid_field(
                fc.coupling.void_fraction,
                fc.coupling.two_way,
                &grid,
                pos,
                rad,
                fc.coupling.void_fraction_min,
                vf,
            )
        };
        let eps0 = fluid_field(&pos, &rad, &vf0);
        let foam_log = std::fs::canonicalize(out).map_err(io)?.join("openfoam.log");
        let mut of = FoamDriver::start(foam, &case, &foam_log, &eps0)?;
        // Outputs.
        let mut trace = TraceWriter::create(&out.join("trace.csv")).map_err(io)?;
        let trace_ids: Option<Vec<u64>> = match &scene.trace {
            None => Some(Vec::new()),
            Some(Trace::All(_)) => None,
            Some(Trace::Ids(ids)) => Some(ids.clone()),
        };
        let probes: Vec<(String, Vec3)> = scene
            .fluid
            .as_ref()
            .map(|f| {
                f.probes
                    .iter()
                    .map(|p| {
                        (
                            p.name.clone(),
                            Vec3::new(p.position[0], p.position[1], p.position[2]),
                        )
                    })
                    .collect()
            })
            .unwrap_or_default();
        let mut probe_writer =
            ProbeWriter::create(&out.join("probes.csv"), &fc.fluid, &probes).map_err(io)?;
        let (mut vtk, mut fluid_vtk) = if scene.output.vtk {
            (
                Some(VtkSeries::create(out).map_err(io)?),
                Some(FluidVtk::create(out).map_err(io)?),
            )
        } else {
            (None, None)
        };
        let density: Vec<f64> = names.iter().map(|n| scene.materials[n].density).collect();
        let m = density.len();
        let mut handed = ParticleForces::default();
        let mut write = |state: &State,
                         fields: &CellFields,
                         eps: &[f64],
                         handed: &ParticleForces,
                         analyser: &mut Option<Box<dyn analysis::Analyser>>|
         -> std::io::Result<()> {
            trace.append(&dry::trace_rows(state, &trace_ids))?;
            probe_writer.append(state.time, fields, eps)?;
            if let Some(v) = &mut vtk {
                v.write_frame(state.time, &dry::particles_of(&state.atoms, &density))?;
            }
            if let Some(v) = &mut fluid_vtk {
                v.write_frame(state.time, &fc.fluid, fields, eps)?;
            }
            if let Some(a) = analyser {
                let ids: Vec<u64> = state.atoms.iter().map(|a| a.id).collect();
                let (pos, vel, rad) = view_of(&state.atoms);
                a.observe(&analysis::Snapshot {
                    time: state.time,
                    ids: &ids,
                    pos: &pos,
                    vel: &vel,
                    radius: &rad,
                    beta: &handed.beta,
                    p: Some(&fields.p),
                    eps: Some(eps),
                });
            }
            Ok(())
        };
        let dt = scene.time.dt;
        let steps = (scene.time.end / dt).round() as u64;
        let every = ((scene.time.output_interval / dt).round() as u64).max(1);
        let interval = fc.coupling.interval.max(1);
        let mut exchanges = 0u64;
        let mut fluid_eps = eps0.clone();
        let mut status = Status::Completed;
        loop {
            // Exchange.
            if state.steps.is_multiple_of(interval) {
                let te = Instant::now();
                let ids: Vec<u64> = state.atoms.iter().map(|a| a.id).collect();
                let (pos, vel, rad) = view_of(&state.atoms);
                let view = ParticleView {
                    pos: &pos,
                    vel: &vel,
                    radius: &rad,
                };
                let vf = void_fraction::compute(
                    fc.coupling.void_fraction,
                    &grid,
                    &pos,
                    &rad,
                    fc.coupling.void_fraction_min,
                );
                let before =
                    exchange::particle_forces(&fc.coupling, &fc.fluid, &fields, &vf, &view);
                timing.exchange += te.elapsed().as_secs_f64();
                if exchanges > 0 {
                    let te = Instant::now();
                    let src = exchange::cell_sources(&fc.coupling, &fc.fluid, &vf, &before, &vel);
                    let n = grid.cells();
                    let ksl = if src.k.is_empty() {
                        vec![0.0; n]
                    } else {
                        src.k.clone()
                    };
                    let us: Vec<Vec3> = (0..n)
                        .map(|c| {
                            if !src.k.is_empty() && src.k[c] > 0.0 {
                                src.k_up[c] / src.k[c]
                            } else {
                                Vec3::zeros()
                            }
                        })
                        .collect();
                    let f_exp: Vec<Vec3> = if src.f_particles.is_empty() {
                        vec![Vec3::zeros(); n]
                    } else {
                        src.f_particles.iter().map(|f| -f).collect()
                    };
                    fluid_eps = fluid_field(&pos, &rad, &vf);
                    timing.exchange += te.elapsed().as_secs_f64();
                    let tf = Instant::now();
                    fields = of.step(exchanges, &fluid_eps, &ksl, &us, &f_exp)?;
                    timing.openfoam += tf.elapsed().as_secs_f64();
                    cfd_steps += 1;
                }
                let te = Instant::now();
                handed = match fc.coupling.treatment {
                    DragTreatment::Explicit => before,
                    DragTreatment::SemiImplicit => {
                        exchange::particle_forces(&fc.coupling, &fc.fluid, &fields, &vf, &view)
                    }
                };
                let semi = fc.coupling.treatment == DragTreatment::SemiImplicit;
                let nb = handed.beta.len();
                let beta: Vec<f64> = if semi {
                    handed.beta.clone()
                } else {
                    vec![0.0; nb]
                };
                let comp = |k: usize, v: &[Vec3]| v.iter().map(|x| x[k]).collect::<Vec<f64>>();
                let explicit: Vec<Vec3> = (0..nb)
                    .map(|i| {
                        if semi {
                            handed.buoyancy[i]
                        } else {
                            handed.buoyancy[i] + handed.drag[i]
                        }
                    })
                    .collect();
                let (ux, uy, uz) = (
                    comp(0, &handed.u_fluid),
                    comp(1, &handed.u_fluid),
                    comp(2, &handed.u_fluid),
                );
                let (fx, fy, fz) = (comp(0, &explicit), comp(1, &explicit), comp(2, &explicit));
                append_sets(&work, &ids, [&beta, &ux, &uy, &uz, &fx, &fy, &fz]).map_err(io)?;
                if let Some(r) = &mut rec {
                    let t = state.time;
                    r.write(
                        "/exchange/particles",
                        t,
                        &particles_msg(&state, Some(exchanges)),
                    )
                    .map_err(io)?;
                    let forces = ForcesMsg {
                        time: t,
                        exchange: exchanges,
                        semi_implicit: semi,
                        forces: (0..nb)
                            .map(|i| ForceMsg {
                                id: ids[i],
                                beta: handed.beta[i],
                                u_fluid: handed.u_fluid[i].into(),
                                drag: handed.drag[i].into(),
                                buoyancy: handed.buoyancy[i].into(),
                            })
                            .collect(),
                    };
                    r.write("/exchange/forces", t, &forces).map_err(io)?;
                    let cells: Vec<usize> =
                        (0..vf.eps.len()).filter(|&c| vf.eps[c] < 1.0).collect();
                    let voids = VoidFractionMsg {
                        time: t,
                        exchange: exchanges,
                        method: fc.coupling.void_fraction.name().into(),
                        min: vf.eps.iter().cloned().fold(1.0, f64::min),
                        floored: vf.floored,
                        eps: cells.iter().map(|&c| vf.eps[c]).collect(),
                        cells,
                    };
                    r.write("/exchange/void_fraction", t, &voids).map_err(io)?;
                    let ke: f64 = state
                        .atoms
                        .iter()
                        .map(|a| {
                            let m = 4.0 / 3.0
                                * std::f64::consts::PI
                                * a.radius.powi(3)
                                * density[(a.kind - 1) % m];
                            0.5 * m * a.vel.norm_squared()
                        })
                        .sum();
                    let scalars = ExchangeScalarsMsg {
                        time: t,
                        exchange: exchanges,
                        step: state.steps,
                        pressure_iterations: 0,
                        pressure_iterations_total: 0,
                        pressure_residual: 0.0,
                        substeps: 1,
                        courant: 0.0,
                        continuity_error: 0.0,
                        particle_kinetic_energy: ke,
                        fluid_kinetic_energy: 0.0,
                        water_volume: (0..grid.cells())
                            .map(|c| fluid_eps[c] * fields.alpha[c] * grid.cell_volume())
                            .sum(),
                        water_outflow: None,
                        balance_error: 0.0,
                        seconds_dem: timing.liggghts,
                        seconds_fluid: timing.openfoam,
                        seconds_exchange: timing.exchange,
                        wall_seconds: t0.elapsed().as_secs_f64(),
                    };
                    r.write("/exchange/scalars", t, &scalars).map_err(io)?;
                    if fields_every == Some(FieldsEvery::Exchange) {
                        r.write(
                            "/fluid/fields",
                            t,
                            &fields_msg(t, &grid.n, &fields, &fluid_eps),
                        )
                        .map_err(io)?;
                    }
                }
                last_vf = Some(vf);
                exchanges += 1;
                timing.exchange += te.elapsed().as_secs_f64();
                let t = Instant::now();
                lg.command(
                    &format!("next {}", COUPLING_VARS.join(" ")),
                    &format!("@bridge next {exchanges}"),
                )?;
                timing.liggghts += t.elapsed().as_secs_f64();
            }
            if state.steps.is_multiple_of(every) || state.steps == steps {
                write(&state, &fields, &fluid_eps, &handed, &mut analyser).map_err(io)?;
                if let Some(r) = &mut rec {
                    r.write(
                        "/output/particles",
                        state.time,
                        &particles_msg(&state, None),
                    )
                    .map_err(io)?;
                    if fields_every == Some(FieldsEvery::Output) {
                        r.write(
                            "/fluid/fields",
                            state.time,
                            &fields_msg(state.time, &grid.n, &fields, &fluid_eps),
                        )
                        .map_err(io)?;
                    }
                }
            }
            if state.steps >= steps {
                break;
            }
            if interrupted() {
                status = Status::Interrupted;
                break;
            }
            let next_ex = (state.steps / interval + 1) * interval;
            let next_out = (state.steps / every + 1) * every;
            let n = next_ex.min(next_out).min(steps) - state.steps;
            chunk += 1;
            let t = Instant::now();
            lg.command(
                &format!("run {n} pre no post no\n{}", write_dump(chunk)),
                &format!("@bridge {chunk}"),
            )?;
            timing.liggghts += t.elapsed().as_secs_f64();
            read(chunk, &mut state)?;
            if !state
                .atoms
                .iter()
                .all(|a| a.pos.iter().chain(a.vel.iter()).all(|x| x.is_finite()))
            {
                return Err(format!(
                    "a particle has a non-finite position or velocity at t = {:.6e} s (LIGGGHTS): the run became unstable",
                    state.time
                ));
            }
            summary.exchanges = exchanges;
            summary.dem_steps = state.steps;
            summary.simulated_time = state.time;
        }
        summary.exchanges = exchanges;
        let contacts = super::contacts::final_contacts(&mut lg, &work, scene, &inp, &state.atoms)?;
        crate::output::csv::write_contacts(&out.join("contacts_final.csv"), &contacts)
            .map_err(io)?;
        lg.finish();
        of.finish();
        if let Some(r) = rec.take() {
            r.finish().map_err(io)?;
        }
        Ok(status)
    })();
    summary.status = match &result {
        Ok(s) => *s,
        Err(_) => Status::Failed,
    };
    summary.error = result.err();
    let density: Vec<f64> = names.iter().map(|n| scene.materials[n].density).collect();
    if let Err(e) = dry::write_final(&opts.out, &state, &names, &density) {
        summary.status = Status::Failed;
        summary
            .error
            .get_or_insert(format!("writing final outputs: {e}"));
    }
    summary.wall_seconds = t0.elapsed().as_secs_f64();
    summary.simulated_time = state.time;
    summary.dem_steps = state.steps;
    summary.cfd_steps = cfd_steps;
    summary.particles = state.atoms.len();
    let present: std::collections::HashSet<u64> = state.atoms.iter().map(|a| a.id).collect();
    summary.removed = scene
        .particles
        .iter()
        .filter(|p| !present.contains(&p.id))
        .count() as u64;
    let mm = &mut summary.metrics;
    let water_volume: f64 = match &last_vf {
        Some(vf) if fc.coupling.two_way => (0..grid.cells())
            .map(|c| vf.eps[c] * fields.alpha[c] * grid.cell_volume())
            .sum(),
        _ => fields.alpha.iter().map(|a| a * grid.cell_volume()).sum(),
    };
    mm.insert("water_volume".into(), json!(water_volume));
    mm.insert(
        "fluid_max_speed".into(),
        json!(fields.u.iter().map(|u| u.norm()).fold(0.0, f64::max)),
    );
    mm.insert(
        "fluid_dt".into(),
        json!(fc.coupling.interval as f64 * scene.time.dt),
    );
    mm.insert("seconds_liggghts".into(), json!(timing.liggghts));
    mm.insert("seconds_openfoam".into(), json!(timing.openfoam));
    mm.insert("seconds_exchange".into(), json!(timing.exchange));
    if let Some(a) = &analyser {
        if let Err(e) = analysis::finish(a.as_ref(), &mut summary.metrics, &opts.out) {
            summary.status = Status::Failed;
            summary.error.get_or_insert(e);
        }
    }
    if let Err(e) = summary.write(&opts.out) {
        summary.status = Status::Failed;
        summary
            .error
            .get_or_insert(format!("writing summary.json: {e}"));
    }
    summary
}

fn particles_msg(state: &State, exchange: Option<u64>) -> ParticlesMsg {
    ParticlesMsg {
        time: state.time,
        step: state.steps,
        exchange,
        particles: state
            .atoms
            .iter()
            .map(|a| ParticleMsg {
                id: a.id,
                position: a.pos.into(),
                velocity: a.vel.into(),
                angular_velocity: a.omega.into(),
                radius: a.radius,
                material: (a.kind - 1) as u16,
                // LIGGGHTS' total force is not read back.
                force: Vec3::zeros().into(),
            })
            .collect(),
    }
}

fn fields_msg(time: f64, n: &[usize; 3], f: &CellFields, eps: &[f64]) -> FluidFieldsMsg {
    FluidFieldsMsg {
        time,
        n: *n,
        u: f.u.iter().flat_map(|v| [v.x, v.y, v.z]).collect(),
        p: f.p.clone(),
        p_rgh: f.p_rgh.clone(),
        alpha: f.alpha.clone(),
        voidfraction: eps.to_vec(),
    }
}
