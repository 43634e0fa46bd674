//! External mode on MPI (`--np 2`) against the serial run (`--np 1`) of the same scene, and
//! the faults of a rank: a dead or stopped rank ends the run within 15 s naming the engine
//! and the rank, with no process left behind and the outputs kept; Ctrl-C the same.
//!
//! These need `bridge setup external` and Open MPI's `mpirun` (installed with OpenFOAM).
//! They are ignored (and counted so in the summary) when build.rs found external mode not
//! set up; tests/external_setup.rs fails then if `BRIDGE_REQUIRE_EXTERNAL=1`. A machine
//! with one core cannot start two ranks: the tests print that they were skipped, and fail
//! if `BRIDGE_REQUIRE_EXTERNAL=1`. The agreement tests are here, the faults in [`faults`].

#[path = "../common/mod.rs"]
mod common;
mod faults;

use std::path::{Path, PathBuf};
use std::process::{Child, Stdio};
use std::time::{Duration, Instant};

use common::{bridge, processes_mentioning, two_ranks_possible, Csv};
use serde_json::{json, Value};

/// `bridge run --external SCENE --np NP` into `out`; the summary.
fn run(scene: &str, np: &str, sets: &[&str], out: &Path) -> Value {
    let mut c = bridge();
    c.args([
        "run",
        "--external",
        scene,
        "--np",
        np,
        "--no-record",
        "--out",
    ])
    .arg(out);
    // More ranks than cores (3 and 4 on this 2-core machine): Open MPI refuses them unless
    // told to oversubscribe; no effect on 2 ranks or fewer here.
    c.env("OMPI_MCA_rmaps_base_oversubscribe", "1");
    for s in sets {
        c.args(["--set", s]);
    }
    let r = c.output().unwrap();
    assert!(
        r.status.success(),
        "{scene} --np {np}: {}",
        String::from_utf8_lossy(&r.stderr)
    );
    serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap()
}

/// The largest difference of each numeric column of two CSV files with the same rows.
fn max_differences(a: &Path, b: &Path) -> Vec<(String, f64)> {
    let (a, b) = (Csv::read(a), Csv::read(b));
    assert_eq!(a.header, b.header);
    assert_eq!(a.rows.len(), b.rows.len(), "row counts differ");
    let mut d: Vec<(String, f64)> = a.header.iter().map(|h| (h.clone(), 0.0)).collect();
    for (ra, rb) in a.rows.iter().zip(&b.rows) {
        for (k, (x, y)) in ra.iter().zip(rb).enumerate() {
            if let (Ok(x), Ok(y)) = (x.parse::<f64>(), y.parse::<f64>()) {
                d[k].1 = d[k].1.max((x - y).abs());
            }
        }
    }
    d
}

fn column_max(d: &[(String, f64)], names: &[&str]) -> f64 {
    d.iter()
        .filter(|(h, _)| names.contains(&h.as_str()))
        .map(|(_, v)| *v)
        .fold(0.0, f64::max)
}

/// A dry bed: 4 x 3 x 4 jittered spheres of 1 mm, the layers staggered, dropped onto a floor
/// in a box twice as long
/// in x as in y, so that LIGGGHTS' 2 x 1 x 1 grid cuts the bed in two and particles cross
/// between the ranks.
fn dry_bed() -> Value {
    let mut particles = Vec::new();
    let mut id = 1;
    for k in 0..4 {
        for j in 0..3 {
            for i in 0..4 {
                let jitter = 1e-5 * ((id * 7919 % 7) as f64 - 3.0);
                // Odd layers sit over the gaps of the even ones, so the bed packs sideways.
                let shift = 0.00055 * (k % 2) as f64;
                particles.push(json!({
                    "id": id,
                    "position": [-0.00165 + 0.0011 * i as f64 + shift + jitter,
                                 -0.0011 + 0.0011 * j as f64 + shift, 0.0006 + 0.0011 * k as f64],
                    "diameter": 0.001, "material": "sand"}));
                id += 1;
            }
        }
    }
    json!({
        "name": "mpi-dry-bed",
        "gravity": [0, 0, -9.81],
        "domain": {"min": [-0.005, -0.0025, 0], "max": [0.005, 0.0025, 0.006]},
        "time": {"dt": 2e-6, "end": 0.02, "output_interval": 0.005},
        "materials": {"sand": {"density": 2650, "youngs_modulus": 1e7, "poisson_ratio": 0.3,
                               "restitution": 0.5, "friction": 0.5}},
        "contact": {"model": "hertz"},
        "walls": [{"type": "domain", "material": "sand"}],
        "particles": particles,
        "trace": [1, 24, 48],
        "output": {"vtk": false}
    })
}

