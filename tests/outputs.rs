//! Run outputs: the files and headers of a run folder, thread-count independence (bitwise),
//! reproducible pouring, scene.json reproducing the run, and a killed run keeping its rows.

mod common;
use common::*;
use serde_json::json;

/// The hopper shortened, with rolling resistance (the built-in has none) so that the rolling
/// model is exercised too.
fn hopper_short() -> Vec<&'static str> {
    vec![
        "--set",
        "time.end=0.15",
        "--set",
        "pour.count=150",
        "--set",
        "materials.sand.rolling_friction=0.1",
        "--set",
        "materials.steel.rolling_friction=0.1",
    ]
}

fn run_builtin(name: &str, extra: &[&str]) -> Run {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let output = bridge()
        .arg("run")
        .arg(name)
        .arg("--out")
        .arg(&out)
        .args(extra)
        .output()
        .unwrap();
    Run { dir, output }
}

#[test]
fn a_run_folder_holds_every_output() {
    let r = run_builtin("hopper", &hopper_short());
    assert_eq!(r.code(), 0, "{}", r.stderr());
    let s = r.summary();
    for key in [
        "scene",
        "mode",
        "status",
        "error",
        "wall_seconds",
        "simulated_time",
        "dem_steps",
        "cfd_steps",
        "exchanges",
        "particles",
        "removed",
        "modules",
        "metrics",
    ] {
        assert!(s.get(key).is_some(), "summary.json lacks {key}");
    }
    assert_eq!(s["mode"], json!("native"));
    assert_eq!(s["status"], json!("completed"));
    assert_eq!(s["metrics"]["inserted"], json!(150));
    let modules: Vec<String> = serde_json::from_value(s["modules"].clone()).unwrap();
    assert!(
        modules.contains(&"rolling:constant_torque".to_string()),
        "{modules:?}"
    );
    assert!(
        modules.iter().all(|m| !m.contains("fluid")),
        "a dry scene runs no fluid code"
    );
    for f in ["probes.csv", "fluid.csv", "vtk/fluid.pvd"] {
        assert!(!r.out().join(f).exists(), "a dry scene wrote {f}");
    }
    assert_eq!(s["cfd_steps"], json!(0));
    assert_eq!(s["exchanges"], json!(0));
    assert_eq!(
        r.csv("trace.csv").header.join(","),
        "time,id,x,y,z,vx,vy,vz,wx,wy,wz"
    );
    assert_eq!(
        r.csv("particles_final.csv").header.join(","),
        "id,x,y,z,vx,vy,vz,diameter,material"
    );
    assert_eq!(
        r.csv("contacts_final.csv").header.join(","),
        "i,j,wall,fx,fy,fz,nx,ny,nz,px,py,pz"
    );
    assert_eq!(
        r.csv("particles_final.csv").rows.len() as u64 + s["removed"].as_u64().unwrap(),
        150
    );
    let pvd = std::fs::read_to_string(r.out().join("vtk/particles.pvd")).unwrap();
    assert!(pvd.contains("particles_000001.vtu"));
    assert!(r.out().join("vtk/particles_000001.vtu").exists());
}

#[test]
fn results_do_not_depend_on_the_thread_count_and_pour_is_reproducible() {
    let mut a1 = vec!["--threads", "1"];
    a1.extend(hopper_short());
    let mut a2 = vec!["--threads", "2"];
    a2.extend(hopper_short());
    let one = run_builtin("hopper", &a1);
    let two = run_builtin("hopper", &a2);
    assert_eq!(one.code(), 0, "{}", one.stderr());
    assert_eq!(two.code(), 0, "{}", two.stderr());
    let f1 = std::fs::read_to_string(one.out().join("particles_final.csv")).unwrap();
    let f2 = std::fs::read_to_string(two.out().join("particles_final.csv")).unwrap();
    assert!(f1.lines().count() > 50);
    assert_eq!(f1, f2, "1 and 2 threads differ");
    // A different seed pours differently.
    let mut a3 = vec!["--set", "pour.seed=2"];
    a3.extend(hopper_short());
    let other = run_builtin("hopper", &a3);
    let f3 = std::fs::read_to_string(other.out().join("particles_final.csv")).unwrap();
    assert_ne!(f1, f3);
}

#[test]
fn coupled_results_do_not_depend_on_the_thread_count() {
    // The settling scene's 6000-cell fluid: on two threads its loops split into pieces
    // (cfd::par, from 2048 elements) and the multigrid sweeps into blocks of planes; every
    // cell must still be computed as on one thread, so the files are the same to the byte.
    // To 0.1 s: the sphere enters the water at 0.065 s and sets it moving.
    let args = |threads| {
        let mut a = vec!["--threads", threads, "--native", "--no-record"];
        a.extend(["--set", "output.vtk=false", "--set", "time.end=0.1"]);
        a
    };
    let one = run_builtin("settling", &args("1"));
    let two = run_builtin("settling", &args("2"));
    assert_eq!(one.code(), 0, "{}", one.stderr());
    assert_eq!(two.code(), 0, "{}", two.stderr());
    let read = |r: &Run, f: &str| std::fs::read_to_string(r.out().join(f)).unwrap();
    let moved = read(&one, "fluid.csv")
        .lines()
        .skip(1)
        .filter_map(|l| l.split(',').nth(3)?.parse::<f64>().ok())
        .fold(0.0, f64::max);
    assert!(moved > 1e-3, "the water moves (max speed {moved} m/s)");
    for f in ["trace.csv", "fluid.csv", "probes.csv", "energy.csv"] {
        assert_eq!(read(&one, f), read(&two, f), "{f}: 1 and 2 threads differ");
    }
}

