//! `summary.json`: written when a run starts (status "running") and rewritten at its end.

use std::path::Path;

use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};

#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    Running,
    Completed,
    Failed,
    Interrupted,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Summary {
    /// The scene's name.
    pub scene: String,
    /// Where the scene came from: a file path or `built-in:NAME`.
    pub source: String,
    /// "native" or "external".
    pub mode: String,
    pub status: Status,
    /// What ended the run: "time.end", a stop criterion (e.g. "at rest: ..."), "interrupt"
    /// or "error".
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ended_by: Option<String>,
    pub error: Option<String>,
    pub wall_seconds: f64,
    pub simulated_time: f64,
    pub dem_steps: u64,
    pub cfd_steps: u64,
    pub exchanges: u64,
    /// Particles at the end.
    pub particles: usize,
    /// Particles that left the domain.
    pub removed: u64,
    /// The models that actually ran.
    pub modules: Vec<String>,
    /// Scene-specific figures.
    pub metrics: Map<String, Value>,
    pub threads: usize,
    pub bridge_version: String,
}

impl Summary {
    pub fn write(&self, dir: &Path) -> std::io::Result<()> {
        let text = serde_json::to_string_pretty(self).expect("summary serialises");
        super::write_atomic(&dir.join("summary.json"), text.as_bytes())
    }
}
