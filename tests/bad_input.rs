//! Bad input, table-driven: each case is refused with exit 1, a message naming the field (or
//! the file, with line and column for JSON that does not parse or does not fit the scene
//! format) and what would be valid, and no panic. No case gets past validation: the table
//! runs in about a second.

mod common;

use std::path::{Path, PathBuf};

use common::*;
use serde_json::{json, Value};

fn good() -> Value {
    json!({
        "name": "good",
        "gravity": [0, 0, -9.81],
        "domain": {"min": [0, 0, 0], "max": [0.02, 0.02, 0.05]},
        "time": {"dt": 1e-5, "end": 0.01, "output_interval": 0.005},
        "materials": {"sand": material(2650.0, 5e6, 0.3, 0.5, 0.5, 0.0)},
        "contact": {"model": "hertz"},
        "walls": [{"type": "domain", "material": "sand"}],
        "particles": [
            {"id": 1, "position": [0.01, 0.01, 0.02], "diameter": 0.001, "material": "sand"},
            {"id": 2, "position": [0.01, 0.01, 0.03], "diameter": 0.001, "material": "sand"}
        ],
        "output": {"vtk": false}
    })
}

fn wet() -> Value {
    let mut s = good();
    s["fluid"] = json!({
        "cells": [10, 10, 25],
        "phases": {"water": {"density": 998.2, "viscosity": 1e-3}, "air": {"density": 1.2, "viscosity": 1.8e-5}},
        "water_level": 0.025
    });
    s["coupling"] = json!({"interval": 20});
    s
}

fn with(mut s: Value, path: &str, x: Value) -> Value {
    let mut cur = &mut s;
    let parts: Vec<&str> = path.split('.').collect();
    for p in &parts[..parts.len() - 1] {
        cur = match p.parse::<usize>() {
            Ok(i) => &mut cur[i],
            Err(_) => &mut cur[*p],
        };
    }
    let last = parts[parts.len() - 1];
    match last.parse::<usize>() {
        Ok(i) => cur[i] = x,
        Err(_) => cur[last] = x,
    }
    s
}

fn push_wall(mut s: Value, w: Value) -> Value {
    s["walls"].as_array_mut().unwrap().push(w);
    s
}

/// A bad scene: `bridge run` and `bridge check` must both refuse it.
struct SceneCase {
    what: &'static str,
    scene: Value,
    needles: &'static [&'static str],
}

