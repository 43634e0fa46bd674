//! Built-in scenes, shipped inside the binary (`bridge scenes`, `bridge scenes show NAME`).

pub struct Builtin {
    pub name: &'static str,
    pub summary: &'static str,
    pub json: &'static str,
}

/// The scene `bridge run` uses when given none: the coupled settling benchmark (DEM, VOF
/// fluid and the coupling, with its references; about 15 s of CPU on this project's
/// machine).
pub const DEFAULT: &str = "settling";

const BUILTINS: &[Builtin] = &[
    Builtin {
        name: "drop",
        summary: "the paper's settling box without fluid: a 1 mm sphere dropped 45 mm onto the floor",
        json: include_str!("builtin/drop.json"),
    },
    Builtin {
        name: "hopper",
        summary: "a small dry sandpile: 600 spheres poured through a conical hopper onto a disc with a ring baffle",
        json: include_str!("builtin/hopper.json"),
    },
    Builtin {
        name: "column",
        summary: "ten spheres stacked on a floor with Hooke contacts, settling under gravity",
        json: include_str!("builtin/column.json"),
    },
    Builtin {
        name: "settling",
        summary: "the paper's section 3.1: a 1 mm sphere falling through air into water in a 20 x 10 x 30 cell box (VOF, Di Felice drag; default)",
        json: include_str!("builtin/settling.json"),
    },
    Builtin {
        name: "consolidation",
        summary: "the paper's section 3.2: a column of 100 spheres in water settling, then consolidating under a 100 Pa surcharge (Terzaghi)",
        json: include_str!("builtin/consolidation.json"),
    },
];

pub fn list() -> &'static [Builtin] {
    BUILTINS
}

pub fn get(name: &str) -> Option<&'static str> {
    BUILTINS.iter().find(|b| b.name == name).map(|b| b.json)
}
