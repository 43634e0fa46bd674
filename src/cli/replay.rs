//! `bridge replay run.mcap --out DIR`: regenerates a run's CSV and VTK outputs from its
//! recording (docs/recording.md says which file comes from which channel).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use clap::Args;

use native_solver::dem::particles::Particles;
use native_solver::Vec3;

use crate::output::csv::{self, EnergyWriter, ParticleRow, TraceRow, TraceWriter};
use crate::output::record::{
    EnergyMsg, FluidFieldsMsg, FluidTotalsMsg, ParticlesMsg, RunInfo, CHANNELS,
};
use crate::output::vtk::VtkSeries;

#[derive(Args, Debug)]
pub struct ReplayArgs {
    /// A recording (run.mcap), or a run folder holding one.
    pub recording: PathBuf,
    /// Where the regenerated outputs go.
    #[arg(long)]
    pub out: PathBuf,
    /// Skip the VTK frames.
    #[arg(long)]
    pub no_vtk: bool,
}

pub fn main(a: ReplayArgs) -> i32 {
    match replay(&a.recording, &a.out, !a.no_vtk) {
        Ok(r) => {
            println!(
                "replayed {} messages ({} outputs, {} exchanges) -> {}: {}",
                r.messages,
                r.outputs,
                r.exchanges,
                a.out.display(),
                r.files.join(", ")
            );
            0
        }
        Err(e) => {
            eprintln!("error: replay: {e}");
            1
        }
    }
}

/// What a replay read and wrote.
#[derive(Debug, Default)]
pub struct Replayed {
    pub messages: u64,
    pub outputs: u64,
    pub exchanges: u64,
    /// Messages per topic.
    pub counts: BTreeMap<String, u64>,
    pub files: Vec<String>,
}

/// Reads a recording into memory (a run folder is taken to mean its run.mcap).
pub fn load(path: &Path) -> Result<Vec<u8>, String> {
    let path = if path.is_dir() {
        path.join("run.mcap")
    } else {
        path.to_path_buf()
    };
    std::fs::read(&path).map_err(|e| format!("cannot read {}: {e}", path.display()))
}

/// The first message on `/run/info`.
pub fn run_info(buf: &[u8]) -> Result<RunInfo, String> {
    for m in mcap::MessageStream::new(buf).map_err(|e| e.to_string())? {
        let m = m.map_err(|e| e.to_string())?;
        if m.channel.topic == "/run/info" {
            return serde_json::from_slice(&m.data).map_err(|e| format!("/run/info: {e}"));
        }
    }
    Err("no /run/info message: not a bridge recording".into())
}

fn trace_rows(info: &RunInfo, msg: &ParticlesMsg) -> Vec<TraceRow> {
    let row = |p: &crate::output::record::ParticleMsg| TraceRow {
        time: msg.time,
        id: p.id,
        pos: p.position.into(),
        vel: p.velocity.into(),
        omega: p.angular_velocity.into(),
    };
    match &info.trace_ids {
        None => {
            let mut order: Vec<usize> = (0..msg.particles.len()).collect();
            order.sort_by_key(|&k| msg.particles[k].id);
            order.into_iter().map(|k| row(&msg.particles[k])).collect()
        }
        Some(ids) => {
            let index: BTreeMap<u64, usize> = msg
                .particles
                .iter()
                .enumerate()
                .map(|(k, p)| (p.id, k))
                .collect();
            ids.iter()
                .filter_map(|id| index.get(id))
                .map(|&k| row(&msg.particles[k]))
                .collect()
        }
    }
}

fn particles(msg: &ParticlesMsg) -> Particles {
    let mut p = Particles::default();
    for q in &msg.particles {
        p.id.push(q.id);
        p.pos.push(q.position.into());
        p.vel.push(q.velocity.into());
        p.omega.push(q.angular_velocity.into());
        p.force.push(q.force.into());
        p.radius.push(q.radius);
        p.material.push(q.material);
    }
    p
}

