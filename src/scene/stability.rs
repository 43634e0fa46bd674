//! What governs the stability of a scene: the time-step limits of explicit DEM (Rayleigh
//! and contact duration) and the overlaps to expect. Shared by `bridge check` and `run`.
//!
//! Rules (a step above a limit is an error; `bridge check` prints the largest safe dt):
//! - Hertz: dt <= 0.5 t_Rayleigh of the smallest particle (LIGGGHTS warns from 0.2; the
//!   paper's sandpile runs at 0.47), and dt <= t_c / 10 (ten steps per contact) for the
//!   shortest Hertz contact at the fastest expected impact.
//! - Hooke: dt <= t_c / 10 for the lightest pair.
//! - The fastest impact: the largest initial or pour speed plus free fall over the domain
//!   height along gravity, sqrt(2 |g| H), or in a fluid the terminal speed in its lightest
//!   phase when that is less.

use native_solver::dem::material::{damping_beta, Material, PairParams};
use native_solver::dem::stability as st;

use super::error::SceneError;
use super::format::*;

pub const RAYLEIGH_LIMIT: f64 = 0.5;
pub const RAYLEIGH_ADVISED: f64 = 0.2;
pub const STEPS_PER_CONTACT: f64 = 10.0;

#[derive(Clone, Debug)]
pub struct Limit {
    pub name: String,
    /// The characteristic time (s).
    pub time: f64,
    /// The largest dt this criterion allows (s).
    pub dt_max: f64,
}

#[derive(Clone, Debug, Default)]
pub struct Report {
    pub dt: f64,
    pub v_max: f64,
    pub limits: Vec<Limit>,
    /// (what, overlap in m, overlap / radius).
    pub overlaps: Vec<(String, f64, f64)>,
    pub warnings: Vec<String>,
}

impl Report {
    pub fn dt_safe(&self) -> f64 {
        self.limits
            .iter()
            .map(|l| l.dt_max)
            .fold(f64::INFINITY, f64::min)
    }

    pub fn dt_error(&self) -> Option<SceneError> {
        let safe = self.dt_safe();
        if self.dt > safe {
            let worst = self
                .limits
                .iter()
                .min_by(|a, b| a.dt_max.total_cmp(&b.dt_max))
                .map(|l| l.name.clone())
                .unwrap_or_default();
            Some(SceneError::new(
                "time.dt",
                format!(
                    "{:.3e} s is above the safe limit set by the {worst}; the largest safe value is {:.3e} s",
                    self.dt,
                    shown_safe(safe)
                ),
            ))
        } else {
            None
        }
    }
}

/// A safe limit as shown (4 significant digits, `{:.3e}`), rounded down so that the value
/// printed is itself accepted (rounded to nearest, 2.9706e-5 showed as 2.971e-5, which
/// is refused).
pub fn shown_safe(x: f64) -> f64 {
    if !(x.is_finite() && x > 0.0) {
        return x;
    }
    let unit = 10f64.powi(x.log10().floor() as i32 - 3);
    let down = (x / unit).floor() * unit;
    // `unit` is inexact: step down once more if the product still rounds above x.
    if down > x {
        ((x / unit).floor() - 1.0) * unit
    } else {
        down
    }
}

/// Diameters used by each particle material (smallest first matters).
fn smallest_diameter_by_material(scene: &Scene) -> Vec<(String, f64)> {
    let mut out: Vec<(String, f64)> = Vec::new();
    let mut add = |m: &str, d: f64| {
        if let Some(e) = out.iter_mut().find(|e| e.0 == m) {
            e.1 = e.1.min(d);
        } else {
            out.push((m.to_string(), d));
        }
    };
    for p in &scene.particles {
        add(&p.material, p.diameter);
    }
    if let Some(pour) = &scene.pour {
        add(&pour.material, pour.smallest_diameter());
    }
    out
}

fn sphere_mass(m: &Material, d: f64) -> f64 {
    m.density * std::f64::consts::PI / 6.0 * d * d * d
}

pub fn analyse(scene: &Scene) -> Report {
    let mut r = Report {
        dt: scene.time.dt,
        v_max: fastest_impact(scene),
        ..Default::default()
    };
    let used = smallest_diameter_by_material(scene);
    let wall_mats: Vec<&str> = {
        let mut v: Vec<&str> = scene.walls.iter().map(|w| w.material()).collect();
        v.sort();
        v.dedup();
        v
    };
    for (name, d) in &used {
        let Some(m) = scene.materials.get(name) else {
            continue;
        };
        if scene.contact.model == ContactModelName::Hertz {
            rayleigh_limit(&mut r, name, m, *d);
        }
        for (what, m2, m_eff, r_eff) in partners(scene, &used, &wall_mats, name, m, *d) {
            contact_limit(
                &mut r,
                scene,
                what,
                PairParams::new(m, m2),
                m_eff,
                r_eff,
                0.5 * d,
            );
        }
    }
    r
}

/// The fastest impact to expect (at least 1 mm/s): the largest initial or pour speed plus
/// free fall over the domain's height along gravity, or the terminal speed in the fluid's
/// lightest phase when that is less.
fn fastest_impact(scene: &Scene) -> f64 {
    let g: f64 = scene.gravity.iter().map(|x| x * x).sum::<f64>().sqrt();
    let height = if g > 0.0 {
        (0..3)
            .map(|k| (scene.domain.max[k] - scene.domain.min[k]) * scene.gravity[k].abs() / g)
            .sum::<f64>()
    } else {
        0.0
    };
    let norm = |v: &V3| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let mut v0 = scene
        .particles
        .iter()
        .map(|p| norm(&p.velocity))
        .fold(0.0, f64::max);
    if let Some(p) = &scene.pour {
        v0 = v0.max(norm(&p.velocity));
    }
    let mut fall = (2.0 * g * height).sqrt();
    // In a fluid a particle cannot fall faster than its terminal speed in the lightest phase.
    if let Some(ut) = terminal_speed(scene, g).filter(|&ut| ut > 0.0) {
        fall = fall.min(ut);
    }
    (v0 + fall).max(1e-3)
}

