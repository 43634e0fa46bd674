//! Sandpile runs end to end: the built-in sandpile-small piles, dry and wet, shrunk to run in
//! seconds (500 spheres poured onto a 10 mm panel instead of 2000 onto 25 mm, the wet one on
//! 8 mm fluid cells instead of 4 mm; about 5 s dry and 15 s wet on this 2-core machine), end
//! by their stop criterion and leave every field of sandpile.json, with the invariants a user
//! would check: the panel carries the pile's (buoyant) weight, the water volume is conserved.
//! Also: the eight Table 2 variants of both bases are valid scenes and equal to their base
//! with the documented --set overrides.

mod common;

use std::path::Path;

use common::bridge;
use serde_json::Value;

const SHRINK: [&str; 5] = [
    "pour.count=500",
    "walls.1.radius=0.01",
    "walls.2.radius=0.01",
    "time.end=0.8",
    "stop.min_time=0.3",
];

fn run(scene: &str, mode: &str, extra: &[&str], out: &Path) -> Value {
    let mut c = bridge();
    c.args(["run", scene, mode, "--no-record", "--out"])
        .arg(out);
    for s in SHRINK.iter().chain(extra) {
        c.args(["--set", s]);
    }
    let r = c.output().unwrap();
    assert!(
        r.status.success(),
        "{scene}: {}",
        String::from_utf8_lossy(&r.stderr)
    );
    serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap()
}

const FIELDS: [&str; 11] = [
    "repose_angle_deg",
    "apex_height",
    "flat_top_height",
    "dip_stress",
    "peak_stress",
    "relative_pressure_dip",
    "average_void_ratio",
    "gamma_shape",
    "gamma_scale",
    "fabric_anisotropy",
    "final_particles",
];

/// Every headline field of sandpile.json is a finite number, and summary.json holds the
/// same figures.
fn check_fields(out: &Path, summary: &Value) -> Value {
    let text = std::fs::read_to_string(out.join("sandpile.json")).expect("sandpile.json");
    let r: Value = serde_json::from_str(&text).unwrap();
    for f in FIELDS {
        let v = r[f].as_f64().unwrap_or(f64::NAN);
        assert!(v.is_finite(), "sandpile.json {f} = {}", r[f]);
        assert_eq!(summary["metrics"][f], r[f], "summary.json metrics.{f}");
    }
    for fig in bridge::analysis::sandpile::OUTPUTS {
        assert!(out.join(fig).is_file(), "{fig}");
    }
    let n = r["final_particles"].as_u64().unwrap();
    assert!(n > 50 && n <= summary["particles"].as_u64().unwrap());
    assert_eq!(summary["ended_by"], "stop.kinetic_energy_below");
    r
}

#[test]
fn dry_small_pile_runs_to_rest_and_gives_every_field() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("dry");
    let s = run("sandpile-small-dry-mono-mr01", "--native", &[], &out);
    let r = check_fields(&out, &s);
    // At rest the panel and baffle carry the pile's weight; the pile's kinetic energy is
    // below 1e-9 J (v_rms ~ 1e-4 m/s), so inertia is 1e-4 of the weight at most: 0.5 %.
    let b = r["static_balance"]["ratio"].as_f64().unwrap();
    assert!((b - 1.0).abs() < 0.005, "static balance {b}");
    assert!(!out.join("fluid.csv").exists(), "a dry scene runs no fluid");
    // Inserted = present + removed (the pour's count).
    let m = &s["metrics"];
    assert_eq!(
        m["inserted"].as_u64().unwrap(),
        s["particles"].as_u64().unwrap() + s["removed"].as_u64().unwrap()
    );
}

