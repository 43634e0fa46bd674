//! `bridge run --native`: the scene on the built-in solver.

use std::collections::HashMap;
use std::path::Path;
use std::time::Instant;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde_json::{json, Map, Value};

use native_solver::cfd::grid::{Boundary, Grid};
use native_solver::cfd::{FluidModel, Phase};
use native_solver::coupling::{CouplingModel, DragTreatment, VoidFractionMethod};
use native_solver::dem::contact::{ContactModel, HertzMindlin, HookeStiffness};
use native_solver::dem::insertion::{PourSpec, Region, SizeDistribution};
use native_solver::dem::particles::ParticleInit;
use native_solver::dem::rolling::RollingModel;
use native_solver::dem::walls::{Axisymmetric, Plane, Wall, WallGeometry};
use native_solver::math::Aabb;
use native_solver::pipeline::coupled::{self, CoupledModel, CoupledState, FluidCoupling};
use native_solver::pipeline::{DemModel, DemState, Load};
use native_solver::Vec3;

use super::{interrupted, Mode, RunOptions};
use crate::analysis;
use crate::output::csv::{self, EnergyWriter, ParticleRow, TraceRow, TraceWriter};
use crate::output::fluid::{FluidVtk, FluidWriter, ProbeWriter};
use crate::output::record::{self, RecordOptions, Recorder};
use crate::output::summary::{Status, Summary};
use crate::output::vtk::VtkSeries;
use crate::scene::format::*;

fn v3(a: &V3) -> Vec3 {
    Vec3::new(a[0], a[1], a[2])
}

/// The solver's model and initial particles for a validated scene, and the material names
/// in index order.
pub fn build_model(scene: &Scene) -> (DemModel, Vec<ParticleInit>, Vec<String>) {
    let names: Vec<String> = scene.materials.keys().cloned().collect();
    let index: HashMap<&str, usize> = names
        .iter()
        .enumerate()
        .map(|(k, n)| (n.as_str(), k))
        .collect();
    let mat = |n: &str| index[n];
    let materials = scene.materials.values().cloned().collect();
    let domain = Aabb::new(v3(&scene.domain.min), v3(&scene.domain.max));

    let mut walls = Vec::new();
    for (source, w) in scene.walls.iter().enumerate() {
        let m = mat(w.material()) as u16;
        let mut push = |geometry, kind| {
            walls.push(Wall {
                geometry,
                material: m,
                kind,
                source,
            })
        };
        match w {
            WallSpec::Plane { point, normal, .. } => push(
                WallGeometry::Plane(Plane::new(v3(point), v3(normal))),
                "plane",
            ),
            WallSpec::Domain { .. } => {
                for k in 0..3 {
                    let mut n = Vec3::zeros();
                    n[k] = 1.0;
                    push(WallGeometry::Plane(Plane::new(domain.min, n)), "domain");
                    push(WallGeometry::Plane(Plane::new(domain.max, -n)), "domain");
                }
            }
            WallSpec::Cylinder {
                center,
                axis,
                radius,
                height,
                ..
            } => push(
                WallGeometry::Axisymmetric(Axisymmetric::cylinder(
                    v3(center),
                    v3(axis),
                    *radius,
                    *height,
                )),
                "cylinder",
            ),
            WallSpec::Ring {
                center,
                axis,
                radius,
                height,
                ..
            } => push(
                WallGeometry::Axisymmetric(Axisymmetric::cylinder(
                    v3(center),
                    v3(axis),
                    *radius,
                    *height,
                )),
                "ring",
            ),
            WallSpec::Cone {
                center,
                axis,
                radius_bottom,
                radius_top,
                height,
                ..
            } => push(
                WallGeometry::Axisymmetric(Axisymmetric::cone(
                    v3(center),
                    v3(axis),
                    *radius_bottom,
                    *radius_top,
                    *height,
                )),
                "cone",
            ),
            WallSpec::Disc {
                center,
                normal,
                radius,
                ..
            } => push(
                WallGeometry::Axisymmetric(Axisymmetric::disc(v3(center), v3(normal), *radius)),
                "disc",
            ),
        }
    }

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

    let pour = scene.pour.as_ref().map(|p| PourSpec {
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
    });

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
        materials,
        contact,
        rolling,
        walls,
        scene.contact.skin * dmax,
        loads,
        pour,
    );
    (model, particles, names)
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
        drag: crate::scene::fluid_stability::drag_model(cp.drag),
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

struct FluidOutputs {
    probes: ProbeWriter,
    totals: FluidWriter,
    vtk: Option<FluidVtk>,
}