fn scene_cases() -> Vec<SceneCase> {
    let cyl = |x: f64| {
        let s = push_wall(
            good(),
            json!({"type": "cylinder", "center": [0.01, 0.01, 0], "radius": 0.008, "height": 0.05, "material": "sand"}),
        );
        with(s, "particles.0.position", json!([x, 0.01, 0.02]))
    };
    let c = |what, scene, needles| SceneCase {
        what,
        scene,
        needles,
    };
    vec![
        c(
            "particle cutting a cylinder wall from inside",
            cyl(0.0177),
            &[
                "particles[0].position",
                "walls[1] (cylinder)",
                "further from the wall",
            ],
        ),
        c(
            "particle centred on a cylinder wall",
            cyl(0.018),
            &[
                "particles[0].position",
                "walls[1] (cylinder)",
                "less than its radius",
            ],
        ),
        c(
            "particle cutting the domain floor",
            with(good(), "particles.0.position", json!([0.01, 0.01, 0.0003])),
            &["particles[0].position", "walls[0] (domain)", "radius"],
        ),
        c(
            "particle cutting a plane",
            push_wall(
                good(),
                json!({"type": "plane", "point": [0, 0, 0.0198], "normal": [0, 0, 1], "material": "sand"}),
            ),
            &["particles[0].position", "walls[1] (plane)", "further"],
        ),
        c(
            "particle behind a one-sided plane",
            push_wall(
                good(),
                json!({"type": "plane", "point": [0, 0, 0.025], "normal": [0, 0, 1], "material": "sand"}),
            ),
            &[
                "particles[0].position",
                "behind walls[1] (plane)",
                "side the normal points to",
            ],
        ),
        c(
            "particle cutting a cone",
            with(
                push_wall(
                    good(),
                    json!({"type": "cone", "center": [0.01, 0.01, 0.01], "radius_bottom": 0.0003, "radius_top": 0.006, "height": 0.02, "material": "sand"}),
                ),
                "particles.0.position",
                json!([0.01315, 0.01, 0.02]),
            ),
            &["particles[0].position", "walls[1] (cone)"],
        ),
        c(
            "particle cutting a disc",
            push_wall(
                good(),
                json!({"type": "disc", "center": [0.01, 0.01, 0.0302], "normal": [0, 0, 1], "radius": 0.005, "material": "sand"}),
            ),
            &["particles[1].position", "walls[1] (disc)"],
        ),
        c(
            "diameter in mm given as metres",
            with(
                with(good(), "domain.max", json!([0.01, 0.01, 0.01])),
                "particles",
                json!([{"id": 1, "position": [0.005, 0.005, 0.005], "diameter": 2, "material": "sand"}]),
            ),
            &[
                "particles[0].diameter",
                "units? a diameter of 2 m in a 0.01 m domain",
            ],
        ),
        c(
            "a particle wider than the domain",
            with(good(), "particles.0.diameter", json!(0.025)),
            &[
                "particles[0].diameter",
                "larger than the domain",
                "at most 0.02",
            ],
        ),
        c(
            "pour diameter in mm",
            with(
                good(),
                "pour",
                json!({"region": {"type": "box", "min": [0, 0, 0.04], "max": [0.02, 0.02, 0.05]},
                       "count": 10, "rate": 100, "material": "sand", "diameter": 2}),
            ),
            &["pour.diameter", "units?"],
        ),
        c(
            "a pour that cannot fit the closed box",
            with(
                good(),
                "pour",
                json!({"region": {"type": "box", "min": [0, 0, 0.04], "max": [0.02, 0.02, 0.05]},
                       "count": 100000, "rate": 1e6, "material": "sand", "diameter": 0.001}),
            ),
            &["pour.count", "random close packing", "at most 24444 fit"],
        ),
        c(
            "pour region outside the domain",
            with(
                good(),
                "pour",
                json!({"region": {"type": "box", "min": [0, 0, 0.04], "max": [0.02, 0.02, 0.06]},
                       "count": 10, "rate": 100, "material": "sand", "diameter": 0.001}),
            ),
            &[
                "pour.region",
                "must lie inside the domain [0.0, 0.0, 0.0]..[0.02, 0.02, 0.05]",
            ],
        ),
        c(
            "pour region narrower than its particles",
            with(
                good(),
                "pour",
                json!({"region": {"type": "box", "min": [0, 0, 0.04], "max": [0.0005, 0.02, 0.05]},
                       "count": 10, "rate": 100, "material": "sand", "diameter": 0.001}),
            ),
            &["pour.region.max[0]", "narrower than the largest particle"],
        ),
        c(
            "density in g/cm^3",
            with(good(), "materials.sand.density", json!(2.65)),
            &["materials.sand.density", "units?", "2650"],
        ),
        c(
            "Young's modulus in GPa",
            with(good(), "materials.sand.youngs_modulus", json!(70)),
            &["materials.sand.youngs_modulus", "units?", "7e10"],
        ),
        c(
            "gravity in mm/s^2",
            with(good(), "gravity", json!([0, 0, -9810])),
            &["gravity", "units?", "9.81"],
        ),
        c(
            "water density in g/cm^3",
            with(wet(), "fluid.phases.water.density", json!(1.0)),
            &["fluid.phases.water.density", "units?", "998.2"],
        ),
        c(
            "water level above the domain",
            with(wet(), "fluid.water_level", json!(0.08)),
            &["fluid.water_level", "above the domain", "between them"],
        ),
        c(
            "water level below the domain",
            with(wet(), "fluid.water_level", json!(-0.01)),
            &["fluid.water_level", "below the domain"],
        ),
        c(
            "probe outside the domain",
            with(
                wet(),
                "fluid.probes",
                json!([{"name": "p", "position": [0.01, 0.01, 0.2]}]),
            ),
            &[
                "fluid.probes[0].position",
                "inside the domain [0.0, 0.0, 0.0]..[0.02, 0.02, 0.05]",
            ],
        ),
        c(
            "cells smaller than a particle with the centre method",
            with(
                with(wet(), "fluid.cells", json!([40, 40, 100])),
                "coupling.void_fraction",
                json!("centre"),
            ),
            &["fluid.cells", "larger than a cell", "\"divided\""],
        ),
        c(
            "water level with one phase",
            with(
                wet(),
                "fluid.phases",
                json!({"water": {"density": 998.2, "viscosity": 1e-3}}),
            ),
            &["fluid.water_level", "only applies with both phases"],
        ),
        c(
            "zero cells",
            with(wet(), "fluid.cells", json!([10, 0, 25])),
            &["fluid.cells[1]", "at least 1"],
        ),
        c(
            "negative viscosity",
            with(wet(), "fluid.phases.air.viscosity", json!(-1.8e-5)),
            &["fluid.phases.air.viscosity", "positive"],
        ),
        c(
            "negative diameter",
            with(good(), "particles.1.diameter", json!(-0.001)),
            &["particles[1].diameter", "positive"],
        ),
        c(
            "output interval shorter than dt",
            with(good(), "time.output_interval", json!(1e-6)),
            &["time.output_interval", "shorter than time.dt"],
        ),
        c(
            "inverted domain",
            with(good(), "domain.min", json!([0, 0, 0.06])),
            &["domain.max[2]", "greater than domain.min[2]"],
        ),
        c(
            "cone with no radius",
            push_wall(
                good(),
                json!({"type": "cone", "center": [0.01, 0.01, 0], "radius_bottom": 0, "radius_top": 0, "height": 0.01, "material": "sand"}),
            ),
            &["walls[1].radius_top", "non-zero radius"],
        ),
        c(
            "wall of an unknown material",
            with(good(), "walls.0.material", json!("steel")),
            &["walls[0].material", "unknown material 'steel'"],
        ),
        c(
            "a number given as text",
            with(good(), "time.dt", json!("1e-5")),
            &["time.dt", "expected f64"],
        ),
    ]
}

