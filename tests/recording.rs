//! run.mcap: the documented channels and message counts, and `bridge replay` reproducing the
//! run's CSV files byte for byte.

mod common;

use std::collections::BTreeMap;
use std::path::Path;

use common::bridge;

fn run_builtin(name: &str, dir: &Path, extra: &[&str]) {
    let out = bridge()
        .args(["run", name, "--out"])
        .arg(dir)
        .args(extra)
        .output()
        .expect("bridge runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Topic -> (schema name, schema encoding, message encoding, message count).
fn channels(path: &Path) -> BTreeMap<String, (String, String, String, u64)> {
    let buf = std::fs::read(path).expect("run.mcap");
    let summary = mcap::Summary::read(&buf)
        .expect("readable")
        .expect("a summary section");
    let stats = summary.stats.expect("statistics");
    summary
        .channels
        .values()
        .map(|c| {
            let s = c.schema.as_ref().expect("every channel has a schema");
            (
                c.topic.clone(),
                (
                    s.name.clone(),
                    s.encoding.clone(),
                    c.message_encoding.clone(),
                    stats
                        .channel_message_counts
                        .get(&c.id)
                        .copied()
                        .unwrap_or(0),
                ),
            )
        })
        .collect()
}

/// Each exchange holds all 100 particles and the forces handed to them; buoyancy points up
/// and carries the weight of the displaced water, rho_w g V.
fn first_exchange_forces_carry_the_buoyancy(mcap_file: &std::path::Path) {
    let buf = std::fs::read(mcap_file).unwrap();
    let mut first = None;
    for m in mcap::MessageStream::new(&buf).unwrap() {
        let m = m.unwrap();
        if m.channel.topic == "/exchange/forces" {
            first = Some(serde_json::from_slice::<serde_json::Value>(&m.data).unwrap());
            break;
        }
    }
    let forces = first.expect("an exchange");
    assert_eq!(forces["forces"].as_array().unwrap().len(), 100);
    assert_eq!(forces["time"], 0.0);
    let b = forces["forces"][0]["buoyancy"]["z"].as_f64().unwrap();
    let v = std::f64::consts::PI / 6.0 * 1e-9;
    assert!((b / (998.2 * 9.81 * v) - 1.0).abs() < 0.05, "buoyancy {b}");
}

#[test]
fn coupled_recording_has_the_documented_channels_and_replays_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    // 2000 DEM steps, an exchange every 10: 200 exchanges; an output every 50 steps and
    // one at the start: 41 outputs.
    run_builtin(
        "consolidation",
        &run,
        &[
            "--set",
            "time.end=0.02",
            "--set",
            "time.output_interval=0.0005",
        ],
    );
    let ch = channels(&run.join("run.mcap"));
    let expect = [
        ("/run/info", "bridge.RunInfo", 1),
        ("/scene/particles", "foxglove.SceneUpdate", 41),
        ("/output/particles", "bridge.Particles", 41),
        ("/output/energy", "bridge.Energy", 41),
        ("/output/fluid", "bridge.FluidTotals", 41),
        ("/fluid/fields", "bridge.FluidFields", 41),
        ("/exchange/particles", "bridge.Particles", 200),
        ("/exchange/forces", "bridge.ExchangeForces", 200),
        ("/exchange/void_fraction", "bridge.VoidFraction", 200),
        ("/exchange/scalars", "bridge.ExchangeScalars", 200),
    ];
    assert_eq!(ch.len(), expect.len(), "channels: {:?}", ch.keys());
    for (topic, schema, count) in expect {
        let (s, se, me, n) = &ch[topic];
        assert_eq!(s, schema, "{topic}");
        assert_eq!(se, "jsonschema", "{topic}");
        assert_eq!(me, "json", "{topic}");
        assert_eq!(*n, count, "messages on {topic}");
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["exchanges"], 200);

    first_exchange_forces_carry_the_buoyancy(&run.join("run.mcap"));

    let replayed = dir.path().join("replayed");
    let out = bridge()
        .arg("replay")
        .arg(run.join("run.mcap"))
        .arg("--out")
        .arg(&replayed)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for f in [
        "trace.csv",
        "energy.csv",
        "particles_final.csv",
        "fluid.csv",
        "probes.csv",
        "scene.json",
    ] {
        let a = std::fs::read(run.join(f)).unwrap();
        let b = std::fs::read(replayed.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
        assert!(a.len() > 40, "{f} is empty");
        assert!(a == b, "replayed {f} differs from the run's");
    }
}

#[test]
fn dry_recording_and_no_record() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    // drop: dt 1e-5 (built-in), 0.02 s at the default output interval.
    run_builtin(
        "drop",
        &run,
        &[
            "--set",
            "time.end=0.02",
            "--set",
            "time.output_interval=0.002",
        ],
    );
    let ch = channels(&run.join("run.mcap"));
    let topics: Vec<&str> = ch
        .iter()
        .filter(|(_, v)| v.3 > 0)
        .map(|(k, _)| k.as_str())
        .collect();
    assert_eq!(
        topics,
        [
            "/output/energy",
            "/output/particles",
            "/run/info",
            "/scene/particles"
        ]
    );
    assert_eq!(ch["/output/particles"].3, 11);
    let replayed = dir.path().join("replayed");
    let out = bridge()
        .arg("replay")
        .arg(&run)
        .arg("--out")
        .arg(&replayed)
        .output()
        .unwrap();
    assert!(out.status.success());
    for f in ["trace.csv", "energy.csv", "particles_final.csv"] {
        assert!(
            std::fs::read(run.join(f)).unwrap() == std::fs::read(replayed.join(f)).unwrap(),
            "{f}"
        );
    }
    assert!(
        std::fs::read(run.join("vtk/particles_000005.vtu")).unwrap()
            == std::fs::read(replayed.join("vtk/particles_000005.vtu")).unwrap()
    );

    let bare = dir.path().join("bare");
    run_builtin("drop", &bare, &["--set", "time.end=0.002", "--no-record"]);
    assert!(bare.join("trace.csv").exists());
    assert!(!bare.join("run.mcap").exists());
}
