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
    // Bounded walls and oblique planes go as meshes; planes normal to x, y or z and the
    // domain's faces stay exact primitives.
    let meshes = super::wall_mesh::build(scene)?;
    let mut w = Walls {
        text: String::new(),
        wall_fixes: Vec::new(),
        mesh_walls: meshes.iter().map(|m| m.source).collect(),
        files: Vec::new(),
    };
    primitives(
        scene,
        ty,
        &format!("{wall_model} primitive"),
        settings,
        &mut w,
    )?;
    mesh_fixes(scene, ty, &meshes, wall_model, settings, &mut w);
    Ok(w)
}

/// One primitive wall fix per axis-normal plane and six per domain wall, into `w`.
fn primitives(
    scene: &Scene,
    ty: &Types,
    model: &str,
    settings: &str,
    w: &mut Walls,
) -> Result<(), InputError> {
    let domain = [v3(&scene.domain.min), v3(&scene.domain.max)];
    // `store_force yes`: the wall force on each atom, for contacts_final.csv.
    let mut primitive = |t: usize, what: String, source: usize| {
        let id = format!("wall{}", w.wall_fixes.len() + 1);
        let _ = writeln!(
            w.text,
            "fix {id} all wall/gran {model} type {t} {what} store_force yes{settings}"
        );
        w.wall_fixes.push((id, vec![source]));
    };
    for (k, wall) in scene.walls.iter().enumerate() {
        let t = ty.wtype(wall.material());
        match wall {
            WallSpec::Plane { point, normal, .. } => {
                one_sided_plane_is_in_front(scene, k, point, normal)?;
                if let Some((ax, _)) = axis_of(normal) {
                    primitive(t, format!("{}plane {:e}", AXES[ax], point[ax]), k);
                }
            }
            WallSpec::Domain { .. } => {
                for ax in 0..3 {
                    for side in &domain {
                        primitive(t, format!("{}plane {:e}", AXES[ax], side[ax]), k);
                    }
                }
            }
            _ => {}
        }
    }
    Ok(())
}

/// The mesh walls' STL files and fixes, into `w`: LIGGGHTS takes all mesh walls in one fix
/// wall/gran; `compute wall/gran/local` (after it, see the input) names the mesh of each
/// contact for contacts_final.csv.
fn mesh_fixes(
    scene: &Scene,
    ty: &Types,
    meshes: &[super::wall_mesh::MeshWall],
    wall_model: &str,
    settings: &str,
    w: &mut Walls,
) {
    let mut mesh_ids = Vec::new();
    for m in meshes {
        let k = m.source;
        let file = format!("wall{k}.stl");
        let t = ty.wtype(scene.walls[k].material());
        let _ = writeln!(w.text, "fix mesh{k} all mesh/surface file {file} type {t}");
        mesh_ids.push(format!("mesh{k}"));
        w.files.push((file, m.stl()));
    }
    if !mesh_ids.is_empty() {
        let _ = writeln!(
            w.text,
            "fix meshwalls all wall/gran {wall_model} mesh n_meshes {} meshes {}{settings}",
            mesh_ids.len(),
            mesh_ids.join(" ")
        );
    }
}
