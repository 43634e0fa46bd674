//! The SVG figures of the sandpile analysis (plotters, SVG backend), after the paper's
//! Figs. 6-8 (the slices, Figs. 9 and 10, are in [`super::slice_plots`]). Lengths are drawn in mm; the r-z projection, the void-ratio map and the force
//! network keep equal scales on both axes so the slope looks as steep as it is.

use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use super::base_pressure::Profile;
use super::gamma_fit::GammaFit;
use super::repose_angle::Repose;

pub(super) const BLUE: RGBColor = RGBColor(31, 119, 180);
pub(super) const RED: RGBColor = RGBColor(214, 39, 40);
pub(super) const GREEN: RGBColor = RGBColor(44, 160, 44);
pub(super) const GREY: RGBColor = RGBColor(150, 150, 150);
pub(super) const MM: f64 = 1e3;

/// plotters failed to draw a figure (its SVG backend reports only formatting errors).
#[derive(Debug, thiserror::Error)]
#[error("plot: {0}")]
pub struct PlotError(String);

pub(super) fn err<E: std::fmt::Debug>(e: E) -> PlotError {
    PlotError(format!("{e:?}"))
}

/// Pixel height for a plot `width` wide showing x0..x1 by y0..y1 at equal scales.
pub(super) fn equal_height(width: u32, x: (f64, f64), y: (f64, f64), extra: u32) -> u32 {
    let plot_w = width.saturating_sub(110) as f64;
    ((plot_w * (y.1 - y.0) / (x.1 - x.0).max(1e-12)) as u32 + extra).clamp(180, 900)
}

/// Fig. 6: every pile particle's centre at (r, w), the surface points (sphere tops) and both
/// fitted lines, with the flat-top height H.
pub fn repose(
    rw: &[(f64, f64)],
    surface: &[(f64, f64)],
    rep: &Repose,
    panel_r: f64,
) -> Result<String, PlotError> {
    let top = surface
        .iter()
        .map(|p| p.1)
        .fold(0.0, f64::max)
        .max(rep.best().apex_height);
    let (x, y) = ((0.0, panel_r * MM * 1.05), (0.0, top * MM * 1.15));
    let width = 900;
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, (width, equal_height(width, x, y, 120)))
            .into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let best = rep.best();
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!(
                    "r-z projection: repose angle {:.1} ± {:.1}° ({})",
                    best.angle_deg, best.angle_err_deg, best.name
                ),
                ("sans-serif", 18),
            )
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(x.0..x.1, y.0..y.1)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("r (mm)")
            .y_desc("z (mm)")
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .map_err(err)?;
        chart
            .draw_series(
                rw.iter()
                    .map(|p| Circle::new((p.0 * MM, p.1 * MM), 1, GREY.filled())),
            )
            .map_err(err)?
            .label("particle centres")
            .legend(|(a, b)| Circle::new((a + 10, b), 3, GREY.filled()));
        chart
            .draw_series(
                surface
                    .iter()
                    .map(|p| Circle::new((p.0 * MM, p.1 * MM), 2, BLUE.filled())),
            )
            .map_err(err)?
            .label("surface points (tops)")
            .legend(|(a, b)| Circle::new((a + 10, b), 3, BLUE.filled()));
        draw_fits(&mut chart, rep, panel_r, x.1)?;
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(err)?;
        root.present().map_err(err)?;
    }
    Ok(s)
}

type Chart<'a, 'b> = ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// The two fitted lines (the headline solid red) and the flat-top height, with legends.
fn draw_fits(chart: &mut Chart, rep: &Repose, panel_r: f64, x_max: f64) -> Result<(), PlotError> {
    for (k, f) in rep.fits.iter().enumerate() {
        let c = if f.name == rep.headline { RED } else { GREEN };
        let line = [0.0, panel_r].map(|r| (r * MM, (f.apex_height + f.slope * r) * MM));
        let label = format!(
            "{}: {:.1}°, H_a = {:.2} mm",
            f.name,
            f.angle_deg,
            f.apex_height * MM
        );
        let a = if k == 0 {
            chart
                .draw_series(DashedLineSeries::new(line, 6, 4, c.stroke_width(2)))
                .map_err(err)?
        } else {
            chart
                .draw_series(LineSeries::new(line, c.stroke_width(2)))
                .map_err(err)?
        };
        a.label(label)
            .legend(move |(a, b)| PathElement::new(vec![(a, b), (a + 20, b)], c.stroke_width(2)));
    }
    let h = rep.flat_top_height * MM;
    chart
        .draw_series(DashedLineSeries::new(
            [(0.0, h), (x_max, h)],
            2,
            4,
            BLACK.stroke_width(1),
        ))
        .map_err(err)?
        .label(format!("flat top H = {h:.2} mm"))
        .legend(|(a, b)| PathElement::new(vec![(a, b), (a + 20, b)], BLACK.stroke_width(1)));
    Ok(())
}

