//! External mode: LIGGGHTS for the particles and an interFoam-derived OpenFOAM solver for the
//! fluid, with bridge exchanging void fractions and forces between them. The orchestration
//! lands with the external-mode issue; until then `--external` stops with this message.

pub const NOT_YET: &str =
    "external mode (LIGGGHTS + OpenFOAM) is not available in this build yet: \
run the scene with --native (the default) for now";
