//! Tells the tests whether external mode is set up on this machine, so that the tests that
//! need the engines are marked ignored (and counted as such in `cargo test`'s summary) when
//! it is not, instead of passing without running:
//!
//! - `cfg(external_liggghts)`: `liggghts` is on PATH (the dry external tests need only it);
//! - `cfg(chromium)`: `chromium` is on PATH (tests/report_render.rs renders the example
//!   reports in it; Debian's package, installed by `.ci/run`);
//! - `cfg(external_engines)`: `bridge setup --check` would pass: the same script
//!   (openfoam-case-templates/setup/setup-openfoam.sh --check) run on the same cache folder
//!   (`$BRIDGE_CACHE`, default `$HOME/.cache/bridge`).
//!
//! Cargo re-runs this script when PATH, HOME or BRIDGE_CACHE change, when a PATH folder
//! changes (installing a package adds files to /usr/bin), when dpkg's status changes, and
//! when a file the check looks at appears, changes or goes. A missing file is watched through
//! its nearest folder that exists inside the cache folder: a missing path itself would make
//! cargo re-run the script, and so rebuild the whole crate, on every build. The one case left
//! unwatched (the cache folder itself missing, the engines' packages already installed, then
//! `bridge setup external`) is caught by tests/external_setup.rs, which fails and says to
//! rebuild.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

const SCRIPT: &str = "openfoam-case-templates/setup/setup-openfoam.sh";

fn main() {
    println!("cargo::rustc-check-cfg=cfg(external_liggghts)");
    println!("cargo::rustc-check-cfg=cfg(external_engines)");
    println!("cargo::rustc-check-cfg=cfg(chromium)");
    println!("cargo::rerun-if-changed=build.rs");
    println!("cargo::rerun-if-changed={SCRIPT}");
    println!("cargo::rerun-if-changed=openfoam-case-templates/solver");
    for var in ["PATH", "HOME", "BRIDGE_CACHE"] {
        println!("cargo::rerun-if-env-changed={var}");
    }

    let path_dirs: Vec<PathBuf> = std::env::var_os("PATH")
        .map(|p| std::env::split_paths(&p).collect())
        .unwrap_or_default();
    let mut watched: Vec<PathBuf> = Vec::new();
    // Absolute PATH folders that exist (a relative one would be this package's folder).
    for d in &path_dirs {
        if d.is_absolute() && d.is_dir() {
            watched.push(d.clone());
        }
    }
    for p in ["/usr/bin", "/var/lib/dpkg/status"] {
        if Path::new(p).exists() {
            watched.push(p.into());
        }
    }

    let liggghts = path_dirs.iter().any(|d| d.join("liggghts").is_file());
    if liggghts {
        println!("cargo::rustc-cfg=external_liggghts");
    }

    if path_dirs.iter().any(|d| d.join("chromium").is_file()) {
        println!("cargo::rustc-cfg=chromium");
    }

    let root = cache_root();
    let cache = root.join("openfoam-v1912");
    let tree = cache.join("OpenFOAM-v1912");
    let checked = [
        cache.join("bin/bridgeInterFoam"),
        cache.join("bin/bridgeInterFoam.stamp"),
        cache.join("env.sh"),
        tree.join("src/OpenFOAM/lnInclude/fvCFD.H"),
        tree.join("src/finiteVolume/lnInclude/fvCFD.H"),
        tree.join("wmake/wmake"),
        tree.join("platforms/tools"),
    ];
    for f in &checked {
        if f.exists() {
            watched.push(f.clone());
        } else if let Some(a) = f
            .ancestors()
            .skip(1)
            .find(|a| a.starts_with(&root) && a.is_dir())
        {
            watched.push(a.to_path_buf());
        }
    }
    watched.sort();
    watched.dedup();
    for w in &watched {
        println!("cargo::rerun-if-changed={}", w.display());
    }

    if liggghts && setup_check_passes() {
        println!("cargo::rustc-cfg=external_engines");
    }
}

/// `$BRIDGE_CACHE` (when not empty, as the setup script reads it), else
/// `$HOME/.cache/bridge`, else /tmp/bridge-cache (src/run/external/openfoam.rs `cache_dir`).
fn cache_root() -> PathBuf {
    std::env::var_os("BRIDGE_CACHE")
        .filter(|v| !v.is_empty())
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cache/bridge")))
        .unwrap_or_else(|| PathBuf::from("/tmp/bridge-cache"))
}

/// The check of `bridge setup --check`: it installs and writes nothing.
fn setup_check_passes() -> bool {
    Command::new("bash")
        .arg(SCRIPT)
        .arg("--check")
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .map(|s| s.success())
        .unwrap_or(false)
}
