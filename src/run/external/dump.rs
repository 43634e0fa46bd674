//! LIGGGHTS' particle state as bridge reads it: `write_dump ... custom` files with
//! [`DUMP_COLUMNS`], sorted by id, at 17 significant digits, into a struct of arrays the
//! outputs take as a [`ParticlesView`].

use std::path::Path;

use native_solver::Vec3;

use super::error::{DumpError, EngineError};
use super::input::ID_OFFSET;
use crate::output::frame::ParticlesView;

pub const DUMP_COLUMNS: &str = "id type x y z vx vy vz omegax omegay omegaz radius";
pub const DUMP_FORMAT: &str = "%d %d %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g";

/// The `write_dump` command that writes `file`.
pub fn write_dump_command(file: &str) -> String {
    format!("write_dump all custom {file} {DUMP_COLUMNS} modify sort id format \"{DUMP_FORMAT}\"")
}

/// The particles LIGGGHTS reported, by scene id, struct of arrays.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Atoms {
    pub time: f64,
    pub steps: u64,
    pub id: Vec<u64>,
    pub pos: Vec<Vec3>,
    pub vel: Vec<Vec3>,
    pub omega: Vec<Vec3>,
    pub radius: Vec<f64>,
    /// The scene material index (LIGGGHTS type - 1, modulo the materials).
    pub material: Vec<u16>,
}

impl Atoms {
    pub fn len(&self) -> usize {
        self.id.len()
    }

    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }

    pub fn view(&self) -> ParticlesView<'_> {
        ParticlesView {
            id: &self.id,
            pos: &self.pos,
            vel: &self.vel,
            omega: &self.omega,
            radius: &self.radius,
            material: &self.material,
            force: None,
        }
    }
}

/// Reads a dump of `materials` materials: the timestep and the atoms.
pub fn read(path: &Path, materials: usize) -> Result<(u64, Atoms), EngineError> {
    let text = std::fs::read_to_string(path).map_err(EngineError::file(path))?;
    parse(&text, materials).map_err(|reason| EngineError::Dump {
        path: path.to_path_buf(),
        reason,
    })
}

fn parse(text: &str, materials: usize) -> Result<(u64, Atoms), DumpError> {
    let mut lines = text.lines();
    let mut step = 0;
    let mut a = Atoms::default();
    let m = materials.max(1);
    while let Some(l) = lines.next() {
        if l.starts_with("ITEM: TIMESTEP") {
            step = lines
                .next()
                .and_then(|s| s.trim().parse().ok())
                .ok_or(DumpError::Timestep)?;
        } else if l.starts_with("ITEM: ATOMS") {
            for row in lines.by_ref() {
                let v: Vec<f64> = row
                    .split_whitespace()
                    .map(|x| x.parse::<f64>())
                    .collect::<Result<_, _>>()
                    .map_err(|source| DumpError::Number {
                        row: row.to_string(),
                        source,
                    })?;
                if v.len() != 12 || v[1] < 1.0 {
                    return Err(DumpError::Row(row.to_string()));
                }
                a.id.push((v[0] as u64).saturating_sub(ID_OFFSET));
                a.material.push(((v[1] as usize - 1) % m) as u16);
                a.pos.push(Vec3::new(v[2], v[3], v[4]));
                a.vel.push(Vec3::new(v[5], v[6], v[7]));
                a.omega.push(Vec3::new(v[8], v[9], v[10]));
                a.radius.push(v[11]);
            }
        }
    }
    Ok((step, a))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_a_dump() {
        let text = "ITEM: TIMESTEP\n200\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS ff ff ff\n0 1\n0 1\n0 1\n\
ITEM: ATOMS id type x y z vx vy vz omegax omegay omegaz radius\n\
2 1 0.1 0.2 0.3 1 2 3 4 5 6 0.0005\n3 4 0.4 0.5 0.6 0 0 -1 0 0 0 0.001\n";
        let (step, a) = parse(text, 2).unwrap();
        assert_eq!(step, 200);
        assert_eq!(a.id, vec![1, 2]);
        // Type 4 of 2 materials is the wall copy of material 1 (types M+1..2M).
        assert_eq!(a.material, vec![0, 1]);
        assert_eq!(a.vel[1], Vec3::new(0.0, 0.0, -1.0));
        assert_eq!(a.radius[0], 0.0005);
        assert!(parse("ITEM: ATOMS\n1 1 0 0\n", 1).is_err());
        assert!(parse("ITEM: ATOMS\n1 0 0 0 0 0 0 0 0 0 0 1\n", 1).is_err());
    }
}