#[test]
#[cfg_attr(
    not(external_liggghts),
    ignore = "liggghts is not on PATH: run `bridge setup external`"
)]
fn a_dry_bed_on_two_ranks_matches_one_rank() {
    if !two_ranks_possible() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("bed.json");
    std::fs::write(&scene, dry_bed().to_string()).unwrap();
    let scene = scene.to_str().unwrap();
    run(scene, "1", &[], &dir.path().join("1"));
    let s2 = run(scene, "2", &[], &dir.path().join("2"));
    assert_eq!(s2["metrics"]["ranks_liggghts"], 2);
    let log = std::fs::read_to_string(dir.path().join("2/liggghts.log")).unwrap();
    assert!(log.contains("processors 2 1 1") && log.contains("on 2 procs"));
    let f = "particles_final.csv";
    let d = max_differences(&dir.path().join("1").join(f), &dir.path().join("2").join(f));
    // The same trajectories up to the order of the force sums (a contact across the cut is
    // computed on both ranks, the neighbour lists are built in another order): measured
    // max |dx| = 1.8e-16 m, max |dv| = 1.0e-12 m/s after 10,000 steps of the bed settling.
    // Round-off grows through the collisions; a force lost at the cut would move a sphere by
    // far more than the bounds (its 1 mm diameter times the relative overlaps, ~1e-6 m).
    let dx = column_max(&d, &["x", "y", "z"]);
    let dv = column_max(&d, &["vx", "vy", "vz"]);
    println!("dry bed, 2 ranks against 1: max |dx| = {dx:e} m, max |dv| = {dv:e} m/s");
    assert!(dx < 1e-9, "positions differ by {dx} m");
    assert!(dv < 1e-6, "velocities differ by {dv} m/s");
}

#[test]
#[cfg_attr(
    not(external_engines),
    ignore = "external mode not set up: run `bridge setup external`"
)]
fn settling_on_two_ranks_matches_one_rank() {
    if !two_ranks_possible() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let sets = ["time.end=0.02", "output.vtk=false"];
    let s1 = run("settling", "1", &sets, &dir.path().join("1"));
    let s2 = run("settling", "2", &sets, &dir.path().join("2"));
    assert_eq!(s2["metrics"]["ranks_openfoam"], 2);
    assert_eq!(s1["cfd_steps"], s2["cfd_steps"]);
    // The decomposed case was reconstructed at its last time, as the serial case writes it.
    let case = dir.path().join("2/openfoam");
    assert!(case.join("processor1").is_dir() && case.join("0.02/U").is_file());
    let trace = max_differences(
        &dir.path().join("1/trace.csv"),
        &dir.path().join("2/trace.csv"),
    );
    let fluid = max_differences(
        &dir.path().join("1/fluid.csv"),
        &dir.path().join("2/fluid.csv"),
    );
    let (dz, dv) = (
        column_max(&trace, &["x", "y", "z"]),
        column_max(&trace, &["vx", "vy", "vz"]),
    );
    let du = column_max(&fluid, &["max_speed"]);
    println!("settling, 2 ranks against 1: |dx| {dz:e} m, |dv| {dv:e} m/s, fluid |d max_speed| {du:e} m/s");
    // OpenFOAM decomposed solves the same equations to the same tolerance (p_rgh to 1e-9 Pa
    // absolute) by another path (the preconditioner works per subdomain): the fields differ
    // within that tolerance, and so does the sphere that falls through them. Measured over
    // 20 exchanges: |dx| 3.4e-10 m, |dv| 3.1e-8 m/s, fluid max speed 9.5e-6 m/s (of about
    // 1e-2 m/s, spurious interface currents that the solver tolerance does not pin down).
    assert!(dz < 1e-7, "positions differ by {dz} m");
    assert!(dv < 1e-5, "velocities differ by {dv} m/s");
    assert!(du < 1e-4, "fluid speeds differ by {du} m/s");
}

