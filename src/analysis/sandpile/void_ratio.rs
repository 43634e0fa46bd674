//! Local void ratio of each particle from its radical (Laguerre) cell (Zhao & Shan 2013,
//! section 4.3, Figs. 8 and 9): e_i = V_cell,i / V_s,i - 1, V_s,i = 4/3 pi r_i^3.
//!
//! Container (panel frame, w up from the panel): the box |u|, |v| <= R + dbar,
//! 0 <= w <= max(w_i + r_i) + dbar, and for each cell three more planes at its particle's
//! azimuth theta_i: the baffle's tangent plane u cos + v sin <= R; the flank of the fitted
//! surface raised by delta_i, w + tan(phi) (u cos + v sin) <= H_a + delta_i; and the flat top
//! w <= H + delta_i. delta_i = max(rbar, w_i + 2 r_i - h(r_i)), h(r) = min(H, H_a - r tan phi):
//! one mean radius above the surface through the sphere tops, more where a sphere stands
//! out, so that no sphere is cut. The surface is convex, so its tangent planes contain it.
//!
//! Counted cells: the particle's centre lies at or above the baffle height (the paper leaves
//! out the bottom layers below it), and the cell has no face on any container plane (a free
//! surface cell reaches the raised surface, a rim cell the baffle, a bottom cell the panel).
//! The average void ratio is the ratio of sums over counted cells,
//! e = sum (V_cell - V_s) / sum V_s, the void ratio of the region they fill.

use native_solver::Vec3;
use serde::{Deserialize, Serialize};

use super::laguerre::{self, Container, HalfSpace};
use super::pile::Pile;
use super::repose_angle::Repose;

pub const BAFFLE: u8 = 6;
pub const FLANK: u8 = 7;
pub const TOP: u8 = 8;

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct VoidSummary {
    pub cells: usize,
    pub counted: usize,
    pub excluded_below_baffle: usize,
    /// Above the baffle height, but with a face on the container (free surface, rim, panel).
    pub excluded_boundary: usize,
    /// Above the baffle height with an empty cell (a sphere engulfed by overlapping larger
    /// ones has no point of least power).
    pub excluded_empty: usize,
    pub average_void_ratio: f64,
    /// Mean and standard deviation of the counted local void ratios.
    pub mean_local: f64,
    pub std_local: f64,
    pub min_local: f64,
    pub max_local: f64,
    /// Sum of the counted cells' volumes (m^3) and of their spheres'.
    pub cell_volume: f64,
    pub solid_volume: f64,
    /// The void ratio of every cell of the pile together (the container's region, surface
    /// and bottom cells included): the fallback of the unit weight when no cell is counted.
    pub all_cells_void_ratio: f64,
}

/// A cell cut by the vertical plane through the axis: its polygon in (u, w) (m).
#[derive(Clone, Debug)]
pub struct SliceCell {
    pub polygon: Vec<(f64, f64)>,
    pub void_ratio: f64,
    pub counted: bool,
}

/// Per-cell results (in the pile's order) and the slice through the axis.
pub struct VoidCells {
    pub e: Vec<f64>,
    pub counted: Vec<bool>,
    /// Cells cut by the plane v = 0: (polygon in (u, w), void ratio, counted).
    pub slice: Vec<SliceCell>,
    pub summary: VoidSummary,
}

