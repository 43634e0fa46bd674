//! How many particles LIGGGHTS inserted and removed, for summary.json.
//!
//! LIGGGHTS deletes atoms that leave its `boundary f f f` box without counting them, so the
//! count removed is what went in (the initial particles and what the pour inserted, the
//! pour fix's `f_ins[1]`) less what is still there.

use super::driver::Driver;
use super::dump::Atoms;
use super::error::EngineError;
use crate::scene::format::Scene;

/// The LIGGGHTS variable holding the number the pour inserted.
pub const INSERTED: &str = "bridge_inserted";

/// The number the pour inserted so far (None without a pour).
pub fn inserted(lg: &mut Driver, scene: &Scene) -> Result<Option<u64>, EngineError> {
    if scene.pour.is_none() {
        return Ok(None);
    }
    let tag = "@bridge inserted";
    let lines = lg.command_output(
        &format!("print \"{tag} ${{{INSERTED}}}\""),
        "@bridge inserted done",
    )?;
    lines
        .iter()
        .filter_map(|l| l.trim().strip_prefix(tag))
        .find_map(|v| v.trim().parse::<f64>().ok())
        .map(|v| Some(v.round() as u64))
        .ok_or(EngineError::NoAnswer {
            what: "the inserted count",
            lines,
        })
}

/// (removed, inserted) for the summary: `inserted` from LIGGGHTS where it answered, else
/// the poured particles still present (which undercounts both).
pub fn tally(scene: &Scene, atoms: &Atoms, inserted: Option<u64>) -> (u64, Option<u64>) {
    let initial: std::collections::HashSet<u64> = scene.particles.iter().map(|p| p.id).collect();
    let present_poured = atoms.id.iter().filter(|id| !initial.contains(id)).count() as u64;
    let present_initial = atoms.len() as u64 - present_poured;
    let lost_initial = initial.len() as u64 - present_initial;
    match (scene.pour.is_some(), inserted) {
        (false, _) => (lost_initial, None),
        (true, Some(n)) => (lost_initial + n.saturating_sub(present_poured), Some(n)),
        (true, None) => (lost_initial, Some(present_poured)),
    }
}
