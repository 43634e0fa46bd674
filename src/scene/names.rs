//! The strings a scene may hold, and why.
//!
//! Scene files are shared (examples, colleagues' set-ups, supplementary data), and some of
//! their strings would otherwise reach files that other programs interpret: a LIGGGHTS input
//! runs `shell` commands and stops a comment at a newline, an OpenFOAM dictionary compiles
//! `#codeStream` blocks and reads `#include` files, a shell splits on spaces and expands `$`.
//! Two rules keep a scene from running anything:
//!
//! 1. Every name a scene sets is checked here against a small alphabet with a bounded length
//!    ([`check`]); the error names the field and shows the offending value escaped.
//! 2. No scene string is written into an engine's input, a command line or a file path:
//!    materials become LIGGGHTS atom types by index, probes become cell indices, the scene's
//!    name stays in bridge's own outputs (summary.json, reports). Run folders are named from
//!    the command line, never from the scene.
//!
//! The alphabets (docs/scene-format.md, "Names"):
//! - scene name and probe names: letters, digits, `_`, `-`, `.` and single inner spaces;
//! - material names: letters, digits, `_` and `-` (they are keys in `--set` paths such as
//!   `materials.sand.density`, so no dots and no spaces);
//! - all: ASCII only, first character a letter or digit, at most [`MAX_NAME`] characters.
//!
//! The description is free text for people: printable characters on one line (no control
//! characters: no newline, tab, NUL or terminal escape), at most [`MAX_DESCRIPTION`]
//! characters; it is never written outside scene.json and bridge's reports.

use super::error::SceneError;

/// Longest name (characters).
pub const MAX_NAME: usize = 64;
/// Longest description (characters).
pub const MAX_DESCRIPTION: usize = 4000;

/// What a name is used for, which sets its alphabet.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// The scene's and probes' names: may hold `.` and inner spaces.
    Label,
    /// Material names: keys of `--set` paths.
    Key,
}

fn allowed(c: char, kind: Kind) -> bool {
    c.is_ascii_alphanumeric()
        || c == '_'
        || c == '-'
        || (kind == Kind::Label && (c == '.' || c == ' '))
}

/// A value as it may be shown in an error: escaped (no control characters reach the
/// terminal) and cut to a readable length.
pub fn shown(value: &str) -> String {
    let cut: String = value.chars().take(40).collect();
    let more = if value.chars().count() > 40 {
        format!("... ({} characters)", value.chars().count())
    } else {
        String::new()
    };
    format!("\"{}\"{more}", cut.escape_debug())
}

/// A name as messages quote it: `'sand'`, or [`shown`] when it holds control characters or
/// is long.
pub fn quoted(value: &str) -> String {
    if value.chars().count() <= MAX_NAME && !value.chars().any(char::is_control) {
        format!("'{value}'")
    } else {
        shown(value)
    }
}

/// Checks one name; Err names `field` and says what is allowed.
pub fn check(field: &str, value: &str, kind: Kind) -> Result<(), SceneError> {
    let what = match kind {
        Kind::Label => "letters, digits, '_', '-', '.' and single spaces between words",
        Kind::Key => "letters, digits, '_' and '-'",
    };
    let fail = |why: String| {
        Err(SceneError::new(
            field,
            format!(
                "{why}; names may hold {what} (ASCII), start with a letter or digit and have at most {MAX_NAME} characters (docs/scene-format.md, Names)"
            ),
        ))
    };
    let n = value.chars().count();
    if n == 0 || value.trim().is_empty() {
        return fail("must not be empty".into());
    }
    if n > MAX_NAME {
        return fail(format!("is {n} characters long"));
    }
    if let Some(c) = value.chars().find(|&c| !allowed(c, kind)) {
        return fail(format!(
            "{} holds the character {}",
            shown(value),
            shown(&c.to_string())
        ));
    }
    if !value.starts_with(|c: char| c.is_ascii_alphanumeric()) {
        return fail(format!("{} starts with {:?}", shown(value), &value[..1]));
    }
    if value.ends_with(' ') || value.contains("  ") {
        return fail(format!("{} has a trailing or double space", shown(value)));
    }
    Ok(())
}

/// Checks the free-text description.
pub fn check_description(field: &str, value: &str) -> Result<(), SceneError> {
    let n = value.chars().count();
    if n > MAX_DESCRIPTION {
        return Err(SceneError::new(
            field,
            format!("is {n} characters long; at most {MAX_DESCRIPTION}"),
        ));
    }
    if let Some(c) = value.chars().find(|c| c.is_control()) {
        return Err(SceneError::new(
            field,
            format!(
                "holds the control character {}; a description is printable text on one line",
                shown(&c.to_string())
            ),
        ));
    }
    Ok(())
}

/// A safe folder-name stem from a command-line argument (a scene file or a built-in name):
/// the file stem with anything outside `[A-Za-z0-9_-]` replaced by `_`, at most 64 bytes.
pub fn folder_stem(arg: &str) -> String {
    let stem = std::path::Path::new(arg)
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let safe: String = stem
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .take(MAX_NAME)
        .collect();
    if safe.is_empty() {
        "scene".into()
    } else {
        safe
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plain_names_pass() {
        for n in ["sand", "glass-beads_2", "A1"] {
            assert!(check("f", n, Kind::Key).is_ok(), "{n}");
            assert!(check("f", n, Kind::Label).is_ok(), "{n}");
        }
        for n in ["settling 1 mm", "run.v2", "wet pile"] {
            assert!(check("f", n, Kind::Label).is_ok(), "{n}");
            assert!(check("f", n, Kind::Key).is_err(), "{n}");
        }
    }

    #[test]
    fn dangerous_names_fail_and_are_shown_escaped() {
        let bad = [
            "evil\nshell touch pwned",
            "a#b",
            "a\"b",
            "$HOME",
            "#codeStream",
            "#include",
            "../up",
            "..",
            "nul\0",
            "tab\there",
            "é",
            " lead",
            "trail ",
            "two  spaces",
            "-dash",
            ".hidden",
            "",
            "   ",
        ];
        for n in bad {
            let e = check("materials", n, Kind::Label).expect_err(n);
            assert_eq!(e.field, "materials");
            assert!(!e.reason.contains('\n') && !e.reason.contains('\0'), "{n}");
        }
        let long = "a".repeat(MAX_NAME + 1);
        assert!(check("name", &long, Kind::Label).is_err());
        assert!(check("name", &"a".repeat(MAX_NAME), Kind::Label).is_ok());
    }

    #[test]
    fn descriptions_are_text() {
        assert!(check_description("description", "Text with $, # and \"quotes\".").is_ok());
        assert!(check_description("description", "bell\u{7}").is_err());
        assert!(check_description("description", "two\nlines").is_err());
        assert!(check_description("description", &"x".repeat(MAX_DESCRIPTION + 1)).is_err());
    }

    #[test]
    fn folder_stems_are_safe() {
        assert_eq!(folder_stem("scenes/my pile.json"), "my_pile");
        assert_eq!(folder_stem("settling"), "settling");
        assert_eq!(folder_stem("../../etc/x;rm -rf"), "x_rm_-rf");
        assert_eq!(folder_stem(""), "scene");
    }
}
