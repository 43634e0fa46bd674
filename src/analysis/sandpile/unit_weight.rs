//! The pile's case (dry or in water, monosized or polydisperse, its rolling friction), the
//! unit weight that normalises the base pressures, and the static balance of the panel.
//!
//! Unit weight: gamma = (rho_s - rho_f) |g| (1 - n), with rho_s the volume-weighted mean
//! solid density of the pile, rho_f the density of the fluid the pile stands in (the water
//! when the scene's water surface lies above the panel, or a scene filled with water; else
//! the air phase if there is one; else 0), and 1 - n = 1 / (1 + e) from the average void
//! ratio: the buoyant unit weight in water, rho_s g (1 - n) dry. The paper writes "by gH_a";
//! its wet piles' normalised pressures are as large as its dry ones, which only the buoyant
//! weight gives. A pile of a few layers has no counted cell; then e is that of all its cells
//! together, and the definition says so.
//!
//! Static balance: at rest, the vertical forces of the panel and the baffle on the pile
//! carry its weight less buoyancy, sum_i (rho_i - rho_f) V_i |g|.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::input::{Contacts, Particles, SceneFacts};
use super::pile::{Frame, Pile};
use super::void_ratio::VoidSummary;
use super::Error;

/// Which of the paper's cases a pile is.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Case {
    pub wet: bool,
    /// The water surface lies between the panel and the apex.
    pub partly_submerged: bool,
    pub polydisperse: bool,
    pub rolling_friction: f64,
    pub solid_density: f64,
    pub fluid_density: f64,
}

/// The vertical force of the panel and the baffle on the pile against its weight.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct StaticBalance {
    pub panel_force: f64,
    pub baffle_force: f64,
    /// Weight of the pile, less the buoyancy of the fluid it stands in (N).
    pub weight: f64,
    /// (panel + baffle) / weight: 1 for a pile at rest.
    pub ratio: f64,
}

/// gamma (N/m^3) and how it was formed.
pub fn unit_weight(case: &Case, v: &VoidSummary, g: f64) -> (f64, String) {
    let (e, source) = if v.counted > 0 {
        (v.average_void_ratio, "the average void ratio")
    } else {
        (
            v.all_cells_void_ratio,
            "all the pile's cells (none is counted)",
        )
    };
    let kind = if case.wet {
        "buoyant unit weight (the pile stands in water)"
    } else {
        "dry unit weight"
    };
    let gamma = (case.solid_density - case.fluid_density) * g / (1.0 + e);
    let text = format!(
        "(rho_s - rho_f) |g| (1 - n) = ({:.1} - {:.1}) * {g:.3} / (1 + {e:.4}), e from {source}: {kind}",
        case.solid_density, case.fluid_density
    );
    (gamma, text)
}

pub fn case_of(scene: &SceneFacts, p: &Particles, pile: &Pile, frame: &Frame, h_a: f64) -> Case {
    let (mut m, mut v) = (0.0, 0.0);
    let mut by_material: BTreeMap<&str, usize> = BTreeMap::new();
    for &i in &pile.index {
        let vol = p.radius[i].powi(3);
        m += vol
            * scene
                .density
                .get(&p.material[i])
                .copied()
                .unwrap_or(f64::NAN);
        v += vol;
        *by_material.entry(&p.material[i]).or_default() += 1;
    }
    let (dmin, dmax) = pile
        .radius
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &r| (a.min(r), b.max(r)));
    let main = by_material
        .iter()
        .max_by_key(|e| *e.1)
        .map(|e| *e.0)
        .unwrap_or("");
    let up_z = frame.origin.z;
    let apex_z = (frame.origin + frame.up * h_a).z.max(up_z);
    let (wet, partly) = match scene.water {
        Some((_, None)) => (true, false),
        Some((_, Some(level))) => (level > up_z, level > up_z && level < apex_z),
        None => (false, false),
    };
    let fluid_density = match (wet, scene.water, scene.air_density) {
        (true, Some((rho, _)), _) => rho,
        (false, _, Some(rho)) => rho,
        _ => 0.0,
    };
    Case {
        wet,
        partly_submerged: partly,
        polydisperse: (dmax - dmin) > 0.01 * pile.mean_radius(),
        rolling_friction: scene.rolling_friction.get(main).copied().unwrap_or(0.0),
        solid_density: m / v,
        fluid_density,
    }
}

pub fn check_densities(scene: &SceneFacts, p: &Particles, pile: &Pile) -> Result<(), Error> {
    for &i in &pile.index {
        if !scene.density.contains_key(&p.material[i]) {
            return Err(Error::new(
                "scene.json",
                format!(
                    "`materials`: no material `{}` (particle {} of particles_final.csv)",
                    p.material[i], p.id[i]
                ),
            ));
        }
    }
    Ok(())
}

/// The pile's panel and baffle forces (along `up`) and its weight less buoyancy.
pub fn static_balance(
    scene: &SceneFacts,
    p: &Particles,
    c: &Contacts,
    pile: &Pile,
    case: &Case,
    frame: &Frame,
) -> StaticBalance {
    let (mut panel, mut baffle) = (0.0, 0.0);
    for k in 0..c.i.len() {
        if pile.slot[c.i[k]].is_none() {
            continue;
        }
        let fz = c.force[k].dot(&frame.up);
        match c.wall[k] {
            Some(w) if w == scene.panel.wall => panel += fz,
            Some(w) if Some(w) == scene.panel.baffle => baffle += fz,
            _ => {}
        }
    }
    let g = scene.gravity.norm();
    let weight: f64 = pile
        .index
        .iter()
        .map(|&i| {
            (scene.density[&p.material[i]] - case.fluid_density) * 4.0 / 3.0
                * std::f64::consts::PI
                * p.radius[i].powi(3)
                * g
        })
        .sum();
    StaticBalance {
        panel_force: panel,
        baffle_force: baffle,
        weight,
        ratio: (panel + baffle) / weight,
    }
}
