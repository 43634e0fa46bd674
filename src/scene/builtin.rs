//! Built-in scenes, shipped inside the binary (`bridge scenes`, `bridge scenes show NAME`).
//!
//! Most are JSON files under `builtin/`. The sandpile variants (the eight columns of the
//! paper's Table 2: dry or wet, monosized or polydisperse, rolling friction 0 or 0.1) are a
//! base scene with `--set` overrides: `bridge run sandpile-small-dry-poly-mr01` is
//! `bridge run sandpile-small` with the overrides [`variant_sets`] lists, and
//! `bridge scenes show` prints the result.

use std::borrow::Cow;
use std::sync::LazyLock;

use serde_json::Value;

pub struct Builtin {
    pub name: String,
    pub summary: String,
    source: Source,
}

enum Source {
    File(&'static str),
    /// A base built-in with overrides, and the variant's description.
    Variant {
        base: &'static str,
        sets: Vec<String>,
        description: String,
    },
}

/// The scene `bridge run` uses when given none: the coupled settling benchmark (DEM, VOF
/// fluid and the coupling, with its references; about 15 s of CPU on this project's
/// machine).
pub const DEFAULT: &str = "settling";

const FILES: &[(&str, &str, &str)] = &[
    (
        "drop",
        "the paper's settling box without fluid: a 1 mm sphere dropped 45 mm onto the floor",
        include_str!("builtin/drop.json"),
    ),
    (
        "hopper",
        "a small dry sandpile: 600 spheres poured through a conical hopper onto a disc with a ring baffle",
        include_str!("builtin/hopper.json"),
    ),
    (
        "column",
        "ten spheres stacked on a floor with Hooke contacts, settling under gravity",
        include_str!("builtin/column.json"),
    ),
    (
        "settling",
        "the paper's section 3.1: a 1 mm sphere falling through air into water in a 20 x 10 x 30 cell box (VOF, Di Felice drag; default)",
        include_str!("builtin/settling.json"),
    ),
    (
        "consolidation",
        "the paper's section 3.2: a column of 100 spheres in water settling, then consolidating under a 100 Pa surcharge (Terzaghi)",
        include_str!("builtin/consolidation.json"),
    ),
    (
        "sandpile",
        "the paper's section 4 (Table 1): 15,000 spheres of 2 mm poured through a 14 mm hopper into water onto a 5 cm panel, 70 GPa, dt 5e-7 s (many hours of computing; variants sandpile-{dry,wet}-{mono,poly}-{mr0,mr01})",
        include_str!("builtin/sandpile.json"),
    ),
    (
        "sandpile-small",
        "the sandpile shrunk to minutes: 2000 spheres onto a 25 mm panel in water, 70 MPa, dt 8e-6 s (variants sandpile-small-{dry,wet}-{mono,poly}-{mr0,mr01})",
        include_str!("builtin/sandpile-small.json"),
    ),
];

/// The polydisperse grain sizes (Fig. 5 of the paper): a sand-like S-shaped sieve curve
/// (cumulative fraction by mass) from 1 to 3 mm with its median at 2 mm.
pub const POLYDISPERSE_CURVE: &str = "[[0.001,0],[0.00125,0.04],[0.0015,0.12],[0.00175,0.28],[0.002,0.5],[0.00225,0.72],[0.0025,0.88],[0.00275,0.96],[0.003,1]]";

/// One column of Table 2: which variant of a sandpile base.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Column {
    pub wet: bool,
    pub polydisperse: bool,
    /// Rolling friction 0.1 (else 0).
    pub rolling: bool,
}

impl Column {
    /// The paper's order of Table 2: monosized first, then by rolling friction, dry before wet.
    pub const ALL: [Column; 8] = [
        Column::of(false, false, false),
        Column::of(false, false, true),
        Column::of(false, true, false),
        Column::of(false, true, true),
        Column::of(true, false, false),
        Column::of(true, false, true),
        Column::of(true, true, false),
        Column::of(true, true, true),
    ];

    pub const fn of(polydisperse: bool, rolling: bool, wet: bool) -> Column {
        Column {
            wet,
            polydisperse,
            rolling,
        }
    }

