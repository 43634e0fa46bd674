//! A scene cannot run commands or touch files through bridge (src/scene/names.rs).
//!
//! Every string field of a scene is tried with the strings that would do harm in a LIGGGHTS
//! input (`shell`, a newline ending a comment, `$` variables, quotes), an OpenFOAM dictionary
//! (`#codeStream`, `#include`), a file path (`../`) or a C string (NUL), and a very long one.
//! Each is refused by `bridge run --external` (and `--native` and `bridge check`) with exit 1
//! and an error naming the field, before either engine starts: the run folder is not created
//! and nothing appears in the working folder. Then a scene with marker names runs on both
//! engines, and no generated LIGGGHTS or OpenFOAM file holds any scene string.

mod common;

use std::path::Path;

use common::bridge;
use serde_json::{json, Value};

/// Strings that would do harm if written raw into an engine input, a path or a C string.
const PAYLOADS: &[&str] = &[
    "evil\nshell touch pwned",
    "x # comment",
    "quote\"d",
    "single'q",
    "$HOME",
    "${HOME}",
    "#codeStream",
    "#include \"/etc/passwd\"",
    "../../pwned",
    "a/b",
    "nul\0byte",
    "tab\there",
    "esc\u{1b}[31m",
    "x;touch pwned",
    "`touch pwned`",
];

/// A dry scene and a scene with a fluid, in which the string fields are replaced.
fn base(wet: bool) -> Value {
    let mut s = json!({
        "name": "inject",
        "description": "A scene to try string fields",
        "domain": {"min": [0, 0, 0], "max": [0.01, 0.01, 0.02]},
        "time": {"dt": 1e-5, "end": 0.002, "output_interval": 0.001},
        "materials": {"sand": common::material(2500.0, 5e6, 0.3, 0.5, 0.5, 0.0)},
        "contact": {"model": "hertz"},
        "walls": [{"type": "domain", "material": "sand"}],
        "particles": [{"id": 1, "position": [0.005, 0.005, 0.01], "diameter": 0.001, "material": "sand"}],
        "pour": {"region": {"type": "box", "min": [0.002, 0.002, 0.015], "max": [0.008, 0.008, 0.018]},
                 "count": 2, "rate": 1000, "diameter": 0.001, "material": "sand"},
        "output": {"vtk": false}
    });
    if wet {
        s["fluid"] = json!({
            "cells": [2, 2, 4], "water_level": 0.012,
            "phases": {"water": {"density": 998.2, "viscosity": 0.001},
                       "air": {"density": 1.2, "viscosity": 1.8e-5}},
            "probes": [{"name": "mid", "position": [0.005, 0.005, 0.005]}]
        });
        s["coupling"] = json!({"interval": 50});
    }
    s
}

/// The base scene with string field `field` set to `v`; None when the field is not in it.
fn with_string(field: &str, v: &str) -> Value {
    let mut s = base(field == "fluid.probes[0].name");
    match field {
        "name" => s["name"] = json!(v),
        "description" => s["description"] = json!(v),
        "materials" => {
            // The key, and every reference to it.
            let m = s["materials"]["sand"].clone();
            s["materials"] = json!({ v: m });
            s["walls"][0]["material"] = json!(v);
            s["particles"][0]["material"] = json!(v);
            s["pour"]["material"] = json!(v);
        }
        "walls[0].material" => s["walls"][0]["material"] = json!(v),
        "particles[0].material" => s["particles"][0]["material"] = json!(v),
        "pour.material" => s["pour"]["material"] = json!(v),
        "fluid.probes[0].name" => s["fluid"]["probes"][0]["name"] = json!(v),
        "contact.model" => s["contact"]["model"] = json!(v),
        "walls[0].type" => s["walls"][0]["type"] = json!(v),
        _ => panic!("no field {field}"),
    }
    s
}

const FIELDS: &[&str] = &[
    "name",
    "description",
    "materials",
    "walls[0].material",
    "particles[0].material",
    "pour.material",
    "fluid.probes[0].name",
    "contact.model",
    "walls[0].type",
];

/// Files anywhere under `dir` (relative paths).
fn files_under(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).into_iter().flatten().flatten() {
            let p = e.path();
            let kind = e.file_type().unwrap();
            if kind.is_dir() {
                stack.push(p);
            } else if kind.is_file() {
                // Regular files only: the exchange FIFOs would block a read.
                out.push(p.strip_prefix(dir).unwrap().display().to_string());
            }
        }
    }
    out.sort();
    out
}

