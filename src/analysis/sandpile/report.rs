//! Runs the analyses in order on one run folder, assembles sandpile.json's report and
//! writes the outputs.

use std::collections::BTreeMap;
use std::path::Path;
use std::time::Instant;

use native_solver::Vec3;
use serde::{Deserialize, Serialize};

use super::base_pressure::{self, Profile};
use super::gamma_fit::{self, GammaFit};
use super::input::{self, Contacts, SceneFacts};
use super::pile::{self, Frame, Pile};
use super::repose_angle::{self, Repose};
use super::satake_1982_fabric::{self as fabric, Fabric};
use super::slice_plots::ForceSegment;
use super::unit_weight::{self, Case, StaticBalance};
use super::void_ratio::{self, SliceCell, VoidCells, VoidSummary};
use super::{plots, slice_plots, table, Error, Options, OUTPUTS};

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct FabricReport {
    pub headline: String,
    /// Pair contacts between two counted particles (the void-ratio cells' set).
    pub counted: Option<Fabric>,
    /// Every pair contact of the pile.
    pub pile: Option<Fabric>,
}

impl FabricReport {
    /// Kanatani's anisotropy of the counted set, else of the pile (NaN without contacts).
    pub fn anisotropy(&self) -> f64 {
        self.counted
            .as_ref()
            .or(self.pile.as_ref())
            .map_or(f64::NAN, |f| f.kanatani_anisotropy)
    }
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct PanelReport {
    pub wall: usize,
    pub radius: f64,
    pub baffle: Option<usize>,
    pub baffle_height: f64,
}

/// sandpile.json. The headline fields first (Table 2), then each analysis in full.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SandpileReport {
    pub scene: String,
    pub repose_angle_deg: f64,
    pub repose_angle_err_deg: f64,
    pub apex_height: f64,
    pub apex_height_err: f64,
    pub flat_top_height: f64,
    pub dip_stress: f64,
    pub dip_stress_err: f64,
    pub peak_stress: f64,
    pub peak_stress_err: f64,
    pub relative_pressure_dip: f64,
    pub relative_pressure_dip_err: f64,
    pub average_void_ratio: f64,
    pub gamma_shape: f64,
    pub gamma_shape_err: f64,
    pub gamma_scale: f64,
    pub gamma_scale_err: f64,
    pub fabric_anisotropy: f64,
    pub final_particles: usize,
    pub case: Case,
    pub panel: PanelReport,
    pub repose: Repose,
    /// gamma (N/m^3) and how it was formed.
    pub unit_weight: f64,
    pub unit_weight_definition: String,
    pub base_pressure: Profile,
    pub static_balance: StaticBalance,
    pub void_ratio: VoidSummary,
    pub gamma_fit: Option<GammaFit>,
    pub fabric: FabricReport,
    pub definitions: BTreeMap<String, String>,
    pub analysis_seconds: f64,
}

/// What the figures draw (not in sandpile.json).
pub struct Figures {
    pub rw: Vec<(f64, f64)>,
    pub surface: Vec<(f64, f64)>,
    pub counted_e: Vec<f64>,
    pub slice: Vec<SliceCell>,
    pub segments: Vec<ForceSegment>,
    pub top: f64,
}

/// The ring profile of the panel's contacts, normalised by `scale`.
fn base_profile(
    scene: &SceneFacts,
    c: &Contacts,
    pile: &Pile,
    frame: &Frame,
    opts: &Options,
    scale: f64,
) -> Profile {
    let rbar = pile.mean_radius();
    let (mut rr, mut fz) = (Vec::new(), Vec::new());
    for k in 0..c.i.len() {
        if c.wall[k] == Some(scene.panel.wall) && pile.slot[c.i[k]].is_some() {
            let q = frame.local(&c.point[k]);
            rr.push(q.x.hypot(q.y));
            fz.push(c.force[k].dot(&frame.up));
        }
    }
    let r_outer = scene.panel.radius - rbar;
    let chosen = opts.ring_width_diameters.map(|w| w * 2.0 * rbar);
    let width = base_pressure::ring_width(r_outer, 2.0 * rbar, chosen);
    base_pressure::profile(&rr, &fz, r_outer, width, scale)
}

