//! Running a scene: one run loop ([`skeleton`]) drives an [`engine::Engine`], the native
//! solver ([`native`]) or the external engines ([`external`]), and the [`observers`]
//! (outputs, recording, analysis, watchdog, progress) see its frames. Both modes leave the
//! same outputs in the run folder.

pub mod engine;
pub mod error;
pub mod external;
pub mod native;
pub mod observers;
pub mod skeleton;
pub mod watchdog;

pub use error::RunError;

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

/// Set by Ctrl-C; runs poll it and stop with status "interrupted".
pub static INTERRUPTED: AtomicBool = AtomicBool::new(false);

pub fn interrupted() -> bool {
    INTERRUPTED.load(Ordering::Relaxed)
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
    pub progress: bool,
}

/// Where external mode finds its engines.
pub struct Engines {
    pub liggghts: PathBuf,
    /// The OpenFOAM set-up, for a scene with a fluid.
    pub openfoam: Option<external::openfoam::FoamSetup>,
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
    let spec = |analysis| skeleton::RunSpec {
        scene,
        source,
        opts,
        record,
        extra: Vec::new(),
        analysis,
    };
    match engines {
        Some(e) => {
            let mut engine = external::ExternalEngine::new(scene, &e.liggghts, e.openfoam.clone());
            let analysis = crate::analysis::for_run(scene, engine.fluid());
            skeleton::run(&mut engine, spec(analysis))
        }
        None => {
            let mut engine = native::NativeEngine::new(scene);
            let analysis = crate::analysis::for_run(scene, engine.model().fluid.as_ref());
            skeleton::run(&mut engine, spec(analysis))
        }
    }
}

/// Prepares the run folder: refuses one that already holds a run unless `overwrite`.
pub fn prepare_out_dir(out: &Path, overwrite: bool) -> Result<(), String> {
    if out.join("summary.json").exists() && !overwrite {
        return Err(format!(
            "{} already holds a run (summary.json); choose another --out or pass --overwrite",
            out.display()
        ));
    }
    std::fs::create_dir_all(out).map_err(|e| format!("cannot create {}: {e}", out.display()))
}

/// A fresh folder under `runs/`: `runs/STEM-YYYYmmdd-HHMMSS[-k]`, where STEM comes from the
/// scene argument of the command line (a built-in's name or the file's stem), never from a
/// string inside the scene ([`crate::scene::names`]).
pub fn default_out_dir(scene_arg: &str) -> PathBuf {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0);
    let (days, rem) = (secs / 86_400, secs % 86_400);
    let (y, m, d) = civil_from_days(days as i64);
    let stamp = format!(
        "{y:04}{m:02}{d:02}-{:02}{:02}{:02}",
        rem / 3600,
        (rem / 60) % 60,
        rem % 60
    );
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

/// Days since 1970-01-01 to a (year, month, day) date (H. Hinnant's algorithm).
fn civil_from_days(z: i64) -> (i64, u32, u32) {
    let z = z + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    (yoe + era * 400 + i64::from(m <= 2), m, d)
}