/// Regenerates trace.csv, energy.csv, particles_final.csv, fluid.csv, probes.csv,
/// scene.json and (with `vtk` and a scene that wrote them) the particle and fluid VTK
/// series from a recording.
pub fn replay(recording: &Path, out: &Path, vtk: bool) -> Result<Replayed, String> {
    let buf = load(recording)?;
    let info = run_info(&buf)?;
    std::fs::create_dir_all(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let io = |e: std::io::Error| format!("writing in {}: {e}", out.display());
    let mut r = Replayed::default();
    if let Some(summary) = mcap::Summary::read(&buf).map_err(|e| e.to_string())? {
        for idx in &summary.attachment_indexes {
            if idx.name == "scene.json" {
                let a = mcap::read::attachment(&buf, idx).map_err(|e| e.to_string())?;
                crate::output::write_atomic(&out.join("scene.json"), &a.data).map_err(io)?;
                r.files.push("scene.json".into());
            }
        }
    }
    let mut trace = TraceWriter::create(&out.join("trace.csv")).map_err(io)?;
    let mut energy = EnergyWriter::create(&out.join("energy.csv")).map_err(io)?;
    r.files.extend(["trace.csv".into(), "energy.csv".into()]);
    let coupled = info.grid.is_some();
    let mut totals = None;
    let mut probes = None;
    if coupled {
        totals =
            Some(csv_file(&out.join("fluid.csv"), crate::output::fluid::FLUID_HEADER).map_err(io)?);
        r.files.push("fluid.csv".into());
        if info.fields != "none" {
            probes = Some(
                csv_file(&out.join("probes.csv"), crate::output::fluid::PROBES_HEADER)
                    .map_err(io)?,
            );
            r.files.push("probes.csv".into());
        }
    }
    let vtk = vtk && info.vtk;
    let mut pvtk = if vtk {
        Some(VtkSeries::create(out).map_err(io)?)
    } else {
        None
    };
    let mut frames = FluidFrames {
        out: out.to_path_buf(),
        info: &info,
        probes: probes.take(),
        vtk,
        written: Vec::new(),
    };
    let mut latest: Option<FluidFieldsMsg> = None;
    let mut last: Option<ParticlesMsg> = None;
    for m in mcap::MessageStream::new(&buf).map_err(|e| e.to_string())? {
        let m = m.map_err(|e| e.to_string())?;
        let topic = m.channel.topic.as_str();
        r.messages += 1;
        *r.counts.entry(topic.to_string()).or_default() += 1;
        let bad = |e: serde_json::Error| format!("{topic}: {e}");
        match topic {
            "/output/particles" => {
                let msg: ParticlesMsg = serde_json::from_slice(&m.data).map_err(bad)?;
                trace.append(&trace_rows(&info, &msg)).map_err(io)?;
                if let Some(v) = &mut pvtk {
                    v.write_frame(msg.time, &particles(&msg)).map_err(io)?;
                }
                r.outputs += 1;
                last = Some(msg);
            }
            "/output/energy" => {
                let e: EnergyMsg = serde_json::from_slice(&m.data).map_err(bad)?;
                let en = native_solver::dem::energy::Energy {
                    translational: e.translational,
                    rotational: e.rotational,
                    gravitational: e.gravitational,
                    elastic: e.elastic,
                };
                energy.append(e.time, &en).map_err(io)?;
            }
            "/output/fluid" => {
                let f: FluidTotalsMsg = serde_json::from_slice(&m.data).map_err(bad)?;
                if let Some(w) = &mut totals {
                    use std::io::Write;
                    writeln!(
                        w,
                        "{},{},{},{},{},{},{},{},{},{},{},{}",
                        f.time,
                        f.water_volume,
                        f.kinetic_energy,
                        f.max_speed,
                        f.courant,
                        f.substeps,
                        f.pressure_iterations,
                        f.pressure_residual,
                        f.continuity_error,
                        f.alpha_clipped,
                        f.floored_cells,
                        f.water_outflow
                    )
                    .map_err(io)?;
                }
                // Fields recorded at exchanges: the output shows the last exchange's.
                if let Some(fields) = &latest {
                    frames.frame(f.time, fields).map_err(io)?;
                }
            }
            "/fluid/fields" => {
                let f: FluidFieldsMsg = serde_json::from_slice(&m.data).map_err(bad)?;
                if info.fields == "output" {
                    frames.frame(f.time, &f).map_err(io)?;
                } else {
                    latest = Some(f);
                }
            }
            "/exchange/scalars" => r.exchanges += 1,
            _ => {}
        }
    }
    use std::io::Write;
    for w in [&mut totals, &mut frames.probes].into_iter().flatten() {
        w.flush().map_err(io)?;
    }
    if let Some(msg) = &last {
        let mut order: Vec<usize> = (0..msg.particles.len()).collect();
        order.sort_by_key(|&k| msg.particles[k].id);
        let rows: Vec<ParticleRow> = order
            .iter()
            .map(|&k| {
                let p = &msg.particles[k];
                ParticleRow {
                    id: p.id,
                    pos: p.position.into(),
                    vel: p.velocity.into(),
                    diameter: 2.0 * p.radius,
                    material: info
                        .materials
                        .get(p.material as usize)
                        .map_or("?", |s| s.as_str()),
                }
            })
            .collect();
        csv::write_particles(&out.join("particles_final.csv"), &rows).map_err(io)?;
        r.files.push("particles_final.csv".into());
    }
    if vtk {
        r.files.push("vtk/".into());
    }
    if r.counts.keys().any(|t| !CHANNELS.iter().any(|c| c.0 == t)) {
        eprintln!("warning: replay: the recording has channels this version does not know");
    }
    Ok(r)
}

/// The probes.csv rows and fluid VTK frames at output times.
struct FluidFrames<'a> {
    out: PathBuf,
    info: &'a RunInfo,
    probes: Option<std::io::BufWriter<std::fs::File>>,
    vtk: bool,
    written: Vec<(f64, String)>,
}

