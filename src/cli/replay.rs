//! `bridge replay run.mcap --out DIR`: regenerates a run's CSV and VTK outputs from its
//! recording (docs/recording.md says which file comes from which channel). The messages of
//! each output are gathered into the same [`Frame`] a run hands its writers, and written by
//! the same writers ([`Files`]), so a replay reproduces the run's files byte for byte.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use clap::Args;

use native_solver::cfd::grid::Grid;
use native_solver::coupling::exchange::CellFields;
use native_solver::Vec3;

use crate::output::csv::write_particles;
use crate::output::fluid::ProbeCell;
use crate::output::frame::{EnergyRow, FluidFrame, FluidTotals, Frame, ParticlesView};
use crate::output::record::reader::{known_topic, Message, ReadError, Recording};
use crate::output::record::{EnergyMsg, FluidFieldsMsg, FluidTotalsMsg, ParticlesMsg, RunInfo};
use crate::run::observers::{Files, FilesSpec};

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

#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    #[error(transparent)]
    Read(#[from] ReadError),
    #[error("writing in {}: {source}", dir.display())]
    Write {
        dir: PathBuf,
        source: std::io::Error,
    },
}

/// The messages of one output, gathered until the next output begins.
struct Pending {
    particles: ParticlesMsg,
    energy: Option<EnergyMsg>,
    totals: Option<FluidTotalsMsg>,
    fields: Option<FluidFieldsMsg>,
}

/// The particles of a message, struct of arrays.
#[derive(Default)]
struct Soa {
    id: Vec<u64>,
    pos: Vec<Vec3>,
    vel: Vec<Vec3>,
    omega: Vec<Vec3>,
    radius: Vec<f64>,
    material: Vec<u16>,
    force: Option<Vec<Vec3>>,
}

impl Soa {
    fn of(m: &ParticlesMsg) -> Self {
        let mut s = Soa {
            force: m.particles.iter().all(|p| p.force.is_some()).then(Vec::new),
            ..Default::default()
        };
        for p in &m.particles {
            s.id.push(p.id);
            s.pos.push(p.position.into());
            s.vel.push(p.velocity.into());
            s.omega.push(p.angular_velocity.into());
            s.radius.push(p.radius);
            s.material.push(p.material);
            if let (Some(f), Some(x)) = (&mut s.force, p.force) {
                f.push(x.into());
            }
        }
        s
    }

    fn view(&self) -> ParticlesView<'_> {
        ParticlesView {
            id: &self.id,
            pos: &self.pos,
            vel: &self.vel,
            omega: &self.omega,
            radius: &self.radius,
            material: &self.material,
            force: self.force.as_deref(),
        }
    }
}

fn cells_of(f: &FluidFieldsMsg) -> CellFields {
    CellFields {
        u: f.u
            .chunks_exact(3)
            .map(|c| Vec3::new(c[0], c[1], c[2]))
            .collect(),
        p: f.p.clone(),
        p_rgh: f.p_rgh.clone(),
        alpha: f.alpha.clone(),
    }
}

fn totals_of(t: &FluidTotalsMsg) -> FluidTotals {
    FluidTotals {
        water_volume: t.water_volume,
        kinetic_energy: t.kinetic_energy,
        max_speed: t.max_speed,
        courant: t.courant,
        substeps: t.substeps,
        pressure_iterations: t.pressure_iterations,
        pressure_residual: t.pressure_residual,
        continuity_error: t.continuity_error,
        alpha_clipped: t.alpha_clipped,
        floored_cells: t.floored_cells,
        water_outflow: t.water_outflow,
    }
}

/// Writes the frame of one gathered output; `latest` are the last exchange's fields for a
/// recording made with `--record-fields exchange`.
fn write_output(
    files: &mut Files,
    grid: Option<&Grid>,
    p: &Pending,
    latest: Option<&FluidFieldsMsg>,
) -> std::io::Result<Soa> {
    let soa = Soa::of(&p.particles);
    let fields = p.fields.as_ref().or(latest);
    let cells = fields.map(cells_of);
    let fluid = match (grid, &p.totals) {
        (Some(grid), Some(t)) => Some(FluidFrame {
            grid,
            cells: cells
                .as_ref()
                .zip(fields)
                .map(|(c, f)| (c, f.voidfraction.as_slice())),
            totals: totals_of(t),
        }),
        _ => None,
    };
    let frame = Frame {
        time: p.particles.time,
        step: p.particles.step,
        particles: soa.view(),
        energy: p.energy.as_ref().map(|e| EnergyRow {
            translational: e.translational,
            rotational: e.rotational,
            gravitational: e.gravitational,
            elastic: e.elastic,
        }),
        fluid,
        beta: &[],
        void_fraction: None,
    };
    files.write(&frame)?;
    Ok(soa)
}