struct Outputs {
    trace: TraceWriter,
    energy: EnergyWriter,
    trace_ids: Option<Vec<u64>>,
    vtk: Option<VtkSeries>,
    fluid: Option<FluidOutputs>,
}

impl Outputs {
    fn write_coupled(&mut self, model: &CoupledModel, state: &CoupledState) -> std::io::Result<()> {
        self.write(&model.dem, &state.dem)?;
        if let (Some(o), Some(f), Some(fs)) = (&mut self.fluid, &model.fluid, &state.fluid) {
            let t = state.dem.time;
            let cells = crate::output::fluid::native_cells(&f.fluid, fs);
            o.probes.append(t, &cells, &fs.eps)?;
            let floored = state.void_fraction.as_ref().map_or(0, |v| v.floored);
            o.totals.append(t, &f.fluid, fs, floored)?;
            if let Some(v) = &mut o.vtk {
                v.write_frame(t, &f.fluid, &cells, &fs.eps)?;
            }
        }
        Ok(())
    }

    fn write(&mut self, model: &DemModel, state: &DemState) -> std::io::Result<()> {
        self.energy.append(state.time, &state.energy(model))?;
        let p = &state.particles;
        let row = |k: usize| TraceRow {
            time: state.time,
            id: p.id[k],
            pos: p.pos[k],
            vel: p.vel[k],
            omega: p.omega[k],
        };
        let rows: Vec<TraceRow> = match &self.trace_ids {
            None => {
                let mut order: Vec<usize> = (0..p.len()).collect();
                order.sort_by_key(|&k| p.id[k]);
                order.into_iter().map(row).collect()
            }
            Some(ids) => {
                let index = state.index_of();
                ids.iter()
                    .filter_map(|id| index.get(id))
                    .map(|&k| row(k))
                    .collect()
            }
        };
        self.trace.append(&rows)?;
        if let Some(v) = &mut self.vtk {
            v.write_frame(state.time, p)?;
        }
        Ok(())
    }
}

fn check_finite(state: &CoupledState) -> Result<(), String> {
    if let Some(f) = &state.fluid {
        if f.u.iter().flatten().any(|x| !x.is_finite()) || f.p.iter().any(|x| !x.is_finite()) {
            return Err(format!(
                "the fluid became non-finite at t = {:.6e} s: the run became unstable (`bridge check` gives the safe coupling interval and time step)",
                state.dem.time
            ));
        }
    }
    let state = &state.dem;
    let p = &state.particles;
    for k in 0..p.len() {
        if !(p.pos[k].iter().all(|x| x.is_finite()) && p.vel[k].iter().all(|x| x.is_finite())) {
            return Err(format!(
                "particle {} has a non-finite position or velocity at t = {:.6e} s: the run became unstable (reduce time.dt; `bridge check` gives the safe value)",
                p.id[k], state.time
            ));
        }
    }
    Ok(())
}

fn metrics(model: &DemModel, state: &DemState) -> Map<String, Value> {
    let p = &state.particles;
    let e = state.energy(model);
    let contacts = state.contacts(model);
    let pp = contacts.iter().filter(|c| c.j.is_some()).count();
    let mut max_overlap_ratio: f64 = 0.0;
    let l = &state.neighbours.lists;
    for (k, i, j) in l.pairs() {
        let f = &state.forces.pairs[k];
        if l.touching[k] != 0 && f.overlap > 0.0 {
            let r = p.radius[i].min(p.radius[j]);
            max_overlap_ratio = max_overlap_ratio.max(f.overlap / r);
        }
    }
    for (k, i, _) in l.wall_pairs() {
        let f = &state.forces.walls[k];
        if l.wall_touching[k] != 0 && f.overlap > 0.0 {
            max_overlap_ratio = max_overlap_ratio.max(f.overlap / p.radius[i]);
        }
    }
    let max_speed = p.vel.iter().map(|v| v.norm()).fold(0.0, f64::max);
    let mut m = Map::new();
    m.insert("kinetic_energy".into(), json!(e.kinetic()));
    m.insert("total_energy".into(), json!(e.total()));
    m.insert("max_speed".into(), json!(max_speed));
    m.insert("max_overlap_ratio".into(), json!(max_overlap_ratio));
    m.insert("particle_contacts".into(), json!(pp));
    m.insert("wall_contacts".into(), json!(contacts.len() - pp));
    m.insert(
        "coordination_number".into(),
        json!(if p.is_empty() {
            0.0
        } else {
            2.0 * pp as f64 / p.len() as f64
        }),
    );
    m.insert("neighbour_builds".into(), json!(state.neighbours.builds));
    if let Some(pour) = &state.pour {
        m.insert("inserted".into(), json!(pour.inserted));
    }
    m
}

