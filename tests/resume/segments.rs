//! The recording of a resumed run: run.mcap, run.1.mcap, run.2.mcap, ... read in order as
//! one recording. The reference is the replay of the recording of the same scene run
//! without stopping: the solver is deterministic and a replay writes its files with the
//! run's own writers, so the two replays must agree byte for byte (tolerance zero): a
//! message lost at a cut, or one kept twice (the killed run went on past its checkpoint,
//! the interrupted one wrote one more output), changes a CSV row.

use std::path::Path;

use crate::common::*;
use crate::support::*;

fn replay(rec: &Path, out: &Path) -> std::process::Output {
    bridge()
        .arg("replay")
        .arg(rec)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap()
}

/// "N messages (X outputs, Y exchanges)" of a replay's report.
fn counts(o: &std::process::Output) -> String {
    let s = String::from_utf8_lossy(&o.stdout);
    let a = s.find("replayed ").expect("a replay report") + "replayed ".len();
    let b = s.find(" -> ").expect("a replay report");
    s[a..b].to_string()
}

/// Every file of `a` (and of `a/vtk`) is in `b` with the same bytes; how many.
fn same_files(a: &Path, b: &Path) -> usize {
    let mut n = 0;
    for sub in ["", "vtk"] {
        for e in std::fs::read_dir(a.join(sub)).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                continue;
            }
            let name = p.file_name().unwrap().to_string_lossy().to_string();
            let q = b.join(sub).join(&name);
            let (x, y) = (std::fs::read(&p).unwrap(), std::fs::read(&q).unwrap());
            assert!(x == y, "{sub}/{name}: the replays differ");
            n += 1;
        }
    }
    n
}

#[test]
fn a_run_killed_then_interrupted_and_resumed_replays_as_the_straight_run() {
    let d = tempfile::tempdir().unwrap();
    let reference = straight_with(d.path(), &with_checkpoints(&wet_scene()), &["--record"]);
    // Segment 0 killed after step 4000's checkpoint (it goes on a little past it, and its
    // last chunk may be cut), segment 1 interrupted after step 9000's (it writes one more
    // output), segment 2 to the end.
    let out = stopped(d.path(), &wet_scene(), "KILL", true, 4000);
    let mut cmd = bridge();
    cmd.arg("resume").arg(&out).args(["--progress", "off"]);
    stop_when(cmd, &out, "INT", |o| newest_checkpoint(o) >= 9000);
    resume(&out);
    same_outputs(&reference, &out);
    for k in 1..=2 {
        assert!(
            out.join(format!("run.{k}.mcap")).is_file(),
            "no segment {k}"
        );
    }
    let (ra, rb) = (
        d.path().join("replay-straight"),
        d.path().join("replay-resumed"),
    );
    let (oa, ob) = (replay(&reference, &ra), replay(&out, &rb));
    for o in [&oa, &ob] {
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    assert_eq!(counts(&oa), counts(&ob), "the messages read differ");
    let n = same_files(&ra, &rb);
    // trace, energy, particles_final, fluid, probes, scene.json and the VTK frames.
    assert!(n >= 8, "only {n} files compared");
    // The replay of the resumed run is also the run's own files.
    for f in ["trace.csv", "energy.csv", "fluid.csv", "probes.csv"] {
        let (x, y) = (std::fs::read(out.join(f)), std::fs::read(rb.join(f)));
        assert!(x.unwrap() == y.unwrap(), "{f}: replay and run differ");
    }

    std::fs::remove_file(out.join("run.1.mcap")).unwrap();
    let o = replay(&out, &d.path().join("replay-gap"));
    assert_eq!(o.status.code(), Some(1));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("run.1.mcap: missing"), "{e}");
}
