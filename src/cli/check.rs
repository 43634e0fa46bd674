//! `bridge check SCENE`: validate and print what governs stability.

use clap::Args;

use crate::scene::fluid_stability::FluidReport;
use crate::scene::format::Scene;
use crate::scene::{self, stability};

#[derive(Args, Debug)]
pub struct CheckArgs {
    /// A scene file or built-in name.
    pub scene: String,
    /// Override a scene field by its dotted path (repeatable).
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub sets: Vec<String>,
    /// Also check what external mode makes of the scene: whether LIGGGHTS can take it, and
    /// per wall sent as a mesh its facet count and largest distance from the exact surface.
    #[arg(long)]
    pub external: bool,
    /// Skip the timed probe that estimates the run's wall time.
    #[arg(long)]
    pub no_estimate: bool,
}

pub fn main(a: CheckArgs) -> i32 {
    // Parse first so that a bad dt still gets its full stability table.
    let parsed = scene::parse(&a.scene, &a.sets);
    let (sc, origin) = match parsed {
        Ok(x) => x,
        Err(e) => {
            eprint!("error: {e}");
            return 1;
        }
    };
    // Problems other than the time step come first: the stability table needs sound input.
    let validation = scene::validate::validate(&sc);
    if let Err(e) = &validation {
        if e.0
            .iter()
            .any(|x| x.field != "time.dt" && x.field != "coupling.interval")
        {
            eprint!("error: {e}");
            return 1;
        }
    }
    let report = stability::analyse(&sc);
    print_dem(&sc, &origin, &report);
    if let Some(f) = crate::scene::fluid_stability::analyse(&sc, report.v_max) {
        print_fluid(&sc, &report, &f);
    }
    if a.external && validation.is_ok() {
        if let Err(e) = crate::run::external::accepts::check(&sc) {
            eprint!("error: {e}");
            return 1;
        }
        if let Err(e) = external_walls(&sc) {
            eprintln!("error: {e}");
            return 1;
        }
    }
    if validation.is_ok() {
        for w in super::check_estimate::pour_warnings(&sc) {
            println!("warning: {w}");
        }
        if !a.no_estimate {
            wall_time(&sc, &origin, a.external);
        }
    }
    match validation {
        Ok(()) => {
            println!("OK");
            0
        }
        Err(e) => {
            eprint!("error: {e}");
            1
        }
    }
}

/// The scene, its time step and the DEM limits, overlaps and warnings.
fn print_dem(sc: &Scene, origin: &str, report: &stability::Report) {
    println!("scene: {} ({origin})", sc.name);
    println!(
        "particles: {} initial{}; walls: {}; contact: {:?}",
        sc.particles.len(),
        sc.pour
            .as_ref()
            .map(|p| format!(", {} poured at {} /s", p.count, p.rate))
            .unwrap_or_default(),
        sc.walls.len(),
        sc.contact.model
    );
    println!("time step dt = {:.3e} s", report.dt);
    println!("fastest expected impact: {:.3} m/s", report.v_max);
    for l in &report.limits {
        println!(
            "  {:<70} {:.3e} s  dt/t = {:.3}  (safe dt <= {:.3e} s)",
            l.name,
            l.time,
            report.dt / l.time,
            l.dt_max
        );
    }
    for (what, ov, ratio) in &report.overlaps {
        println!(
            "  expected overlap, {:<55} {:.3e} m = {:.2}% of the radius",
            what,
            ov,
            100.0 * ratio
        );
    }
    println!(
        "largest safe dt: {:.3e} s",
        crate::scene::stability::shown_safe(report.dt_safe())
    );
    for w in &report.warnings {
        println!("warning: {w}");
    }
}

/// The fluid: cells, phases, the fluid step's Courant and viscous numbers, sub-steps, the
/// particle relaxation time, cell size, void fraction and free surface.
fn print_fluid(sc: &Scene, report: &stability::Report, f: &FluidReport) {
    let cp = sc.coupling.clone().unwrap_or_default();
    let fl = sc.fluid.as_ref().expect("fluid");
    println!(
        "fluid: {}x{}x{} cells, {}; coupling every {} DEM steps: fluid step {:.3e} s",
        fl.cells[0],
        fl.cells[1],
        fl.cells[2],
        match (&fl.phases.water, &fl.phases.air) {
            (Some(_), Some(_)) => "water and air (VOF)",
            (Some(_), None) => "water",
            _ => "air",
        },
        cp.interval,
        f.fluid_dt
    );
    println!(
        "  Courant number at {:.3} m/s: {:.3} (native: sub-steps of at most fluid.max_courant = {}; external: at most 1)",
        report.v_max, f.courant, fl.max_courant
    );
    println!(
        "  viscous number nu dt_f sum 1/h^2: {:.3} (native: sub-steps of at most 0.5; external: implicit, no limit)",
        f.viscous_number
    );
    println!(
        "  native fluid sub-steps per fluid step: about {} (at most {})",
        f.substeps,
        native_solver::cfd::MAX_SUBSTEPS
    );
    if f.relaxation_time.is_finite() {
        println!(
            "  particle relaxation time m/beta: {:.3e} s at the terminal speed {:.4} m/s; fluid step / relaxation time = {:.3} ({} drag{})",
            f.relaxation_time,
            f.terminal_velocity,
            f.fluid_dt / f.relaxation_time,
            match cp.drag_treatment {
                crate::scene::format::DragTreatmentName::Explicit => "explicit",
                _ => "semi-implicit",
            },
            match cp.drag_treatment {
                crate::scene::format::DragTreatmentName::Explicit => ": at most 1",
                _ => ": stable at any ratio",
            }
        );
    }
    println!(
        "  cell size / particle diameter: {:.3}",
        f.cell_over_diameter
    );
    println!(
        "  void fraction: a lone particle makes {:.4} in its cell; a packed bed about 0.36-0.45; floor {}",
        f.lone_particle_void_fraction, cp.void_fraction_min
    );
    if let Some(r) = crate::scene::free_surface::rise(sc) {
        println!(
            "  free surface: the particles that can end up under water ({:.3e} m^3) raise it by up to {:.2} mm, to {:.4} m; headroom to the {} top {:.2} mm, needed {:.2} mm (rise + one cell)",
            r.displaced,
            1e3 * r.rise,
            r.level,
            if r.top_open { "open" } else { "closed" },
            1e3 * r.headroom,
            1e3 * r.needed
        );
    }
    for w in &f.warnings {
        println!("warning: {w}");
    }
}