/// The pile's cells in its container (see the module doc); eps is the geometric tolerance.
fn cells(pile: &Pile, panel_radius: f64, repose: &Repose, eps: f64) -> Vec<laguerre::Cell> {
    let rbar = pile.mean_radius();
    let r_max = pile.radius.iter().copied().fold(0.0, f64::max);
    let top = (0..pile.len())
        .map(|k| pile.local[k].z + pile.radius[k])
        .fold(0.0, f64::max);
    let fit = repose.best();
    let tan_phi = (-fit.slope).max(0.0);
    let (h_a, h_flat) = (fit.apex_height, repose.flat_top_height);
    let profile = |r: f64| h_flat.min(h_a - r * tan_phi);
    let extra = |k: usize| -> Vec<HalfSpace> {
        let p = pile.local[k];
        let r = p.x.hypot(p.y);
        let (c, s) = if r > 0.0 {
            (p.x / r, p.y / r)
        } else {
            (1.0, 0.0)
        };
        let delta = rbar.max(p.z + 2.0 * pile.radius[k] - profile(r));
        let mut planes = vec![
            (Vec3::new(c, s, 0.0), panel_radius, BAFFLE),
            (Vec3::z(), h_flat + delta, TOP),
        ];
        if tan_phi > 0.0 {
            let norm = (1.0 + tan_phi * tan_phi).sqrt();
            planes.push((
                Vec3::new(tan_phi * c, tan_phi * s, 1.0) / norm,
                (h_a + delta) / norm,
                FLANK,
            ));
        }
        planes
    };
    let keep = |k: usize| pile.local[k].y.abs() < 3.0 * r_max;
    let reach = panel_radius + 2.0 * rbar;
    let container = Container {
        min: Vec3::new(-reach, -reach, 0.0),
        max: Vec3::new(reach, reach, top + 2.0 * rbar),
        extra: &extra,
        keep: &keep,
    };
    laguerre::tessellate(&pile.local, &pile.radius, &container, eps)
}

impl VoidCells {
    /// The void ratios of the counted cells, in the pile's order.
    pub fn counted_void_ratios(&self) -> Vec<f64> {
        (0..self.e.len())
            .filter(|&k| self.counted[k])
            .map(|k| self.e[k])
            .collect()
    }
}

pub fn measure(pile: &Pile, panel_radius: f64, baffle_height: f64, repose: &Repose) -> VoidCells {
    let eps = 1e-9 * 2.0 * pile.mean_radius();
    let cells = cells(pile, panel_radius, repose, eps);
    let mut e = Vec::with_capacity(cells.len());
    let mut counted = Vec::with_capacity(cells.len());
    let mut slice = Vec::new();
    let (mut below, mut boundary, mut empties) = (0, 0, 0);
    let (mut vc, mut vs) = (0.0, 0.0);
    let (mut vc_all, mut vs_all) = (0.0, 0.0);
    let mut locals = Vec::new();
    for (k, cell) in cells.iter().enumerate() {
        let solid = 4.0 / 3.0 * std::f64::consts::PI * pile.radius[k].powi(3);
        let ek = cell.volume / solid - 1.0;
        let is_below = pile.local[k].z < baffle_height;
        let empty = cell.volume <= 0.0;
        let ok = !is_below && cell.boundaries == 0 && !empty;
        vc_all += cell.volume;
        vs_all += solid;
        below += is_below as usize;
        boundary += (!is_below && cell.boundaries != 0) as usize;
        empties += (!is_below && cell.boundaries == 0 && empty) as usize;
        if ok {
            vc += cell.volume;
            vs += solid;
            locals.push(ek);
        }
        if let Some(poly) = cell
            .shape
            .as_ref()
            .and_then(|s| s.section(Vec3::y(), 0.0, eps))
        {
            slice.push(SliceCell {
                polygon: poly.iter().map(|p| (p.x, p.z)).collect(),
                void_ratio: ek,
                counted: ok,
            });
        }
        e.push(ek);
        counted.push(ok);
    }
    let n = locals.len() as f64;
    let mean = if locals.is_empty() {
        f64::NAN
    } else {
        locals.iter().sum::<f64>() / n
    };
    let var = if locals.len() < 2 {
        f64::NAN
    } else {
        locals.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)
    };
    let summary = VoidSummary {
        cells: cells.len(),
        counted: locals.len(),
        excluded_below_baffle: below,
        excluded_boundary: boundary,
        excluded_empty: empties,
        average_void_ratio: if vs > 0.0 { (vc - vs) / vs } else { f64::NAN },
        mean_local: mean,
        std_local: var.sqrt(),
        min_local: locals.iter().copied().reduce(f64::min).unwrap_or(f64::NAN),
        max_local: locals.iter().copied().reduce(f64::max).unwrap_or(f64::NAN),
        cell_volume: vc,
        solid_volume: vs,
        all_cells_void_ratio: if vs_all > 0.0 {
            (vc_all - vs_all) / vs_all
        } else {
            f64::NAN
        },
    };
    VoidCells {
        e,
        counted,
        slice,
        summary,
    }
}
