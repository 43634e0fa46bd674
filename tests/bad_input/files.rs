//! Files that are cut off or not bridge's: scenes that do not parse (line and column), and
//! truncated or foreign files given to `replay`, `compare`, `analyze` and `sweep --resume`.
//! [`real_runs_cut_off`] cuts the files of a run that really ran.
//!
//! [`cases`] is one table of cases, long because it is data: one entry per bad file.

use std::path::Path;

use serde_json::json;

use super::*;

pub fn cases(dir: &Path) -> Vec<FileCase> {
    let scene = write(dir, "good.json", &good().to_string());
    let pretty = serde_json::to_string_pretty(&good()).unwrap();
    let truncated = write(dir, "truncated.json", &pretty[..pretty.len() / 2]);
    let typed_text =
        serde_json::to_string_pretty(&with(good(), "time.dt", json!("small"))).unwrap();
    let typed = write(dir, "typed.json", &typed_text);
    // serde_json stops after the value: the line of "small", 1-based.
    let typed_line = 1 + typed_text
        .lines()
        .position(|l| l.contains("\"small\""))
        .unwrap();
    let typed_at: &'static str = Box::leak(format!("at line {typed_line} column").into_boxed_str());
    let empty = write(dir, "empty.json", "");
    let foreign = write(dir, "foreign.txt", "this is not a bridge file\n");
    let fake_mcap = write(dir, "fake.mcap", "\u{89}MCAP0\r\nnot really");
    // A run folder whose files are cut off or foreign.
    let broken_run = dir.join("broken-run");
    write(&broken_run, "summary.json", "{\"scene\": \"good\", \"sta");
    write(&broken_run, "scene.json", &pretty[..40]);
    let foreign_run = dir.join("foreign-run");
    write(&foreign_run, "summary.json", "[1, 2, 3]");
    write(&foreign_run, "particles_final.csv", "a,b\n1,2\n");
    write(&foreign_run, "contacts_final.csv", "garbage");
    write(&foreign_run, "scene.json", &good().to_string());
    // A sweep folder whose point holds a summary that is not one, or another scene's run.
    let sweep_cut = dir.join("sweep-cut");
    write(
        &sweep_cut.join("runs/native-00-dt_1e-5"),
        "summary.json",
        "{\"status\": \"compl",
    );
    let sweep_foreign = dir.join("sweep-foreign");
    let other = with(good(), "name", json!("other"));
    write(
        &sweep_foreign.join("runs/native-00-dt_1e-5"),
        "summary.json",
        "{\"status\": \"completed\"}",
    );
    write(
        &sweep_foreign.join("runs/native-00-dt_1e-5"),
        "scene.json",
        &other.to_string(),
    );
    let o = |n: &str| s(&dir.join(n));
    let v = args;
    let run = |file: &Path| v(&["run", &s(file), "--out", &o("o-run")]);
    let sweep = |out: &Path| {
        v(&[
            "sweep",
            &s(&scene),
            "--vary",
            "time.dt=1e-5",
            "--resume",
            "--out",
            &s(out),
        ])
    };
    vec![
        (
            "malformed JSON",
            run(&truncated),
            &["malformed JSON", "line", "column"],
        ),
        (
            "a type error in the file gives its line and column",
            run(&typed),
            vec!["time.dt", "expected f64", typed_at].leak(),
        ),
        (
            "an empty scene file",
            run(&empty),
            &["malformed JSON", "line 1"],
        ),
        (
            "a foreign file as scene",
            run(&foreign),
            &["malformed JSON", "foreign.txt at line 1 column"],
        ),
        (
            "replay of a foreign file",
            v(&["replay", &s(&foreign), "--out", &o("o-replay1")]),
            &["foreign.txt"],
        ),
        (
            "replay of a truncated recording",
            v(&["replay", &s(&fake_mcap), "--out", &o("o-replay2")]),
            &["fake.mcap"],
        ),
        (
            "replay of a folder with no recording",
            v(&["replay", &s(&broken_run), "--out", &o("o-replay3")]),
            &["run.mcap"],
        ),
        (
            "compare of cut-off runs",
            v(&[
                "compare",
                &s(&broken_run),
                &s(&foreign_run),
                "--out",
                &o("o-cmp1"),
            ]),
            &[
                "broken-run/summary.json",
                "cut off, or not written by bridge",
            ],
        ),
        (
            "compare --analytic of a foreign run",
            v(&[
                "compare",
                &s(&foreign_run),
                "--analytic",
                "--out",
                &o("o-cmp2"),
            ]),
            &["--analytic needs the settling or consolidation analysis"],
        ),
        (
            "analyze sandpile of a foreign run",
            v(&[
                "analyze",
                "sandpile",
                &s(&foreign_run),
                "--out",
                &o("o-an1"),
            ]),
            &["foreign-run", "no `disc` wall"],
        ),
        (
            "analyze sandpile of a cut-off run",
            v(&["analyze", "sandpile", &s(&broken_run), "--out", &o("o-an2")]),
            &["broken-run"],
        ),
        (
            "sweep --resume over a cut-off summary",
            sweep(&sweep_cut),
            &["--resume", "is not a bridge summary", "remove"],
        ),
        (
            "sweep --resume over another scene's run",
            sweep(&sweep_foreign),
            &["--resume", "another scene or other settings", "remove it"],
        ),
    ]
}

#[test]
fn bad_files_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let cases = cases(dir.path());
    refuse_commands(dir.path(), &cases);
    // Nothing was run: no run folder got a summary.
    for o in ["o-run", "o-replay1", "o-replay2", "o-replay3"] {
        assert!(!dir.path().join(o).join("summary.json").exists(), "{o}");
    }
}

/// A run that ran, then its recording cut in half, its trace cut inside a row and its final
/// particles cut inside a row: replay, compare and analyze name the file and refuse.
#[test]
fn real_runs_cut_off() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scene = write(d, "good.json", &good().to_string());
    let ran = d.join("ran");
    let r = bridge_in(d, &args(&["run", &s(&scene), "--out", &s(&ran)]));
    assert_eq!(r.code, 0, "{}", r.stderr);
    let cut = |from: &Path, name: &str, to: &Path| {
        std::fs::create_dir_all(to).unwrap();
        for e in std::fs::read_dir(from).unwrap() {
            let e = e.unwrap();
            if e.file_type().unwrap().is_file() {
                std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
            }
        }
        let text = std::fs::read(from.join(name)).unwrap();
        // Inside the last half, never at a line end.
        let mut at = text.len() / 2;
        while at < text.len() && text[at] == b'\n' {
            at += 1;
        }
        std::fs::write(to.join(name), &text[..at]).unwrap();
    };
    let (rec, tr, fin) = (d.join("cut-mcap"), d.join("cut-trace"), d.join("cut-final"));
    cut(&ran, "run.mcap", &rec);
    cut(&ran, "trace.csv", &tr);
    cut(&ran, "particles_final.csv", &fin);
    let o = |n: &str| s(&d.join(n));
    let cases: Vec<FileCase> = vec![
        (
            "replay of a recording cut in half",
            args(&["replay", &s(&rec), "--out", &o("o1")]),
            &["run.mcap"],
        ),
        (
            "compare with a trace cut inside a row",
            args(&["compare", &s(&ran), &s(&tr), "--out", &o("o2")]),
            &["trace.csv"],
        ),
        (
            "analyze sandpile of a run whose final particles are cut inside a row",
            args(&["analyze", "sandpile", &s(&fin), "--out", &o("o3")]),
            &["cut-final"],
        ),
    ];
    refuse_commands(d, &cases);
}
