//! CSV outputs: `trace.csv` and `energy.csv` (appended per output), `particles_final.csv`,
//! `contacts_final.csv`; the run and `bridge replay` both write them through these
//! functions. Plain `{}` formatting of f64 is the shortest text that reads back
//! to the same number, so CSV values round-trip exactly.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

use native_solver::pipeline::ContactRecord;

use super::frame::{traced, EnergyRow, Frame, ParticlesView};

pub const TRACE_HEADER: &str = "time,id,x,y,z,vx,vy,vz,wx,wy,wz";
pub const PARTICLES_HEADER: &str = "id,x,y,z,vx,vy,vz,diameter,material";
pub const ENERGY_HEADER: &str = "time,translational,rotational,gravitational,elastic,total";
pub const CONTACTS_HEADER: &str = "i,j,wall,fx,fy,fz,nx,ny,nz,px,py,pz";

pub struct TraceWriter {
    out: BufWriter<File>,
}

impl TraceWriter {
    pub fn create(path: &Path) -> std::io::Result<Self> {
        let mut out = BufWriter::new(File::create(path)?);
        writeln!(out, "{TRACE_HEADER}")?;
        out.flush()?;
        Ok(Self { out })
    }

    /// Continues `path` at `len` bytes (a resumed run).
    pub fn resume(path: &Path, len: u64) -> std::io::Result<Self> {
        Ok(Self {
            out: BufWriter::new(super::reopen_at(path, len)?),
        })
    }

    /// The file's synced length (a checkpoint).
    pub fn synced_len(&mut self) -> std::io::Result<u64> {
        super::synced_len(&mut self.out)
    }

    /// Appends the traced particles of `f` ([`traced`]) and flushes them to disk.
    pub fn append(&mut self, f: &Frame, ids: Option<&[u64]>) -> std::io::Result<()> {
        let p = &f.particles;
        for k in traced(p, ids) {
            let (x, v, w) = (p.pos[k], p.vel[k], p.omega[k]);
            writeln!(
                self.out,
                "{},{},{},{},{},{},{},{},{},{},{}",
                f.time, p.id[k], x.x, x.y, x.z, v.x, v.y, v.z, w.x, w.y, w.z
            )?;
        }
        self.out.flush()
    }
}

/// `particles_final.csv`: every particle by id; `materials` names the material indices.
pub fn write_particles(
    path: &Path,
    p: &ParticlesView,
    materials: &[String],
) -> std::io::Result<()> {
    let mut out = BufWriter::new(File::create(path)?);
    writeln!(out, "{PARTICLES_HEADER}")?;
    for k in p.by_id() {
        let (x, v) = (p.pos[k], p.vel[k]);
        let name = materials
            .get(p.material[k] as usize)
            .map_or("?", |s| s.as_str());
        writeln!(
            out,
            "{},{},{},{},{},{},{},{},{}",
            p.id[k],
            x.x,
            x.y,
            x.z,
            v.x,
            v.y,
            v.z,
            2.0 * p.radius[k],
            name
        )?;
    }
    out.flush()
}

pub fn write_contacts(path: &Path, contacts: &[ContactRecord]) -> std::io::Result<()> {
    let mut out = BufWriter::new(File::create(path)?);
    writeln!(out, "{CONTACTS_HEADER}")?;
    for c in contacts {
        let j = c.j.map(|j| j.to_string()).unwrap_or_default();
        let w = c.wall.map(|w| w.to_string()).unwrap_or_default();
        writeln!(
            out,
            "{},{},{},{},{},{},{},{},{},{},{},{}",
            c.i,
            j,
            w,
            c.force.x,
            c.force.y,
            c.force.z,
            c.normal.x,
            c.normal.y,
            c.normal.z,
            c.point.x,
            c.point.y,
            c.point.z
        )?;
    }
    out.flush()
}

/// `energy.csv`: the energy budget at every output (J); the elastic energy and the total
/// are empty where the engine does not report the contact springs.
pub struct EnergyWriter {
    out: BufWriter<File>,
}

impl EnergyWriter {
    pub fn create(path: &Path) -> std::io::Result<Self> {
        let mut out = BufWriter::new(File::create(path)?);
        writeln!(out, "{ENERGY_HEADER}")?;
        out.flush()?;
        Ok(Self { out })
    }

    /// Continues `path` at `len` bytes (a resumed run).
    pub fn resume(path: &Path, len: u64) -> std::io::Result<Self> {
        Ok(Self {
            out: BufWriter::new(super::reopen_at(path, len)?),
        })
    }

    /// The file's synced length (a checkpoint).
    pub fn synced_len(&mut self) -> std::io::Result<u64> {
        super::synced_len(&mut self.out)
    }

    pub fn append(&mut self, time: f64, e: &EnergyRow) -> std::io::Result<()> {
        writeln!(
            self.out,
            "{},{},{},{},{},{}",
            time,
            e.translational,
            e.rotational,
            e.gravitational,
            opt(e.elastic),
            opt(e.total())
        )?;
        self.out.flush()
    }
}

/// A value, or an empty field when it is not known.
pub fn opt<T: std::fmt::Display>(v: Option<T>) -> String {
    v.map(|v| v.to_string()).unwrap_or_default()
}
