//! A dry scene as a LIGGGHTS 3.8 input (`liggghts-templates/dry.in`), its data file and the
//! STL meshes of its cones, discs and rings (the pour's commands in [`super::pour`]).
//!
//! The walls section is in [`super::walls_input`]; with the error type the file is about
//! 440 lines, each section a function under 80 lines.
//!
//! Atom types: the scene's materials (those of particles first, then by name) are types
//! 1..M for particles and M+1..2M for walls (`Input::names` gives the order). Pair coefficients follow the native mixing rules
//! ([`native_solver::dem::material::PairParams`]): restitution, friction and rolling friction
//! are the means of the two materials; LIGGGHTS forms the effective moduli itself.

use std::collections::BTreeMap;
use std::f64::consts::PI;
use std::fmt::Write as _;

use native_solver::dem::material::{damping_beta, Material};
use native_solver::Vec3;

use super::error::SceneError;
use super::liggghts::{data_file, render, DataAtom};
use super::walls_input::{walls_section, Walls};
use crate::scene::format::*;

/// Why a scene does not go into a LIGGGHTS input.
#[derive(Debug, thiserror::Error)]
pub enum InputError {
    /// A particle behind a one-sided plane: the native solver lets it pass, LIGGGHTS'
    /// two-sided walls would stop it.
    #[error("walls[{wall}]: particle {particle} lies behind this one-sided plane ({distance:e} m from it); the native solver lets it pass, but LIGGGHTS' walls are two-sided and would stop it: move the particle in front of the plane or remove the plane")]
    BehindOneSidedPlane {
        wall: usize,
        particle: u64,
        distance: f64,
    },
    /// A wall that does not go as a LIGGGHTS mesh, or a pour LIGGGHTS cannot express.
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// The input template did not fill (a bridge bug: a placeholder left or unknown).
    #[error("liggghts-templates/dry.in: {0}")]
    Template(SceneError),
}

/// LIGGGHTS atom ids start at 1; scene ids may start at 0. Atom id = scene id + ID_OFFSET.
pub const ID_OFFSET: u64 = 1;

pub const TEMPLATE: &str = include_str!("../../../liggghts-templates/dry.in");

/// Everything to write into the LIGGGHTS working folder.
pub struct Input {
    /// Primitive wall fixes (id) and the scene walls each stands for.
    pub wall_fixes: Vec<(String, Vec<usize>)>,
    /// The scene wall of each mesh of the mesh fix, in its order (`compute wall/gran/local`
    /// numbers them from 0).
    pub mesh_walls: Vec<usize>,
    pub script: String,
    pub data: String,
    /// (file name, ASCII STL).
    pub meshes: Vec<(String, String)>,
    /// Material names in type order (type k+1 is `names[k]`).
    pub names: Vec<String>,
    /// The pour's commands as they stand in `script` ("# none" without a pour), which a
    /// resumed run replaces once the pour is complete ([`super::restart`]).
    pub pour: String,
}

pub(super) fn v3(a: &V3) -> Vec3 {
    Vec3::new(a[0], a[1], a[2])
}

/// The axis (0, 1, 2) and sign of a vector along x, y or z.
pub(super) fn axis_of(v: &V3) -> Option<(usize, f64)> {
    super::wall_mesh::axis_of(v).map(|k| (k, v[k].signum()))
}

pub(super) const AXES: [&str; 3] = ["x", "y", "z"];

/// The smallest prime >= n (n below 2^31; LIGGGHTS' seeds must be primes).
pub(super) fn next_prime(n: u64) -> u64 {
    let prime = |m: u64| {
        m >= 2
            && (2..)
                .take_while(|d| d * d <= m)
                .all(|d| !m.is_multiple_of(d))
    };
    (n..)
        .find(|&m| prime(m))
        .expect("a prime follows every number")
}

/// LIGGGHTS 3.8 refuses a Young's modulus below this in SI units unless `soft_particles yes`
/// is given (global_properties.cpp: "youngsModulus >= 5e6 required for SI units").
pub const LIGGGHTS_SOFT_BELOW: f64 = 5e6;

