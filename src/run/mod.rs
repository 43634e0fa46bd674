//! Running a scene: one run loop ([`skeleton`]) drives an [`engine::Engine`], the native
//! solver ([`native`]) or the external engines ([`external`]), and the [`observers`]
//! (outputs, recording, analysis, watchdog, progress) see its frames. Both modes leave the
//! same outputs in the run folder.

pub mod checkpoint;
pub mod engine;
pub mod error;
pub mod external;
pub mod finite;
pub mod native;
pub mod observers;
pub mod sandpile_end;
pub mod skeleton;
pub mod stop;
pub mod watchdog;

pub use error::RunError;

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicI32, Ordering};

/// Set to stop a run as an interruption from inside the process; runs poll it (and the
/// signals of [`catch_signals`]) and stop with status "interrupted".
pub static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// The number of the signal that asked the run to stop (0: none).
static SIGNALLED: AtomicI32 = AtomicI32::new(0);

/// SIGINT and SIGTERM stop the run, with every output flushed, the summary "interrupted"
/// and the engines stopped; a second one kills the engines and ends the process at once
/// (exit 128 + the signal).
/// tokio::signal on a thread of its own with a current-thread runtime, which sets a flag and
/// a tokio watch channel: the native solver and the run skeleton stay synchronous and poll
/// [`interrupted`]; the external exchange loop's waits select over [`interruption`], so a
/// signal stops the engines in the middle of a chunk. Returns once both handlers are
/// installed.
pub fn catch_signals() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let (ready, installed) = std::sync::mpsc::channel();
        let spawned = std::thread::Builder::new()
            .name("bridge-signals".into())
            .spawn(move || wait_for_signals(ready));
        if spawned.is_ok() {
            // The handlers are in place before the run starts (false: they could not be).
            let _ = installed.recv();
        }
    });
}

fn wait_for_signals(ready: std::sync::mpsc::Sender<bool>) {
    use tokio::signal::unix::{signal, SignalKind};
    let rt = tokio::runtime::Builder::new_current_thread()
        .enable_io()
        .build();
    let Ok(rt) = rt else {
        let _ = ready.send(false);
        return;
    };
    rt.block_on(async {
        let (Ok(mut int), Ok(mut term)) = (
            signal(SignalKind::interrupt()),
            signal(SignalKind::terminate()),
        ) else {
            let _ = ready.send(false);
            return;
        };
        let _ = ready.send(true);
        loop {
            let sig = tokio::select! {
                _ = int.recv() => nix::libc::SIGINT,
                _ = term.recv() => nix::libc::SIGTERM,
            };
            if SIGNALLED
                .compare_exchange(0, sig, Ordering::SeqCst, Ordering::SeqCst)
                .is_err()
            {
                external::groups::kill_all();
                std::process::exit(128 + sig);
            }
            stop_channel().send_replace(sig);
        }
    });
}

/// The signal of [`catch_signals`] as a tokio watch channel (0: none yet), for async waits.
fn stop_channel() -> &'static tokio::sync::watch::Sender<i32> {
    static TX: std::sync::OnceLock<tokio::sync::watch::Sender<i32>> = std::sync::OnceLock::new();
    TX.get_or_init(|| tokio::sync::watch::channel(0).0)
}

/// Resolves once SIGINT or SIGTERM has asked the run to stop (at once when one has): the
/// shutdown future that every wait of the external exchange loop selects over. Works on
/// any tokio runtime (the channel is fed from the signal thread's own).
pub async fn interruption() {
    let mut rx = stop_channel().subscribe();
    // The sender is static and never dropped: this only returns on a signal.
    let _ = rx.wait_for(|sig| *sig != 0).await;
}

/// The signal that interrupted the run, if one did.
pub fn signal() -> Option<i32> {
    match SIGNALLED.load(Ordering::Relaxed) {
        0 => None,
        s => Some(s),
    }
}

/// The exit status of an interrupted run: 128 + the signal (130 for SIGINT, 143 for
/// SIGTERM), as a shell reports a process the signal killed.
pub fn interrupted_exit_code() -> i32 {
    128 + signal().unwrap_or(nix::libc::SIGINT)
}

pub fn interrupted() -> bool {
    INTERRUPTED.load(Ordering::Relaxed) || signal().is_some()
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    Native,
    External,
}

impl Mode {
    pub fn name(&self) -> &'static str {
        match self {
            Mode::Native => "native",
            Mode::External => "external",
        }
    }
}

pub struct RunOptions {
    pub out: PathBuf,
    pub progress: ProgressMode,
}

/// How a run shows its progress on stderr.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ProgressMode {
    /// A bar redrawn in place (stderr is a terminal).
    Bar,
    /// A plain line every few seconds (CI logs, nohup).
    Lines,
    /// Nothing.
    Off,
}

/// Where external mode finds its engines.
pub struct Engines {
    pub liggghts: PathBuf,
    /// The OpenFOAM set-up, for a scene with a fluid.
    pub openfoam: Option<external::openfoam::FoamSetup>,
    /// MPI ranks per engine (`--np`).
    pub ranks: external::mpi::Ranks,
}