/// The fabric of the counted particles' pair contacts (headline) and of the whole pile's.
fn fabric_report(c: &Contacts, pile: &Pile, voids: &VoidCells) -> FabricReport {
    let in_pile = |i: usize| pile.slot[i].is_some();
    let counted_of = |i: usize| pile.slot[i].is_some_and(|k| voids.counted[k]);
    let normals = |keep: &dyn Fn(usize) -> bool| -> Vec<Vec3> {
        (0..c.i.len())
            .filter(|&k| c.j[k].is_some_and(|j| keep(c.i[k]) && keep(j)))
            .map(|k| c.normal[k])
            .collect()
    };
    let counted = fabric::fabric(normals(&counted_of).into_iter());
    let set = if counted.is_some() {
        "counted"
    } else {
        "pile (no pair contact between counted particles)"
    };
    FabricReport {
        headline: format!("{set}: Kanatani sqrt(3/2 a:a), a = 15/2 (F - I/3)"),
        counted,
        pile: fabric::fabric(normals(&in_pile).into_iter()),
    }
}

pub fn compute(run_dir: &Path, opts: &Options) -> Result<(SandpileReport, Figures), Error> {
    let t0 = Instant::now();
    let scene = input::read_scene(run_dir)?;
    let p = input::read_particles(run_dir)?;
    let c = input::read_contacts(run_dir, &p, scene.n_walls)?;
    let frame = Frame::of(&scene.panel);
    let pile = pile::find(&p, &c, &scene.panel, &frame)?;
    unit_weight::check_densities(&scene, &p, &pile)?;
    let repose = repose_angle::measure(&pile, scene.panel.radius)?;
    let best = repose.best().clone();
    let case = unit_weight::case_of(&scene, &p, &pile, &frame, best.apex_height);
    let voids = void_ratio::measure(
        &pile,
        scene.panel.radius,
        scene.panel.baffle_height,
        &repose,
    );
    let (unit_weight, unit_weight_definition) =
        unit_weight::unit_weight(&case, &voids.summary, scene.gravity.norm());
    let profile = base_profile(
        &scene,
        &c,
        &pile,
        &frame,
        opts,
        unit_weight * best.apex_height,
    );
    let balance = unit_weight::static_balance(&scene, &p, &c, &pile, &case, &frame);
    let counted_e = voids.counted_void_ratios();
    let gamma = gamma_fit::fit(
        &counted_e
            .iter()
            .copied()
            .filter(|&x| x > 0.0)
            .collect::<Vec<_>>(),
    );
    let fab = fabric_report(&c, &pile, &voids);
    let figures = figures(&c, &pile, &frame, &repose, &voids, counted_e);
    let g = |f: fn(&GammaFit) -> f64| gamma.as_ref().map_or(f64::NAN, f);
    let rep = SandpileReport {
        scene: scene.name.clone(),
        repose_angle_deg: best.angle_deg,
        repose_angle_err_deg: best.angle_err_deg,
        apex_height: best.apex_height,
        apex_height_err: best.apex_height_err,
        flat_top_height: repose.flat_top_height,
        dip_stress: profile.dip_stress,
        dip_stress_err: profile.dip_stress_err,
        peak_stress: profile.peak_stress,
        peak_stress_err: profile.peak_stress_err,
        relative_pressure_dip: profile.relative_pressure_dip,
        relative_pressure_dip_err: profile.relative_pressure_dip_err,
        average_void_ratio: voids.summary.average_void_ratio,
        gamma_shape: g(|f| f.shape),
        gamma_shape_err: g(|f| f.shape_err),
        gamma_scale: g(|f| f.scale),
        gamma_scale_err: g(|f| f.scale_err),
        fabric_anisotropy: fab.anisotropy(),
        final_particles: pile.len(),
        case,
        panel: PanelReport {
            wall: scene.panel.wall,
            radius: scene.panel.radius,
            baffle: scene.panel.baffle,
            baffle_height: scene.panel.baffle_height,
        },
        repose,
        unit_weight,
        unit_weight_definition,
        base_pressure: profile,
        static_balance: balance,
        void_ratio: voids.summary,
        gamma_fit: gamma,
        fabric: fab,
        definitions: definitions(),
        analysis_seconds: t0.elapsed().as_secs_f64(),
    };
    Ok((rep, figures))
}

fn figures(
    c: &Contacts,
    pile: &Pile,
    frame: &Frame,
    repose: &Repose,
    voids: &VoidCells,
    counted_e: Vec<f64>,
) -> Figures {
    let rw: Vec<(f64, f64)> = (0..pile.len())
        .map(|k| (pile.r(k), pile.local[k].z))
        .collect();
    let top = (0..pile.len())
        .map(|k| pile.local[k].z + pile.radius[k])
        .fold(0.0, f64::max);
    let half = 2.0 * pile.mean_radius();
    let mut segments = Vec::new();
    for k in 0..c.i.len() {
        let Some(a) = pile.slot[c.i[k]] else { continue };
        let from = pile.local[a];
        let to = match c.j[k] {
            Some(j) => match pile.slot[j] {
                Some(b) => pile.local[b],
                None => continue,
            },
            None => frame.local(&c.point[k]),
        };
        let mid: Vec3 = 0.5 * (from + to);
        if mid.y.abs() < half {
            segments.push(ForceSegment {
                from: (from.x, from.z),
                to: (to.x, to.z),
                force: c.force[k].norm(),
            });
        }
    }
    Figures {
        rw,
        surface: repose_angle::surface_points(pile, repose.column),
        counted_e,
        slice: voids.slice.clone(),
        segments,
        top,
    }
}