/// `soft_particles yes` where a material is softer than LIGGGHTS accepts by default (it
/// only lifts that check; the contact law is the same).
fn soft_particles(mats: &[&Material]) -> String {
    if mats.iter().any(|m| m.youngs_modulus < LIGGGHTS_SOFT_BELOW) {
        "soft_particles yes".into()
    } else {
        "# soft_particles: not needed (every youngsModulus >= 5e6 Pa)".into()
    }
}

fn per_type(values: impl Iterator<Item = f64>) -> String {
    values.map(|v| format!(" {v:e}")).collect()
}

/// The scene's materials as atom types: particles' materials first (LIGGGHTS wants an atom
/// of type 1), then by name; types 1..M for particles, M+1..2M for walls.
pub(super) struct Types<'a> {
    names: Vec<String>,
    pub(super) mats: Vec<&'a Material>,
    index: BTreeMap<String, usize>,
    m: usize,
}

impl<'a> Types<'a> {
    fn of(scene: &'a Scene) -> Self {
        let used: std::collections::HashSet<&str> = scene
            .particles
            .iter()
            .map(|p| p.material.as_str())
            .chain(scene.pour.iter().map(|p| p.material.as_str()))
            .collect();
        let mut names: Vec<String> = scene.materials.keys().cloned().collect();
        names.sort_by_key(|n| (!used.contains(n.as_str()), n.clone()));
        let mats: Vec<&Material> = names.iter().map(|n| &scene.materials[n]).collect();
        let index = names
            .iter()
            .enumerate()
            .map(|(k, n)| (n.clone(), k))
            .collect();
        let m = names.len();
        Self {
            names,
            mats,
            index,
            m,
        }
    }

    pub(super) fn ptype(&self, name: &str) -> usize {
        self.index[name] + 1
    }

    pub(super) fn wtype(&self, name: &str) -> usize {
        self.index[name] + 1 + self.m
    }

    /// The material of type t (1-based).
    fn mat_of(&self, t: usize) -> &Material {
        self.mats[(t - 1) % self.m]
    }
}

/// A `peratomtypepair` matrix over the 2M types.
fn pair_matrix(ty: &Types, f: &dyn Fn(usize, usize) -> f64) -> String {
    let nt = 2 * ty.m;
    let mut s = format!("peratomtypepair {nt}");
    for i in 1..=nt {
        for j in 1..=nt {
            let _ = write!(s, " {:e}", f(i, j));
        }
    }
    s
}

fn mean(ty: &Types, i: usize, j: usize, g: fn(&Material) -> f64) -> f64 {
    0.5 * (g(ty.mat_of(i)) + g(ty.mat_of(j)))
}

/// Representative particle mass per material (mean over initial particles and the pour),
/// for the Hooke damping coefficients, which LIGGGHTS takes per type pair.
fn representative_masses(scene: &Scene, ty: &Types) -> Vec<f64> {
    let (m, mats) = (ty.m, &ty.mats);
    let index = |name: &str| ty.index[name];
    let mut mass_sum = vec![0.0; m];
    let mut mass_n = vec![0usize; m];
    let mass = |d: f64, rho: f64| rho * PI / 6.0 * d * d * d;
    for p in &scene.particles {
        let k = index(p.material.as_str());
        mass_sum[k] += mass(p.diameter, mats[k].density);
        mass_n[k] += 1;
    }
    if let Some(p) = &scene.pour {
        let k = index(p.material.as_str());
        let d = super::pour_sizes::representative_diameter(p);
        mass_sum[k] += mass(d, mats[k].density);
        mass_n[k] += 1;
    }
    (0..m)
        .map(|k| {
            if mass_n[k] > 0 {
                mass_sum[k] / mass_n[k] as f64
            } else {
                f64::NAN
            }
        })
        .collect()
}

