//! Bad input never panics: each bad scene exits 1 with a message naming the field and the
//! reason; usage errors exit 2.

mod common;
use common::*;
use serde_json::{json, Value};

fn good() -> Value {
    json!({
        "name": "good",
        "gravity": [0, 0, -9.81],
        "domain": {"min": [0, 0, 0], "max": [0.02, 0.01, 0.05]},
        "time": {"dt": 1e-5, "end": 0.01, "output_interval": 0.005},
        "materials": {"sand": material(3000.0, 5e6, 0.45, 0.3, 0.5, 0.0)},
        "contact": {"model": "hertz"},
        "walls": [{"type": "domain", "material": "sand"}],
        "particles": [
            {"id": 1, "position": [0.01, 0.005, 0.02], "diameter": 0.001, "material": "sand"},
            {"id": 2, "position": [0.01, 0.005, 0.03], "diameter": 0.001, "material": "sand"}
        ],
        "output": {"vtk": false}
    })
}

/// Runs `bridge check` and `bridge run` on the scene; both must exit 1 and name `needles`.
fn rejects(scene: &Value, needles: &[&str]) {
    let r = run_scene(scene, &[]);
    let err = r.stderr();
    assert_eq!(r.code(), 1, "run should exit 1, got {}: {err}", r.code());
    assert!(!err.contains("panicked"), "panic: {err}");
    for n in needles {
        assert!(err.contains(n), "message lacks '{n}': {err}");
    }
    let path = r.dir.path().join("scene.json");
    let out = bridge().arg("check").arg(&path).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "check should exit 1: {err}");
    for n in needles {
        assert!(err.contains(n), "check message lacks '{n}': {err}");
    }
}

#[test]
fn the_good_scene_is_good() {
    let r = run_ok(&good(), &[]);
    assert_eq!(r.summary()["status"], json!("completed"));
}

#[test]
fn unknown_key_suggests_the_closest() {
    let mut s = good();
    s["gravty"] = json!([0, 0, -9.81]);
    rejects(&s, &["gravty", "did you mean 'gravity'"]);
    let mut s = good();
    set_path(&mut s, "materials.sand.densty", json!(3000));
    rejects(&s, &["materials.sand", "densty", "did you mean 'density'"]);
    let mut s = good();
    set_path(&mut s, "walls.0.materal", json!("sand"));
    rejects(&s, &["walls[0]", "materal"]);
}

#[test]
fn bad_material_values() {
    for (field, value, needle) in [
        ("density", json!(-1.0), "materials.sand.density"),
        ("poisson_ratio", json!(0.5), "materials.sand.poisson_ratio"),
        ("restitution", json!(0.0), "materials.sand.restitution"),
        ("restitution", json!(1.2), "(0, 1]"),
        ("friction", json!(-0.1), "materials.sand.friction"),
        (
            "youngs_modulus",
            json!("hard"),
            "materials.sand.youngs_modulus",
        ),
    ] {
        let mut s = good();
        set_path(&mut s, &format!("materials.sand.{field}"), value);
        rejects(&s, &[needle]);
    }
}

#[test]
fn particle_outside_the_domain() {
    let mut s = good();
    set_path(&mut s, "particles.1.position", json!([0.01, 0.005, 0.07]));
    rejects(&s, &["particles[1].position", "outside the domain"]);
}

#[test]
fn overlapping_initial_particles() {
    let mut s = good();
    set_path(&mut s, "particles.1.position", json!([0.01, 0.005, 0.0205]));
    rejects(&s, &["particles[1].position", "overlaps particle 1"]);
}

#[test]
fn duplicate_ids_and_unknown_material() {
    let mut s = good();
    set_path(&mut s, "particles.1.id", json!(1));
    rejects(&s, &["particles[1].id", "used twice"]);
    let mut s = good();
    set_path(&mut s, "particles.0.material", json!("snad"));
    rejects(&s, &["particles[0].material", "did you mean 'sand'"]);
}

#[test]
fn dt_above_the_safe_limit_gives_the_safe_value() {
    let mut s = good();
    set_path(&mut s, "time.dt", json!(1e-3));
    rejects(&s, &["time.dt", "largest safe value is"]);
}

#[test]
fn malformed_json_names_the_line() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("broken.json");
    std::fs::write(
        &path,
        "{\n  \"name\": \"x\",\n  \"time\": {\"dt\": 1e-5,,}\n}\n",
    )
    .unwrap();
    let out = bridge()
        .arg("run")
        .arg(&path)
        .arg("--out")
        .arg(dir.path().join("o"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("malformed JSON") && err.contains("line 3"),
        "{err}"
    );
}

#[test]
fn contact_model_errors() {
    let mut s = good();
    set_path(&mut s, "contact.model", json!("hertzz"));
    rejects(&s, &["contact.model", "did you mean 'hertz'"]);
    let mut s = good();
    set_path(&mut s, "contact", json!({"model": "hooke"}));
    rejects(&s, &["contact.normal_stiffness", "hooke model needs"]);
    let mut s = good();
    set_path(&mut s, "contact.normal_stiffness", json!(100));
    rejects(&s, &["contact.normal_stiffness", "only the hooke model"]);
}

#[test]
fn wall_and_domain_errors() {
    let mut s = good();
    set_path(
        &mut s,
        "walls.0",
        json!({"type": "sphere", "material": "sand"}),
    );
    rejects(&s, &["walls[0]", "unknown value 'sphere'"]);
    let mut s = good();
    set_path(
        &mut s,
        "walls.0",
        json!({"type": "disc", "center": [0, 0, 0], "normal": [0, 0, 0], "radius": 0.01, "material": "sand"}),
    );
    rejects(&s, &["walls[0].normal", "non-zero"]);
    let mut s = good();
    set_path(&mut s, "domain.max", json!([0.02, 0.01, -0.05]));
    rejects(&s, &["domain.max[2]"]);
}