/// Runs a validated scene natively, writing every output into `opts.out`.
/// Returns the final summary (also on failure: its status says what happened).
pub fn run(scene: &Scene, source: &str, opts: &RunOptions) -> Summary {
    run_recorded(scene, source, opts, None)
}

/// [`run`], recording into `run.mcap` when `record` is given ([`crate::output::record`]).
pub fn run_recorded(
    scene: &Scene,
    source: &str,
    opts: &RunOptions,
    record: Option<RecordOptions>,
) -> Summary {
    let t0 = Instant::now();
    let (dem_model, init, names) = build_model(scene);
    let model = CoupledModel::new(dem_model, build_fluid(scene));
    let mut summary = Summary {
        scene: scene.name.clone(),
        source: source.to_string(),
        mode: Mode::Native.name().into(),
        status: Status::Running,
        error: None,
        wall_seconds: 0.0,
        simulated_time: 0.0,
        dem_steps: 0,
        cfd_steps: 0,
        exchanges: 0,
        particles: init.len(),
        removed: 0,
        modules: model.modules(),
        metrics: Map::new(),
        threads: rayon::current_num_threads(),
        bridge_version: env!("CARGO_PKG_VERSION").into(),
    };
    let dem_state = DemState::new(&model.dem, &init);
    let mut state = CoupledState::new(&model, dem_state);
    let kn = match &model.dem.contact {
        ContactModel::Hooke(h) => Some(h.kn),
        _ => None,
    };
    let mut analyser = analysis::for_scene(
        scene,
        &analysis::Context {
            fluid: model.fluid.as_ref(),
            gravity: model.dem.gravity,
            kn,
        },
    );
    let result = (|| -> Result<Status, String> {
        let out = &opts.out;
        let io = |e: std::io::Error| format!("writing outputs in {}: {e}", out.display());
        let scene_json = serde_json::to_string_pretty(scene).expect("scene serialises");
        crate::output::write_atomic(&out.join("scene.json"), scene_json.as_bytes()).map_err(io)?;
        summary.write(out).map_err(io)?;
        let fluid_outputs = match (&model.fluid, &scene.fluid) {
            (Some(f), Some(spec)) => {
                let probes: Vec<(String, Vec3)> = spec
                    .probes
                    .iter()
                    .map(|p| (p.name.clone(), v3(&p.position)))
                    .collect();
                Some(FluidOutputs {
                    probes: ProbeWriter::create(&out.join("probes.csv"), &f.fluid, &probes)
                        .map_err(io)?,
                    totals: FluidWriter::create(&out.join("fluid.csv")).map_err(io)?,
                    vtk: if scene.output.vtk {
                        Some(FluidVtk::create(out).map_err(io)?)
                    } else {
                        None
                    },
                })
            }
            _ => None,
        };
        let mut outputs = Outputs {
            trace: TraceWriter::create(&out.join("trace.csv")).map_err(io)?,
            energy: EnergyWriter::create(&out.join("energy.csv")).map_err(io)?,
            trace_ids: match &scene.trace {
                None => Some(Vec::new()),
                Some(Trace::All(_)) => None,
                Some(Trace::Ids(ids)) => Some(ids.clone()),
            },
            vtk: if scene.output.vtk {
                Some(VtkSeries::create(out).map_err(io)?)
            } else {
                None
            },
            fluid: fluid_outputs,
        };
        let steps = (scene.time.end / scene.time.dt).round() as u64;
        let every = ((scene.time.output_interval / scene.time.dt).round() as u64).max(1);
        let bar = if opts.progress {
            let b = ProgressBar::with_draw_target(Some(steps), ProgressDrawTarget::stderr());
            b.set_style(
                ProgressStyle::with_template(
                    "{spinner} {msg} [{bar:40}] {percent}% t={prefix} eta {eta}",
                )
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
            );
            b.set_message(scene.name.clone());
            b
        } else {
            ProgressBar::hidden()
        };
        // Recording (run.mcap): the hooks are the `rec` lines below.
        let mut rec = match record {
            Some(r) => {
                let info = record::run_info(scene, source, &model, &names, r.fields);
                Some(Recorder::create(&out.join("run.mcap"), &info, &scene_json, r).map_err(io)?)
            }
            None => None,
        };
        coupled::initialise(&model, &mut state);
        outputs.write_coupled(&model, &state).map_err(io)?;
        if let Some(r) = &mut rec {
            r.after_step(&model, &state).map_err(io)?;
            r.output(&model, &state).map_err(io)?;
        }
        if let Some(a) = &mut analyser {
            a.observe(&snapshot(&state));
        }
        let mut status = Status::Completed;
        while state.dem.steps < steps {
            if let Some(r) = &mut rec {
                r.before_step(&model, &state);
            }
            coupled::step(&model, &mut state);
            if let Some(r) = &mut rec {
                r.after_step(&model, &state).map_err(io)?;
            }
            if state.dem.steps.is_multiple_of(every) || state.dem.steps == steps {
                check_finite(&state)?;
                outputs.write_coupled(&model, &state).map_err(io)?;
                if let Some(r) = &mut rec {
                    r.output(&model, &state).map_err(io)?;
                }
                if let Some(a) = &mut analyser {
                    a.observe(&snapshot(&state));
                }
                bar.set_position(state.dem.steps);
                bar.set_prefix(format!("{:.4}", state.dem.time));
            }
            if state.dem.steps.is_multiple_of(256) && interrupted() {
                if !state.dem.steps.is_multiple_of(every) {
                    outputs.write_coupled(&model, &state).map_err(io)?;
                    if let Some(r) = &mut rec {
                        r.output(&model, &state).map_err(io)?;
                    }
                }
                status = Status::Interrupted;
                break;
            }
        }
        bar.finish_and_clear();
        if let Some(r) = rec {
            r.finish().map_err(io)?;
        }
        Ok(status)
    })();
    summary.status = match &result {
        Ok(s) => *s,
        Err(_) => Status::Failed,
    };
    summary.error = result.err();
    // Whatever happened, the final state goes to disk.
    let final_io = write_final(&opts.out, &model.dem, &state.dem, &names);
    if let Err(e) = final_io {
        summary.status = Status::Failed;
        summary
            .error
            .get_or_insert(format!("writing final outputs: {e}"));
    }
    summary.wall_seconds = t0.elapsed().as_secs_f64();
    summary.simulated_time = state.dem.time;
    summary.dem_steps = state.dem.steps;
    summary.cfd_steps = state.fluid.as_ref().map_or(0, |f| f.steps);
    summary.exchanges = state.exchanges;
    summary.particles = state.dem.particles.len();
    summary.removed = state.dem.removed;
    summary.metrics = metrics(&model.dem, &state.dem);
    if model.fluid.is_some() {
        coupled_metrics(&model, &state, &mut summary.metrics);
    }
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

fn snapshot(state: &CoupledState) -> analysis::Snapshot<'_> {
    let p = &state.dem.particles;
    analysis::Snapshot {
        time: state.dem.time,
        ids: &p.id,
        pos: &p.pos,
        vel: &p.vel,
        radius: &p.radius,
        beta: &state.forces.beta,
        p: state.fluid.as_ref().map(|f| f.p.as_slice()),
        eps: state.void_fraction.as_ref().map(|v| v.eps.as_slice()),
    }
}

