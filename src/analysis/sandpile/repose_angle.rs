//! Repose angle, apex height H_a and flat-top height H from the r-z projection of the pile
//! (Zhao & Shan 2013, section 4.1 and Fig. 6).
//!
//! Surface points: the horizontal plane is divided into square columns of side one mean
//! particle diameter (centred on the axis); in each column the particle whose top
//! w_i + r_i is highest gives the point (r_i, w_i + r_i), r_i its distance from the axis.
//!
//! Each fit is the least-squares line z = a + b r through the surface points with
//! lo R <= r_i <= hi R (R the panel radius). The repose angle is phi = atan(-b), the apex
//! height is the line's height on the axis, H_a = a (the apex of the cone the flank
//! belongs to). Two ranges are fitted: 0.2R-0.85R, and the outer flank 0.4R-0.9R. The
//! headline is the outer flank: the paper's Fig. 6 fits the cone's flank and finds its apex
//! above the flat top, and on small piles the plateau reaches into 0.2R-0.85R and lowers
//! that fit by several degrees (docs/sandpile.md).
//!
//! Standard errors are those of ordinary least squares (residual variance s^2 over n - 2
//! degrees of freedom): se(b) = s / sqrt(S_rr), se(a) = s sqrt(1/n + rbar^2 / S_rr);
//! se(phi) = se(b) / (1 + b^2). Neighbouring surface points are correlated, so these are
//! lower bounds of the uncertainty.
//!
//! Flat-top height H: the mean top of the surface points with r < 0.2R (the highest top when
//! no point lies there). The plateau's edge is where the headline line reaches H:
//! r_H = (H_a - H) / tan(phi), at most R.

use std::collections::HashMap;

use serde::{Deserialize, Serialize};

use super::pile::Pile;
use super::Error;

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct LineFit {
    pub name: String,
    pub r_min: f64,
    pub r_max: f64,
    pub points: usize,
    pub angle_deg: f64,
    pub angle_err_deg: f64,
    /// Height of the line on the axis (m).
    pub apex_height: f64,
    pub apex_height_err: f64,
    /// dz/dr of the line.
    pub slope: f64,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Repose {
    /// Side of the square columns (m).
    pub column: f64,
    pub surface_points: usize,
    /// The two fits; `headline` names the one the headline values use.
    pub fits: Vec<LineFit>,
    pub headline: String,
    pub flat_top_height: f64,
    pub flat_top_points: usize,
    pub flat_top_radius: f64,
}

impl Repose {
    pub fn best(&self) -> &LineFit {
        self.fits
            .iter()
            .find(|f| f.name == self.headline)
            .unwrap_or(&self.fits[0])
    }
}

/// The fitted ranges (fractions of the panel radius): (name, lo, hi).
pub const RANGES: [(&str, f64, f64); 2] =
    [("0.2R-0.85R", 0.2, 0.85), ("flank 0.4R-0.9R", 0.4, 0.9)];
pub const HEADLINE: &str = "flank 0.4R-0.9R";

/// (r, top) of the highest particle in each square column of side `column`.
pub fn surface_points(pile: &Pile, column: f64) -> Vec<(f64, f64)> {
    let mut best: HashMap<(i64, i64), (f64, f64)> = HashMap::new();
    for k in 0..pile.len() {
        let p = pile.local[k];
        let key = (
            (p.x / column + 0.5).floor() as i64,
            (p.y / column + 0.5).floor() as i64,
        );
        let top = p.z + pile.radius[k];
        let e = best.entry(key).or_insert((pile.r(k), top));
        if top > e.1 {
            *e = (pile.r(k), top);
        }
    }
    let mut pts: Vec<(f64, f64)> = best.into_values().collect();
    pts.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    pts
}

/// Least-squares line through the points with lo <= r <= hi; None with fewer than 3 points.
pub fn fit_line(name: &str, pts: &[(f64, f64)], lo: f64, hi: f64) -> Option<LineFit> {
    let sel: Vec<(f64, f64)> = pts
        .iter()
        .copied()
        .filter(|p| p.0 >= lo && p.0 <= hi)
        .collect();
    let n = sel.len();
    if n < 3 {
        return None;
    }
    let nf = n as f64;
    let rbar = sel.iter().map(|p| p.0).sum::<f64>() / nf;
    let zbar = sel.iter().map(|p| p.1).sum::<f64>() / nf;
    let srr: f64 = sel.iter().map(|p| (p.0 - rbar).powi(2)).sum();
    if srr <= 0.0 {
        return None;
    }
    let srz: f64 = sel.iter().map(|p| (p.0 - rbar) * (p.1 - zbar)).sum();
    let b = srz / srr;
    let a = zbar - b * rbar;
    let s2 = sel.iter().map(|p| (p.1 - a - b * p.0).powi(2)).sum::<f64>() / (nf - 2.0);
    let se_b = (s2 / srr).sqrt();
    let se_a = (s2 * (1.0 / nf + rbar * rbar / srr)).sqrt();
    Some(LineFit {
        name: name.to_string(),
        r_min: lo,
        r_max: hi,
        points: n,
        angle_deg: (-b).atan().to_degrees(),
        angle_err_deg: (se_b / (1.0 + b * b)).to_degrees(),
        apex_height: a,
        apex_height_err: se_a,
        slope: b,
    })
}

pub fn measure(pile: &Pile, panel_radius: f64) -> Result<Repose, Error> {
    let column = 2.0 * pile.mean_radius();
    let pts = surface_points(pile, column);
    let mut fits = Vec::new();
    for (name, lo, hi) in RANGES {
        let f = fit_line(name, &pts, lo * panel_radius, hi * panel_radius).ok_or_else(|| {
            let n = pts.iter().filter(|p| p.0 >= lo * panel_radius && p.0 <= hi * panel_radius).count();
            Error::new(
                "particles_final.csv",
                format!("repose angle: {n} surface points between {lo}R and {hi}R of the panel (R = {panel_radius} m); a line needs 3 at different radii: the pile does not cover the panel"),
            )
        })?;
        fits.push(f);
    }
    let plateau: Vec<f64> = pts
        .iter()
        .filter(|p| p.0 < 0.2 * panel_radius)
        .map(|p| p.1)
        .collect();
    let flat_top_height = if plateau.is_empty() {
        pts.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max)
    } else {
        plateau.iter().sum::<f64>() / plateau.len() as f64
    };
    let best = fits.iter().find(|f| f.name == HEADLINE).unwrap_or(&fits[0]);
    let flat_top_radius = if best.slope < 0.0 {
        ((best.apex_height - flat_top_height) / -best.slope).clamp(0.0, panel_radius)
    } else {
        panel_radius
    };
    Ok(Repose {
        column,
        surface_points: pts.len(),
        fits,
        headline: HEADLINE.to_string(),
        flat_top_height,
        flat_top_points: plateau.len(),
        flat_top_radius,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_line_through_exact_points_has_its_slope_and_no_error() {
        let pts: Vec<(f64, f64)> = (0..20).map(|k| (k as f64, 10.0 - 0.5 * k as f64)).collect();
        let f = fit_line("x", &pts, 2.0, 15.0).unwrap();
        assert_eq!(f.points, 14);
        assert!((f.angle_deg - 0.5f64.atan().to_degrees()).abs() < 1e-12);
        assert!((f.apex_height - 10.0).abs() < 1e-12);
        assert!(f.angle_err_deg < 1e-9);
        assert!(
            fit_line("x", &pts, 2.0, 3.5).is_none(),
            "two points make no fit with an error"
        );
    }
}