/// The material fixes (moduli, restitution, friction, rolling) and the rolling keywords of
/// the contact model.
fn material_fixes(scene: &Scene, ty: &Types) -> (String, String) {
    let mats = &ty.mats;
    let mut materials = String::new();
    let _ = writeln!(
        materials,
        "fix m1 all property/global youngsModulus peratomtype{}",
        per_type((1..=2 * ty.m).map(|t| ty.mat_of(t).youngs_modulus))
    );
    let _ = writeln!(
        materials,
        "fix m2 all property/global poissonsRatio peratomtype{}",
        per_type((1..=2 * ty.m).map(|t| ty.mat_of(t).poisson_ratio))
    );
    let _ = writeln!(
        materials,
        "fix m3 all property/global coefficientRestitution {}",
        pair_matrix(ty, &|i, j| mean(ty, i, j, |x| x.restitution))
    );
    let _ = writeln!(
        materials,
        "fix m4 all property/global coefficientFriction {}",
        pair_matrix(ty, &|i, j| mean(ty, i, j, |x| x.friction))
    );
    let any_rolling = mats.iter().any(|x| x.rolling_friction > 0.0);
    let rolling = if any_rolling {
        let _ = writeln!(
            materials,
            "fix m5 all property/global coefficientRollingFriction {}",
            pair_matrix(ty, &|i, j| mean(ty, i, j, |x| x.rolling_friction))
        );
        match scene.contact.rolling {
            RollingName::ConstantTorque => " rolling_friction cdt".to_string(),
            RollingName::Epsd => {
                let _ = writeln!(
                    materials,
                    "fix m6 all property/global coefficientRollingViscousDamping {}",
                    pair_matrix(ty, &|i, j| mean(ty, i, j, |x| x.rolling_viscous_damping))
                );
                " rolling_friction epsd".to_string()
            }
        }
    } else {
        String::new()
    };
    (materials, rolling)
}

/// The contact model words (and the fixes of Hooke's stiffness and damping, appended to
/// `materials`): (model, settings after the models).
fn contact_model(
    scene: &Scene,
    ty: &Types,
    rep_mass: &[f64],
    materials: &mut String,
) -> (String, String) {
    let m = ty.m;
    let model = match scene.contact.model {
        ContactModelName::Hertz => "hertz".to_string(),
        ContactModelName::Hooke => {
            // LIGGGHTS takes absolute damping per type pair; bridge's Hooke damping is
            // gamma = 2 |beta| sqrt(m* k), with m* from the representative masses (exact for
            // monosized materials) and m* = m for walls.
            let kn = scene.contact.normal_stiffness.unwrap_or(0.0);
            let kt = scene.contact.tangential_stiffness.unwrap_or(0.0);
            let meff = |i: usize, j: usize| -> f64 {
                let (wi, wj) = (i > m, j > m);
                let mi = rep_mass[(i - 1) % m];
                let mj = rep_mass[(j - 1) % m];
                let v = match (wi, wj) {
                    (false, false) => mi * mj / (mi + mj),
                    (false, true) => mi,
                    (true, false) => mj,
                    (true, true) => 1.0,
                };
                if v.is_finite() {
                    v
                } else {
                    1.0
                }
            };
            let gamma = |i: usize, j: usize, k: f64| {
                let b = -damping_beta(mean(ty, i, j, |x| x.restitution));
                2.0 * b * (meff(i, j) * k).sqrt()
            };
            let _ = writeln!(
                materials,
                "fix m7 all property/global kn {}",
                pair_matrix(ty, &|_, _| kn)
            );
            let _ = writeln!(
                materials,
                "fix m8 all property/global kt {}",
                pair_matrix(ty, &|_, _| kt)
            );
            let _ = writeln!(
                materials,
                "fix m9 all property/global gamman_abs {}",
                pair_matrix(ty, &|i, j| gamma(i, j, kn))
            );
            let _ = writeln!(
                materials,
                "fix m10 all property/global gammat_abs {}",
                pair_matrix(ty, &|i, j| gamma(i, j, kt))
            );
            "hooke/stiffness absolute_damping on".to_string()
        }
    };
    // `model hooke/stiffness absolute_damping on tangential history`: keywords after models.
    let (model, settings) = match model.split_once(' ') {
        Some((a, b)) => (a.to_string(), format!(" {b}")),
        None => (model, String::new()),
    };
    (model, settings)
}

fn gravity_line(scene: &Scene) -> String {
    let g = v3(&scene.gravity);
    if g.norm() > 0.0 {
        let d = g.normalize();
        format!(
            "fix gravi all gravity {:e} vector {:e} {:e} {:e}",
            g.norm(),
            d.x,
            d.y,
            d.z
        )
    } else {
        "# no gravity".into()
    }
}

