//! contacts_final.csv in external mode: particle pairs from LIGGGHTS' `compute
//! pair/gran/local` (positions, ids, force on the first atom); contacts with primitive walls
//! from the per-atom wall forces every primitive `fix wall/gran` stores (`store_force yes`);
//! contacts with mesh walls from `compute wall/gran/local` (contact point, atom position,
//! mesh index in the mesh fix, triangle id, atom id, force on the atom), one row per
//! triangle, summed per atom and mesh, so the mesh names the scene wall. The normal and the
//! contact point are taken from the scene's wall geometry (the native walls), so the rows
//! read like the native mode's.

use std::collections::HashMap;

/// What the contact geometry needs of a particle.
struct Sphere {
    pos: Vec3,
    radius: f64,
}
use std::path::Path;

use native_solver::pipeline::ContactRecord;
use native_solver::Vec3;

use super::driver::Driver;
use super::dump::Atoms;
use super::error::EngineError;
use super::input::{Input, ID_OFFSET};
use crate::scene::format::Scene;

fn numbers(text: &str) -> Vec<Vec<f64>> {
    let mut rows = Vec::new();
    let mut body = false;
    for l in text.lines() {
        if l.starts_with("ITEM: ENTRIES") || l.starts_with("ITEM: ATOMS") {
            body = true;
            continue;
        }
        if l.starts_with("ITEM:") {
            body = false;
            continue;
        }
        if body {
            if let Ok(v) = l
                .split_whitespace()
                .map(|x| x.parse::<f64>())
                .collect::<Result<Vec<f64>, _>>()
            {
                rows.push(v);
            }
        }
    }
    rows
}

/// Asks LIGGGHTS for the contacts of its current state.
pub fn final_contacts(
    lg: &mut Driver,
    work: &Path,
    scene: &Scene,
    inp: &Input,
    atoms: &Atoms,
) -> Result<Vec<ContactRecord>, EngineError> {
    lg.command(&dump_commands(inp), "@bridge contacts")?;
    // Position and radius by id.
    let by_id: HashMap<u64, Sphere> = (0..atoms.len())
        .map(|k| {
            let s = Sphere {
                pos: atoms.pos[k],
                radius: atoms.radius[k],
            };
            (atoms.id[k], s)
        })
        .collect();
    let read = |name: &str| -> Result<Vec<Vec<f64>>, EngineError> {
        let p = work.join(name);
        let text = std::fs::read_to_string(&p).map_err(EngineError::file(&p))?;
        let _ = std::fs::remove_file(&p);
        Ok(numbers(&text))
    };
    let mut out = pair_contacts(&read("pairs.final.txt")?, &by_id);
    // (atom id, scene walls to choose from, force on the atom).
    let mut wall_forces: Vec<(u64, Vec<usize>, Vec3)> = Vec::new();
    for (fix, sources) in &inp.wall_fixes {
        for r in read(&format!("walls.{fix}.txt"))? {
            if r.len() >= 4 {
                wall_forces.push((r[0] as u64, sources.clone(), Vec3::new(r[1], r[2], r[3])));
            }
        }
    }
    if !inp.mesh_walls.is_empty() {
        let mut per_mesh: std::collections::BTreeMap<(u64, usize), Vec3> = Default::default();
        for r in read("meshes.final.txt")? {
            if r.len() < 12 {
                continue;
            }
            let Some(&wall) = inp.mesh_walls.get(r[6] as usize) else {
                continue;
            };
            *per_mesh.entry((r[8] as u64, wall)).or_insert(Vec3::zeros()) +=
                Vec3::new(r[9], r[10], r[11]);
        }
        wall_forces.extend(per_mesh.into_iter().map(|((id, w), f)| (id, vec![w], f)));
    }
    out.extend(wall_contacts(scene, &wall_forces, &by_id));
    Ok(out)
}

/// The `write_dump` commands of the pair, primitive-wall and mesh-wall contacts.
fn dump_commands(inp: &Input) -> String {
    let cols: Vec<String> = (1..=12).map(|k| format!("c_bridge_pairs[{k}]")).collect();
    let fmt = ["%.17g"; 12].join(" ");
    let mut cmd = format!(
        "write_dump all local pairs.final.txt {} modify format \"{fmt}\"\n",
        cols.join(" ")
    );
    for (fix, _) in &inp.wall_fixes {
        cmd.push_str(&format!(
            "write_dump all custom walls.{fix}.txt id f_force_{fix}[1] f_force_{fix}[2] f_force_{fix}[3] modify sort id format \"%d %.17g %.17g %.17g\"\n"
        ));
    }
    if !inp.mesh_walls.is_empty() {
        let cols: Vec<String> = (1..=12).map(|k| format!("c_bridge_walls[{k}]")).collect();
        cmd.push_str(&format!(
            "write_dump all local meshes.final.txt {} modify format \"{fmt}\"\n",
            cols.join(" ")
        ));
    }
    cmd
}

/// The particle pairs of `pair/gran/local` rows (pos i, pos j, id i, id j, ..., force).
fn pair_contacts(rows: &[Vec<f64>], by_id: &HashMap<u64, Sphere>) -> Vec<ContactRecord> {
    let mut out = Vec::new();
    for r in rows {
        if r.len() < 12 {
            continue;
        }
        let (i, j) = (
            (r[6] as u64).saturating_sub(ID_OFFSET),
            (r[7] as u64).saturating_sub(ID_OFFSET),
        );
        let (xi, xj) = (Vec3::new(r[0], r[1], r[2]), Vec3::new(r[3], r[4], r[5]));
        let force = Vec3::new(r[9], r[10], r[11]);
        if force.norm() == 0.0 {
            continue;
        }
        let d = xi - xj;
        let n = d.normalize();
        let (ri, rj) = (
            by_id.get(&i).map_or(0.0, |a| a.radius),
            by_id.get(&j).map_or(0.0, |a| a.radius),
        );
        let overlap = ri + rj - d.norm();
        out.push(ContactRecord {
            i,
            j: Some(j),
            wall: None,
            force,
            normal: n,
            point: xi - (ri - 0.5 * overlap) * n,
        });
    }
    out
}

/// The wall contacts of the per-atom wall forces: each at the scene wall (of those its fix
/// stands for) whose centre distance is closest to the radius.
fn wall_contacts(
    scene: &Scene,
    wall_forces: &[(u64, Vec<usize>, Vec3)],
    by_id: &HashMap<u64, Sphere>,
) -> Vec<ContactRecord> {
    let (model, _, _) = crate::scene::solver::build_model(scene);
    let mut out = Vec::new();
    for (atom, sources, force) in wall_forces {
        if force.norm() == 0.0 {
            continue;
        }
        let force = *force;
        let id = atom.saturating_sub(ID_OFFSET);
        let Some(a) = by_id.get(&id) else { continue };
        // The wall the particle touches: centre distance closest to r.
        let best = model
            .walls
            .iter()
            .filter(|w| sources.contains(&w.source))
            .filter_map(|w| w.distance(&a.pos, a.radius).map(|(d, n)| (d, n, w.source)))
            .min_by(|x, y| (x.0 - a.radius).abs().total_cmp(&(y.0 - a.radius).abs()));
        let (d, normal, source) = best.unwrap_or((a.radius, force.normalize(), sources[0]));
        let overlap = a.radius - d;
        out.push(ContactRecord {
            i: id,
            j: None,
            wall: Some(source),
            force,
            normal,
            point: a.pos - (a.radius - 0.5 * overlap) * normal,
        });
    }
    out
}
