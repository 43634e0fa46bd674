//! Semantic checks of a parsed scene. Every error names the field and the reason; all
//! problems are reported at once. The time-step check lives in [`super::stability`], the
//! geometric ones that need the built walls in [`super::placement`].
//!
//! One file per part of the scene: [`walls`], [`particles`] (with loads and the trace),
//! [`pour`], [`fluid`] (with the coupling and the analyses that need a fluid), [`stop`].

use super::error::{closest, SceneError, SceneErrors};
use super::format::*;
use super::names::{self, Kind};

mod fluid;
mod particles;
mod pour;
mod stop;
mod walls;

struct Checker<'a> {
    scene: &'a Scene,
    errors: Vec<SceneError>,
}

impl Checker<'_> {
    fn err(&mut self, field: impl Into<String>, reason: impl Into<String>) {
        self.errors.push(SceneError::new(field, reason));
    }

    fn name(&mut self, field: &str, value: &str, kind: Kind) {
        if let Err(e) = names::check(field, value, kind) {
            self.errors.push(e);
        }
    }

    fn positive(&mut self, field: &str, v: f64) {
        if !(v > 0.0 && v.is_finite()) {
            self.err(field, format!("must be a positive number (got {v})"));
        }
    }

    fn non_negative(&mut self, field: &str, v: f64) {
        if !(v >= 0.0 && v.is_finite()) {
            self.err(field, format!("must be zero or positive (got {v})"));
        }
    }

    fn nonzero_vec(&mut self, field: &str, v: &V3) {
        if v.iter().map(|x| x * x).sum::<f64>() == 0.0 {
            self.err(field, "must be a non-zero vector");
        }
    }

    fn material(&mut self, field: &str, name: &str) {
        if !self.scene.materials.contains_key(name) {
            let names: Vec<&str> = self.scene.materials.keys().map(|s| s.as_str()).collect();
            let hint = match closest(name, names.iter().copied()) {
                Some(c) => format!("; did you mean {}?", names::quoted(c)),
                None => {
                    let all: Vec<String> = names.iter().map(|n| names::quoted(n)).collect();
                    format!(" (materials: {})", all.join(", "))
                }
            };
            self.err(
                field,
                format!("unknown material {}{hint}", names::quoted(name)),
            );
        }
    }

    fn inside_domain(&self, p: &V3) -> bool {
        let d = &self.scene.domain;
        (0..3).all(|k| p[k] >= d.min[k] && p[k] <= d.max[k])
    }
}

pub fn validate(scene: &Scene) -> Result<(), SceneErrors> {
    let mut c = Checker {
        scene,
        errors: Vec::new(),
    };
    names_domain_time(&mut c);
    materials(&mut c);
    contact(&mut c);
    walls::check(&mut c);
    let ids = particles::check(&mut c);
    pour::check(&mut c);
    particles::loads_and_trace(&mut c, &ids);
    fluid::check(&mut c, &ids);
    stop::check(&mut c);
    c.errors.extend(super::units::check(scene));
    c.errors.extend(super::placement::sizes(scene));
    if c.errors.is_empty() {
        // The wall geometry is built from walls that passed the checks above.
        c.errors.extend(super::placement::check(scene));
    }

    if c.errors.is_empty() {
        // The time-step limit needs a scene that is otherwise sound.
        let report = super::stability::analyse(scene);
        if let Some(e) = report.dt_error() {
            c.errors.push(e);
        }
        if let Some(f) = super::fluid_stability::analyse(scene, report.v_max) {
            c.errors.extend(f.errors);
        }
    }
    if c.errors.is_empty() {
        Ok(())
    } else {
        Err(SceneErrors(c.errors))
    }
}

/// Names, the domain and the times.
fn names_domain_time(c: &mut Checker) {
    let scene = c.scene;
    // Names first: docs/scene-format.md ("Names") and super::names say why.
    c.name("name", &scene.name, Kind::Label);
    if let Err(e) = names::check_description("description", &scene.description) {
        c.errors.push(e);
    }
    for name in scene.materials.keys() {
        c.name(
            &format!("materials.{}", names::shown(name)),
            name,
            Kind::Key,
        );
    }
    for k in 0..3 {
        if scene.domain.min[k] >= scene.domain.max[k] || scene.domain.max[k].is_nan() {
            c.err(
                format!("domain.max[{k}]"),
                format!(
                    "must be greater than domain.min[{k}] ({} <= {})",
                    scene.domain.max[k], scene.domain.min[k]
                ),
            );
        }
    }
    c.positive("time.dt", scene.time.dt);
    c.positive("time.end", scene.time.end);
    c.positive("time.output_interval", scene.time.output_interval);
    if scene.time.dt > 0.0
        && scene.time.output_interval > 0.0
        && scene.time.output_interval < scene.time.dt
    {
        c.err(
            "time.output_interval",
            format!(
                "is shorter than time.dt ({} < {})",
                scene.time.output_interval, scene.time.dt
            ),
        );
    }
}

fn materials(c: &mut Checker) {
    let scene = c.scene;
    if scene.materials.is_empty() {
        c.err("materials", "at least one material is needed");
    }
    for (name, m) in &scene.materials {
        let key = match names::check("", name, Kind::Key) {
            Ok(()) => name.clone(),
            Err(_) => names::shown(name),
        };
        let f = |k: &str| format!("materials.{key}.{k}");
        c.positive(&f("density"), m.density);
        c.positive(&f("youngs_modulus"), m.youngs_modulus);
        if !(m.poisson_ratio > -1.0 && m.poisson_ratio < 0.5) {
            c.err(
                f("poisson_ratio"),
                format!("must lie in (-1, 0.5) (got {}); 0.5 is an incompressible solid, which a Hertz contact cannot use", m.poisson_ratio),
            );
        }
        if !(m.restitution > 0.0 && m.restitution <= 1.0) {
            c.err(
                f("restitution"),
                format!("must lie in (0, 1] (got {})", m.restitution),
            );
        }
        c.non_negative(&f("friction"), m.friction);
        c.non_negative(&f("rolling_friction"), m.rolling_friction);
        c.non_negative(&f("rolling_viscous_damping"), m.rolling_viscous_damping);
    }
}

fn contact(c: &mut Checker) {
    let scene = c.scene;
    match scene.contact.model {
        ContactModelName::Hooke => {
            match scene.contact.normal_stiffness {
                Some(k) => c.positive("contact.normal_stiffness", k),
                None => c.err(
                    "contact.normal_stiffness",
                    "the hooke model needs normal_stiffness (N/m)",
                ),
            }
            match scene.contact.tangential_stiffness {
                Some(k) => c.non_negative("contact.tangential_stiffness", k),
                None => c.err("contact.tangential_stiffness", "the hooke model needs tangential_stiffness (N/m); 2/7 of normal_stiffness is the usual choice"),
            }
        }
        ContactModelName::Hertz => {
            for (k, v) in [
                ("normal_stiffness", scene.contact.normal_stiffness),
                ("tangential_stiffness", scene.contact.tangential_stiffness),
            ] {
                if v.is_some() {
                    c.err(
                        format!("contact.{k}"),
                        "only the hooke model takes a stiffness; hertz derives it from youngs_modulus and poisson_ratio",
                    );
                }
            }
        }
    }
    if !(scene.contact.skin > 0.0 && scene.contact.skin <= 2.0) {
        c.err(
            "contact.skin",
            format!(
                "must lie in (0, 2] particle diameters (got {})",
                scene.contact.skin
            ),
        );
    }
}