struct Refused {
    code: i32,
    stderr: String,
}

fn bridge_in(dir: &Path, args: &[String]) -> Refused {
    let out = bridge().current_dir(dir).args(args).output().unwrap();
    Refused {
        code: out.status.code().unwrap_or(-1),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

fn assert_refused(what: &str, r: &Refused, needles: &[&str]) -> Vec<String> {
    let mut problems = Vec::new();
    if r.code != 1 {
        problems.push(format!("{what}: exit {} (want 1): {}", r.code, r.stderr));
    }
    if r.stderr.contains("panicked") {
        problems.push(format!("{what}: panicked: {}", r.stderr));
    }
    for n in needles {
        if !r.stderr.contains(n) {
            problems.push(format!("{what}: message lacks '{n}': {}", r.stderr));
        }
    }
    problems
}

fn s(p: &Path) -> String {
    p.display().to_string()
}

#[test]
fn bad_scenes_are_refused_by_run_and_check() {
    let dir = tempfile::tempdir().unwrap();
    let cases = scene_cases();
    assert!(cases.len() >= 30, "{} scene cases", cases.len());
    let mut problems = Vec::new();
    for (k, c) in cases.iter().enumerate() {
        let path = dir.path().join(format!("scene{k}.json"));
        std::fs::write(&path, serde_json::to_string_pretty(&c.scene).unwrap()).unwrap();
        let out = dir.path().join(format!("out{k}"));
        let run = bridge_in(
            dir.path(),
            &["run".into(), s(&path), "--out".into(), s(&out)],
        );
        problems.extend(assert_refused(&format!("run: {}", c.what), &run, c.needles));
        assert!(
            !out.join("summary.json").exists(),
            "{}: a run started",
            c.what
        );
        let check = bridge_in(dir.path(), &["check".into(), s(&path)]);
        problems.extend(assert_refused(
            &format!("check: {}", c.what),
            &check,
            c.needles,
        ));
    }
    assert!(problems.is_empty(), "{}", problems.join("\n\n"));
}

/// A command and what its refusal must say, with the files it needs made in `dir`.
type FileCase = (&'static str, Vec<String>, &'static [&'static str]);

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    if let Some(parent) = p.parent() {
        std::fs::create_dir_all(parent).unwrap();
    }
    std::fs::write(&p, text).unwrap();
    p
}

fn file_cases(dir: &Path) -> Vec<FileCase> {
    let scene = write(dir, "good.json", &good().to_string());
    let pretty = serde_json::to_string_pretty(&good()).unwrap();
    let truncated = write(dir, "truncated.json", &pretty[..pretty.len() / 2]);
    let typed_text =
        serde_json::to_string_pretty(&with(good(), "time.dt", json!("small"))).unwrap();
    let typed = write(dir, "typed.json", &typed_text);
    // serde_json stops after the value: the line of "small", 1-based.
    let typed_line = 1 + typed_text
        .lines()
        .position(|l| l.contains("\"small\""))
        .unwrap();
    let typed_at: &'static str = Box::leak(format!("at line {typed_line} column").into_boxed_str());
    let empty = write(dir, "empty.json", "");
    let foreign = write(dir, "foreign.txt", "this is not a bridge file\n");
    let fake_mcap = write(dir, "fake.mcap", "\u{89}MCAP0\r\nnot really");
    // A run folder whose files are cut off or foreign.
    let broken_run = dir.join("broken-run");
    write(&broken_run, "summary.json", "{\"scene\": \"good\", \"sta");
    write(&broken_run, "scene.json", &pretty[..40]);
    let foreign_run = dir.join("foreign-run");
    write(&foreign_run, "summary.json", "[1, 2, 3]");
    write(&foreign_run, "particles_final.csv", "a,b\n1,2\n");
    write(&foreign_run, "contacts_final.csv", "garbage");
    write(&foreign_run, "scene.json", &good().to_string());
    // A sweep folder whose point holds a summary that is not one, or another scene's run.
    let sweep_cut = dir.join("sweep-cut");
    write(
        &sweep_cut.join("runs/native-00-dt_1e-5"),
        "summary.json",
        "{\"status\": \"compl",
    );
    let sweep_foreign = dir.join("sweep-foreign");
    let other = with(good(), "name", json!("other"));
    write(
        &sweep_foreign.join("runs/native-00-dt_1e-5"),
        "summary.json",
        "{\"status\": \"completed\"}",
    );
    write(
        &sweep_foreign.join("runs/native-00-dt_1e-5"),
        "scene.json",
        &other.to_string(),
    );
    let a_file = write(dir, "a-file", "");
    let o = |n: &str| s(&dir.join(n));
    let v = |x: &[&str]| x.iter().map(|a| a.to_string()).collect::<Vec<String>>();
    let run = |file: &Path, extra: &[&str]| {
        let mut a = v(&["run", &s(file), "--out", &o("o-run")]);
        a.extend(v(extra));
        a
    };
    let sweep = |out: &Path| {
        v(&[
            "sweep",
            &s(&scene),
            "--vary",
            "time.dt=1e-5",
            "--resume",
            "--out",
            &s(out),
        ])
    };
    vec![
        (
            "malformed JSON",
            run(&truncated, &[]),
            &["malformed JSON", "line", "column"],
        ),
        (
            "a type error in the file gives its line and column",
            run(&typed, &[]),
            vec!["time.dt", "expected f64", typed_at].leak(),
        ),
        (
            "an empty scene file",
            run(&empty, &[]),
            &["malformed JSON", "line 1"],
        ),
        (
            "a foreign file as scene",
            run(&foreign, &[]),
            &["malformed JSON", "foreign.txt at line 1 column"],
        ),
        (
            "--set of a key that does not exist",
            run(&scene, &["--set", "time.dtt=1e-5"]),
            &["time.dtt", "did you mean 'dt'"],
        ),
        (
            "--set into a material that does not exist",
            run(&scene, &["--set", "materials.gravel.density=2650"]),
            &["materials.gravel"],
        ),
        (
            "--set of a particle index past the end",
            run(&scene, &["--set", "particles.7.diameter=0.001"]),
            &["particles", "7"],
        ),
        (
            "--set with no value",
            run(&scene, &["--set", "time.dt"]),
            &["--set", "PATH=VALUE"],
        ),
        (
            "--out under a file",
            v(&["run", &s(&scene), "--out", &format!("{}/out", s(&a_file))]),
            &["cannot create", "a-file"],
        ),
        (
            "--out in a read-only file system",
            v(&["run", &s(&scene), "--out", "/proc/bridge-out"]),
            &["cannot create", "/proc/bridge-out"],
        ),
        (
            "replay of a foreign file",
            v(&["replay", &s(&foreign), "--out", &o("o-replay1")]),
            &["foreign.txt"],
        ),
        (
            "replay of a truncated recording",
            v(&["replay", &s(&fake_mcap), "--out", &o("o-replay2")]),
            &["fake.mcap"],
        ),
        (
            "replay of a folder with no recording",
            v(&["replay", &s(&broken_run), "--out", &o("o-replay3")]),
            &["run.mcap"],
        ),
        (
            "compare of cut-off runs",
            v(&[
                "compare",
                &s(&broken_run),
                &s(&foreign_run),
                "--out",
                &o("o-cmp1"),
            ]),
            &[
                "broken-run/summary.json",
                "cut off, or not written by bridge",
            ],
        ),
        (
            "compare --analytic of a foreign run",
            v(&[
                "compare",
                &s(&foreign_run),
                "--analytic",
                "--out",
                &o("o-cmp2"),
            ]),
            &["--analytic needs the settling or consolidation analysis"],
        ),
        (
            "analyze sandpile of a foreign run",
            v(&[
                "analyze",
                "sandpile",
                &s(&foreign_run),
                "--out",
                &o("o-an1"),
            ]),
            &["foreign-run", "no `disc` wall"],
        ),
        (
            "analyze sandpile of a cut-off run",
            v(&["analyze", "sandpile", &s(&broken_run), "--out", &o("o-an2")]),
            &["broken-run"],
        ),
        (
            "sweep --resume over a cut-off summary",
            sweep(&sweep_cut),
            &["--resume", "is not a bridge summary", "remove"],
        ),
        (
            "sweep --resume over another scene's run",
            sweep(&sweep_foreign),
            &["--resume", "another scene or other settings", "remove it"],
        ),
        (
            "external mode refuses a fluid step over the Courant limit before the engines start",
            run(
                &write(
                    dir,
                    "courant.json",
                    &with(wet(), "coupling.interval", json!(1000)).to_string(),
                ),
                &["--external"],
            ),
            &[
                "coupling.interval",
                "external mode",
                "Courant",
                "largest safe interval is",
            ],
        ),
    ]
}

#[test]
fn bad_files_and_arguments_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let cases = file_cases(dir.path());
    let mut problems = Vec::new();
    for (what, args, needles) in &cases {
        let r = bridge_in(dir.path(), args);
        problems.extend(assert_refused(what, &r, needles));
    }
    assert!(problems.is_empty(), "{}", problems.join("\n\n"));
    // Nothing was run: no run folder got a summary.
    for o in ["o-run", "o-replay1", "o-replay2", "o-replay3"] {
        assert!(!dir.path().join(o).join("summary.json").exists(), "{o}");
    }
    assert!(scene_cases().len() + cases.len() >= 40);
}