impl FluidFrames<'_> {
    fn frame(&mut self, time: f64, f: &FluidFieldsMsg) -> std::io::Result<()> {
        use std::io::Write;
        if let Some(w) = &mut self.probes {
            for p in &self.info.probes {
                let c = p.cell;
                writeln!(
                    w,
                    "{},{},{},{},{},{},{},{},{}",
                    time,
                    p.name,
                    f.u[3 * c],
                    f.u[3 * c + 1],
                    f.u[3 * c + 2],
                    f.p[c],
                    f.p_rgh[c],
                    f.alpha[c],
                    f.voidfraction[c]
                )?;
            }
        }
        if let (true, Some(g)) = (self.vtk, &self.info.grid) {
            let dir = self.out.join("vtk");
            let name = format!("fluid_{:06}.vti", self.written.len());
            write_fluid_vti(&dir.join(&name), g, time, f)?;
            self.written.push((time, name));
            crate::output::vtk::write_pvd(&dir.join("fluid.pvd"), &self.written)?;
        }
        Ok(())
    }
}

fn csv_file(path: &Path, header: &str) -> std::io::Result<std::io::BufWriter<std::fs::File>> {
    use std::io::Write;
    let mut w = std::io::BufWriter::new(std::fs::File::create(path)?);
    writeln!(w, "{header}")?;
    Ok(w)
}

/// The fluid frame of `vtk/fluid_NNNNNN.vti`, as [`crate::output::fluid::FluidVtk`] writes it.
fn write_fluid_vti(
    path: &Path,
    g: &crate::output::record::GridInfo,
    time: f64,
    f: &FluidFieldsMsg,
) -> std::io::Result<()> {
    use vtkio::model::{
        Attribute, Attributes, ByteOrder, DataSet, Extent, ImageDataPiece, Piece, Version, Vtk,
    };
    let extent = Extent::Ranges([0..=g.n[0] as i32, 0..=g.n[1] as i32, 0..=g.n[2] as i32]);
    let piece = ImageDataPiece {
        extent: extent.clone(),
        data: Attributes {
            point: vec![],
            cell: vec![
                Attribute::vectors("U").with_data(f.u.clone()),
                Attribute::scalars("p", 1).with_data(f.p.clone()),
                Attribute::scalars("p_rgh", 1).with_data(f.p_rgh.clone()),
                Attribute::scalars("alpha", 1).with_data(f.alpha.clone()),
                Attribute::scalars("voidfraction", 1).with_data(f.voidfraction.clone()),
            ],
        },
    };
    let o: Vec3 = g.origin.into();
    let vtk = Vtk {
        version: Version::new((1, 0)),
        title: format!("bridge fluid t = {time}"),
        byte_order: ByteOrder::LittleEndian,
        data: DataSet::ImageData {
            extent,
            origin: [o.x as f32, o.y as f32, o.z as f32],
            spacing: [g.h[0] as f32, g.h[1] as f32, g.h[2] as f32],
            meta: None,
            pieces: vec![Piece::Inline(Box::new(piece))],
        },
        file_path: None,
    };
    if let Some(d) = path.parent() {
        std::fs::create_dir_all(d)?;
    }
    vtk.export(path)
        .map_err(|e| std::io::Error::other(format!("writing {}: {e:?}", path.display())))
}