/// The largest terminal speed of any particle (or poured size) in the fluid's lightest
/// phase; `None` for a dry scene.
fn terminal_speed(scene: &Scene, g: f64) -> Option<f64> {
    let f = scene.fluid.as_ref()?;
    let drag = super::fluid_stability::drag_model(scene.coupling.clone().unwrap_or_default().drag);
    let phases = [f.phases.water, f.phases.air];
    let light = phases
        .iter()
        .flatten()
        .min_by(|a, b| a.density.total_cmp(&b.density))?;
    let at = native_solver::coupling::drag::FluidAt {
        density: light.density,
        viscosity: light.viscosity,
        eps: 1.0,
    };
    let ut = smallest_diameter_by_material(scene)
        .iter()
        .filter_map(|(m, _)| scene.materials.get(m).map(|mat| (mat.density, m)))
        .flat_map(|(rho, m)| {
            diameters_of(scene, m).into_iter().map(move |d| {
                native_solver::coupling::single_particle::terminal_velocity(drag, &at, rho, d, g)
            })
        })
        .fold(0.0, f64::max);
    Some(ut)
}

/// The diameters of material `m`: each particle's, and the pour's largest.
fn diameters_of(scene: &Scene, m: &str) -> Vec<f64> {
    scene
        .particles
        .iter()
        .filter(|p| p.material == m)
        .map(|p| p.diameter)
        .chain(
            scene
                .pour
                .iter()
                .filter(|p| p.material == m)
                .map(Pour::largest_diameter),
        )
        .collect()
}

/// Hertz: the Rayleigh limit of the smallest particle of a material, and the warning above
/// LIGGGHTS' advised fraction.
fn rayleigh_limit(r: &mut Report, name: &str, m: &Material, d: f64) {
    let t = st::rayleigh_time(0.5 * d, m.density, m.shear_modulus(), m.poisson_ratio);
    r.limits.push(Limit {
        name: format!("Rayleigh time of a {d:.3e} m '{name}' particle"),
        time: t,
        dt_max: RAYLEIGH_LIMIT * t,
    });
    if r.dt > RAYLEIGH_ADVISED * t && r.dt <= RAYLEIGH_LIMIT * t {
        r.warnings.push(format!(
            "dt is {:.2} of the Rayleigh time of '{name}' (LIGGGHTS advises at most {RAYLEIGH_ADVISED}); fine for slow, dense flows",
            r.dt / t
        ));
    }
}

/// The contact partners of material `name` (diameter `d`): every particle material and
/// every wall material, as (what, partner material, effective mass, effective radius).
fn partners<'a>(
    scene: &'a Scene,
    used: &[(String, f64)],
    wall_mats: &[&str],
    name: &str,
    m: &Material,
    d: f64,
) -> Vec<(String, &'a Material, f64, f64)> {
    let (radius, mass) = (0.5 * d, sphere_mass(m, d));
    let mut out = Vec::new();
    for (other, d2) in used {
        if let Some(m2) = scene.materials.get(other) {
            let m_eff = mass * sphere_mass(m2, *d2) / (mass + sphere_mass(m2, *d2));
            let r_eff = radius * 0.5 * d2 / (radius + 0.5 * d2);
            out.push((format!("'{name}'-'{other}' particles"), m2, m_eff, r_eff));
        }
    }
    for w in wall_mats {
        if let Some(mw) = scene.materials.get(*w) {
            out.push((
                format!("'{name}' particle on a '{w}' wall"),
                mw,
                mass,
                radius,
            ));
        }
    }
    out
}

/// Ten steps per contact of one pair at the fastest impact, and its overlap.
fn contact_limit(
    r: &mut Report,
    scene: &Scene,
    what: String,
    pp: PairParams,
    m_eff: f64,
    r_eff: f64,
    radius: f64,
) {
    let (tc, overlap) = match scene.contact.model {
        ContactModelName::Hertz => (
            st::hertz_contact_time(pp.y_star, r_eff, m_eff, r.v_max),
            st::hertz_max_overlap(pp.y_star, r_eff, m_eff, r.v_max),
        ),
        ContactModelName::Hooke => {
            let kn = scene.contact.normal_stiffness.unwrap_or(f64::NAN);
            (
                st::hooke_contact_time(kn, m_eff, damping_beta(pp.restitution)),
                st::hooke_max_overlap(kn, m_eff, r.v_max),
            )
        }
    };
    r.limits.push(Limit {
        name: format!("contact time of {what} at {:.3} m/s", r.v_max),
        time: tc,
        dt_max: tc / STEPS_PER_CONTACT,
    });
    let ratio = overlap / radius;
    if ratio > 0.05 {
        r.warnings.push(format!(
            "{what}: an impact at {:.3} m/s overlaps by {:.1}% of the radius; stiffer contacts or slower impacts keep DEM accurate",
            r.v_max,
            100.0 * ratio
        ));
    }
    r.overlaps.push((what, overlap, ratio));
}
