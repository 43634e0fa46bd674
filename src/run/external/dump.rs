//! LIGGGHTS' particle state as bridge reads it: `write_dump ... custom` files with
//! [`DUMP_COLUMNS`] at 17 significant digits, one sorted file on one rank or one file per
//! rank joined by bridge ([`DumpFiles`]), into a struct of arrays sorted by id that the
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

/// One dump of the particle state: the `write_dump` command that writes it and the files it
/// becomes. On one rank, one file sorted by id, as LIGGGHTS gathers it on its rank 0. On
/// several, each rank writes its own atoms into its own file (`%` in the name, which LAMMPS'
/// Dump replaces by the rank), without `sort id` (LIGGGHTS 3.8's SortBuffer moves the atoms
/// between the ranks by id range before writing, the communication this avoids), and bridge
/// joins the files and sorts them by id: the same atoms in the same order as the gather.
#[derive(Clone, Debug)]
pub struct DumpFiles {
    /// The file name with `%` for the rank (one rank: no `%`).
    name: String,
    ranks: usize,
}

impl DumpFiles {
    /// Dump number `chunk` of LIGGGHTS on `ranks` ranks.
    pub fn new(chunk: u64, ranks: usize) -> Self {
        let name = match ranks {
            0 | 1 => format!("dump.{chunk}.txt"),
            _ => format!("dump.{chunk}.%.txt"),
        };
        Self { name, ranks }
    }

    /// The `write_dump` command. On several ranks it is followed by a `print` of a
    /// `count(all)` variable: the count is an MPI_Allreduce, so rank 0 prints it (and the
    /// driver's marker after it) only once every rank has left `write_dump`, its file
    /// closed. Without it rank 0 goes on while another rank still writes, and bridge read
    /// a file that was still empty (measured on `consolidation`, 2 ranks).
    pub fn command(&self) -> String {
        match self.ranks {
            0 | 1 => write_dump_command(&self.name),
            _ => format!(
                "write_dump all custom {} {DUMP_COLUMNS} modify format \"{DUMP_FORMAT}\"\n\
                 variable bridge_dumped equal count(all)\n\
                 print \"@bridge dumped ${{bridge_dumped}}\"",
                self.name
            ),
        }
    }

    /// The files of the dump in `dir`, by rank.
    pub fn paths(&self, dir: &Path) -> Vec<std::path::PathBuf> {
        match self.ranks {
            0 | 1 => vec![dir.join(&self.name)],
            n => (0..n)
                .map(|r| dir.join(self.name.replace('%', &r.to_string())))
                .collect(),
        }
    }

    /// Reads (and removes) the files of the dump in `dir`: the timestep and the atoms by id.
    pub fn take(&self, dir: &Path, materials: usize) -> Result<(u64, Atoms), EngineError> {
        let mut parts = Vec::with_capacity(self.ranks.max(1));
        for p in self.paths(dir) {
            parts.push(read(&p, materials)?);
            let _ = std::fs::remove_file(&p);
        }
        let first = parts.first().map_or(0, |(s, _)| *s);
        if let Some((rank, (step, _))) = parts.iter().enumerate().find(|(_, (s, _))| *s != first) {
            return Err(EngineError::Dump {
                path: self.paths(dir)[rank].clone(),
                reason: DumpError::Steps {
                    rank,
                    step: *step,
                    first,
                },
            });
        }
        if parts.len() == 1 {
            return Ok(parts.pop().expect("one part"));
        }
        Ok((first, merge(parts.into_iter().map(|(_, a)| a).collect())))
    }
}

/// The ranks' atoms joined and sorted by id.
fn merge(parts: Vec<Atoms>) -> Atoms {
    let mut all = Atoms::default();
    for p in parts {
        all.id.extend(p.id);
        all.pos.extend(p.pos);
        all.vel.extend(p.vel);
        all.omega.extend(p.omega);
        all.radius.extend(p.radius);
        all.material.extend(p.material);
    }
    let mut order: Vec<usize> = (0..all.len()).collect();
    order.sort_unstable_by_key(|&k| all.id[k]);
    let pick = |v: &[Vec3]| order.iter().map(|&k| v[k]).collect::<Vec<_>>();
    Atoms {
        time: 0.0,
        steps: 0,
        id: order.iter().map(|&k| all.id[k]).collect(),
        pos: pick(&all.pos),
        vel: pick(&all.vel),
        omega: pick(&all.omega),
        radius: order.iter().map(|&k| all.radius[k]).collect(),
        material: order.iter().map(|&k| all.material[k]).collect(),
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

    #[test]
    fn per_rank_dumps_are_joined_by_id() {
        let head = "ITEM: TIMESTEP\n200\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS ff ff ff\n0 1\n0 1\n0 1\nITEM: ATOMS id type x y z vx vy vz omegax omegay omegaz radius\n";
        let dir = tempfile::tempdir().unwrap();
        let d = DumpFiles::new(3, 2);
        assert!(d.command().contains("dump.3.%.txt") && !d.command().contains("sort"));
        assert!(d
            .command()
            .ends_with("print \"@bridge dumped ${bridge_dumped}\""));
        let serial = DumpFiles::new(3, 1).command();
        assert!(
            serial.contains("dump.3.txt ") && serial.contains("sort id"),
            "{serial}"
        );
        // Rank 0 holds atom 3 and 1 (ids 2 and 0 in the scene), rank 1 atom 2.
        let r0 = format!("{head}3 1 0.3 0 0 0 0 0 0 0 0 0.001\n1 1 0.1 0 0 0 0 0 0 0 0 0.001\n");
        let r1 = format!("{head}2 2 0.2 0 0 0 0 0 0 0 0 0.002\n");
        std::fs::write(dir.path().join("dump.3.0.txt"), &r0).unwrap();
        std::fs::write(dir.path().join("dump.3.1.txt"), &r1).unwrap();
        let (step, a) = d.take(dir.path(), 2).unwrap();
        assert_eq!(step, 200);
        assert_eq!(a.id, vec![0, 1, 2]);
        assert_eq!(
            a.pos.iter().map(|p| p.x).collect::<Vec<_>>(),
            vec![0.1, 0.2, 0.3]
        );
        assert_eq!((a.radius[1], a.material[1]), (0.002, 1));
        assert!(!dir.path().join("dump.3.0.txt").exists());
        // Files at different steps are an error naming the rank; a missing one names its file.
        std::fs::write(dir.path().join("dump.3.0.txt"), &r0).unwrap();
        std::fs::write(
            dir.path().join("dump.3.1.txt"),
            r1.replace("\n200\n", "\n300\n"),
        )
        .unwrap();
        let e = d.take(dir.path(), 2).unwrap_err().to_string();
        assert!(e.contains("rank 1's file is at step 300"), "{e}");
        std::fs::write(dir.path().join("dump.3.0.txt"), &r0).unwrap();
        let e = d.take(dir.path(), 2).unwrap_err().to_string();
        assert!(e.contains("dump.3.1.txt"), "{e}");
    }
}