#[test]
fn scene_json_reproduces_the_run() {
    let first = run_builtin("drop", &["--set", "time.end=0.12"]);
    assert_eq!(first.code(), 0, "{}", first.stderr());
    let scene: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(first.out().join("scene.json")).unwrap())
            .unwrap();
    assert_eq!(scene["time"]["end"], json!(0.12));
    assert_eq!(
        scene["contact"]["rolling"],
        json!("constant_torque"),
        "defaults are filled in"
    );
    let again = run_ok(&scene, &[]);
    assert_eq!(
        std::fs::read_to_string(first.out().join("trace.csv")).unwrap(),
        std::fs::read_to_string(again.out().join("trace.csv")).unwrap()
    );
}

#[test]
fn an_existing_run_folder_is_not_overwritten() {
    let first = run_builtin("drop", &["--set", "time.end=0.01"]);
    assert_eq!(first.code(), 0);
    let again = bridge()
        .args(["run", "drop", "--out"])
        .arg(first.out())
        .output()
        .unwrap();
    assert_eq!(again.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&again.stderr).contains("already holds a run"));
}

#[test]
fn a_killed_run_keeps_what_it_computed() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let mut child = bridge()
        .args(["run", "hopper", "--set", "time.end=1000", "--out"])
        .arg(&out)
        .spawn()
        .unwrap();
    let trace = out.join("trace.csv");
    let t0 = std::time::Instant::now();
    while t0.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_millis(200));
        let rows = std::fs::read_to_string(&trace)
            .map(|t| t.lines().count())
            .unwrap_or(0);
        if rows > 100 {
            break;
        }
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let text = std::fs::read_to_string(&trace).unwrap();
    assert!(text.lines().count() > 100, "trace rows were not flushed");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["status"], json!("running"));
}

#[test]
fn a_fluid_run_writes_probes_and_fluid_fields() {
    // The paper's settling case, cut short.
    let r = run_builtin(
        "settling",
        &[
            "--set",
            "time.end=0.02",
            "--set",
            "time.output_interval=0.005",
        ],
    );
    assert_eq!(r.code(), 0, "{}", r.stderr());
    let s = r.summary();
    // 2000 DEM steps, an exchange every 50 from t = 0; each exchange after the first
    // brings the fluid up to the particles' time.
    assert_eq!(s["cfd_steps"], json!(39));
    assert_eq!(s["exchanges"], json!(40));
    let modules: Vec<String> = serde_json::from_value(s["modules"].clone()).unwrap();
    for m in [
        "fluid:locally_averaged_navier_stokes",
        "vof:fct",
        "void_fraction:divided",
        "drag:di_felice_1994",
        "buoyancy",
        "two_way",
    ] {
        assert!(modules.contains(&m.to_string()), "{m} not in {modules:?}");
    }
    let p = r.csv("probes.csv");
    assert_eq!(
        p.header.join(","),
        "time,probe,ux,uy,uz,p,p_rgh,alpha,voidfraction"
    );
    // Three probes at five output times.
    assert_eq!(p.rows.len(), 3 * 5);
    // The bottom probe reads water at rest: p = rho_a g (50 - 24.17 mm) + rho_w g (24.17 - 0.83 mm).
    let k = (0..p.rows.len())
        .find(|&k| p.rows[k][1] == "bottom")
        .unwrap();
    let exact = 1.2 * 9.81 * (0.05 - 0.024166666666666666)
        + 998.2 * 9.81 * (0.024166666666666666 - 0.05 / 60.0);
    assert!(
        (p.f(k, "p") / exact - 1.0).abs() < 1e-3,
        "{} against {exact}",
        p.f(k, "p")
    );
    assert_eq!(p.f(k, "alpha"), 1.0);
    let index = std::fs::read_to_string(r.out().join("vtk/fluid.pvd")).unwrap();
    assert_eq!(index.matches("<DataSet").count(), 5);
    // The XML header names the arrays; the raw appended data after it is binary.
    let frame = std::fs::read(r.out().join("vtk/fluid_000004.vti")).unwrap();
    let header = String::from_utf8_lossy(&frame);
    for name in ["\"U\"", "\"p_rgh\"", "\"alpha\"", "\"voidfraction\""] {
        assert!(header.contains(name), "{name} missing from the fluid frame");
    }
    let fl = r.csv("fluid.csv");
    assert!(fl.header.join(",").starts_with("time,water_volume"));
}