/// Regenerates trace.csv, energy.csv, particles_final.csv, fluid.csv, probes.csv,
/// scene.json and (with `vtk` and a scene that wrote them) the particle and fluid VTK
/// series from a recording.
pub fn replay(recording: &Path, out: &Path, vtk: bool) -> Result<Replayed, ReplayError> {
    let rec = Recording::open(recording)?;
    let info = rec.info()?;
    let io = |source| ReplayError::Write {
        dir: out.to_path_buf(),
        source,
    };
    std::fs::create_dir_all(out).map_err(io)?;
    let mut r = Replayed::default();
    if let Some(scene) = rec.scene_json()? {
        crate::output::write_atomic(&out.join("scene.json"), &scene).map_err(io)?;
        r.files.push("scene.json".into());
    }
    let mut files = Files::new(spec(&info, vtk, &mut r.files), out).map_err(io)?;
    let grid = info.grid.as_ref().map(|g| g.grid());
    let mut pending: Option<Pending> = None;
    let mut latest: Option<FluidFieldsMsg> = None;
    let mut last: Option<Soa> = None;
    let by_output = info.fields == "output";
    rec.each(|m| -> Result<(), ReplayError> {
        r.messages += 1;
        let topic = topic_of(&m);
        *r.counts.entry(topic).or_default() += 1;
        match m {
            Message::OutputParticles(msg) => {
                if let Some(p) = pending.take() {
                    last = Some(
                        write_output(&mut files, grid.as_ref(), &p, latest.as_ref()).map_err(io)?,
                    );
                }
                r.outputs += 1;
                pending = Some(Pending {
                    particles: msg,
                    energy: None,
                    totals: None,
                    fields: None,
                });
            }
            Message::Energy(e) => pending.iter_mut().for_each(|p| p.energy = Some(e.clone())),
            Message::FluidTotals(t) => pending.iter_mut().for_each(|p| p.totals = Some(t.clone())),
            Message::FluidFields(f) if by_output => {
                pending.iter_mut().for_each(|p| p.fields = Some(f.clone()))
            }
            Message::FluidFields(f) => latest = Some(f),
            Message::Scalars(_) => r.exchanges += 1,
            _ => {}
        }
        Ok(())
    })?;
    if let Some(p) = pending.take() {
        last = Some(write_output(&mut files, grid.as_ref(), &p, latest.as_ref()).map_err(io)?);
    }
    if let Some(s) = &last {
        write_particles(&out.join("particles_final.csv"), &s.view(), &info.materials)
            .map_err(io)?;
        r.files.push("particles_final.csv".into());
    }
    if r.counts.keys().any(|t| !known_topic(t)) {
        eprintln!("warning: replay: the recording has channels this version does not know");
    }
    Ok(r)
}

/// The files a recording can give (listed into `names`).
fn spec(info: &RunInfo, vtk: bool, names: &mut Vec<String>) -> FilesSpec {
    let coupled = info.grid.is_some();
    let fields = info.fields != "none";
    names.extend(["trace.csv".into(), "energy.csv".into()]);
    if coupled {
        names.push("fluid.csv".into());
        if fields {
            names.push("probes.csv".into());
        }
    }
    let vtk = vtk && info.vtk;
    if vtk {
        names.push("vtk/".into());
    }
    FilesSpec {
        trace_ids: info.trace_ids.clone(),
        vtk,
        probes: (coupled && fields).then(|| {
            info.probes
                .iter()
                .map(|p| ProbeCell {
                    name: p.name.clone(),
                    cell: p.cell,
                })
                .collect()
        }),
        fluid: coupled,
        fluid_vtk: vtk && coupled && fields,
    }
}

fn topic_of(m: &Message) -> String {
    match m {
        Message::Info(_) => "/run/info",
        Message::OutputParticles(_) => "/output/particles",
        Message::Energy(_) => "/output/energy",
        Message::FluidTotals(_) => "/output/fluid",
        Message::FluidFields(_) => "/fluid/fields",
        Message::ExchangeParticles(_) => "/exchange/particles",
        Message::Forces(_) => "/exchange/forces",
        Message::VoidFraction(_) => "/exchange/void_fraction",
        Message::Scalars(_) => "/exchange/scalars",
        Message::Other(t) => t.as_str(),
    }
    .to_string()
}
