//! What the sandpile analysis reads from a run folder, and nothing else: `particles_final.csv`,
//! `contacts_final.csv` and `scene.json` (columns by header name, so hand-written files with
//! the same headers work). Every error names the file, the line and the field.

use std::collections::HashMap;
use std::path::Path;

use native_solver::Vec3;
use serde_json::Value;

use super::Error;
use crate::scene::format::WallSpec;

/// The final particles, struct of arrays.
#[derive(Clone, Debug, Default)]
pub struct Particles {
    pub id: Vec<u64>,
    pub pos: Vec<Vec3>,
    pub radius: Vec<f64>,
    pub material: Vec<String>,
}

/// The final contacts, struct of arrays (indices into [`Particles`]).
#[derive(Clone, Debug, Default)]
pub struct Contacts {
    pub i: Vec<usize>,
    /// The other particle; None for a wall contact.
    pub j: Vec<Option<usize>>,
    /// The wall's index in the scene's `walls`; None for a pair contact.
    pub wall: Vec<Option<usize>>,
    /// Force on particle i (N).
    pub force: Vec<Vec3>,
    /// Unit normal towards i.
    pub normal: Vec<Vec3>,
    pub point: Vec<Vec3>,
}

/// The receiving panel (a `disc` wall) and its baffle (a `ring` wall round it, if any).
#[derive(Clone, Debug)]
pub struct Panel {
    pub wall: usize,
    pub center: Vec3,
    /// Unit normal pointing up (against gravity).
    pub up: Vec3,
    pub radius: f64,
    pub baffle: Option<usize>,
    pub baffle_height: f64,
}

/// The facts of the scene the analysis needs.
#[derive(Clone, Debug)]
pub struct SceneFacts {
    pub name: String,
    pub gravity: Vec3,
    pub panel: Panel,
    /// Solid density (kg/m^3) by material name.
    pub density: HashMap<String, f64>,
    /// Rolling friction by material name (for the matching column of the paper's Table 2).
    pub rolling_friction: HashMap<String, f64>,
    /// Water density and the height of its surface (None: the fluid fills the domain);
    /// None when the scene has no water.
    pub water: Option<(f64, Option<f64>)>,
    pub air_density: Option<f64>,
    /// How many walls the scene lists (contacts name them by index).
    pub n_walls: usize,
}

fn read_text(dir: &Path, name: &str) -> Result<String, Error> {
    let p = dir.join(name);
    std::fs::read_to_string(&p)
        .map_err(|e| Error::new(name, format!("cannot read {}: {e}", p.display())))
}

/// A CSV file: its header's column positions and its data lines (line numbers from 1).
struct Csv<'a> {
    name: &'a str,
    cols: HashMap<&'a str, usize>,
    lines: Vec<(usize, Vec<&'a str>)>,
}

impl<'a> Csv<'a> {
    fn parse(name: &'a str, text: &'a str, needed: &[&str]) -> Result<Csv<'a>, Error> {
        let mut it = text.lines().enumerate();
        let header = it
            .next()
            .map(|(_, l)| l.trim())
            .filter(|l| !l.is_empty())
            .ok_or_else(|| Error::new(name, "the file is empty (no header line)"))?;
        let cols: HashMap<&str, usize> = header
            .split(',')
            .map(str::trim)
            .enumerate()
            .map(|(k, h)| (h, k))
            .collect();
        for c in needed {
            if !cols.contains_key(c) {
                return Err(Error::new(
                    name,
                    format!("no column `{c}` in the header `{header}`"),
                ));
            }
        }
        let width = header.split(',').count();
        let mut lines = Vec::new();
        for (k, l) in it {
            if l.trim().is_empty() {
                continue;
            }
            let fields: Vec<&str> = l.split(',').map(str::trim).collect();
            if fields.len() != width {
                return Err(Error::new(
                    name,
                    format!(
                        "line {}: {} fields where the header has {width}",
                        k + 1,
                        fields.len()
                    ),
                ));
            }
            lines.push((k + 1, fields));
        }
        Ok(Csv { name, cols, lines })
    }
    fn field(&self, row: &[&'a str], col: &str) -> &'a str {
        row[self.cols[col]]
    }
    fn num(&self, line: usize, row: &[&str], col: &str) -> Result<f64, Error> {
        let s = row[self.cols[col]];
        match s.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(Error::new(
                self.name,
                format!("line {line}: field `{col}`: '{s}' is not a finite number"),
            )),
        }
    }
    fn vec(&self, line: usize, row: &[&str], c: [&str; 3]) -> Result<Vec3, Error> {
        Ok(Vec3::new(
            self.num(line, row, c[0])?,
            self.num(line, row, c[1])?,
            self.num(line, row, c[2])?,
        ))
    }
}

