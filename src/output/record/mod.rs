//! `run.mcap`: the recording of a run (`bridge run --record`, on by default).
//!
//! An MCAP file of JSON messages on channels with JSON Schema schemas ([`messages`], derived
//! by `schemars`), so Foxglove and the `mcap` CLI read it without custom code. The log time
//! of a message is the simulated time in nanoseconds; every message also carries `time` (s)
//! as an exact f64. The scene goes in as the attachment `scene.json`. The channels are
//! documented in docs/recording.md:
//!
//! - `/run/info`: once, at t = 0;
//! - `/scene/particles`: at every output, the particles as spheres for Foxglove's 3D panel
//!   (the well-known `foxglove.SceneUpdate`, [`foxglove`]);
//! - `/output/particles`, `/output/energy`: at every output (what trace.csv, energy.csv,
//!   particles_final.csv and the particle VTK frames are made from);
//! - `/output/fluid`: at every output of a coupled run (the rows of fluid.csv);
//! - `/fluid/fields`: the cell fields, at every output (or every exchange with
//!   `--record-fields exchange`, none with `--record-fields none`);
//! - `/exchange/particles`, `/exchange/forces`, `/exchange/void_fraction`,
//!   `/exchange/scalars`: at every exchange of a coupled run.
//!
//! The recorder writes [`Frame`]s and [`ExchangeFrame`]s, whichever engine made them;
//! [`reader`] reads a recording back for `bridge replay` and `bridge compare`; [`sink`]
//! encodes and writes the messages (on a thread of its own when the run has more than one).
//! About 420 lines, over the project's ~400: the recorder's channels, its segments for
//! resumed runs and its compression settings are one writer's state.

pub mod foxglove;
pub mod messages;
pub mod reader;
mod sink;

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;
use std::time::Instant;

use serde::Serialize;
use serde_json::Value;

pub use messages::*;

use super::frame::{ExchangeFrame, FluidFrame, Frame, ParticlesView};
use sink::{err, Sink};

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
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FieldsEvery {
    /// At every output (the VTK frames' times).
    Output,
    /// At every exchange (large: cells x exchanges).
    Exchange,
    /// Never.
    None,
}

impl FieldsEvery {
    pub fn name(&self) -> &'static str {
        match self {
            FieldsEvery::Output => "output",
            FieldsEvery::Exchange => "exchange",
            FieldsEvery::None => "none",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RecordOptions {
    pub fields: FieldsEvery,
}

/// The JSON Schema of a channel's messages.
pub fn schema(name: &str) -> Value {
    let s = match name {
        "bridge.RunInfo" => schemars::schema_for!(RunInfo),
        "bridge.Particles" => schemars::schema_for!(ParticlesMsg),
        "bridge.Energy" => schemars::schema_for!(EnergyMsg),
        "bridge.FluidTotals" => schemars::schema_for!(FluidTotalsMsg),
        "bridge.FluidFields" => schemars::schema_for!(FluidFieldsMsg),
        "bridge.ExchangeForces" => schemars::schema_for!(ForcesMsg),
        "bridge.VoidFraction" => schemars::schema_for!(VoidFractionMsg),
        "bridge.ExchangeScalars" => schemars::schema_for!(ExchangeScalarsMsg),
        "foxglove.SceneUpdate" => schemars::schema_for!(foxglove::SceneUpdate),
        _ => schemars::json_schema!({}),
    };
    let mut s = s.to_value();
    s["title"] = Value::from(name);
    s
}

pub fn log_time(t: f64) -> u64 {
    (t * 1e9).round().max(0.0) as u64
}

/// The particles of a view as a message (storage order).
pub fn particles_msg(
    p: &ParticlesView,
    time: f64,
    step: u64,
    exchange: Option<u64>,
) -> ParticlesMsg {
    ParticlesMsg {
        time,
        step,
        exchange,
        particles: (0..p.len())
            .map(|k| ParticleMsg {
                id: p.id[k],
                position: p.pos[k].into(),
                velocity: p.vel[k].into(),
                angular_velocity: p.omega[k].into(),
                radius: p.radius[k],
                material: p.material[k],
                force: p.force.map(|f| f[k].into()),
            })
            .collect(),
    }
}

/// The cell fields of a fluid frame as a message (None without fields).
pub fn fields_msg(time: f64, f: &FluidFrame) -> Option<FluidFieldsMsg> {
    let (c, eps) = f.cells?;
    Some(FluidFieldsMsg {
        time,
        n: f.grid.n,
        u: c.u.iter().flat_map(|v| [v.x, v.y, v.z]).collect(),
        p: c.p.clone(),
        p_rgh: c.p_rgh.clone(),
        alpha: c.alpha.clone(),
        voidfraction: eps.to_vec(),
    })
}

/// The file of recording segment `k`: run.mcap, then run.1.mcap, run.2.mcap, ... for each
/// `bridge resume` of the run (an mcap file cannot be continued once closed or cut off;
/// docs/howto/resume.md).
pub fn segment_name(k: u32) -> String {
    match k {
        0 => "run.mcap".into(),
        k => format!("run.{k}.mcap"),
    }
}

/// Removes the segments after `segment` in `dir`, left by an earlier run in the same
/// folder or by a resume from a later checkpoint: they are not part of this run.
pub fn remove_segments_after(dir: &Path, segment: u32) -> std::io::Result<()> {
    for k in reader::segments_in(dir)? {
        if k > segment {
            std::fs::remove_file(dir.join(segment_name(k)))?;
        }
    }
    Ok(())
}

pub struct Recorder {
    sink: Sink,
    channels: BTreeMap<&'static str, u16>,
    sequence: u32,
    fields: FieldsEvery,
    t0: Instant,
}

/// zstd level of run.mcap's chunks (1: the fastest of the standard levels).
const ZSTD_LEVEL: u32 = 1;

impl Recorder {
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
            // zstd level 1 rather than the library's default 3: the recorded fluid fields
            // (JSON numbers) were 17% of a settling run's time at level 3; any level reads
            // back the same (replay, Foxglove, the mcap CLI).
            .compression_level(ZSTD_LEVEL)
            // Chunks compressed on the recorder's own thread, not by zstd's workers (the
            // library starts one per physical core): on two cores those took a core from the
            // fluid's second thread at random moments, and every parallel loop waited for it.
            // `bridge run settling --native`: 3.4-3.8 s against 3.9-4.3 s, the same file size.
            .compression_threads(0)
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
            sink: Sink::new(out),
            channels,
            sequence: 0,
            fields: opts.fields,
            t0: Instant::now(),
        };
        r.write("/run/info", info.time, info.clone())?;
        Ok(r)
    }