/// The particle loads as addforce fixes from their start step.
fn loads_section(scene: &Scene) -> String {
    let mut loads = String::new();
    for (k, l) in scene.loads.iter().enumerate() {
        let from = (l.from / scene.time.dt).round() as u64;
        let _ = writeln!(loads, "group load{k} id {}", l.particle + ID_OFFSET);
        for (c, f) in ["x", "y", "z"].iter().zip(l.force) {
            let _ = writeln!(loads, "variable load{k}{c} equal {f:e}*(step>={from})");
        }
        let _ = writeln!(
            loads,
            "fix load{k} load{k} addforce v_load{k}x v_load{k}y v_load{k}z"
        );
    }
    if loads.is_empty() {
        loads.push_str("# none");
    }
    loads
}

/// The input for a dry scene, its pour placed by bridge; Err names what external mode cannot
/// express yet.
pub fn build(scene: &Scene) -> Result<Input, InputError> {
    build_with(scene, super::pour::PourBy::Bridge)
}

/// [`build`] with the pour placed `by` bridge or by LIGGGHTS' own insertion.
pub fn build_with(scene: &Scene, by: super::pour::PourBy) -> Result<Input, InputError> {
    let ty = Types::of(scene);
    let rep_mass = representative_masses(scene, &ty);
    let (mut materials, rolling) = material_fixes(scene, &ty);
    let (model, settings) = contact_model(scene, &ty, &rep_mass, &mut materials);
    // Model settings (absolute_damping) follow the models in pair_style, and the geometry
    // in fix wall/gran.
    let pair_model = format!("model {model} tangential history{rolling}{settings}");
    let wall_model = format!("model {model} tangential history{rolling}");
    let gravity = gravity_line(scene);
    let Walls {
        text: walls,
        wall_fixes,
        mesh_walls,
        files,
    } = walls_section(scene, &ty, &wall_model, &settings)?;
    let pour = super::pour::pour_section(scene, &ty, by)?;
    let loads = loads_section(scene);
    let (mats, ptype) = (&ty.mats, |name: &str| ty.ptype(name));
    let nt = 2 * ty.m;
    let domain_lo = v3(&scene.domain.min);
    let domain_hi = v3(&scene.domain.max);
    let dmax = scene
        .particles
        .iter()
        .map(|p| p.diameter)
        .chain(scene.pour.as_ref().map(super::pour_sizes::largest_diameter))
        .fold(0.0, f64::max);
    let script = render(
        TEMPLATE,
        &[
            ("SKIN", format!("{:e}", scene.contact.skin * dmax)),
            ("MATERIALS", materials.trim_end().to_string()),
            ("CONTACT", pair_model),
            ("DT", format!("{:e}", scene.time.dt)),
            ("GRAVITY", gravity),
            ("WALLS", walls.trim_end().to_string()),
            ("POUR", pour.trim_end().to_string()),
            ("LOADS", loads.trim_end().to_string()),
            ("THERMO", "1000".into()),
            ("SOFT", soft_particles(mats)),
        ],
    )
    .map_err(InputError::Template)?;
    // Extra commands for LIGGGHTS, appended as given (tuning and debugging; the tests use it
    // to provoke a LIGGGHTS error).
    let mut script = script;
    // Pair contacts for contacts_final.csv (must exist before the first run).
    script.push_str("compute bridge_pairs all pair/gran/local pos id force\n");
    if !mesh_walls.is_empty() {
        script.push_str("compute bridge_walls all wall/gran/local pos id force\n");
    }
    if let Ok(extra) = std::env::var("BRIDGE_LIGGGHTS_EXTRA") {
        script.push_str("# From $BRIDGE_LIGGGHTS_EXTRA\n");
        script.push_str(&extra);
        script.push('\n');
    }
    let atoms: Vec<DataAtom> = scene
        .particles
        .iter()
        .map(|p| DataAtom {
            id: p.id + ID_OFFSET,
            kind: ptype(&p.material),
            diameter: p.diameter,
            density: scene.materials[&p.material].density,
            pos: v3(&p.position),
            vel: v3(&p.velocity),
            omega: v3(&p.angular_velocity),
        })
        .collect();
    Ok(Input {
        wall_fixes,
        mesh_walls,
        script,
        data: data_file(domain_lo, domain_hi, nt, &atoms),
        meshes: files,
        names: ty.names.clone(),
        pour: pour.trim_end().to_string(),
    })
}
