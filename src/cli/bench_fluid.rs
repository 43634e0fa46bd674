//! `bridge bench coupled`: wall time of the built-in settling and consolidation scenes in
//! native and in external mode, as ratios, with the share of external time spent in
//! LIGGGHTS, in OpenFOAM and in bridge's exchanges.

use crate::run::external::openfoam;

pub fn coupled(scenes: &[String]) -> i32 {
    let Some(setup) = openfoam::find_setup() else {
        eprintln!("error: {}", openfoam::INSTALL_HINT);
        return 1;
    };
    let Ok(exe) = crate::run::external::liggghts_or_hint() else {
        eprintln!("error: liggghts is not installed (bridge setup external)");
        return 1;
    };
    println!(
        "{:<15} {:>10} {:>10} {:>15} {:>10} {:>10} {:>10}",
        "scene", "native s", "external s", "external/native", "LIGGGHTS", "OpenFOAM", "exchange"
    );
    for name in scenes {
        let (scene, source) = match crate::scene::prepare(name, &["output.vtk=false".to_string()]) {
            Ok(s) => s,
            Err(e) => {
                eprintln!("error: {e}");
                return 1;
            }
        };
        let dir = match tempfile::tempdir() {
            Ok(d) => d,
            Err(e) => {
                eprintln!("error: {e}");
                return 1;
            }
        };
        let opts = |sub: &str| crate::run::RunOptions {
            out: dir.path().join(sub),
            progress: crate::run::ProgressMode::Off,
        };
        for sub in ["n", "e"] {
            let _ = std::fs::create_dir_all(dir.path().join(sub));
        }
        let n = crate::run::run(&scene, &source, &opts("n"), None, None);
        let engines = crate::run::Engines {
            liggghts: exe.clone(),
            openfoam: scene.fluid.is_some().then(|| setup.clone()),
            ranks: Default::default(),
        };
        let e = crate::run::run(&scene, &source, &opts("e"), Some(&engines), None);
        if let Some(err) = n.error.as_ref().or(e.error.as_ref()) {
            eprintln!("error: {name}: {err}");
            return 1;
        }
        let share = |k: &str| {
            e.metrics.get(k).and_then(|v| v.as_f64()).unwrap_or(0.0) / e.wall_seconds * 100.0
        };
        println!(
            "{:<15} {:>10.2} {:>10.2} {:>15.1} {:>9.0}% {:>9.0}% {:>9.1}%",
            name,
            n.wall_seconds,
            e.wall_seconds,
            e.wall_seconds / n.wall_seconds,
            share("seconds_liggghts"),
            share("seconds_openfoam"),
            share("seconds_exchange")
        );
    }
    0
}