/// Runs `args` on the scene in a fresh working folder; asserts a refusal that names `field`
/// and leaves nothing behind but the scene file.
fn assert_refused(scene: &Value, args: &[&str], field: &str, payload: &str) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("scene.json");
    std::fs::write(&path, serde_json::to_string(scene).unwrap()).unwrap();
    let mut c = bridge();
    c.current_dir(dir.path()).args(args).arg(&path);
    if args[0] == "run" {
        c.args(["--out", "out"]);
    }
    let r = c.output().unwrap();
    let err = String::from_utf8_lossy(&r.stderr);
    let what = format!("{args:?} with {field} = {payload:?}");
    assert_eq!(
        r.status.code(),
        Some(1),
        "{what}: exit status; stderr {err}"
    );
    // The error names the field (its first path component, as serde and the checks name it).
    let head = field.split(['.', '[']).next().unwrap();
    assert!(
        err.contains(head),
        "{what}: error does not name {head}: {err}"
    );
    // No control character from the scene reaches the terminal raw.
    assert!(
        !err.contains('\0') && !err.contains('\u{1b}') && !err.contains("\nshell"),
        "{what}: raw control characters in the error: {err:?}"
    );
    assert_eq!(
        files_under(dir.path()),
        vec!["scene.json".to_string()],
        "{what}: files were created"
    );
}

#[test]
fn every_string_field_refuses_every_payload_in_every_command() {
    let long = "a".repeat(100_000);
    let mut payloads: Vec<&str> = PAYLOADS.to_vec();
    payloads.push(&long);
    for field in FIELDS {
        for p in &payloads {
            let scene = with_string(field, p);
            // The description is free text: printable payloads are allowed there (the test
            // below shows it never reaches an engine); control characters and length are not.
            if *field == "description" && !p.chars().any(char::is_control) && p.len() < 4000 {
                continue;
            }
            for args in [
                &["run", "--external"][..],
                &["run", "--native"][..],
                &["check"][..],
            ] {
                assert_refused(&scene, args, field, p);
            }
        }
    }
}

#[test]
fn set_overrides_are_checked_like_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("scene.json");
    std::fs::write(&path, serde_json::to_string(&base(false)).unwrap()).unwrap();
    let r = bridge()
        .current_dir(dir.path())
        .args(["run", "--external"])
        .arg(&path)
        .args(["--out", "out", "--set", "name=x\nshell touch pwned"])
        .output()
        .unwrap();
    assert_eq!(r.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&r.stderr).contains("name:"));
    assert_eq!(files_under(dir.path()), vec!["scene.json".to_string()]);
}

#[test]
#[cfg_attr(
    not(external_engines),
    ignore = "external mode not set up: run `bridge setup external`"
)]
fn no_scene_string_reaches_an_engine_input() {
    let mut s = base(true);
    s["name"] = json!("zqscenemark run.1");
    s["description"] = json!("zqdescmark with #codeStream, $HOME and \"quotes\"");
    let m = s["materials"]["sand"].clone();
    s["materials"] = json!({ "zqmatmark": m });
    s["walls"][0]["material"] = json!("zqmatmark");
    s["particles"][0]["material"] = json!("zqmatmark");
    s["pour"]["material"] = json!("zqmatmark");
    s["fluid"]["probes"][0]["name"] = json!("zqprobemark");
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("scene.json");
    std::fs::write(&path, serde_json::to_string(&s).unwrap()).unwrap();
    let r = bridge()
        .current_dir(dir.path())
        .args(["run", "--external"])
        .arg(&path)
        .args(["--out", "out", "--no-record"])
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let out = dir.path().join("out");
    let mut checked = 0;
    for rel in files_under(&out) {
        if !(rel.starts_with("liggghts/") || rel.starts_with("openfoam/")) {
            continue;
        }
        let bytes = std::fs::read(out.join(&rel)).unwrap();
        let text = String::from_utf8_lossy(&bytes);
        for mark in ["zqscenemark", "zqdescmark", "zqmatmark", "zqprobemark"] {
            assert!(!text.contains(mark), "{rel} holds the scene string {mark}");
        }
        checked += 1;
    }
    // The LIGGGHTS input, its data file, and the OpenFOAM case (system, constant, 0).
    assert!(checked >= 10, "only {checked} engine files were checked");
    // bridge's own outputs keep the names.
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    assert!(summary.contains("zqscenemark run.1"));
    let probes = std::fs::read_to_string(out.join("probes.csv")).unwrap();
    assert!(probes.contains("zqprobemark"));
    let parts = std::fs::read_to_string(out.join("particles_final.csv")).unwrap();
    assert!(parts.contains("zqmatmark"));
    // Only the run folder and the scene are in the working folder.
    let top: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(top.len(), 2, "{top:?}");
}

#[test]
fn default_run_folder_comes_from_the_command_line() {
    let dir = tempfile::tempdir().unwrap();
    let mut s = base(false);
    s["name"] = json!("inner name");
    let path = dir.path().join("my pile.json");
    std::fs::write(&path, serde_json::to_string(&s).unwrap()).unwrap();
    let r = bridge()
        .current_dir(dir.path())
        .arg("run")
        .arg(&path)
        .arg("--no-record")
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let runs: Vec<String> = std::fs::read_dir(dir.path().join("runs"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(runs.len(), 1);
    assert!(runs[0].starts_with("my_pile-"), "{runs:?}");
}