#[test]
fn wet_small_pile_runs_to_rest_and_gives_every_field() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("wet");
    let s = run(
        "sandpile-small-wet-mono-mr01",
        "--native",
        // On 8 mm cells the pour leaves the water circulating at 0.2 m/s (fluid.csv), whose
        // drag keeps the surface grains moving: the panel's kinetic energy levels off at
        // 4e-9 to 1e-8 J (since a particle reads the mean fluid velocity of all the cells
        // it is spread over), above the scene's 1e-9 J. The shrunk pile stops at 2e-8 J,
        // v_rms 4 mm/s, 4e-4 of the pile's potential energy over one diameter (5e-5 J).
        &["fluid.cells=[8,8,10]", "stop.kinetic_energy_below=2e-8"],
        &out,
    );
    let r = check_fields(&out, &s);
    assert_eq!(r["case"]["wet"], true);
    // The panel carries the buoyant weight. The pour leaves the water circulating (0.2 m/s
    // at the stop, fluid.csv): its drag and pressure on the pile are not those of still
    // water, which the 5 % allows (the full-size wet pile gives 0.996).
    let b = r["static_balance"]["ratio"].as_f64().unwrap();
    assert!((b - 1.0).abs() < 0.05, "static balance {b}");
    // Water volume (sum of eps alpha V) is conserved by the transport to round-off.
    let t = common::Csv::read(&out.join("fluid.csv"));
    let v: Vec<f64> = (0..t.rows.len()).map(|k| t.f(k, "water_volume")).collect();
    let (first, last) = (v[0], *v.last().unwrap());
    assert!(((last - first) / first).abs() < 1e-9, "{first} -> {last}");
}

#[test]
fn dry_small_pile_runs_externally_and_gives_every_field() {
    if !common::need_liggghts("dry_small_pile_runs_externally_and_gives_every_field") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("ext");
    let s = run("sandpile-small-dry-mono-mr01", "--external", &[], &out);
    let r = check_fields(&out, &s);
    // LIGGGHTS' wall forces (compute wall/gran/local at the last step) balance the weight
    // less closely than the native ones: 0.994 here, 0.9986 on the full small pile,
    // against 0.9998 natively; 1 % holds them.
    let b = r["static_balance"]["ratio"].as_f64().unwrap();
    assert!((b - 1.0).abs() < 0.01, "static balance {b}");
    // LIGGGHTS deletes the atoms that fall out of the domain; bridge counts them.
    let m = &s["metrics"];
    assert_eq!(m["inserted"].as_u64().unwrap(), 500);
    assert_eq!(
        500,
        s["particles"].as_u64().unwrap() + s["removed"].as_u64().unwrap()
    );
}

fn shown(name: &str) -> Value {
    let out = bridge().args(["scenes", "show", name]).output().unwrap();
    assert!(out.status.success(), "{name}");
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn variants_are_their_base_with_the_documented_overrides() {
    let list = bridge().arg("scenes").output().unwrap();
    let list = String::from_utf8_lossy(&list.stdout).to_string();
    for base in ["sandpile", "sandpile-small"] {
        for c in bridge::scene::builtin::Column::ALL {
            let name = format!("{base}-{}", c.suffix());
            assert!(list.contains(&name), "bridge scenes lists {name}");
            let check = bridge()
                .args(["check", "--no-estimate", &name])
                .output()
                .unwrap();
            assert!(
                check.status.success(),
                "{name}: {}",
                String::from_utf8_lossy(&check.stderr)
            );
            let mut v = shown(&name);
            let sets = bridge::scene::builtin::column_sets(base, c);
            let (mut b, _) = bridge::scene::load_source(base).unwrap();
            for s in &sets {
                bridge::scene::overrides::apply(&mut b, s).unwrap();
            }
            let a = bridge::scene::from_value(v.clone()).unwrap();
            b["name"] = v["name"].take();
            b["description"] = v["description"].take();
            let b = bridge::scene::from_value(b).unwrap();
            assert_eq!(a, b, "{name}");
            assert_eq!(a.fluid.is_some(), c.wet, "{name}");
            assert_eq!(
                a.pour.as_ref().unwrap().size_distribution.is_some(),
                c.polydisperse
            );
            assert_eq!(a.materials["sand"].rolling_friction, c.rolling_friction());
            assert_eq!(a.materials["steel"].rolling_friction, c.rolling_friction());
        }
    }
}