/// The observers a scene asks for beyond the standard ones: its `stop` criterion, and the
/// sandpile analysis at the end of a run whose `analysis` is `sandpile`.
fn scene_observers(
    scene: &crate::scene::Scene,
    materials: &[String],
    out: &Path,
) -> Vec<Box<dyn engine::Observer>> {
    let mut v: Vec<Box<dyn engine::Observer>> = Vec::new();
    if let Some(s) = stop::KineticStop::new(scene, materials, out) {
        v.push(Box::new(s));
    }
    if scene.analysis == Some(crate::scene::format::Analysis::Sandpile) {
        v.push(Box::new(sandpile_end::SandpileEnd));
    }
    v
}

/// Runs a validated scene in `mode` (`engines` for external mode) with every standard output,
/// recording when `record` is given; the summary says how it ended.
pub fn run(
    scene: &crate::scene::Scene,
    source: &str,
    opts: &RunOptions,
    engines: Option<&Engines>,
    record: Option<crate::output::record::RecordOptions>,
) -> crate::output::summary::Summary {
    run_from(scene, source, opts, engines, record, None)
}

/// Continues a run from a checkpoint of its folder `opts.out` (`bridge resume`), natively
/// or with `engines` for an external run: the outputs go on from the checkpoint's rows as if
/// the run had never stopped.
pub fn resume(
    scene: &crate::scene::Scene,
    opts: &RunOptions,
    from: checkpoint::Checkpoint,
    engines: Option<&Engines>,
) -> crate::output::summary::Summary {
    let record = checkpoint::record_of(from.record.as_deref());
    let source = from.source.clone();
    run_from(scene, &source, opts, engines, record, Some(from))
}

fn run_from(
    scene: &crate::scene::Scene,
    source: &str,
    opts: &RunOptions,
    engines: Option<&Engines>,
    record: Option<crate::output::record::RecordOptions>,
    resume: Option<checkpoint::Checkpoint>,
) -> crate::output::summary::Summary {
    use engine::Engine;
    let spec = |analysis, materials: &[String]| skeleton::RunSpec {
        scene,
        source,
        opts,
        record,
        extra: scene_observers(scene, materials, &opts.out),
        analysis,
        resume: resume.clone(),
    };
    match engines {
        Some(e) => {
            let mut engine = external::ExternalEngine::new(scene, &e.liggghts, e.openfoam.clone())
                .with_ranks(e.ranks.clone());
            let analysis = crate::analysis::for_run(scene, engine.fluid());
            let s = spec(analysis, engine.materials());
            skeleton::run(&mut engine, s)
        }
        None => {
            let mut engine = native::NativeEngine::new(scene);
            let analysis = crate::analysis::for_run(scene, engine.model().fluid.as_ref());
            let s = spec(analysis, engine.materials());
            skeleton::run(&mut engine, s)
        }
    }
}

/// Prepares the run folder: refuses one that already holds a run unless `overwrite`.
pub fn prepare_out_dir(out: &Path, overwrite: bool) -> Result<(), error::OutDirError> {
    use error::OutDirError;
    let dir = || out.to_path_buf();
    if out.join("summary.json").exists() && !overwrite {
        return Err(OutDirError::HoldsRun(dir()));
    }
    std::fs::create_dir_all(out).map_err(|source| OutDirError::Create { dir: dir(), source })?;
    // Writable? Known now rather than at the first output.
    let probe = out.join(".bridge-write-test");
    std::fs::write(&probe, b"")
        .and_then(|()| std::fs::remove_file(&probe))
        .map_err(|source| OutDirError::NotWritable { dir: dir(), source })
}

/// A fresh folder under `runs/`: `runs/STEM-YYYYmmdd-HHMMSS[-k]`, where STEM comes from the
/// scene argument of the command line (a built-in's name or the file's stem), never from a
/// string inside the scene ([`crate::scene::names`]).
pub fn default_out_dir(scene_arg: &str) -> PathBuf {
    let stamp = utc_stamp(time::OffsetDateTime::now_utc());
    let safe = crate::scene::names::folder_stem(scene_arg);
    let base = PathBuf::from("runs").join(format!("{safe}-{stamp}"));
    let mut dir = base.clone();
    let mut k = 1;
    while dir.exists() {
        dir = PathBuf::from(format!("{}-{k}", base.display()));
        k += 1;
    }
    dir
}

/// `YYYYmmdd-HHMMSS` of a time, in UTC.
fn utc_stamp(t: time::OffsetDateTime) -> String {
    let format = time::macros::format_description!("[year][month][day]-[hour][minute][second]");
    t.to_offset(time::UtcOffset::UTC)
        .format(format)
        .expect("a UTC date has every component of the format")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stamps_are_utc_dates() {
        // 1797298328 s after the epoch is 2026-12-15 01:32:08 UTC; day 0 and a leap day.
        let at = |s: i64| utc_stamp(time::OffsetDateTime::from_unix_timestamp(s).unwrap());
        assert_eq!(at(1_797_298_328), "20261215-013208");
        assert_eq!(at(0), "19700101-000000");
        assert_eq!(at(951_782_400 + 86_399), "20000229-235959");
        // A time given with an offset is shown in UTC.
        let plus2 = time::OffsetDateTime::from_unix_timestamp(0)
            .unwrap()
            .to_offset(time::UtcOffset::from_hms(2, 0, 0).unwrap());
        assert_eq!(utc_stamp(plus2), "19700101-000000");
    }
}