#[test]
fn missing_fields_loads_and_pours() {
    let mut s = good();
    s["time"].as_object_mut().unwrap().remove("dt");
    rejects(&s, &["time", "missing field `dt`"]);
    let mut s = good();
    s["loads"] = json!([{"particle": 7, "force": [0, 0, -1]}]);
    rejects(&s, &["loads[0].particle", "no particle has id 7"]);
    let mut s = good();
    s["pour"] = json!({
        "region": {"type": "box", "min": [0.0, 0.0, 0.04], "max": [0.02, 0.01, 0.05]},
        "count": 10, "rate": 100, "material": "sand",
        "size_distribution": [[0.0008, 0.0], [0.001, 0.7]]
    });
    rejects(
        &s,
        &["pour.size_distribution[1]", "last fraction must be 1"],
    );
}

fn wet() -> Value {
    let mut s = good();
    s["fluid"] = json!({
        "cells": [20, 10, 30],
        "phases": {"water": {"density": 998.2, "viscosity": 1e-3}, "air": {"density": 1.2, "viscosity": 1.8e-5}},
        "water_level": 0.025
    });
    s["coupling"] = json!({"interval": 50});
    s
}

#[test]
fn the_wet_scene_is_good() {
    let r = run_ok(&wet(), &[]);
    let m = r.summary()["modules"].clone();
    assert!(m.as_array().unwrap().iter().any(|x| x == "vof:fct"), "{m}");
}

#[test]
fn fluid_errors_name_the_field() {
    let mut s = wet();
    s["fluid"]["phases"]["water"]["viscosity"] = json!(-1.0);
    rejects(&s, &["fluid.phases.water.viscosity", "positive"]);
    let mut s = wet();
    s["fluid"].as_object_mut().unwrap().remove("water_level");
    rejects(&s, &["fluid.water_level", "two phases"]);
    let mut s = wet();
    s["fluid"]["cells"] = json!([20, 0, 30]);
    rejects(&s, &["fluid.cells[1]"]);
    let mut s = wet();
    s["fluid"]["probes"] = json!([{"name": "p", "position": [1, 0, 0]}]);
    rejects(&s, &["fluid.probes[0].position", "inside the domain"]);
    let mut s = wet();
    s["fluid"]["boundaries"] = json!({"zmax": "opne"});
    rejects(&s, &["opne", "open"]);
    let mut s = wet();
    s["coupling"]["void_fraction"] = json!("divide");
    rejects(&s, &["divide", "divided"]);
    let mut s = wet();
    s["coupling"]["interval"] = json!(0);
    rejects(&s, &["coupling.interval"]);
    let mut s = good();
    s["coupling"] = json!({"interval": 10});
    rejects(&s, &["coupling", "needs a 'fluid'"]);
    let mut s = wet();
    s["analysis"] = json!({"type": "settling", "particle": 7});
    rejects(&s, &["analysis.particle", "no particle has id 7"]);
}

#[test]
fn unstable_coupling_gives_the_reason_and_a_safe_interval() {
    // Courant: a 1e-5 s x 1000 fluid step on 1 mm cells at about 1 m/s. The native fluid
    // sub-steps it (check says how many); external mode (OpenFOAM's fixed step) refuses it.
    let mut s = wet();
    s["coupling"]["interval"] = json!(1000);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("scene.json");
    std::fs::write(&path, s.to_string()).unwrap();
    let out = bridge()
        .args(["check", "--no-estimate"])
        .arg(&path)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{text}");
    assert!(text.contains("sub-steps"), "{text}");
    let out = bridge()
        .args(["check", "--external"])
        .arg(&path)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    for n in ["coupling.interval", "Courant", "largest safe interval is"] {
        assert!(err.contains(n), "{err}");
    }
    // Beyond 1000 sub-steps native refuses too.
    s["coupling"]["interval"] = json!(100_000);
    s["time"]["end"] = json!(2.0);
    rejects(
        &s,
        &[
            "coupling.interval",
            "Courant",
            "1000 sub-steps",
            "largest safe interval is",
        ],
    );
    // Explicit drag held longer than the particle relaxation time: a 0.1 mm particle
    // in water relaxes in about 2 ms; a 10 ms fluid step is unstable.
    let mut s = wet();
    s["particles"] =
        json!([{"id": 1, "position": [0.01, 0.005, 0.01], "diameter": 1e-4, "material": "sand"}]);
    s["fluid"]["cells"] = json!([4, 2, 10]);
    s["time"]["dt"] = json!(1e-6);
    s["coupling"] = json!({"interval": 10000, "drag_treatment": "explicit"});
    rejects(
        &s,
        &["coupling.interval", "relaxation time", "semi_implicit"],
    );
    // The same step with semi-implicit drag is accepted by that criterion.
    s["coupling"]["drag_treatment"] = json!("semi_implicit");
    let r = run_scene(&s, &[]);
    assert!(!r.stderr().contains("relaxation time"), "{}", r.stderr());
}

#[test]
fn set_errors_are_clear() {
    let r = run_scene(&good(), &["--set", "time.dtt=1e-5"]);
    assert_eq!(r.code(), 1);
    assert!(r.stderr().contains("did you mean 'dt'"), "{}", r.stderr());
}

#[test]
fn unknown_scene_and_usage_errors() {
    let out = bridge().args(["run", "no-such-scene"]).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("neither a scene file nor a built-in"));
    let out = bridge().args(["run", "--bogus-flag"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    // The two modes exclude each other.
    let out = bridge()
        .args(["run", "--external", "--native", "drop"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
}