#[test]
#[cfg_attr(
    not(external_engines),
    ignore = "external mode not set up: run `bridge setup external`"
)]
fn consolidation_on_two_ranks_matches_one_rank() {
    if !two_ranks_possible() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let sets = ["time.end=0.02", "output.vtk=false"];
    run("consolidation", "1", &sets, &dir.path().join("1"));
    run("consolidation", "2", &sets, &dir.path().join("2"));
    let p = max_differences(
        &dir.path().join("1/particles_final.csv"),
        &dir.path().join("2/particles_final.csv"),
    );
    let fluid = max_differences(
        &dir.path().join("1/fluid.csv"),
        &dir.path().join("2/fluid.csv"),
    );
    let (dz, dv) = (
        column_max(&p, &["x", "y", "z"]),
        column_max(&p, &["vx", "vy", "vz"]),
    );
    let du = column_max(&fluid, &["max_speed"]);
    println!("consolidation, 2 ranks against 1: |dx| {dz:e} m, |dv| {dv:e} m/s, fluid |d max_speed| {du:e} m/s");
    // A column in water without an interface: the decomposed pressure solve converges to
    // round-off of the serial one here. Measured after 0.02 s (200 exchanges): |dx| 5.6e-17
    // m, |dv| 2.7e-13 m/s, fluid max speed 1.9e-12 m/s; the bounds leave the solver tolerance
    // (1e-9 Pa on p_rgh, ~1e-9 m/s on a 1e-3 m/s flow) to spare.
    assert!(dz < 1e-10, "positions differ by {dz} m");
    assert!(dv < 1e-7, "velocities differ by {dv} m/s");
    assert!(du < 1e-7, "fluid speeds differ by {du} m/s");
}

/// The dry bed on `np` ranks against one rank: the largest differences of the final
/// positions and velocities.
fn dry_bed_differences(dir: &Path, np: &str) -> (f64, f64) {
    let scene = dir.join("bed.json");
    std::fs::write(&scene, dry_bed().to_string()).unwrap();
    let scene = scene.to_str().unwrap();
    if !dir.join("1/particles_final.csv").is_file() {
        run(scene, "1", &[], &dir.join("1"));
    }
    let s = run(scene, np, &[], &dir.join(np));
    assert_eq!(s["metrics"]["ranks_liggghts"].to_string(), np);
    let log = std::fs::read_to_string(dir.join(np).join("liggghts.log")).unwrap();
    assert!(log.contains(&format!("on {np} procs")), "{np} ranks");
    let f = "particles_final.csv";
    let d = max_differences(&dir.join("1").join(f), &dir.join(np).join(f));
    (
        column_max(&d, &["x", "y", "z"]),
        column_max(&d, &["vx", "vy", "vz"]),
    )
}