fn coupled_metrics(model: &CoupledModel, state: &CoupledState, m: &mut Map<String, Value>) {
    let (Some(f), Some(fs)) = (&model.fluid, &state.fluid) else {
        return;
    };
    m.insert("fluid_dt".into(), json!(model.fluid_dt()));
    m.insert("water_volume".into(), json!(fs.water_volume(&f.fluid)));
    m.insert("fluid_max_speed".into(), json!(fs.max_speed(&f.fluid)));
    m.insert(
        "exchange_balance_error".into(),
        json!(state.worst_balance_error),
    );
    m.insert(
        "last_pressure_iterations".into(),
        json!(fs.last.pressure.iterations),
    );
    m.insert("seconds_dem".into(), json!(state.timings.dem));
    m.insert("seconds_fluid".into(), json!(state.timings.fluid));
    m.insert("seconds_exchange".into(), json!(state.timings.exchange));
}

fn write_final(
    out: &Path,
    model: &DemModel,
    state: &DemState,
    names: &[String],
) -> std::io::Result<()> {
    let p = &state.particles;
    let mut order: Vec<usize> = (0..p.len()).collect();
    order.sort_by_key(|&k| p.id[k]);
    let rows: Vec<ParticleRow> = order
        .iter()
        .map(|&k| ParticleRow {
            id: p.id[k],
            pos: p.pos[k],
            vel: p.vel[k],
            diameter: 2.0 * p.radius[k],
            material: &names[p.material[k] as usize],
        })
        .collect();
    csv::write_particles(&out.join("particles_final.csv"), &rows)?;
    csv::write_contacts(&out.join("contacts_final.csv"), &state.contacts(model))
}
