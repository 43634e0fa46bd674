//! Scene errors: each names the field (a dotted path) and the reason.

use std::fmt;

#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{}: {}", printable(.field), printable(.reason))]
pub struct SceneError {
    /// Dotted path of the offending field (`materials.sand.density`), or `scene` for the
    /// file as a whole.
    pub field: String,
    pub reason: String,
}

impl SceneError {
    pub fn new(field: impl Into<String>, reason: impl Into<String>) -> Self {
        Self {
            field: field.into(),
            reason: reason.into(),
        }
    }
}

/// Control characters from a scene (a newline in a name, a terminal escape) never reach the
/// terminal raw: they are shown escaped.
fn printable(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_control() {
                c.escape_debug().to_string()
            } else {
                c.to_string()
            }
        })
        .collect()
}

/// All problems found in one scene.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{}", Listed(.0))]
pub struct SceneErrors(pub Vec<SceneError>);

/// "invalid scene (N problems):" and one indented line per problem.
struct Listed<'a>(&'a [SceneError]);

impl fmt::Display for Listed<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let n = self.0.len();
        writeln!(
            f,
            "invalid scene ({n} problem{}):",
            if n == 1 { "" } else { "s" }
        )?;
        for e in self.0 {
            writeln!(f, "  {e}")?;
        }
        Ok(())
    }
}

impl From<SceneError> for SceneErrors {
    fn from(e: SceneError) -> Self {
        SceneErrors(vec![e])
    }
}

/// The closest of `candidates` to `word`, if it is close enough to be a likely typo.
pub fn closest<'a>(word: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    candidates
        .into_iter()
        .map(|c| (strsim::jaro_winkler(word, c), c))
        .filter(|(s, _)| *s > 0.8)
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, c)| c)
}

/// Rewrites serde's messages for unknown keys and values into "did you mean" form.
pub fn explain_serde_message(msg: &str) -> String {
    // serde: "unknown field `densty`, expected one of `density`, `youngs_modulus`"
    //        "unknown variant `hertzz`, expected `hertz` or `hooke`"
    for what in ["field", "variant"] {
        let head = format!("unknown {what} `");
        if let Some(rest) = msg.strip_prefix(&head) {
            let Some(end) = rest.find('`') else { break };
            let word = &rest[..end];
            let candidates: Vec<&str> = rest[end + 1..].split('`').skip(1).step_by(2).collect();
            let kind = if what == "field" { "key" } else { "value" };
            let known = if candidates.is_empty() {
                "this object takes no keys".to_string()
            } else {
                format!("known: {}", candidates.join(", "))
            };
            return match closest(word, candidates.iter().copied()) {
                Some(c) => format!("unknown {kind} '{word}'; did you mean '{c}'? ({known})"),
                None => format!("unknown {kind} '{word}' ({known})"),
            };
        }
    }
    if msg.contains("untagged enum StopRegion") {
        return "must be \"panel\", \"all\", {\"type\": \"box\", \"min\", \"max\"} or {\"type\": \"cylinder\", \"center\", \"radius\", \"height\"[, \"axis\"]}".into();
    }
    if msg.contains("untagged enum Trace") {
        return "must be a list of particle ids or \"all\"".into();
    }
    msg.to_string()
}