    /// Hands `msg` to the sink, which encodes and writes it ([`sink`]: on a thread of its
    /// own when the run has more than one).
    pub fn write<T: Serialize + Send + 'static>(
        &mut self,
        topic: &str,
        time: f64,
        msg: T,
    ) -> std::io::Result<()> {
        let header = mcap::records::MessageHeader {
            channel_id: self.channels[topic],
            sequence: self.sequence,
            log_time: log_time(time),
            publish_time: log_time(time),
        };
        self.sequence += 1;
        self.sink.message(
            header,
            Box::new(move |buf| serde_json::to_writer(buf, &msg)),
        )
    }

    /// How many messages were written so far.
    pub fn messages(&self) -> u64 {
        u64::from(self.sequence)
    }

    /// Closes the current chunk and hands it to the file, so that a run killed after this
    /// keeps every message written so far (at a checkpoint).
    pub fn flush(&mut self) -> std::io::Result<()> {
        self.sink.sync()
    }

    /// Whether exchange frames should carry the fluid's cell fields.
    pub fn wants_exchange_fields(&self) -> bool {
        self.fields == FieldsEvery::Exchange
    }

    /// The messages of one output; each output closes a chunk, so a killed run keeps a
    /// readable recording.
    pub fn output(&mut self, f: &Frame) -> std::io::Result<()> {
        let t = f.time;
        let p = &f.particles;
        self.write(
            "/scene/particles",
            t,
            foxglove::scene_update(p, log_time(t)),
        )?;
        self.write("/output/particles", t, particles_msg(p, t, f.step, None))?;
        if let Some(e) = &f.energy {
            let msg = EnergyMsg {
                time: t,
                translational: e.translational,
                rotational: e.rotational,
                gravitational: e.gravitational,
                elastic: e.elastic,
                total: e.total(),
            };
            self.write("/output/energy", t, msg)?;
        }
        if let Some(fl) = &f.fluid {
            let x = &fl.totals;
            let msg = FluidTotalsMsg {
                time: t,
                water_volume: x.water_volume,
                kinetic_energy: x.kinetic_energy,
                max_speed: x.max_speed,
                courant: x.courant,
                substeps: x.substeps,
                pressure_iterations: x.pressure_iterations,
                pressure_residual: x.pressure_residual,
                continuity_error: x.continuity_error,
                alpha_clipped: x.alpha_clipped,
                floored_cells: x.floored_cells,
                water_outflow: x.water_outflow,
            };
            self.write("/output/fluid", t, msg)?;
            if let (FieldsEvery::Output, Some(msg)) = (self.fields, fields_msg(t, fl)) {
                self.write("/fluid/fields", t, msg)?;
            }
        }
        self.sink.close_chunk()
    }

    /// The messages of one exchange.
    pub fn exchange(&mut self, x: &ExchangeFrame) -> std::io::Result<()> {
        let (t, k) = (x.time, x.exchange);
        let parts = particles_msg(&x.particles, t, x.step, Some(k));
        self.write("/exchange/particles", t, parts)?;
        let fr = x.forces;
        let forces = (0..fr.beta.len())
            .map(|i| ForceMsg {
                id: x.force_ids[i],
                beta: fr.beta[i],
                u_fluid: fr.u_fluid[i].into(),
                drag: fr.drag[i].into(),
                buoyancy: fr.buoyancy[i].into(),
            })
            .collect();
        let msg = ForcesMsg {
            time: t,
            exchange: k,
            semi_implicit: x.semi_implicit,
            forces,
        };
        self.write("/exchange/forces", t, msg)?;
        let vf = x.void_fraction;
        let cells: Vec<usize> = (0..vf.eps.len()).filter(|&c| vf.eps[c] < 1.0).collect();
        let msg = VoidFractionMsg {
            time: t,
            exchange: k,
            method: x.method.into(),
            min: vf.eps.iter().copied().fold(1.0, f64::min),
            floored: vf.floored,
            eps: cells.iter().map(|&c| vf.eps[c]).collect(),
            cells,
        };
        self.write("/exchange/void_fraction", t, msg)?;
        let s = &x.scalars;
        let msg = ExchangeScalarsMsg {
            time: t,
            exchange: k,
            step: x.step,
            pressure_iterations: s.pressure_iterations,
            pressure_iterations_total: s.pressure_iterations_total,
            pressure_residual: s.pressure_residual,
            substeps: s.substeps,
            courant: s.courant,
            continuity_error: s.continuity_error,
            particle_kinetic_energy: s.particle_kinetic_energy,
            fluid_kinetic_energy: s.fluid_kinetic_energy,
            water_volume: s.water_volume,
            water_outflow: s.water_outflow,
            balance_error: s.balance_error,
            seconds_dem: s.seconds_dem,
            seconds_fluid: s.seconds_fluid,
            seconds_exchange: s.seconds_exchange,
            wall_seconds: self.t0.elapsed().as_secs_f64(),
        };
        self.write("/exchange/scalars", t, msg)?;
        if let Some(msg) = x.fluid.as_ref().and_then(|fl| fields_msg(t, fl)) {
            if self.fields == FieldsEvery::Exchange {
                self.write("/fluid/fields", t, msg)?;
            }
        }
        Ok(())
    }

    /// Writes the summary and index records.
    pub fn finish(self) -> std::io::Result<()> {
        self.sink.finish()
    }
}

