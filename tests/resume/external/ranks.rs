//! External checkpoints and resume on MPI ranks (`--np 2`: LIGGGHTS under mpirun, the fluid
//! decomposed), against the straight run on the same ranks: LIGGGHTS' `write_restart` on
//! ranks followed by `run 0` (atoms redistributed, neighbour lists rebuilt), each fluid
//! rank's time folder saved and put back, `bridge resume` on the run's own ranks.
//!
//! Ignored without `bridge setup external`, as the rest of [`super`]; a machine with one
//! core cannot start two ranks: the tests print that they were skipped, and fail if
//! `BRIDGE_REQUIRE_EXTERNAL=1`.

use super::*;

const NP2: &[&str] = &["--np", "2"];

/// The resumed run's engines ran on the ranks of the run it continues.
fn on_two_ranks(out: &Path, fluid: bool) {
    let m = &summary(out)["metrics"];
    assert_eq!(m["ranks_liggghts"], 2, "{m}");
    if fluid {
        assert_eq!(m["ranks_openfoam"], 2, "{m}");
    }
}

#[test]
#[cfg_attr(
    not(external_engines),
    ignore = "external mode not set up: run `bridge setup external`"
)]
fn a_coupled_run_on_two_ranks_killed_and_resumed_ends_within_the_engines_tolerance() {
    if !two_ranks_possible() {
        return;
    }
    let d = tempfile::tempdir().unwrap();
    let reference = straight_with(d.path(), "straight", &wet_scene(), NP2);
    let ticked = straight_with(d.path(), "ticked", &with_checkpoints(&wet_scene()), NP2);
    // On ranks each checkpoint is followed by LIGGGHTS' `run 0` (restart.rs says why),
    // whose setup computes the checkpoint step's forces again: with the last exchange's
    // set at the full-step velocity, where the straight run keeps those of the step
    // itself. Measured 2.4e-9 m after four checkpoints (the fluid side, decomposed, alone
    // gives 0: `--np-dem 1 --np-cfd 2`). 1e-8 m is 1e-5 of the diameter, 4x the measured;
    // a checkpoint that integrated with forces left on the wrong atoms (the `run 0`
    // missing) or lost a rank's fluid moves the spheres by their drag, millimetres.
    let dx = largest_position_difference(&reference, &ticked);
    println!("checkpoints on 2 ranks: final positions differ by {dx:e} m");
    assert!(dx < 1e-8, "checkpoints changed the run by {dx:e} m");
    let out = stopped_with(d.path(), &wet_scene(), "KILL", 3000, NP2);
    assert_eq!(summary(&out)["status"], "running");
    resume(&out);
    assert_eq!(summary(&out)["status"], "completed");
    on_two_ranks(&out, true);
    for f in ["energy.csv", "probes.csv", "fluid.csv"] {
        same_rows(&reference, &out, f);
    }
    // Measured 9.3e-10 m (the checkpoints' own 2.4e-9 m above partly in it); the same
    // 1e-8 m (1e-5 of the diameter, 10x the measured).
    let dx = largest_position_difference(&reference, &out);
    println!("resumed on 2 ranks: final positions differ by {dx:e} m");
    assert!(dx < 1e-8, "final positions differ by {dx:e} m");
    same_counts(&reference, &out);
}

#[test]
#[cfg_attr(
    not(external_engines),
    ignore = "external mode not set up: run `bridge setup external`"
)]
fn a_dry_pour_on_two_ranks_interrupted_and_resumed_ends_within_the_engines_tolerance() {
    if !two_ranks_possible() {
        return;
    }
    let d = tempfile::tempdir().unwrap();
    // The reference writes the same checkpoints (each with its `run 0` on ranks): a pour
    // is chaotic, and the checkpoints' own change to the first forces after them grows
    // into millimetres by the end (measured 6.2e-3 m against a run without them, as
    // the serial resume's 1.8e-4 m/s on the floor grows into 7.0e-4 m in external.rs). What is compared here is
    // the resume itself: read_restart on two ranks against going on.
    let straight = straight_with(d.path(), "straight", &dry_scene(), NP2);
    let reference = straight_with(d.path(), "ticked", &with_checkpoints(&dry_scene()), NP2);
    let dx = largest_position_difference(&straight, &reference);
    println!("dry, checkpoints on 2 ranks: final positions differ by {dx:e} m");
    let out = stopped_with(d.path(), &dry_scene(), "INT", 7000, NP2);
    assert_eq!(summary(&out)["status"], "interrupted");
    resume(&out);
    let s = summary(&out);
    assert_eq!(s["status"], "completed");
    on_two_ranks(&out, false);
    assert_eq!(s["metrics"]["inserted"], 60);
    assert_eq!(s["particles"], summary(&reference)["particles"]);
    same_rows(&reference, &out, "energy.csv");
    // Measured 1.1e-3 m from the checkpointed run going on (serial: 7.0e-4 m, the primitive
    // walls' tangential history that LIGGGHTS' read_restart does not carry exactly); the
    // serial bound, 3 mm (1.5 diameters, 3x the measured): a pour inserted again or a
    // rank's atoms lost changes the counts above, a lost contact history lets the bed
    // slump by more.
    let dx = largest_position_difference(&reference, &out);
    println!("dry, resumed on 2 ranks: final positions differ by {dx:e} m");
    assert!(dx < 3e-3, "final positions differ by {dx:e} m");
}
