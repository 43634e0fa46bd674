//! Scenes: the file format, overrides from the command line, validation, built-ins, and
//! the stability figures `bridge check` reports.

pub mod builtin;
pub mod error;
pub mod fluid_stability;
pub mod format;
pub mod free_surface;
pub mod names;
pub mod overrides;
pub mod placement;
pub mod solver;
pub mod stability;
pub mod units;
pub mod validate;

use std::path::Path;

pub use error::{SceneError, SceneErrors};
pub use format::Scene;
use serde_json::Value;
pub use solver::v3;

/// A scene argument: a file path, or the name of a built-in scene.
pub fn load_source(arg: &str) -> Result<(Value, String), SceneErrors> {
    let path = Path::new(arg);
    if path.is_file() {
        let text = std::fs::read_to_string(path).map_err(|e| {
            SceneError::new("scene", format!("cannot read {}: {e}", path.display()))
        })?;
        Ok((parse_json(&text, arg)?, arg.to_string()))
    } else if let Some(text) = builtin::get(arg) {
        Ok((parse_json(&text, arg)?, format!("built-in:{arg}")))
    } else {
        let names: Vec<&str> = builtin::list().iter().map(|b| b.name.as_str()).collect();
        let hint = match error::closest(arg, names.iter().copied()) {
            Some(c) => format!("; did you mean the built-in '{c}'?"),
            None => format!(" (built-ins: {})", names.join(", ")),
        };
        Err(SceneError::new(
            "scene",
            format!("'{arg}' is neither a scene file nor a built-in scene{hint}"),
        )
        .into())
    }
}

/// JSON text to a value; syntax errors name the line and column.
pub fn parse_json(text: &str, origin: &str) -> Result<Value, SceneErrors> {
    serde_json::from_str(text).map_err(|e| {
        SceneError::new(
            "scene",
            format!(
                "malformed JSON in {origin} at line {} column {}: {e}",
                e.line(),
                e.column()
            ),
        )
        .into()
    })
}

/// A JSON value to a [`Scene`]; errors name the field and suggest the closest known key.
pub fn from_value(v: Value) -> Result<Scene, SceneErrors> {
    serde_path_to_error::deserialize::<_, Scene>(v).map_err(|e| {
        let path = e.path().to_string();
        let field = if path == "." || path.is_empty() {
            "scene".to_string()
        } else {
            path
        };
        // serde_json appends no position for Value input; keep only the message.
        let msg = e.into_inner().to_string();
        SceneError::new(field, error::explain_serde_message(&msg)).into()
    })
}

/// Reads, overrides and parses a scene (no validation). A type error in a file read as
/// it is (no `--set`) also gives its line and column in the file.
pub fn parse(arg: &str, sets: &[String]) -> Result<(Scene, String), SceneErrors> {
    let (mut v, origin) = load_source(arg)?;
    for s in sets {
        overrides::apply(&mut v, s)?;
    }
    match from_value(v) {
        Ok(scene) => Ok((scene, origin)),
        Err(mut e) => {
            if sets.is_empty() {
                if let Some((line, column)) = error_position(arg) {
                    for x in &mut e.0 {
                        x.reason
                            .push_str(&format!(" (at line {line} column {column} of {arg})"));
                    }
                }
            }
            Err(e)
        }
    }
}

/// Where in the file `arg` deserialising a [`Scene`] stops (serde_json counts lines and
/// columns from 1), for a file that is valid JSON but not a valid scene.
fn error_position(arg: &str) -> Option<(usize, usize)> {
    let text = std::fs::read_to_string(Path::new(arg)).ok()?;
    let mut de = serde_json::Deserializer::from_str(&text);
    let e = serde_path_to_error::deserialize::<_, Scene>(&mut de).err()?;
    let inner = e.inner();
    (inner.line() > 0).then(|| (inner.line(), inner.column()))
}

/// Reads, overrides, parses and validates a scene: what `run` and `check` share.
pub fn prepare(arg: &str, sets: &[String]) -> Result<(Scene, String), SceneErrors> {
    let (scene, origin) = parse(arg, sets)?;
    validate::validate(&scene)?;
    Ok((scene, origin))
}
