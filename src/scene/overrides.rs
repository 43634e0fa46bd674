//! `--set PATH=VALUE`: override any scene field by its dotted path before parsing.
//! Path segments are object keys or array indices (`particles.0.diameter`); VALUE is read
//! as JSON when it parses as JSON (numbers, booleans, arrays, objects, quoted strings) and
//! as a plain string otherwise (`--set contact.model=hooke`).

use serde_json::Value;

use super::error::SceneError;

pub fn apply(root: &mut Value, assignment: &str) -> Result<(), SceneError> {
    let Some((path, raw)) = assignment.split_once('=') else {
        return Err(SceneError::new(
            "--set",
            format!("'{assignment}' is not PATH=VALUE"),
        ));
    };
    let path = path.trim();
    if path.is_empty() {
        return Err(SceneError::new("--set", "empty path"));
    }
    let value: Value = serde_json::from_str(raw).unwrap_or_else(|_| Value::String(raw.into()));
    let segments: Vec<&str> = path.split('.').collect();
    let mut cur = root;
    for (k, seg) in segments.iter().enumerate() {
        let last = k + 1 == segments.len();
        let here = segments[..=k].join(".");
        cur = match cur {
            Value::Array(items) => {
                let idx: usize = seg.parse().map_err(|_| {
                    SceneError::new(&here, "this is a list: the path needs an index here")
                })?;
                let len = items.len();
                items.get_mut(idx).ok_or_else(|| {
                    SceneError::new(&here, format!("index {idx} out of range (list of {len})"))
                })?
            }
            Value::Object(map) => {
                if !map.contains_key(*seg) && !last && k == 1 && segments[0] == "materials" {
                    return Err(no_such_material(&here, seg, map));
                }
                if !map.contains_key(*seg) {
                    map.insert(
                        seg.to_string(),
                        if last {
                            Value::Null
                        } else {
                            Value::Object(Default::default())
                        },
                    );
                }
                map.get_mut(*seg).expect("inserted above")
            }
            Value::Null => {
                *cur = Value::Object(Default::default());
                let Value::Object(map) = cur else {
                    unreachable!()
                };
                map.entry(seg.to_string()).or_insert(Value::Null)
            }
            _ => {
                return Err(SceneError::new(
                    segments[..k].join("."),
                    "is a value, not an object: cannot set a field inside it",
                ))
            }
        };
    }
    *cur = value;
    Ok(())
}

/// `--set materials.NAME.FIELD=...` with no material NAME: setting one field would make a
/// material with that field only, which then fails with "missing field"; say which exist.
fn no_such_material(here: &str, name: &str, map: &serde_json::Map<String, Value>) -> SceneError {
    let known: Vec<String> = map.keys().map(|k| super::names::quoted(k)).collect();
    SceneError::new(
        here,
        format!(
            "no material {} in the scene (materials: {}); set a field of one of those, or add a whole material with --set '{here}={{\"density\": ..., \"youngs_modulus\": ..., ...}}'",
            super::names::quoted(name),
            known.join(", ")
        ),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn sets_numbers_strings_and_indices() {
        let mut v = json!({"time": {"end": 1.0}, "particles": [{"diameter": 1.0}]});
        apply(&mut v, "time.end=0.1").unwrap();
        apply(&mut v, "contact.model=hooke").unwrap();
        apply(&mut v, "particles.0.diameter=2e-3").unwrap();
        apply(&mut v, "gravity=[0,0,-1]").unwrap();
        assert_eq!(v["time"]["end"], json!(0.1));
        assert_eq!(v["contact"]["model"], json!("hooke"));
        assert_eq!(v["particles"][0]["diameter"], json!(2e-3));
        assert_eq!(v["gravity"], json!([0, 0, -1]));
        assert!(apply(&mut v, "particles.3.diameter=1").is_err());
        assert!(apply(&mut v, "time.end.x=1").is_err());
    }
}