/// The run info of a validated scene; `grid` is the fluid's (None for a dry scene).
pub fn run_info(
    scene: &crate::scene::Scene,
    source: &str,
    mode: &str,
    grid: Option<&native_solver::cfd::grid::Grid>,
    materials: &[String],
    fields: FieldsEvery,
) -> RunInfo {
    let probes = match (grid, &scene.fluid) {
        (Some(g), Some(spec)) => spec
            .probes
            .iter()
            .map(|p| ProbeInfo {
                name: p.name.clone(),
                cell: g.idx(g.cell_of(&crate::scene::v3(&p.position))),
            })
            .collect(),
        _ => Vec::new(),
    };
    RunInfo {
        time: 0.0,
        scene: scene.name.clone(),
        source: source.into(),
        mode: mode.into(),
        dt: scene.time.dt,
        output_interval: scene.time.output_interval,
        coupling_interval: grid.map(|_| scene.coupling.clone().unwrap_or_default().interval),
        trace_ids: scene.traced_ids(),
        materials: materials.to_vec(),
        vtk: scene.output.vtk,
        grid: grid.map(|g| GridInfo {
            n: g.n,
            origin: g.origin.into(),
            h: g.h,
        }),
        probes,
        fields: fields.name().into(),
        resumed: None,
    }
}
