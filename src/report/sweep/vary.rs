//! The grid of a sweep: `--vary` values (linked paths too), every combination of them, and
//! the label and folder name of each point.

use serde::Serialize;
use serde_json::Value;

use super::super::ArgError;

/// `--vary PATH=v1,v2,...`: values split at the commas outside brackets, so
/// `fluid.cells=[20,10,30],[10,5,15]` has two values.
#[derive(Clone, Debug, Serialize)]
pub struct Vary {
    pub path: String,
    pub values: Vec<String>,
}

impl std::str::FromStr for Vary {
    type Err = ArgError;
    fn from_str(s: &str) -> Result<Self, ArgError> {
        let (path, list) = s
            .split_once('=')
            .ok_or_else(|| ArgError::NotPathValues(s.into()))?;
        let mut values = Vec::new();
        let (mut depth, mut cur) = (0i32, String::new());
        for c in list.chars() {
            match c {
                '[' | '{' => depth += 1,
                ']' | '}' => depth -= 1,
                _ => {}
            }
            if c == ',' && depth == 0 {
                values.push(std::mem::take(&mut cur));
            } else {
                cur.push(c);
            }
        }
        values.push(cur);
        let values: Vec<String> = values.into_iter().map(|v| v.trim().to_string()).collect();
        if path.trim().is_empty() || values.iter().any(|v| v.is_empty()) {
            return Err(ArgError::EmptyPathOrValue(s.into()));
        }
        let v = Vary {
            path: path.trim().into(),
            values,
        };
        for x in &v.values {
            v.assignments(x)?;
        }
        Ok(v)
    }
}

impl Vary {
    /// The paths this varies together: `a+b+c` links three paths, whose values are arrays
    /// `[va,vb,vc]` (e.g. a Young's modulus, the wall's, and the time step it allows).
    pub fn paths(&self) -> Vec<&str> {
        self.path.split('+').map(str::trim).collect()
    }

    /// The `--set` assignments of one value.
    pub fn assignments(&self, value: &str) -> Result<Vec<(String, String)>, ArgError> {
        let paths = self.paths();
        if paths.len() == 1 {
            return Ok(vec![(self.path.clone(), value.to_string())]);
        }
        let items = match serde_json::from_str::<Value>(value) {
            Ok(Value::Array(a)) if a.len() == paths.len() => a,
            _ => {
                return Err(ArgError::LinkedValue {
                    path: self.path.clone(),
                    n: paths.len(),
                    value: value.into(),
                })
            }
        };
        Ok(paths
            .iter()
            .zip(items)
            .map(|(p, x)| {
                let text = match x {
                    Value::String(s) => s,
                    other => other.to_string(),
                };
                (p.to_string(), text)
            })
            .collect())
    }
}

/// Every combination of the varied values, the first path slowest; a linked vary gives
/// all its paths' assignments at each of its values.
pub fn grid(vary: &[Vary]) -> Vec<Vec<(String, String)>> {
    let mut g: Vec<Vec<(String, String)>> = vec![Vec::new()];
    for v in vary {
        g = g
            .into_iter()
            .flat_map(|p| {
                v.values.iter().map(move |x| {
                    let mut q = p.clone();
                    q.extend(v.assignments(x).unwrap_or_default());
                    q
                })
            })
            .collect();
    }
    g
}

/// `path=value` of each varied setting, the path by its last part. The other paths of a
/// linked vary are named too where their value is a number or a word (`interval=10
/// drag_treatment=explicit`), not where it is an object or an array (a whole `time`).
pub(super) fn label_with(settings: &[(String, String)], followers: &[&str]) -> String {
    let scalar = |v: &str| !v.starts_with('{') && !v.starts_with('[');
    settings
        .iter()
        .filter(|(p, v)| !followers.contains(&p.as_str()) || scalar(v))
        .map(|(p, v)| format!("{}={v}", p.rsplit('.').next().unwrap_or(p)))
        .collect::<Vec<_>>()
        .join(" ")
}

/// The folder-name part of a point: its first path per vary only, as before linked paths
/// were named in labels, so that `--resume` finds the runs of earlier sweeps.
pub(super) fn dir_label(settings: &[(String, String)], followers: &[&str]) -> String {
    settings
        .iter()
        .filter(|(p, _)| !followers.contains(&p.as_str()))
        .map(|(p, v)| format!("{}={v}", p.rsplit('.').next().unwrap_or(p)))
        .collect::<Vec<_>>()
        .join(" ")
}

/// The paths of linked varies after their first.
pub fn followers(vary: &[Vary]) -> Vec<&str> {
    vary.iter()
        .flat_map(|v| v.paths().into_iter().skip(1))
        .collect()
}

pub(super) fn safe(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '.' {
                c
            } else {
                '_'
            }
        })
        .collect()
}