fn definitions() -> BTreeMap<String, String> {
    let d = [
        ("pile", "particles touching the panel or its baffle, and all joined to them by particle-particle contacts"),
        ("surface_points", "in each square column of side one mean diameter, the particle with the highest top w + r: (r, w + r)"),
        ("repose_angle_deg", "atan(-slope) of the least-squares line through the surface points on the outer flank 0.4R-0.9R (R: panel radius); the 0.2R-0.85R fit is in repose.fits"),
        ("apex_height", "height of the headline line on the axis (H_a)"),
        ("flat_top_height", "mean top of the surface points with r < 0.2R (H)"),
        ("base_pressure", "sum of the panel's vertical contact forces per ring over the ring area, rings over 0 <= r <= R - mean radius; error sqrt(sum F^2) / area"),
        ("dip_stress", "centre ring pressure / (unit_weight * apex_height)"),
        ("peak_stress", "largest ring pressure / (unit_weight * apex_height)"),
        ("relative_pressure_dip", "(peak - dip) / peak"),
        ("unit_weight", "(rho_s - rho_f) |g| / (1 + average_void_ratio): buoyant in water, dry otherwise"),
        ("local_void_ratio", "radical (Laguerre) cell volume / sphere volume - 1"),
        ("counted_cells", "centre at or above the baffle height and no face on the container (box, baffle, the fitted surface raised by one mean radius)"),
        ("average_void_ratio", "sum (V_cell - V_s) / sum V_s over the counted cells"),
        ("gamma_shape", "maximum-likelihood Gamma shape k of the counted local void ratios (scale theta: gamma_scale); errors from the Fisher information; KS statistic and p-value in gamma_fit"),
        ("fabric_anisotropy", "sqrt(3/2 a:a), a = 15/2 (F - I/3), F = mean n n over pair contacts between counted particles; F1 - F3 in fabric"),
        ("static_balance", "(panel + baffle vertical force) / (weight less buoyancy of the pile): 1 at rest"),
    ];
    d.iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect()
}

pub fn write(out: &Path, rep: &SandpileReport, f: &Figures) -> Result<(), Error> {
    let io = |name: &str, e: std::io::Error| {
        Error::new(
            name,
            format!("cannot write {}: {e}", out.join(name).display()),
        )
    };
    std::fs::create_dir_all(out).map_err(|e| io("the output folder", e))?;
    let json = serde_json::to_string_pretty(rep)
        .map_err(|e| Error::new("sandpile.json", e.to_string()))?;
    let put = |name: &str, text: &str| {
        crate::output::write_atomic(&out.join(name), text.as_bytes()).map_err(|e| io(name, e))
    };
    put(OUTPUTS[0], &json)?;
    let name = if rep.scene.is_empty() {
        "this pile".to_string()
    } else {
        rep.scene.clone()
    };
    let paper: Vec<table::PaperColumn> = table::paper_column(
        rep.case.polydisperse,
        rep.case.rolling_friction,
        rep.case.wet,
    )
    .into_iter()
    .collect();
    let md = format!(
        "# Sandpile analysis: {name}\n\n{}\nDefinitions: docs/sandpile.md. Figures: {}.\n",
        table::markdown(&[(name.clone(), rep)], &paper),
        OUTPUTS[2..].join(", ")
    );
    put(OUTPUTS[1], &md)?;
    let r = rep.panel.radius;
    let svgs = [
        plots::repose(&f.rw, &f.surface, &rep.repose, r),
        plots::base_pressure(&rep.base_pressure, r),
        plots::void_histogram(&f.counted_e, rep.gamma_fit.as_ref()),
        slice_plots::void_map(&f.slice, r, f.top),
        slice_plots::force_network(&f.segments, r, f.top),
    ];
    for (k, svg) in svgs.into_iter().enumerate() {
        let name = OUTPUTS[2 + k];
        put(name, &svg.map_err(|e| Error::new(name, e.to_string()))?)?;
    }
    Ok(())
}