pub fn read_particles(dir: &Path) -> Result<Particles, Error> {
    const NAME: &str = "particles_final.csv";
    let text = read_text(dir, NAME)?;
    let csv = Csv::parse(NAME, &text, &["id", "x", "y", "z", "diameter", "material"])?;
    let mut p = Particles::default();
    for (line, row) in &csv.lines {
        let id_text = csv.field(row, "id");
        let id = id_text.parse::<u64>().map_err(|_| {
            Error::new(
                NAME,
                format!("line {line}: field `id`: '{id_text}' is not a particle id"),
            )
        })?;
        let d = csv.num(*line, row, "diameter")?;
        if d <= 0.0 {
            return Err(Error::new(
                NAME,
                format!("line {line}: field `diameter`: {d} is not positive"),
            ));
        }
        p.id.push(id);
        p.pos.push(csv.vec(*line, row, ["x", "y", "z"])?);
        p.radius.push(0.5 * d);
        p.material.push(csv.field(row, "material").to_string());
    }
    Ok(p)
}

pub fn read_contacts(dir: &Path, particles: &Particles, n_walls: usize) -> Result<Contacts, Error> {
    const NAME: &str = "contacts_final.csv";
    let text = read_text(dir, NAME)?;
    let cols = [
        "i", "j", "wall", "fx", "fy", "fz", "nx", "ny", "nz", "px", "py", "pz",
    ];
    let csv = Csv::parse(NAME, &text, &cols)?;
    let index: HashMap<u64, usize> = particles
        .id
        .iter()
        .enumerate()
        .map(|(k, &id)| (id, k))
        .collect();
    let particle = |line: usize, col: &str, s: &str| -> Result<usize, Error> {
        s.parse::<u64>()
            .ok()
            .and_then(|id| index.get(&id).copied())
            .ok_or_else(|| {
                Error::new(
                    NAME,
                    format!(
                        "line {line}: field `{col}`: '{s}' is no particle of particles_final.csv"
                    ),
                )
            })
    };
    let mut c = Contacts::default();
    for (line, row) in &csv.lines {
        let i = particle(*line, "i", csv.field(row, "i"))?;
        let (js, ws) = (csv.field(row, "j"), csv.field(row, "wall"));
        let (j, wall) = match (js.is_empty(), ws.is_empty()) {
            (false, true) => (Some(particle(*line, "j", js)?), None),
            (true, false) => {
                let w = ws.parse::<usize>().ok().filter(|&w| w < n_walls).ok_or_else(|| {
                    Error::new(NAME, format!("line {line}: field `wall`: '{ws}' is not the index of one of the scene's {n_walls} walls"))
                })?;
                (None, Some(w))
            }
            _ => {
                return Err(Error::new(
                    NAME,
                    format!("line {line}: give exactly one of `j` (a particle) and `wall`"),
                ))
            }
        };
        c.i.push(i);
        c.j.push(j);
        c.wall.push(wall);
        c.force.push(csv.vec(*line, row, ["fx", "fy", "fz"])?);
        c.normal.push(csv.vec(*line, row, ["nx", "ny", "nz"])?);
        c.point.push(csv.vec(*line, row, ["px", "py", "pz"])?);
    }
    Ok(c)
}

fn v3(v: &Value, path: &str) -> Result<Vec3, Error> {
    let a: [f64; 3] = serde_json::from_value(v.clone())
        .map_err(|_| Error::new("scene.json", format!("`{path}`: expected three numbers")))?;
    Ok(Vec3::new(a[0], a[1], a[2]))
}