/// Fig. 7: the normalised ring pressures against r/R with their sampling errors.
pub fn base_pressure(p: &Profile, panel_r: f64) -> Result<String, PlotError> {
    let pts: Vec<(f64, f64, f64)> = p
        .rings
        .iter()
        .map(|r| {
            (
                0.5 * (r.r_inner + r.r_outer) / panel_r,
                r.normalised,
                r.normalised_err,
            )
        })
        .collect();
    let hi = pts.iter().map(|q| q.1 + q.2).fold(0.0, f64::max).max(0.1) * 1.1;
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, (760, 440)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let title = format!(
            "Base pressure: dip {:.3} ± {:.3}, peak {:.3} ± {:.3}, relative dip {:.1} ± {:.1}%",
            p.dip_stress,
            p.dip_stress_err,
            p.peak_stress,
            p.peak_stress_err,
            100.0 * p.relative_pressure_dip,
            100.0 * p.relative_pressure_dip_err
        );
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 16))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..1.0, 0.0..hi)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("r / R")
            .y_desc("vertical pressure / (unit weight × H_a)")
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .map_err(err)?;
        chart
            .draw_series(pts.iter().map(|q| {
                ErrorBar::new_vertical(q.0, q.1 - q.2, q.1, q.1 + q.2, BLUE.stroke_width(2), 8)
            }))
            .map_err(err)?
            .label("ring pressure ± sampling error")
            .legend(|(a, b)| PathElement::new(vec![(a, b), (a + 20, b)], BLUE.stroke_width(2)));
        chart
            .draw_series(LineSeries::new(
                pts.iter().map(|q| (q.0, q.1)),
                BLUE.stroke_width(1),
            ))
            .map_err(err)?;
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::LowerRight)
            .draw()
            .map_err(err)?;
        root.present().map_err(err)?;
    }
    Ok(s)
}

/// The histogram of Fig. 8 as a probability density: (axis from, axis to, bin width, density
/// per bin); sqrt(n) bins, 8 to 40.
fn histogram(e: &[f64]) -> (f64, f64, f64, Vec<f64>) {
    let (lo, hi) = e
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    let (lo, hi) = if lo < hi {
        (lo.min(0.0).max(lo - 0.05), hi + 0.05)
    } else {
        (0.0, 2.0)
    };
    let bins = ((e.len() as f64).sqrt().round() as usize).clamp(8, 40);
    let w = (hi - lo) / bins as f64;
    let mut count = vec![0usize; bins];
    for &x in e {
        count[(((x - lo) / w) as usize).min(bins - 1)] += 1;
    }
    let n = e.len().max(1) as f64;
    (
        lo,
        hi,
        w,
        count.iter().map(|&c| c as f64 / (n * w)).collect(),
    )
}

/// Fig. 8: the histogram (as a probability density) of the counted local void ratios with
/// the fitted Gamma density.
pub fn void_histogram(e: &[f64], fit: Option<&GammaFit>) -> Result<String, PlotError> {
    let (lo, hi, w, dens) = histogram(e);
    let curve: Vec<(f64, f64)> = match fit {
        Some(f) => (0..=200)
            .map(|k| lo + (hi - lo) * k as f64 / 200.0)
            .filter(|x| *x > 0.0)
            .map(|x| (x, f.pdf(x)))
            .collect(),
        None => Vec::new(),
    };
    let top = dens
        .iter()
        .copied()
        .chain(curve.iter().map(|p| p.1))
        .fold(0.0, f64::max)
        .max(1e-9)
        * 1.15;
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, (760, 440)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!("Local void ratio of {} counted cells", e.len()),
                ("sans-serif", 18),
            )
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(lo..hi, 0.0..top)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("local void ratio e")
            .y_desc("probability density")
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .map_err(err)?;
        chart
            .draw_series(dens.iter().enumerate().map(|(k, &d)| {
                let x0 = lo + k as f64 * w;
                Rectangle::new([(x0, 0.0), (x0 + w, d)], BLUE.mix(0.5).filled())
            }))
            .map_err(err)?
            .label("cells")
            .legend(|(a, b)| Rectangle::new([(a, b - 4), (a + 16, b + 4)], BLUE.mix(0.5).filled()));
        if let Some(f) = fit {
            chart
                .draw_series(LineSeries::new(curve, RED.stroke_width(2)))
                .map_err(err)?
                .label(format!(
                    "Gamma k = {:.2}, θ = {:.4} (KS D = {:.3}, p = {:.2e})",
                    f.shape, f.scale, f.ks_statistic, f.ks_p_value
                ))
                .legend(|(a, b)| PathElement::new(vec![(a, b), (a + 20, b)], RED.stroke_width(2)));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(err)?;
        root.present().map_err(err)?;
    }
    Ok(s)
}
