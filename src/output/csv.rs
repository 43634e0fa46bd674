//! CSV outputs: `trace.csv` (appended per output), `particles_final.csv`,
//! `contacts_final.csv`. Plain `{}` formatting of f64 is the shortest text that reads back
//! to the same number, so CSV values round-trip exactly.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

use native_solver::pipeline::ContactRecord;
use native_solver::Vec3;

pub const TRACE_HEADER: &str = "time,id,x,y,z,vx,vy,vz,wx,wy,wz";
pub const PARTICLES_HEADER: &str = "id,x,y,z,vx,vy,vz,diameter,material";
pub const ENERGY_HEADER: &str = "time,translational,rotational,gravitational,elastic,total";
pub const CONTACTS_HEADER: &str = "i,j,wall,fx,fy,fz,nx,ny,nz,px,py,pz";

/// One traced particle at one time.
pub struct TraceRow {
    pub time: f64,
    pub id: u64,
    pub pos: Vec3,
    pub vel: Vec3,
    pub omega: Vec3,
}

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

    /// Appends rows and flushes them to disk.
    pub fn append(&mut self, rows: &[TraceRow]) -> std::io::Result<()> {
        for r in rows {
            writeln!(
                self.out,
                "{},{},{},{},{},{},{},{},{},{},{}",
                r.time,
                r.id,
                r.pos.x,
                r.pos.y,
                r.pos.z,
                r.vel.x,
                r.vel.y,
                r.vel.z,
                r.omega.x,
                r.omega.y,
                r.omega.z
            )?;
        }
        self.out.flush()
    }
}

/// One particle of the final state.
pub struct ParticleRow<'a> {
    pub id: u64,
    pub pos: Vec3,
    pub vel: Vec3,
    pub diameter: f64,
    pub material: &'a str,
}

pub fn write_particles(path: &Path, rows: &[ParticleRow]) -> std::io::Result<()> {
    let mut out = BufWriter::new(File::create(path)?);
    writeln!(out, "{PARTICLES_HEADER}")?;
    for r in rows {
        writeln!(
            out,
            "{},{},{},{},{},{},{},{},{}",
            r.id, r.pos.x, r.pos.y, r.pos.z, r.vel.x, r.vel.y, r.vel.z, r.diameter, r.material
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

/// `energy.csv`: the energy budget at every output (J).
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

    pub fn append(
        &mut self,
        time: f64,
        e: &native_solver::dem::energy::Energy,
    ) -> std::io::Result<()> {
        writeln!(
            self.out,
            "{},{},{},{},{},{}",
            time,
            e.translational,
            e.rotational,
            e.gravitational,
            e.elastic,
            e.total()
        )?;
        self.out.flush()
    }
}
