//! Semantic checks of a parsed scene. Every error names the field and the reason; all
//! problems are reported at once. The time-step check lives in [`super::stability`].

use std::collections::{HashMap, HashSet};

use super::error::{closest, SceneError, SceneErrors};
use super::format::*;
use super::names::{self, Kind};

mod stop;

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

    for (w, wall) in scene.walls.iter().enumerate() {
        let f = |k: &str| format!("walls[{w}].{k}");
        c.material(&f("material"), wall.material());
        match wall {
            WallSpec::Plane { normal, .. } => c.nonzero_vec(&f("normal"), normal),
            WallSpec::Domain { .. } => {}
            WallSpec::Cylinder {
                axis,
                radius,
                height,
                ..
            }
            | WallSpec::Ring {
                axis,
                radius,
                height,
                ..
            } => {
                c.nonzero_vec(&f("axis"), axis);
                c.positive(&f("radius"), *radius);
                c.positive(&f("height"), *height);
            }
            WallSpec::Cone {
                axis,
                radius_bottom,
                radius_top,
                height,
                ..
            } => {
                c.nonzero_vec(&f("axis"), axis);
                c.non_negative(&f("radius_bottom"), *radius_bottom);
                c.non_negative(&f("radius_top"), *radius_top);
                c.positive(&f("height"), *height);
                if *radius_bottom == 0.0 && *radius_top == 0.0 {
                    c.err(
                        f("radius_top"),
                        "a cone needs a non-zero radius at one end at least",
                    );
                }
            }
            WallSpec::Disc { normal, radius, .. } => {
                c.nonzero_vec(&f("normal"), normal);
                c.positive(&f("radius"), *radius);
            }
        }
    }

    let mut ids = HashSet::new();
    for (k, p) in scene.particles.iter().enumerate() {
        let f = |s: &str| format!("particles[{k}].{s}");
        if !ids.insert(p.id) {
            c.err(f("id"), format!("id {} is used twice", p.id));
        }
        c.positive(&f("diameter"), p.diameter);
        c.material(&f("material"), &p.material);
        if !c.inside_domain(&p.position) {
            c.err(
                f("position"),
                format!(
                    "particle {} at {:?} is outside the domain {:?}..{:?}",
                    p.id, p.position, scene.domain.min, scene.domain.max
                ),
            );
        }
    }
    check_overlaps(&mut c);

    if let Some(pour) = &scene.pour {
        c.material("pour.material", &pour.material);
        if pour.count == 0 {
            c.err("pour.count", "must be at least 1");
        }
        c.positive("pour.rate", pour.rate);
        c.positive("pour.interval", pour.interval);
        c.non_negative("pour.start", pour.start);
        if pour.max_attempts == 0 {
            c.err("pour.max_attempts", "must be at least 1");
        }
        match (&pour.diameter, &pour.size_distribution) {
            (Some(d), None) => c.positive("pour.diameter", *d),
            (None, Some(points)) => check_distribution(&mut c, points),
            (Some(_), Some(_)) => c.err(
                "pour.diameter",
                "give either diameter or size_distribution, not both",
            ),
            (None, None) => c.err(
                "pour.diameter",
                "a pour needs a diameter or a size_distribution",
            ),
        }
        let dmax = pour
            .diameter
            .or_else(|| {
                pour.size_distribution
                    .as_ref()
                    .and_then(|p| p.last().map(|x| x[0]))
            })
            .unwrap_or(0.0);
        match &pour.region {
            RegionSpec::Box { min, max } => {
                for k in 0..3 {
                    if max[k] - min[k] < dmax {
                        c.err(
                            format!("pour.region.max[{k}]"),
                            format!(
                                "the region is narrower than the largest particle ({} < {dmax})",
                                max[k] - min[k]
                            ),
                        );
                    }
                }
                if !c.inside_domain(min) || !c.inside_domain(max) {
                    c.err(
                        "pour.region",
                        format!(
                            "{min:?}..{max:?} must lie inside the domain {:?}..{:?}",
                            scene.domain.min, scene.domain.max
                        ),
                    );
                }
            }
            RegionSpec::Cylinder {
                axis,
                radius,
                height,
                ..
            } => {
                c.nonzero_vec("pour.region.axis", axis);
                if 2.0 * radius < dmax {
                    c.err(
                        "pour.region.radius",
                        format!(
                            "the region is narrower than the largest particle ({} < {dmax})",
                            2.0 * radius
                        ),
                    );
                }
                if *height < dmax {
                    c.err(
                        "pour.region.height",
                        format!(
                            "the region is lower than the largest particle ({height} < {dmax})"
                        ),
                    );
                }
            }
        }
    }

    for (k, l) in scene.loads.iter().enumerate() {
        if !ids.contains(&l.particle) {
            c.err(
                format!("loads[{k}].particle"),
                format!("no particle has id {}", l.particle),
            );
        }
        c.non_negative(&format!("loads[{k}].from"), l.from);
    }
    if let Some(Trace::Ids(list)) = &scene.trace {
        // A pour numbers its particles from the largest initial id + 1 on.
        let first = scene.particles.iter().map(|p| p.id + 1).max().unwrap_or(0);
        let poured = first..first + scene.pour.as_ref().map_or(0, |p| p.count as u64);
        for (k, id) in list.iter().enumerate() {
            if !ids.contains(id) && !poured.contains(id) {
                c.err(
                    format!("trace[{k}]"),
                    format!(
                        "no particle has id {id} (initial particles, or ids {}..{} from the pour)",
                        poured.start, poured.end
                    ),
                );
            }
        }
    }
    check_fluid(&mut c, &ids);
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

