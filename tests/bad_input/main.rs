//! Bad input, table-driven: each case is refused with exit 1, a message naming the field (or
//! the file, with line and column for JSON that does not parse or does not fit the scene
//! format) and what would be valid, and no panic. One file per kind: [`geometry`],
//! [`units`] (values and units), [`fluid`], [`files`] (given to replay, compare, analyze and
//! sweep --resume) and [`cli`] (arguments, output folders, a disk that fills during a run).
//! Only the last gets past validation; the whole binary runs in a few seconds.

#[path = "../common/mod.rs"]
mod common;

mod cli;
mod files;
mod fluid;
mod geometry;
mod units;

use std::path::{Path, PathBuf};

use common::*;
use serde_json::{json, Value};

pub fn good() -> Value {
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

pub fn wet() -> Value {
    let mut s = good();
    s["fluid"] = json!({
        "cells": [10, 10, 25],
        "phases": {"water": {"density": 998.2, "viscosity": 1e-3}, "air": {"density": 1.2, "viscosity": 1.8e-5}},
        "water_level": 0.025
    });
    s["coupling"] = json!({"interval": 20});
    s
}

pub fn with(mut s: Value, path: &str, x: Value) -> Value {
    set_path(&mut s, path, x);
    s
}

pub fn push_wall(mut s: Value, w: Value) -> Value {
    s["walls"].as_array_mut().unwrap().push(w);
    s
}

/// A bad scene: `bridge run` and `bridge check` must both refuse it.
pub struct SceneCase {
    pub what: &'static str,
    pub scene: Value,
    pub needles: &'static [&'static str],
}

/// A case.
pub fn case(what: &'static str, scene: Value, needles: &'static [&'static str]) -> SceneCase {
    SceneCase {
        what,
        scene,
        needles,
    }
}

pub struct Refused {
    pub code: i32,
    pub stderr: String,
}

pub fn bridge_in(dir: &Path, args: &[String]) -> Refused {
    let out = bridge().current_dir(dir).args(args).output().unwrap();
    Refused {
        code: out.status.code().unwrap_or(-1),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

pub fn assert_refused(what: &str, r: &Refused, needles: &[&str]) -> Vec<String> {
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

pub fn s(p: &Path) -> String {
    p.display().to_string()
}

/// Every case refused by `bridge run` (no run started) and by `bridge check`.
pub fn refuse_all(cases: &[SceneCase]) {
    let dir = tempfile::tempdir().unwrap();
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
pub type FileCase = (&'static str, Vec<String>, &'static [&'static str]);

pub fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    if let Some(parent) = p.parent() {
        std::fs::create_dir_all(parent).unwrap();
    }
    std::fs::write(&p, text).unwrap();
    p
}

/// Every command refused with exit 1 and its needles.
pub fn refuse_commands(dir: &Path, cases: &[FileCase]) {
    let mut problems = Vec::new();
    for (what, args, needles) in cases {
        let r = bridge_in(dir, args);
        problems.extend(assert_refused(what, &r, needles));
    }
    assert!(problems.is_empty(), "{}", problems.join("\n\n"));
}

/// `strings` as the owned arguments of a command.
pub fn args(strings: &[&str]) -> Vec<String> {
    strings.iter().map(|a| a.to_string()).collect()
}

#[test]
fn at_least_forty_cases() {
    let dir = tempfile::tempdir().unwrap();
    let n = geometry::cases().len()
        + units::cases().len()
        + fluid::cases().len()
        + files::cases(dir.path()).len()
        + cli::cases(dir.path()).len();
    assert!(n >= 40, "{n} cases");
}
