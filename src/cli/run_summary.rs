//! The plain summary `bridge run` prints on stdout at the end of a completed run: what ran
//! (the modules in words), the key results of the scene's analysis against their
//! references with the error, where the outputs are, and the next commands to try.

use std::fmt::Write as _;
use std::path::Path;

use serde_json::{Map, Value};

use crate::output::summary::Summary;
use crate::scene::Scene;

/// The whole text, lines ending in '\n'.
pub fn text(s: &Summary, scene: &Scene, out: &Path) -> String {
    let mut t = String::new();
    let _ = writeln!(
        t,
        "{} ({}): completed {} DEM steps{} ({:.4} s simulated) in {:.1} s; {} particles at the end, {} removed",
        s.scene,
        s.mode,
        s.dem_steps,
        if s.cfd_steps > 0 {
            format!(", {} fluid steps", s.cfd_steps)
        } else {
            String::new()
        },
        s.simulated_time,
        s.wall_seconds,
        s.particles,
        s.removed,
    );
    t.push_str("\nWhat ran:\n");
    for line in modules(&s.modules, scene) {
        let _ = writeln!(t, "  {line}");
    }
    let results = results(&s.metrics);
    if !results.is_empty() {
        t.push_str("\nResults against their references:\n");
        for r in results {
            let _ = writeln!(t, "  {r}");
        }
    }
    let d = out.display();
    let _ = write!(
        t,
        "\nOutputs in {d}/: summary.json (all figures), trace.csv, energy.csv, particles_final.csv"
    );
    if s.cfd_steps > 0 {
        t.push_str(", fluid.csv, probes.csv");
    }
    if out.join("run.mcap").exists() {
        t.push_str(", run.mcap");
    }
    if out.join("vtk").exists() {
        t.push_str(", vtk/");
    }
    t.push_str("\n\nNext:\n");
    if scene.analysis.is_some() {
        let _ = writeln!(
            t,
            "  bridge compare {d} --analytic --out {d}-report    # plots against the references: report.html"
        );
    }
    if out.join("vtk/particles.pvd").exists() {
        let fluid = if out.join("vtk/fluid.pvd").exists() {
            format!(" {d}/vtk/fluid.pvd")
        } else {
            String::new()
        };
        let _ = writeln!(
            t,
            "  paraview {d}/vtk/particles.pvd{fluid}    # the particles (and fluid) over time"
        );
    }
    if out.join("run.mcap").exists() {
        let _ = writeln!(
            t,
            "  open {d}/run.mcap in Foxglove (https://app.foxglove.dev, Open local file)    # 3D particles, plots"
        );
    }
    t.push_str(
        "  bridge scenes    # the other built-in scenes; README.md has a five-minute tour\n",
    );
    t
}

/// The modules of summary.json in words, one line per part.
fn modules(m: &[String], scene: &Scene) -> Vec<String> {
    let value = |prefix: &str| {
        m.iter()
            .find_map(|x| x.strip_prefix(prefix))
            .map(|v| v.replace('_', " "))
    };
    let has = |name: &str| m.iter().any(|x| x == name);
    let mut lines = Vec::new();
    let engine = if has("engine:liggghts") {
        " (LIGGGHTS)"
    } else {
        ""
    };
    let n = scene.particles.len();
    let mut dem = format!(
        "DEM{engine}: {n} particle{}, {} contacts",
        if n == 1 { "" } else { "s" },
        value("contact:").unwrap_or_else(|| "?".into())
    );
    if let Some(r) = value("rolling:") {
        let _ = write!(dem, ", {r} rolling resistance");
    }
    if has("walls") {
        dem.push_str(", walls");
    }
    if has("insertion:pour") {
        dem.push_str(", pouring");
    }
    lines.push(dem);
    if let Some(f) = &scene.fluid {
        let c = f.cells;
        let vof = if has("vof:fct") {
            "air over water (VOF)"
        } else {
            "one phase"
        };
        let engine = if m.iter().any(|x| x.starts_with("engine:openfoam")) {
            " (OpenFOAM bridgeInterFoam)"
        } else {
            ""
        };
        lines.push(format!(
            "fluid{engine}: locally averaged Navier-Stokes, {vof}, {} x {} x {} cells",
            c[0], c[1], c[2]
        ));
        let mut cpl = format!(
            "coupling: {} void fraction, {} drag",
            value("void_fraction:").unwrap_or_else(|| "?".into()),
            value("drag:").map(drag_name).unwrap_or_else(|| "?".into()),
        );
        if has("buoyancy") {
            cpl.push_str(", buoyancy");
        }
        let way = if has("one_way") { "one-way" } else { "two-way" };
        if let Some(c) = &scene.coupling {
            let _ = write!(cpl, ", {way} every {} DEM steps", c.interval);
        }
        lines.push(cpl);
    } else {
        lines.push("no fluid (a dry scene)".into());
    }
    lines
}

