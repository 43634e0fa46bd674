//! `run.mcap`: the recording of a run (`bridge run --record`, on by default).
//!
//! An MCAP file of JSON messages on channels with JSON Schema schemas, so Foxglove and the
//! `mcap` CLI read it without custom code. The log time of a message is the simulated time
//! in nanoseconds; every message also carries `time` (s) as an exact f64. The scene goes in
//! as the attachment `scene.json`. The channels are documented in docs/recording.md:
//!
//! - `/run/info`: once, at t = 0;
//! - `/scene/particles`: at every output, the particles as spheres for Foxglove's 3D panel
//!   (the well-known `foxglove.SceneUpdate`);
//! - `/output/particles`, `/output/energy`: at every output (what trace.csv, energy.csv,
//!   particles_final.csv and the particle VTK frames are made from);
//! - `/output/fluid`: at every output of a coupled run (the rows of fluid.csv);
//! - `/fluid/fields`: the cell fields, at every output (or every exchange with
//!   `--record-fields exchange`, none with `--record-fields none`);
//! - `/exchange/particles`, `/exchange/forces`, `/exchange/void_fraction`,
//!   `/exchange/scalars`: at every exchange of a coupled run.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;
use std::time::Instant;

use serde::{Deserialize, Serialize};
use serde_json::{json, Value};

use native_solver::pipeline::coupled::{CoupledModel, CoupledState};
use native_solver::pipeline::DemState;
use native_solver::Vec3;

/// The channels, in the order they are created: (topic, schema name).
pub const CHANNELS: [(&str, &str); 10] = [
    ("/run/info", "bridge.RunInfo"),
    ("/scene/particles", "foxglove.SceneUpdate"),
    ("/output/particles", "bridge.Particles"),
    ("/output/energy", "bridge.Energy"),
    ("/output/fluid", "bridge.FluidTotals"),
    ("/fluid/fields", "bridge.FluidFields"),
    ("/exchange/particles", "bridge.Particles"),
    ("/exchange/forces", "bridge.ExchangeForces"),
    ("/exchange/void_fraction", "bridge.VoidFraction"),
    ("/exchange/scalars", "bridge.ExchangeScalars"),
];