/// Beyond two ranks, oversubscribed on this 2-core machine (Open MPI is told to start more
/// ranks than cores): 3 ranks cut the bed's box into 3 x 1 x 1 (every rank holds a slice
/// 3.3 mm wide, three spheres across) and 4 ranks into 4 x 1 x 1 (2.5 mm), so that more
/// spheres sit on a cut and each rank's particles come back in a file of its own.
#[test]
#[cfg_attr(
    not(external_liggghts),
    ignore = "liggghts is not on PATH: run `bridge setup external`"
)]
fn a_dry_bed_on_three_and_four_ranks_matches_one_rank() {
    if !two_ranks_possible() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    for (np, grid) in [("3", "processors 3 1 1"), ("4", "processors 4 1 1")] {
        let (dx, dv) = dry_bed_differences(dir.path(), np);
        let input = std::fs::read_to_string(dir.path().join(np).join("liggghts/in.liggghts"));
        assert!(input.unwrap().contains(grid), "{np} ranks: {grid}");
        println!("dry bed, {np} ranks against 1: max |dx| = {dx:e} m, max |dv| = {dv:e} m/s");
        // As for 2 ranks: the same trajectories up to the order of the force sums, which
        // the cuts change. Measured after 10,000 steps: 3 ranks 0 m and 0 m/s (bit for bit),
        // 4 ranks max |dx| = 1.8e-16 m, max |dv| = 1.0e-12 m/s (the 2-rank figures). A lost
        // or doubled contact force at a cut would move a sphere by its overlap (~1e-6 m),
        // far above the bound.
        assert!(dx < 1e-9, "{np} ranks: positions differ by {dx} m");
        assert!(dv < 1e-6, "{np} ranks: velocities differ by {dv} m/s");
    }
}

/// A pour on 1 and 2 ranks places the same particles: bridge places them
/// (src/run/external/placement.rs) against the dump of the event's step, and LIGGGHTS only
/// creates them, on whichever rank owns the place. Before, LIGGGHTS' own insert/rate/region
/// drew on each rank in its own part of the region (final positions up to 6.2 mm apart).
#[test]
#[cfg_attr(
    not(external_liggghts),
    ignore = "liggghts is not on PATH: run `bridge setup external`"
)]
fn a_pour_on_two_ranks_places_the_same_particles() {
    if !two_ranks_possible() {
        return;
    }
    let scene = json!({
        "name": "pour-ranks",
        "gravity": [0, 0, -9.81],
        "domain": {"min": [-0.005, -0.005, 0], "max": [0.005, 0.005, 0.01]},
        "time": {"dt": 1e-5, "end": 0.01, "output_interval": 0.005},
        "materials": {"m": {"density": 2500, "youngs_modulus": 5e6, "poisson_ratio": 0.3,
                            "restitution": 0.5, "friction": 0.3}},
        "contact": {"model": "hertz"},
        "walls": [{"type": "domain", "material": "m"}],
        "pour": {"region": {"type": "box", "min": [-0.004, -0.004, 0.006], "max": [0.004, 0.004, 0.009]},
                 "count": 20, "rate": 4000, "interval": 0.001, "diameter": 0.001, "material": "m"},
        "output": {"vtk": false}
    });
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("pour.json");
    std::fs::write(&path, scene.to_string()).unwrap();
    let path = path.to_str().unwrap();
    let s1 = run(path, "1", &[], &dir.path().join("1"));
    let s2 = run(path, "2", &[], &dir.path().join("2"));
    assert_eq!(s1["metrics"]["inserted"], 20, "{s1}");
    assert_eq!(s2["metrics"]["inserted"], 20, "{s2}");
    assert_eq!(s1["particles"], s2["particles"]);
    let f = |np: &str| dir.path().join(np).join("particles_final.csv");
    let (a, b) = (Csv::read(&f("1")), Csv::read(&f("2")));
    let ids = |t: &Csv| t.rows.iter().map(|r| r[0].clone()).collect::<Vec<_>>();
    assert_eq!(ids(&a), ids(&b), "the same ids");
    let d = max_differences(&f("1"), &f("2"));
    let dx = column_max(&d, &["x", "y", "z"]);
    println!("pour, 2 ranks against 1: max |dx| = {dx:e} m");
    // Every sphere falls freely (6-9 mm up, at most 0.5 mm of fall in 10 ms, placed clear
    // of each other at one velocity): each rank integrates its own spheres with the same
    // arithmetic as the serial run, so positions agree to round-off; 1e-12 m is 1e-9 of
    // the diameter, while a sphere placed elsewhere is off by the region's draw (mm).
    assert!(
        dx < 1e-12,
        "2 ranks against 1: positions differ by {dx:e} m"
    );
}
