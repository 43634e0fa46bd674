//! The walls section of the LIGGGHTS input ([`super::input`]): exact primitives for planes
//! normal to an axis and the domain's faces, one mesh fix for every other wall (their STL
//! from [`super::wall_mesh`]), and the refusal of a particle behind a one-sided plane.

use std::fmt::Write as _;

use super::input::{axis_of, v3, InputError, Types, AXES};
use crate::scene::format::*;

/// A particle behind a one-sided plane by more than its radius passes it in the native
/// solver; LIGGGHTS' planes and meshes are two-sided and would stop it: refuse.
fn one_sided_plane_is_in_front(
    scene: &Scene,
    k: usize,
    point: &V3,
    normal: &V3,
) -> Result<(), InputError> {
    let n = v3(normal).normalize();
    for p in &scene.particles {
        let d = (v3(&p.position) - v3(point)).dot(&n);
        if d < -0.5 * p.diameter {
            return Err(InputError::BehindOneSidedPlane {
                wall: k,
                particle: p.id,
                distance: d,
            });
        }
    }
    Ok(())
}

/// The wall fixes: primitives for planes normal to an axis and the domain's faces, one mesh
/// fix for every other wall.
pub(super) struct Walls {
    pub(super) text: String,
    pub(super) wall_fixes: Vec<(String, Vec<usize>)>,
    pub(super) mesh_walls: Vec<usize>,
    pub(super) files: Vec<(String, String)>,
}

pub(super) fn walls_section(
    scene: &Scene,
    ty: &Types,
    wall_model: &str,
    settings: &str,
) -> Result<Walls, InputError> {
    let domain_lo = v3(&scene.domain.min);
    let domain_hi = v3(&scene.domain.max);
    let wtype = |name: &str| ty.wtype(name);
    let mut walls = String::new();
    let mut n_wall = 0;
    let mut wall_fixes: Vec<(String, Vec<usize>)> = Vec::new();
    // `store_force yes`: the wall force on each atom, for contacts_final.csv.
    let mut primitive = |walls: &mut String, t: usize, what: String, source: usize| {
        n_wall += 1;
        let _ = writeln!(
            walls,
            "fix wall{n_wall} all wall/gran {wall_model} primitive type {t} {what} store_force yes{settings}"
        );
        wall_fixes.push((format!("wall{n_wall}"), vec![source]));
    };
    // Bounded walls and oblique planes go as meshes; planes normal to x, y or z and the
    // domain's faces stay exact primitives.
    let meshes = super::wall_mesh::build(scene)?;
    for (k, w) in scene.walls.iter().enumerate() {
        let t = wtype(w.material());
        match w {
            WallSpec::Plane { point, normal, .. } => {
                one_sided_plane_is_in_front(scene, k, point, normal)?;
                if let Some((ax, _)) = axis_of(normal) {
                    primitive(
                        &mut walls,
                        t,
                        format!("{}plane {:e}", AXES[ax], point[ax]),
                        k,
                    );
                }
            }
            WallSpec::Domain { .. } => {
                for ax in 0..3 {
                    primitive(
                        &mut walls,
                        t,
                        format!("{}plane {:e}", AXES[ax], domain_lo[ax]),
                        k,
                    );
                    primitive(
                        &mut walls,
                        t,
                        format!("{}plane {:e}", AXES[ax], domain_hi[ax]),
                        k,
                    );
                }
            }
            _ => {}
        }
    }
    // LIGGGHTS takes all mesh walls in one fix wall/gran; `compute wall/gran/local` (after
    // it, see below) names the mesh of each contact for contacts_final.csv.
    let mut files = Vec::new();
    let mut mesh_ids = Vec::new();
    let mesh_walls: Vec<usize> = meshes.iter().map(|m| m.source).collect();
    for m in &meshes {
        let k = m.source;
        let file = format!("wall{k}.stl");
        let t = wtype(scene.walls[k].material());
        let _ = writeln!(walls, "fix mesh{k} all mesh/surface file {file} type {t}");
        mesh_ids.push(format!("mesh{k}"));
        files.push((file, m.stl()));
    }
    if !mesh_ids.is_empty() {
        let _ = writeln!(
            walls,
            "fix meshwalls all wall/gran {wall_model} mesh n_meshes {} meshes {}{settings}",
            mesh_ids.len(),
            mesh_ids.join(" ")
        );
    }
    Ok(Walls {
        text: walls,
        wall_fixes,
        mesh_walls,
        files,
    })
}