/// When the fluid fields are recorded.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum FieldsEvery {
    /// At every output (the VTK frames' times).
    Output,
    /// At every exchange (large: cells x exchanges).
    Exchange,
    /// Never.
    None,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RecordOptions {
    pub fields: FieldsEvery,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Xyz {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

impl From<Vec3> for Xyz {
    fn from(v: Vec3) -> Self {
        Self {
            x: v.x,
            y: v.y,
            z: v.z,
        }
    }
}

impl From<Xyz> for Vec3 {
    fn from(v: Xyz) -> Self {
        Vec3::new(v.x, v.y, v.z)
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GridInfo {
    pub n: [usize; 3],
    pub origin: Xyz,
    pub h: [f64; 3],
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ProbeInfo {
    pub name: String,
    /// Linear index of the cell it reads (x fastest).
    pub cell: usize,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunInfo {
    pub time: f64,
    pub scene: String,
    pub source: String,
    pub mode: String,
    pub dt: f64,
    pub output_interval: f64,
    pub coupling_interval: Option<u64>,
    /// The traced ids; null: every particle.
    pub trace_ids: Option<Vec<u64>>,
    /// Material names by index.
    pub materials: Vec<String>,
    pub vtk: bool,
    pub grid: Option<GridInfo>,
    pub probes: Vec<ProbeInfo>,
    /// "output", "exchange" or "none".
    pub fields: String,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ParticleMsg {
    pub id: u64,
    pub position: Xyz,
    pub velocity: Xyz,
    pub angular_velocity: Xyz,
    pub radius: f64,
    pub material: u16,
    /// The total force on the particle (N) at that time.
    pub force: Xyz,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ParticlesMsg {
    pub time: f64,
    pub step: u64,
    /// The exchange number (1 = the first), on /exchange/particles.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub exchange: Option<u64>,
    /// In the solver's storage order.
    pub particles: Vec<ParticleMsg>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EnergyMsg {
    pub time: f64,
    pub translational: f64,
    pub rotational: f64,
    pub gravitational: f64,
    pub elastic: f64,
    pub total: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FluidTotalsMsg {
    pub time: f64,
    pub water_volume: f64,
    pub kinetic_energy: f64,
    pub max_speed: f64,
    pub courant: f64,
    pub substeps: usize,
    pub pressure_iterations: usize,
    pub pressure_residual: f64,
    pub continuity_error: f64,
    pub alpha_clipped: f64,
    pub floored_cells: usize,
    /// Net water volume that has left through open faces since the start (m^3).
    pub water_outflow: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FluidFieldsMsg {
    pub time: f64,
    pub n: [usize; 3],
    /// Cell-centred velocity, [ux, uy, uz] per cell, cells x fastest.
    #[serde(rename = "U")]
    pub u: Vec<f64>,
    pub p: Vec<f64>,
    pub p_rgh: Vec<f64>,
    pub alpha: Vec<f64>,
    pub voidfraction: Vec<f64>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ForceMsg {
    pub id: u64,
    pub beta: f64,
    pub u_fluid: Xyz,
    pub drag: Xyz,
    pub buoyancy: Xyz,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ForcesMsg {
    pub time: f64,
    pub exchange: u64,
    pub semi_implicit: bool,
    pub forces: Vec<ForceMsg>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct VoidFractionMsg {
    pub time: f64,
    pub exchange: u64,
    pub method: String,
    pub min: f64,
    pub floored: usize,
    /// The cells with a void fraction below 1 and their void fractions (sparse).
    pub cells: Vec<usize>,
    pub eps: Vec<f64>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ExchangeScalarsMsg {
    pub time: f64,
    pub exchange: u64,
    pub step: u64,
    pub pressure_iterations: usize,
    pub pressure_iterations_total: usize,
    pub pressure_residual: f64,
    pub substeps: usize,
    pub courant: f64,
    pub continuity_error: f64,
    pub particle_kinetic_energy: f64,
    pub fluid_kinetic_energy: f64,
    pub water_volume: f64,
    /// Net water volume that has left through open faces since the start (m^3); null in
    /// external recordings (OpenFOAM's patch fluxes are not read back).
    pub water_outflow: Option<f64>,
    pub balance_error: f64,
    /// Cumulative seconds of each side so far.
    pub seconds_dem: f64,
    pub seconds_fluid: f64,
    pub seconds_exchange: f64,
    pub wall_seconds: f64,
}

fn num() -> Value {
    json!({"type": "number"})
}
fn int() -> Value {
    json!({"type": "integer"})
}
fn arr(items: Value) -> Value {
    json!({"type": "array", "items": items})
}
fn obj(props: &[(&str, Value)]) -> Value {
    let mut p = serde_json::Map::new();
    for (k, v) in props {
        p.insert(k.to_string(), v.clone());
    }
    json!({"type": "object", "properties": Value::Object(p)})
}
fn xyz() -> Value {
    obj(&[("x", num()), ("y", num()), ("z", num())])
}

/// The JSON Schema of a schema name of [`CHANNELS`].
pub fn schema(name: &str) -> Value {
    let particle = obj(&[
        ("id", int()),
        ("position", xyz()),
        ("velocity", xyz()),
        ("angular_velocity", xyz()),
        ("radius", num()),
        ("material", int()),
        ("force", xyz()),
    ]);
    let s = match name {
        "bridge.RunInfo" => obj(&[
            ("time", num()),
            ("scene", json!({"type": "string"})),
            ("source", json!({"type": "string"})),
            ("mode", json!({"type": "string"})),
            ("dt", num()),
            ("output_interval", num()),
            ("coupling_interval", json!({"type": ["integer", "null"]})),
            (
                "trace_ids",
                json!({"type": ["array", "null"], "items": int()}),
            ),
            ("materials", arr(json!({"type": "string"}))),
            ("vtk", json!({"type": "boolean"})),
            (
                "grid",
                json!({"type": ["object", "null"], "properties": {
                    "n": arr(int()), "origin": xyz(), "h": arr(num())}}),
            ),
            (
                "probes",
                arr(obj(&[("name", json!({"type": "string"})), ("cell", int())])),
            ),
            ("fields", json!({"type": "string"})),
        ]),
        "bridge.Particles" => obj(&[
            ("time", num()),
            ("step", int()),
            ("exchange", int()),
            ("particles", arr(particle)),
        ]),
        "bridge.Energy" => obj(&[
            ("time", num()),
            ("translational", num()),
            ("rotational", num()),
            ("gravitational", num()),
            ("elastic", num()),
            ("total", num()),
        ]),
        "bridge.FluidTotals" => obj(&[
            ("time", num()),
            ("water_volume", num()),
            ("kinetic_energy", num()),
            ("max_speed", num()),
            ("courant", num()),
            ("substeps", int()),
            ("pressure_iterations", int()),
            ("pressure_residual", num()),
            ("continuity_error", num()),
            ("alpha_clipped", num()),
            ("floored_cells", int()),
            ("water_outflow", num()),
        ]),
        "bridge.FluidFields" => obj(&[
            ("time", num()),
            ("n", arr(int())),
            ("U", arr(num())),
            ("p", arr(num())),
            ("p_rgh", arr(num())),
            ("alpha", arr(num())),
            ("voidfraction", arr(num())),
        ]),
        "bridge.ExchangeForces" => obj(&[
            ("time", num()),
            ("exchange", int()),
            ("semi_implicit", json!({"type": "boolean"})),
            (
                "forces",
                arr(obj(&[
                    ("id", int()),
                    ("beta", num()),
                    ("u_fluid", xyz()),
                    ("drag", xyz()),
                    ("buoyancy", xyz()),
                ])),
            ),
        ]),
        "bridge.VoidFraction" => obj(&[
            ("time", num()),
            ("exchange", int()),
            ("method", json!({"type": "string"})),
            ("min", num()),
            ("floored", int()),
            ("cells", arr(int())),
            ("eps", arr(num())),
        ]),
        "bridge.ExchangeScalars" => obj(&[
            ("time", num()),
            ("exchange", int()),
            ("step", int()),
            ("pressure_iterations", int()),
            ("pressure_iterations_total", int()),
            ("pressure_residual", num()),
            ("substeps", int()),
            ("courant", num()),
            ("continuity_error", num()),
            ("particle_kinetic_energy", num()),
            ("fluid_kinetic_energy", num()),
            ("water_volume", num()),
            ("water_outflow", json!({"type": ["number", "null"]})),
            ("balance_error", num()),
            ("seconds_dem", num()),
            ("seconds_fluid", num()),
            ("seconds_exchange", num()),
            ("wall_seconds", num()),
        ]),
        "foxglove.SceneUpdate" => {
            let time = obj(&[("sec", int()), ("nsec", int())]);
            let sphere = obj(&[
                (
                    "pose",
                    obj(&[
                        ("position", xyz()),
                        (
                            "orientation",
                            obj(&[("x", num()), ("y", num()), ("z", num()), ("w", num())]),
                        ),
                    ]),
                ),
                ("size", xyz()),
                (
                    "color",
                    obj(&[("r", num()), ("g", num()), ("b", num()), ("a", num())]),
                ),
            ]);
            let any = arr(json!({"type": "object"}));
            obj(&[
                ("deletions", any.clone()),
                (
                    "entities",
                    arr(obj(&[
                        ("timestamp", time.clone()),
                        ("frame_id", json!({"type": "string"})),
                        ("id", json!({"type": "string"})),
                        ("lifetime", time),
                        ("frame_locked", json!({"type": "boolean"})),
                        ("metadata", any.clone()),
                        ("arrows", any.clone()),
                        ("cubes", any.clone()),
                        ("spheres", arr(sphere)),
                        ("cylinders", any.clone()),
                        ("lines", any.clone()),
                        ("triangles", any.clone()),
                        ("texts", any.clone()),
                        ("models", any),
                    ])),
                ),
            ])
        }
        _ => json!({}),
    };
    let mut s = s;
    s["$schema"] = json!("https://json-schema.org/draft/2020-12/schema");
    s["title"] = json!(name);
    s
}

/// Nanoseconds of simulated time (the MCAP log time).
pub fn log_time(t: f64) -> u64 {
    (t * 1e9).round().max(0.0) as u64
}

pub fn particles_of(state: &DemState, exchange: Option<u64>) -> ParticlesMsg {
    let p = &state.particles;
    ParticlesMsg {
        time: state.time,
        step: state.steps,
        exchange,
        particles: (0..p.len())
            .map(|k| ParticleMsg {
                id: p.id[k],
                position: p.pos[k].into(),
                velocity: p.vel[k].into(),
                angular_velocity: p.omega[k].into(),
                radius: p.radius[k],
                material: p.material[k],
                force: p.force[k].into(),
            })
            .collect(),
    }
}

/// The particles as a `foxglove.SceneUpdate` of spheres (one entity, replaced each output),
/// coloured by material, in the frame `world` (m).
pub fn scene_update(state: &DemState) -> Value {
    let p = &state.particles;
    let ns = log_time(state.time);
    let stamp = json!({"sec": ns / 1_000_000_000, "nsec": ns % 1_000_000_000});
    const PALETTE: [[f64; 3]; 4] = [
        [0.85, 0.65, 0.3],
        [0.3, 0.5, 0.85],
        [0.4, 0.75, 0.4],
        [0.8, 0.3, 0.3],
    ];
    let spheres: Vec<Value> = (0..p.len())
        .map(|k| {
            let c = PALETTE[p.material[k] as usize % PALETTE.len()];
            let d = 2.0 * p.radius[k];
            json!({
                "pose": {"position": {"x": p.pos[k].x, "y": p.pos[k].y, "z": p.pos[k].z},
                         "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}},
                "size": {"x": d, "y": d, "z": d},
                "color": {"r": c[0], "g": c[1], "b": c[2], "a": 1.0}
            })
        })
        .collect();
    json!({
        "deletions": [],
        "entities": [{
            "timestamp": stamp,
            "frame_id": "world",
            "id": "particles",
            "lifetime": {"sec": 0, "nsec": 0},
            "frame_locked": false,
            "metadata": [],
            "arrows": [], "cubes": [], "spheres": spheres, "cylinders": [],
            "lines": [], "triangles": [], "texts": [], "models": []
        }]
    })
}

type Mcap = mcap::Writer<BufWriter<File>>;

pub struct Recorder {
    out: Mcap,
    channels: BTreeMap<&'static str, u16>,
    sequence: u32,
    fields: FieldsEvery,
    /// The particles at the start of a step that begins with an exchange.
    pending: Option<ParticlesMsg>,
    exchanges_seen: u64,
    t0: Instant,
}

fn err(e: mcap::McapError) -> std::io::Error {
    std::io::Error::other(format!("run.mcap: {e}"))
}

impl Recorder {
    /// Creates `path` and writes `/run/info` and the scene attachment.
    pub fn create(
        path: &Path,
        info: &RunInfo,
        scene_json: &str,
        opts: RecordOptions,
    ) -> std::io::Result<Self> {
        let file = BufWriter::new(File::create(path)?);
        let mut out = mcap::WriteOptions::new()
            .profile("")
            .library(format!("bridge {}", env!("CARGO_PKG_VERSION")))
            .compression(Some(mcap::Compression::Zstd))
            .create(file)
            .map_err(err)?;
        let mut channels = BTreeMap::new();
        for (topic, name) in CHANNELS {
            let text = serde_json::to_vec(&schema(name)).expect("schema serialises");
            let sid = out.add_schema(name, "jsonschema", &text).map_err(err)?;
            let cid = out
                .add_channel(sid, topic, "json", &BTreeMap::new())
                .map_err(err)?;
            channels.insert(topic, cid);
        }
        out.attach(&mcap::Attachment {
            log_time: 0,
            create_time: 0,
            name: "scene.json".into(),
            media_type: "application/json".into(),
            data: std::borrow::Cow::Borrowed(scene_json.as_bytes()),
        })
        .map_err(err)?;
        let mut r = Self {
            out,
            channels,
            sequence: 0,
            fields: opts.fields,
            pending: None,
            exchanges_seen: 0,
            t0: Instant::now(),
        };
        r.write("/run/info", info.time, info)?;
        Ok(r)
    }

    pub fn write<T: Serialize>(&mut self, topic: &str, time: f64, msg: &T) -> std::io::Result<()> {
        let data = serde_json::to_vec(msg).map_err(std::io::Error::other)?;
        let header = mcap::records::MessageHeader {
            channel_id: self.channels[topic],
            sequence: self.sequence,
            log_time: log_time(time),
            publish_time: log_time(time),
        };
        self.sequence += 1;
        self.out.write_to_known_channel(&header, &data).map_err(err)
    }

    /// At every output: the particles and energy, and for a coupled run the fluid totals
    /// (and the fields, by default).
    pub fn output(&mut self, model: &CoupledModel, state: &CoupledState) -> std::io::Result<()> {
        let t = state.dem.time;
        self.write("/scene/particles", t, &scene_update(&state.dem))?;
        self.write("/output/particles", t, &particles_of(&state.dem, None))?;
        let e = state.dem.energy(&model.dem);
        self.write(
            "/output/energy",
            t,
            &EnergyMsg {
                time: t,
                translational: e.translational,
                rotational: e.rotational,
                gravitational: e.gravitational,
                elastic: e.elastic,
                total: e.total(),
            },
        )?;
        if let (Some(f), Some(fs)) = (&model.fluid, &state.fluid) {
            let l = &fs.last;
            let m = &f.fluid;
            self.write(
                "/output/fluid",
                t,
                &FluidTotalsMsg {
                    time: t,
                    water_volume: fs.water_volume(m),
                    kinetic_energy: fs.kinetic_energy(m),
                    max_speed: fs.max_speed(m),
                    courant: l.courant,
                    substeps: l.substeps,
                    pressure_iterations: l.pressure_iterations_total,
                    pressure_residual: l.pressure.relative_residual,
                    continuity_error: l.continuity_error,
                    alpha_clipped: l.alpha_clipped,
                    floored_cells: state.void_fraction.as_ref().map_or(0, |v| v.floored),
                    water_outflow: fs.water_outflow,
                },
            )?;
            if self.fields == FieldsEvery::Output {
                self.fields_now(model, state, t)?;
            }
        }
        // Each output closes a chunk, so a killed run keeps a readable recording.
        self.out.flush().map_err(err)
    }

    fn fields_now(
        &mut self,
        model: &CoupledModel,
        state: &CoupledState,
        time: f64,
    ) -> std::io::Result<()> {
        let (Some(f), Some(fs)) = (&model.fluid, &state.fluid) else {
            return Ok(());
        };
        let m = &f.fluid;
        let g = &m.grid;
        let n = g.cells();
        let mut u = Vec::with_capacity(3 * n);
        for c in 0..n {
            let v = fs.cell_velocity(g, c);
            u.extend([v.x, v.y, v.z]);
        }
        let msg = FluidFieldsMsg {
            time,
            n: g.n,
            u,
            p: fs.p.clone(),
            p_rgh: (0..n).map(|c| fs.p_rgh(m, c)).collect(),
            alpha: (0..n).map(|c| fs.alpha_at(c)).collect(),
            voidfraction: fs.eps.clone(),
        };
        self.write("/fluid/fields", time, &msg)
    }

    /// Before a DEM step: keeps the particles if an exchange opens the step.
    pub fn before_step(&mut self, model: &CoupledModel, state: &CoupledState) {
        self.pending = model
            .fluid
            .as_ref()
            .filter(|f| state.dem.steps.is_multiple_of(f.coupling.interval.max(1)))
            .map(|_| particles_of(&state.dem, None));
    }

    /// After `coupled::initialise` or a step: records the exchange if one took place.
    pub fn after_step(
        &mut self,
        model: &CoupledModel,
        state: &CoupledState,
    ) -> std::io::Result<()> {
        if state.exchanges == self.exchanges_seen {
            return Ok(());
        }
        self.exchanges_seen = state.exchanges;
        let mut parts = self
            .pending
            .take()
            .unwrap_or_else(|| particles_of(&state.dem, None));
        parts.exchange = Some(state.exchanges);
        let t = parts.time;
        let k = state.exchanges;
        self.write("/exchange/particles", t, &parts)?;
        let fr = &state.forces;
        let forces = (0..fr.beta.len())
            .map(|i| ForceMsg {
                id: state.force_ids[i],
                beta: fr.beta[i],
                u_fluid: fr.u_fluid[i].into(),
                drag: fr.drag[i].into(),
                buoyancy: fr.buoyancy[i].into(),
            })
            .collect();
        self.write(
            "/exchange/forces",
            t,
            &ForcesMsg {
                time: t,
                exchange: k,
                semi_implicit: model.dem.implicit_drag,
                forces,
            },
        )?;
        let Some(f) = &model.fluid else { return Ok(()) };
        if let Some(vf) = &state.void_fraction {
            let cells: Vec<usize> = (0..vf.eps.len()).filter(|&c| vf.eps[c] < 1.0).collect();
            let eps = cells.iter().map(|&c| vf.eps[c]).collect();
            self.write(
                "/exchange/void_fraction",
                t,
                &VoidFractionMsg {
                    time: t,
                    exchange: k,
                    method: f.coupling.void_fraction.name().into(),
                    min: vf.eps.iter().copied().fold(1.0, f64::min),
                    floored: vf.floored,
                    cells,
                    eps,
                },
            )?;
        }
        if let Some(fs) = &state.fluid {
            let l = &fs.last;
            let m = &f.fluid;
            let ke = state.dem.energy(&model.dem);
            self.write(
                "/exchange/scalars",
                t,
                &ExchangeScalarsMsg {
                    time: t,
                    exchange: k,
                    step: parts.step,
                    pressure_iterations: l.pressure.iterations,
                    pressure_iterations_total: l.pressure_iterations_total,
                    pressure_residual: l.pressure.relative_residual,
                    substeps: l.substeps,
                    courant: l.courant,
                    continuity_error: l.continuity_error,
                    particle_kinetic_energy: ke.kinetic(),
                    fluid_kinetic_energy: fs.kinetic_energy(m),
                    water_volume: fs.water_volume(m),
                    water_outflow: Some(fs.water_outflow),
                    balance_error: state.balance.relative_error(),
                    seconds_dem: state.timings.dem,
                    seconds_fluid: state.timings.fluid,
                    seconds_exchange: state.timings.exchange,
                    wall_seconds: self.t0.elapsed().as_secs_f64(),
                },
            )?;
            if self.fields == FieldsEvery::Exchange {
                self.fields_now(model, state, t)?;
            }
        }
        Ok(())
    }

    /// Writes the summary and index records.
    pub fn finish(mut self) -> std::io::Result<()> {
        self.out.finish().map_err(err)?;
        Ok(())
    }
}

/// The run info of a validated scene.
pub fn run_info(
    scene: &crate::scene::format::Scene,
    source: &str,
    model: &CoupledModel,
    materials: &[String],
    fields: FieldsEvery,
) -> RunInfo {
    use crate::scene::format::Trace;
    let grid = model.fluid.as_ref().map(|f| GridInfo {
        n: f.fluid.grid.n,
        origin: f.fluid.grid.origin.into(),
        h: f.fluid.grid.h,
    });
    let probes = match (&model.fluid, &scene.fluid) {
        (Some(f), Some(spec)) => spec
            .probes
            .iter()
            .map(|p| {
                let g = &f.fluid.grid;
                let x = Vec3::new(p.position[0], p.position[1], p.position[2]);
                ProbeInfo {
                    name: p.name.clone(),
                    cell: g.idx(g.cell_of(&x)),
                }
            })
            .collect(),
        _ => Vec::new(),
    };
    RunInfo {
        time: 0.0,
        scene: scene.name.clone(),
        source: source.into(),
        mode: "native".into(),
        dt: scene.time.dt,
        output_interval: scene.time.output_interval,
        coupling_interval: model.fluid.as_ref().map(|f| f.coupling.interval),
        trace_ids: match &scene.trace {
            None => Some(Vec::new()),
            Some(Trace::All(_)) => None,
            Some(Trace::Ids(ids)) => Some(ids.clone()),
        },
        materials: materials.to_vec(),
        vtk: scene.output.vtk,
        grid,
        probes,
        fields: match fields {
            FieldsEvery::Output => "output",
            FieldsEvery::Exchange => "exchange",
            FieldsEvery::None => "none",
        }
        .into(),
    }
}
