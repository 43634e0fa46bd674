//! The figures of a vertical slice through the pile's axis: the void-ratio map (the paper's
//! Fig. 9) and the contact force network (Fig. 10). Equal scales on both axes.

use plotters::prelude::*;

use super::plots::{equal_height, err, PlotError, MM, RED};
use super::void_ratio::SliceCell;

/// A contact of the force network drawn from `from` to `to` in (u, w) (m), force in N.
#[derive(Clone, Debug)]
pub struct ForceSegment {
    pub from: (f64, f64),
    pub to: (f64, f64),
    pub force: f64,
}

/// Colour range of the map: the 2nd to 98th percentile of the counted values.
fn colour_range(values: &[f64]) -> (f64, f64) {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return (0.0, 1.0);
    }
    v.sort_by(f64::total_cmp);
    let at = |q: f64| v[((v.len() - 1) as f64 * q).round() as usize];
    let (a, b) = (at(0.02), at(0.98));
    if b - a > 1e-6 * a.abs().max(1.0) {
        (a, b)
    } else {
        (a - 0.05, a + 0.05)
    }
}

/// Viridis colour of v on lo..hi (clamped; the middle colour for a non-finite v).
fn colour(v: f64, lo: f64, hi: f64) -> RGBColor {
    let t = ((v - lo) / (hi - lo)).clamp(0.0, 1.0);
    ViridisRGB.get_color(if t.is_finite() { t as f32 } else { 0.5 })
}

/// Fig. 9: the cells cut by the vertical plane through the axis, filled by their void
/// ratio (not-counted cells grey), with a colour bar.
pub fn void_map(slice: &[SliceCell], panel_r: f64, top: f64) -> Result<String, PlotError> {
    let counted: Vec<f64> = slice
        .iter()
        .filter(|c| c.counted)
        .map(|c| c.void_ratio)
        .collect();
    let (lo, hi) = colour_range(&counted);
    let (x, y) = (
        (-panel_r * MM * 1.05, panel_r * MM * 1.05),
        (0.0, top * MM * 1.1),
    );
    let width = 1000;
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, (width, equal_height(width, x, y, 110)))
            .into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let (main, bar) = root.split_horizontally(width - 110);
        let mut chart = ChartBuilder::on(&main)
            .caption(
                "Local void ratio in the vertical slice through the axis (grey: not counted)",
                ("sans-serif", 16),
            )
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(x.0..x.1, y.0..y.1)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("x (mm)")
            .y_desc("z (mm)")
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .map_err(err)?;
        for cell in slice {
            let (e, ok) = (&cell.void_ratio, &cell.counted);
            let pts: Vec<(f64, f64)> = cell.polygon.iter().map(|p| (p.0 * MM, p.1 * MM)).collect();
            let fill = if *ok {
                colour(*e, lo, hi)
            } else {
                RGBColor(215, 215, 215)
            };
            chart
                .draw_series(std::iter::once(Polygon::new(pts.clone(), fill.filled())))
                .map_err(err)?;
            let mut ring = pts;
            ring.push(ring[0]);
            chart
                .draw_series(std::iter::once(PathElement::new(
                    ring,
                    WHITE.stroke_width(1),
                )))
                .map_err(err)?;
        }
        colour_bar(&bar, lo, hi)?;
        root.present().map_err(err)?;
    }
    Ok(s)
}

/// The colour bar of Fig. 9 from `lo` to `hi`.
fn colour_bar(
    bar: &DrawingArea<SVGBackend, plotters::coord::Shift>,
    lo: f64,
    hi: f64,
) -> Result<(), PlotError> {
    let mut cb = ChartBuilder::on(bar)
        .margin_top(40)
        .margin_bottom(52)
        .margin_right(25)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..1.0, lo..hi)
        .map_err(err)?;
    cb.configure_mesh()
        .disable_x_mesh()
        .disable_x_axis()
        .y_labels(6)
        .y_label_style(("sans-serif", 13))
        .y_label_formatter(&|v| format!("{v:.3}"))
        .y_desc("e")
        .light_line_style(WHITE.mix(0.0))
        .draw()
        .map_err(err)?;
    let steps = 60;
    cb.draw_series((0..steps).map(|k| {
        let (a, b) = (
            lo + (hi - lo) * k as f64 / steps as f64,
            lo + (hi - lo) * (k + 1) as f64 / steps as f64,
        );
        Rectangle::new([(0.0, a), (1.0, b)], colour(0.5 * (a + b), lo, hi).filled())
    }))
    .map_err(err)?;
    Ok(())
}

/// Fig. 10: the contact force network of the slice |y| < one mean diameter: a line between
/// the centres of each pair in contact (to the contact point for the panel), width and
/// darkness by the force over the mean force of the slice.
pub fn force_network(
    segments: &[ForceSegment],
    panel_r: f64,
    top: f64,
) -> Result<String, PlotError> {
    let mean = segments.iter().map(|s| s.force).sum::<f64>() / segments.len().max(1) as f64;
    let (x, y) = (
        (-panel_r * MM * 1.05, panel_r * MM * 1.05),
        (-0.5, top * MM * 1.1),
    );
    let width = 1000;
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, (width, equal_height(width, x, y, 110)))
            .into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(format!("Contact forces in the slice |y| < one diameter ({} contacts; width ∝ force, mean {:.3e} N)", segments.len(), mean), ("sans-serif", 16))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(x.0..x.1, y.0..y.1)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("x (mm)")
            .y_desc("z (mm)")
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .map_err(err)?;
        let mut sorted: Vec<&ForceSegment> = segments.iter().collect();
        sorted.sort_by(|a, b| a.force.total_cmp(&b.force));
        for seg in sorted {
            let (a, b, f) = (seg.from, seg.to, seg.force);
            let ratio = if mean > 0.0 { f / mean } else { 1.0 };
            let w = (0.5 + 1.5 * ratio).round().clamp(1.0, 8.0) as u32;
            let shade = (200.0 * (1.0 - (ratio / 3.0).min(1.0))) as u8;
            let c = RGBColor(shade, shade, shade);
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(a.0 * MM, a.1 * MM), (b.0 * MM, b.1 * MM)],
                    c.stroke_width(w),
                )))
                .map_err(err)?;
        }
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(x.0, 0.0), (x.1, 0.0)],
                RED.stroke_width(2),
            )))
            .map_err(err)?;
        root.present().map_err(err)?;
    }
    Ok(s)
}