fn drag_name(d: String) -> String {
    match d.as_str() {
        "di felice 1994" => "Di Felice (1994)".into(),
        "schiller naumann 1933" => "Schiller-Naumann (1933)".into(),
        _ => d,
    }
}

/// One line per key result that has a reference: name, value, reference, error.
fn results(m: &Map<String, Value>) -> Vec<String> {
    // (metric, its reference, words, unit, what the reference is)
    const PAIRS: &[(&str, &str, &str, &str, &str)] = &[
        (
            "water_entry_time",
            "water_entry_time_reference",
            "water entry time",
            "s",
            "lone particle, same drag law",
        ),
        (
            "terminal_velocity",
            "terminal_velocity_reference",
            "terminal velocity",
            "m/s",
            "lone particle, same drag law and void fraction",
        ),
        (
            "impact_velocity",
            "impact_velocity_reference",
            "impact speed",
            "m/s",
            "free fall",
        ),
        (
            "restitution",
            "restitution_reference",
            "restitution",
            "",
            "the scene's e",
        ),
        (
            "final_settlement",
            "settlement_reference",
            "settlement under the load",
            "m",
            "n F / k_n",
        ),
    ];
    let num = |k: &str| m.get(k).and_then(Value::as_f64);
    let mut out = Vec::new();
    for (k, r, words, unit, what) in PAIRS {
        if let (Some(v), Some(rv)) = (num(k), num(r)) {
            let err = if rv != 0.0 {
                let pct = (v / rv - 1.0) * 100.0;
                if pct != 0.0 && pct.abs() < 0.01 {
                    format!("{pct:+.1e}%")
                } else {
                    format!("{pct:+.2}%")
                }
            } else {
                "n/a".into()
            };
            let (v, rv) = (crate::report::fmt(v), crate::report::fmt(rv));
            out.push(format!(
                "{words:<26} {v:<11} {unit:<4} reference {rv:<11} ({what}): error {err}"
            ));
        }
    }
    if let Some(rms) = num("terzaghi_rms") {
        out.push(format!(
            "{:<26} RMS of U - U_Terzaghi over 0 <= Tv <= 2: {rms:.4}",
            "degree of consolidation"
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn a_result_and_its_reference_give_the_relative_error() {
        let m = json!({"terminal_velocity": 0.171, "terminal_velocity_reference": 0.164})
            .as_object()
            .unwrap()
            .clone();
        let r = results(&m);
        assert_eq!(r.len(), 1);
        // 0.171 / 0.164 - 1 = 4.27%.
        assert!(r[0].contains("+4.27%"), "{}", r[0]);
    }

    #[test]
    fn a_metric_without_its_reference_is_left_out() {
        let m = json!({"terminal_velocity": 0.171})
            .as_object()
            .unwrap()
            .clone();
        assert!(results(&m).is_empty());
    }
}