fn number(v: &Value, path: &str) -> Result<f64, Error> {
    v.as_f64()
        .ok_or_else(|| Error::new("scene.json", format!("`{path}`: expected a number")))
}

pub fn read_scene(dir: &Path) -> Result<SceneFacts, Error> {
    const NAME: &str = "scene.json";
    let text = read_text(dir, NAME)?;
    let v: Value =
        serde_json::from_str(&text).map_err(|e| Error::new(NAME, format!("not JSON: {e}")))?;
    let gravity = match v.get("gravity") {
        Some(g) => v3(g, "gravity")?,
        None => Vec3::new(0.0, 0.0, -9.81),
    };
    if gravity.norm() == 0.0 {
        return Err(Error::new(NAME, "`gravity` is zero: a pile needs gravity"));
    }
    let walls: Vec<WallSpec> = match v.get("walls") {
        None => Vec::new(),
        Some(w) => serde_path_to_error::deserialize(w.clone())
            .map_err(|e| Error::new(NAME, format!("`walls.{}`: {}", e.path(), e.inner())))?,
    };
    let panel = find_panel(&walls, &gravity)?;
    let mut density = HashMap::new();
    let mut rolling_friction = HashMap::new();
    if let Some(m) = v.get("materials").and_then(Value::as_object) {
        for (name, mat) in m {
            density.insert(
                name.clone(),
                number(&mat["density"], &format!("materials.{name}.density"))?,
            );
            let mu_r = mat
                .get("rolling_friction")
                .and_then(Value::as_f64)
                .unwrap_or(0.0);
            rolling_friction.insert(name.clone(), mu_r);
        }
    }
    let fluid = v.get("fluid").filter(|f| !f.is_null());
    let phase = |p: &str| -> Result<Option<f64>, Error> {
        match fluid
            .and_then(|f| f.get("phases"))
            .and_then(|ph| ph.get(p))
            .filter(|x| !x.is_null())
        {
            None => Ok(None),
            Some(x) => Ok(Some(number(
                &x["density"],
                &format!("fluid.phases.{p}.density"),
            )?)),
        }
    };
    let water_level = match fluid
        .and_then(|f| f.get("water_level"))
        .filter(|x| !x.is_null())
    {
        None => None,
        Some(x) => Some(number(x, "fluid.water_level")?),
    };
    let water = phase("water")?.map(|rho| (rho, water_level));
    Ok(SceneFacts {
        name: v
            .get("name")
            .and_then(Value::as_str)
            .unwrap_or("")
            .to_string(),
        gravity,
        panel,
        density,
        rolling_friction,
        water,
        air_density: phase("air")?,
        n_walls: walls.len(),
    })
}

/// The first `disc` wall is the panel; its baffle is a `ring` with the same centre and radius.
fn find_panel(walls: &[WallSpec], gravity: &Vec3) -> Result<Panel, Error> {
    let (wall, center, normal, radius) = walls
        .iter()
        .enumerate()
        .find_map(|(k, w)| match w {
            WallSpec::Disc {
                center,
                normal,
                radius,
                ..
            } => Some((k, *center, *normal, *radius)),
            _ => None,
        })
        .ok_or_else(|| {
            Error::new(
                "scene.json",
                "`walls`: no `disc` wall: the sandpile analysis needs the receiving panel",
            )
        })?;
    let center = Vec3::from(center);
    let mut up = Vec3::from(normal);
    if up.norm() == 0.0 || radius <= 0.0 {
        return Err(Error::new(
            "scene.json",
            format!("`walls.{wall}`: the disc needs a normal and a positive radius"),
        ));
    }
    up = up.normalize();
    if up.dot(gravity) > 0.0 {
        up = -up;
    }
    let baffle = walls.iter().enumerate().find_map(|(k, w)| match w {
        WallSpec::Ring {
            center: c,
            radius: r,
            height,
            ..
        } if (Vec3::from(*c) - center).norm() <= 1e-6 * radius
            && (r - radius).abs() <= 1e-6 * radius =>
        {
            Some((k, *height))
        }
        _ => None,
    });
    Ok(Panel {
        wall,
        center,
        up,
        radius,
        baffle: baffle.map(|b| b.0),
        baffle_height: baffle.map_or(0.0, |b| b.1),
    })
}