    /// `dry-mono-mr0` and so on.
    pub fn suffix(&self) -> String {
        format!(
            "{}-{}-{}",
            if self.wet { "wet" } else { "dry" },
            if self.polydisperse { "poly" } else { "mono" },
            if self.rolling { "mr01" } else { "mr0" }
        )
    }

    pub fn rolling_friction(&self) -> f64 {
        if self.rolling {
            0.1
        } else {
            0.0
        }
    }
}

/// The overrides that turn a sandpile base (wet, monosized, no rolling friction) into the
/// column `c`, in the order they are applied.
pub fn column_sets(base: &str, c: Column) -> Vec<String> {
    let mut s: Vec<String> = Vec::new();
    if c.rolling {
        s.push("materials.sand.rolling_friction=0.1".into());
        s.push("materials.steel.rolling_friction=0.1".into());
    }
    if c.polydisperse {
        s.push("pour.diameter=null".into());
        s.push(format!("pour.size_distribution={POLYDISPERSE_CURVE}"));
        // The 1 mm particles halve the time-step limits.
        let (dt, interval) = if base == "sandpile" {
            ("2.5e-7", "2000")
        } else {
            ("4e-6", "120")
        };
        s.push(format!("time.dt={dt}"));
        s.push(format!("coupling.interval={interval}"));
    }
    if !c.wet {
        s.push("fluid=null".into());
        s.push("coupling=null".into());
    }
    s
}

static BUILTINS: LazyLock<Vec<Builtin>> = LazyLock::new(|| {
    let mut v: Vec<Builtin> = FILES
        .iter()
        .map(|(name, summary, json)| Builtin {
            name: name.to_string(),
            summary: summary.to_string(),
            source: Source::File(json),
        })
        .collect();
    for base in ["sandpile", "sandpile-small"] {
        for c in Column::ALL {
            let what = format!(
                "{}, {}, rolling friction {}",
                if c.wet { "wet" } else { "dry" },
                if c.polydisperse {
                    "polydisperse 1-3 mm"
                } else {
                    "monosized 2 mm"
                },
                c.rolling_friction()
            );
            let sets = column_sets(base, c);
            v.push(Builtin {
                name: format!("{base}-{}", c.suffix()),
                summary: format!("{base}, {what} (a Table 2 column)"),
                source: Source::Variant {
                    base,
                    description: format!(
                        "The built-in {base}, {what}: the paper's Table 2 column of this kind. The same as `bridge run {base}` with --set {}.",
                        if sets.is_empty() { "nothing".to_string() } else { sets.join(" --set ") }
                    ),
                    sets,
                },
            });
        }
    }
    v
});

pub fn list() -> &'static [Builtin] {
    &BUILTINS
}

/// The scene's JSON text.
pub fn get(name: &str) -> Option<Cow<'static, str>> {
    let b = BUILTINS.iter().find(|b| b.name == name)?;
    match &b.source {
        Source::File(json) => Some(Cow::Borrowed(json)),
        Source::Variant {
            base,
            sets,
            description,
        } => {
            let text = FILES.iter().find(|f| f.0 == *base)?.2;
            let mut v: Value = serde_json::from_str(text).ok()?;
            for s in sets {
                super::overrides::apply(&mut v, s).ok()?;
            }
            v["name"] = Value::String(b.name.clone());
            v["description"] = Value::String(description.clone());
            drop_nulls(&mut v);
            Some(Cow::Owned(serde_json::to_string_pretty(&v).ok()? + "\n"))
        }
    }
}

/// A variant's base and overrides (None for a scene of its own).
pub fn variant_sets(name: &str) -> Option<(&'static str, &'static [String])> {
    match &BUILTINS.iter().find(|b| b.name == name)?.source {
        Source::Variant { base, sets, .. } => Some((base, sets.as_slice())),
        Source::File(_) => None,
    }
}

/// `null` means absent for the scene's optional fields: leave such keys out of a shown scene.
fn drop_nulls(v: &mut Value) {
    match v {
        Value::Object(m) => {
            m.retain(|_, x| !x.is_null());
            m.values_mut().for_each(drop_nulls);
        }
        Value::Array(a) => a.iter_mut().for_each(drop_nulls),
        _ => {}
    }
}