/// Prints the estimated wall time of the run in the mode asked for (a warning past a day).
fn wall_time(sc: &crate::scene::format::Scene, origin: &str, external: bool) {
    use super::check_estimate::{self as ce, human};
    let engines = if external {
        match crate::run::external::engines(sc, Default::default()) {
            Ok(e) => Some(e),
            Err(hint) => {
                println!("wall time: not estimated, external mode cannot start: {hint}");
                return;
            }
        }
    } else {
        None
    };
    let mode = if external { "external" } else { "native" };
    match ce::estimate(sc, origin, engines.as_ref()) {
        Ok(e) => {
            let pour = if e.count_scale != 1.0 {
                format!(
                    ", times {:.2} for the pour's growing particle count",
                    e.count_scale
                )
            } else {
                String::new()
            };
            println!(
                "estimated wall time ({mode}, this machine at its present load, {} thread(s), default outputs): {} to time.end = {} s ({} DEM steps at {:.3e} s each{pour}, start-up {:.2} s); from timed probes up to {} steps ({:.2} s), {:.1} s of probing",
                rayon::current_num_threads(),
                human(e.predicted),
                sc.time.end,
                e.total_steps,
                e.per_step,
                e.start_up,
                e.probe_steps,
                e.probe_wall,
                e.probing
            );
            if e.predicted > ce::LONG_RUN {
                println!(
                    "warning: the run is predicted to take {} ({:.3e} s, more than a day): {} steps at {:.3e} s each; a larger time.dt (`largest safe dt` above), fewer cells, a larger coupling.interval or a shorter time.end cut it",
                    human(e.predicted),
                    e.predicted,
                    e.total_steps,
                    e.per_step * e.count_scale
                );
            }
        }
        Err(err) => println!("warning: wall time not estimated: {err}"),
    }
}

use crate::run::external::{input, wall_mesh};

/// How external mode sends each wall to LIGGGHTS; Err where it cannot run the scene.
fn external_walls(sc: &crate::scene::format::Scene) -> Result<(), input::InputError> {
    input::build(sc)?;
    let meshes = wall_mesh::build(sc)?;
    let r_min = wall_mesh::smallest_radius(sc);
    println!(
        "external mode: {} of {} walls go to LIGGGHTS as triangle meshes, N segments round with N the smallest count (at least {}) that keeps the mesh within {}% of the smallest particle radius{} of the exact surface; the others are exact LIGGGHTS primitives",
        meshes.len(),
        sc.walls.len(),
        wall_mesh::MIN_SEGMENTS,
        100.0 * wall_mesh::ERROR_FRACTION,
        r_min.map(|r| format!(" ({r:.3e} m)")).unwrap_or_default()
    );
    for (k, w) in sc.walls.iter().enumerate() {
        let Some(m) = meshes.iter().find(|m| m.source == k) else {
            let what = match w {
                crate::scene::format::WallSpec::Domain { .. } => "six planes",
                _ => "plane",
            };
            println!("  walls[{k}] {}: exact primitive ({what})", kind(w));
            continue;
        };
        let dev = crate::run::external::mesh_deviation::deviation(m);
        let round = if m.segments > 0 {
            let rows = if m.rows == 1 { "row" } else { "rows" };
            format!(" ({} round, {} {rows})", m.segments, m.rows)
        } else {
            " (its polygon in the domain)".into()
        };
        let rel = r_min
            .map(|r| format!(" = {:.3}% of the smallest particle radius", 100.0 * dev / r))
            .unwrap_or_default();
        println!(
            "  walls[{k}] {}: mesh of {} facets{round}; largest distance to the exact surface {dev:.3e} m{rel}",
            m.kind,
            m.triangles.len()
        );
        if let Some(r) = r_min {
            if dev > wall_mesh::ERROR_FRACTION * r * (1.0 + 1e-9) {
                println!(
                    "warning: walls[{k}]: the mesh is capped at {} segments round; its distance to the exact surface exceeds {}% of the smallest particle radius",
                    wall_mesh::MAX_SEGMENTS,
                    100.0 * wall_mesh::ERROR_FRACTION
                );
            }
        }
    }
    Ok(())
}

fn kind(w: &crate::scene::format::WallSpec) -> &'static str {
    use crate::scene::format::WallSpec::*;
    match w {
        Plane { .. } => "plane",
        Domain { .. } => "domain",
        Cylinder { .. } => "cylinder",
        Cone { .. } => "cone",
        Disc { .. } => "disc",
        Ring { .. } => "ring",
    }
}