fn check_distribution(c: &mut Checker, points: &[[f64; 2]]) {
    if points.len() < 2 {
        c.err(
            "pour.size_distribution",
            "needs two points at least ([[d_min, 0], ..., [d_max, 1]])",
        );
        return;
    }
    for (k, w) in points.windows(2).enumerate() {
        if w[1][0] <= w[0][0] {
            c.err(
                format!("pour.size_distribution[{}]", k + 1),
                "diameters must increase",
            );
        }
        if w[1][1] < w[0][1] {
            c.err(
                format!("pour.size_distribution[{}]", k + 1),
                "cumulative fractions must not decrease",
            );
        }
    }
    if points[0][0] <= 0.0 {
        c.err("pour.size_distribution[0]", "diameters must be positive");
    }
    if points[0][1] != 0.0 {
        c.err(
            "pour.size_distribution[0]",
            "the first fraction must be 0 (nothing finer)",
        );
    }
    if (points[points.len() - 1][1] - 1.0).abs() > 1e-9 {
        c.err(
            format!("pour.size_distribution[{}]", points.len() - 1),
            "the last fraction must be 1",
        );
    }
}

/// Initial particles may touch but not overlap (a cell hash keeps this O(N)).
fn check_overlaps(c: &mut Checker) {
    let ps = &c.scene.particles;
    let dmax = ps.iter().map(|p| p.diameter).fold(0.0, f64::max);
    if dmax <= 0.0 {
        return;
    }
    let key = |x: &V3| [0, 1, 2].map(|k| (x[k] / dmax).floor() as i64);
    let mut grid: HashMap<[i64; 3], Vec<usize>> = HashMap::new();
    for (k, p) in ps.iter().enumerate() {
        grid.entry(key(&p.position)).or_default().push(k);
    }
    let mut found = Vec::new();
    for (a, p) in ps.iter().enumerate() {
        let [x, y, z] = key(&p.position);
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    for &b in grid.get(&[x + dx, y + dy, z + dz]).into_iter().flatten() {
                        if b <= a {
                            continue;
                        }
                        let q = &ps[b];
                        let d2: f64 = (0..3)
                            .map(|k| (p.position[k] - q.position[k]).powi(2))
                            .sum();
                        let rs = 0.5 * (p.diameter + q.diameter);
                        // Touching within round-off is allowed.
                        if d2.sqrt() < rs * (1.0 - 1e-9) {
                            found.push((a, b, rs - d2.sqrt()));
                        }
                    }
                }
            }
        }
    }
    found.sort_by_key(|f| (f.0, f.1));
    for (a, b, ov) in found.into_iter().take(10) {
        c.err(
            format!("particles[{b}].position"),
            format!(
                "particle {} overlaps particle {} by {:.3e} m; initial particles must not overlap",
                ps[b].id, ps[a].id, ov
            ),
        );
    }
}

fn check_fluid(c: &mut Checker, ids: &HashSet<u64>) {
    let scene = c.scene;
    let Some(f) = &scene.fluid else {
        if scene.coupling.is_some() {
            c.err(
                "coupling",
                "needs a 'fluid' to couple to; remove 'coupling' for a dry scene",
            );
        }
        if let Some(Analysis::Settling { .. } | Analysis::Consolidation { .. }) = &scene.analysis {
            c.err(
                "analysis",
                "settling and consolidation analyses need a 'fluid'",
            );
        }
        return;
    };
    for (k, n) in f.cells.iter().enumerate() {
        if *n == 0 {
            c.err(format!("fluid.cells[{k}]"), "must be at least 1");
        }
    }
    let total = f.cells.iter().map(|&n| n as u128).product::<u128>();
    if total > 50_000_000 {
        c.err(
            "fluid.cells",
            format!("{total} cells is more than this solver is meant for (50 million)"),
        );
    }
    for (name, ph) in [("water", &f.phases.water), ("air", &f.phases.air)] {
        if let Some(ph) = ph {
            c.positive(&format!("fluid.phases.{name}.density"), ph.density);
            c.positive(&format!("fluid.phases.{name}.viscosity"), ph.viscosity);
        }
    }
    let two = f.phases.water.is_some() && f.phases.air.is_some();
    if f.phases.water.is_none() && f.phases.air.is_none() {
        c.err("fluid.phases", "needs 'water', 'air' or both");
    }
    match (two, f.water_level) {
        (true, None) => c.err(
            "fluid.water_level",
            "is needed with two phases (water below it, air above)",
        ),
        (false, Some(_)) => c.err(
            "fluid.water_level",
            "only applies with both phases; remove it, or add the other phase",
        ),
        (true, Some(z)) => {
            if !z.is_finite() {
                c.err("fluid.water_level", "must be a number");
            }
            if scene.gravity[0] != 0.0 || scene.gravity[1] != 0.0 {
                c.err(
                    "fluid.water_level",
                    "is a height along z: two-phase scenes need gravity along z",
                );
            }
        }
        _ => {}
    }
    for (k, pr) in f.probes.iter().enumerate() {
        c.name(&format!("fluid.probes[{k}].name"), &pr.name, Kind::Label);
        if !c.inside_domain(&pr.position) {
            c.err(
                format!("fluid.probes[{k}].position"),
                format!(
                    "{:?} must be inside the domain {:?}..{:?}",
                    pr.position, scene.domain.min, scene.domain.max
                ),
            );
        }
    }
    let mut names = HashSet::new();
    for (k, pr) in f.probes.iter().enumerate() {
        if !names.insert(pr.name.as_str()) {
            c.err(
                format!("fluid.probes[{k}].name"),
                format!("{} is used by another probe", names::quoted(&pr.name)),
            );
        }
    }
    if !(f.pressure_tolerance > 0.0 && f.pressure_tolerance < 1e-2) {
        c.err(
            "fluid.pressure_tolerance",
            format!("must be in (0, 0.01) (got {})", f.pressure_tolerance),
        );
    }
    if !(f.max_courant > 0.0 && f.max_courant <= 1.0) {
        c.err(
            "fluid.max_courant",
            format!(
                "must be in (0, 1]: the water fraction stays bounded only below 1 (got {})",
                f.max_courant
            ),
        );
    }
    if !(0.0..=1.0).contains(&f.interface_compression) {
        c.err(
            "fluid.interface_compression",
            format!("must be between 0 and 1 (got {})", f.interface_compression),
        );
    }
    let faces = f.boundaries.faces();
    if faces.iter().all(|b| *b == BoundaryName::Open) {
        c.err(
            "fluid.boundaries",
            "at least one face must be a wall or slip",
        );
    }
    let cp = scene.coupling.clone().unwrap_or_default();
    if cp.interval == 0 {
        c.err("coupling.interval", "must be at least 1 DEM step");
    }
    if !(cp.void_fraction_min > 0.0 && cp.void_fraction_min < 1.0) {
        c.err(
            "coupling.void_fraction_min",
            format!("must be between 0 and 1 (got {})", cp.void_fraction_min),
        );
    }
    match &scene.analysis {
        Some(Analysis::Settling { particle } | Analysis::Impact { particle })
            if !ids.contains(particle) =>
        {
            c.err(
                "analysis.particle",
                format!("no particle has id {particle}"),
            );
        }
        Some(Analysis::Consolidation {
            particle,
            surcharge,
        }) => {
            if !ids.contains(particle) {
                c.err(
                    "analysis.particle",
                    format!("no particle has id {particle}"),
                );
            }
            c.positive("analysis.surcharge", *surcharge);
            if !scene.loads.iter().any(|l| l.particle == *particle) {
                c.err(
                    "analysis.particle",
                    format!("particle {particle} carries no load; add one to 'loads' (the surcharge times the column's cross-section)"),
                );
            }
        }
        _ => {}
    }
}
