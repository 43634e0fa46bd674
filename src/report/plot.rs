//! SVG plots (plotters, SVG backend): line plots of series, and the sweep's Pareto plot.

use plotters::prelude::*;

use super::ReportError;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Style {
    Line,
    Dashed,
    Points,
}

pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
    pub style: Style,
    /// The colour index (None: the series' own index).
    pub colour: Option<usize>,
}

const COLOURS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(23, 190, 207),
];

fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = if hi > lo {
        0.04 * (hi - lo)
    } else {
        lo.abs().max(1e-12) * 0.1
    };
    (lo - pad, hi + pad)
}

fn svg_err<E: std::fmt::Debug>(e: E) -> ReportError {
    ReportError::Plot(format!("{e:?}"))
}

/// A line plot of `series` against a common x axis.
pub fn lines(
    title: &str,
    xlabel: &str,
    ylabel: &str,
    series: &[Series],
) -> Result<String, ReportError> {
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, (760, 420)).into_drawing_area();
        root.fill(&WHITE).map_err(svg_err)?;
        let (x0, x1) = range(series.iter().flat_map(|s| s.points.iter().map(|p| p.0)));
        let (y0, y1) = range(series.iter().flat_map(|s| s.points.iter().map(|p| p.1)));
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(80)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(svg_err)?;
        chart
            .configure_mesh()
            .x_desc(xlabel)
            .y_desc(ylabel)
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .map_err(svg_err)?;
        for (k, sr) in series.iter().enumerate() {
            let c = COLOURS[sr.colour.unwrap_or(k) % COLOURS.len()];
            let pts: Vec<(f64, f64)> = sr
                .points
                .iter()
                .copied()
                .filter(|p| p.0.is_finite() && p.1.is_finite())
                .collect();
            let anno = match sr.style {
                Style::Line => chart
                    .draw_series(LineSeries::new(pts, c.stroke_width(2)))
                    .map_err(svg_err)?,
                Style::Dashed => chart
                    .draw_series(DashedLineSeries::new(pts, 6, 4, c.stroke_width(2)))
                    .map_err(svg_err)?,
                Style::Points => chart
                    .draw_series(pts.into_iter().map(|p| Circle::new(p, 2, c.filled())))
                    .map_err(svg_err)?,
            };
            anno.label(sr.name.clone()).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
            });
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(svg_err)?;
        root.present().map_err(svg_err)?;
    }
    Ok(s)
}

/// Error against cost: every setting as a point with its label, the Pareto-optimal ones
/// filled red and joined by the front. Axes are log10 when `log` (values must be > 0).
pub fn pareto(
    title: &str,
    points: &[(f64, f64, String)],
    front: &[usize],
    log: bool,
) -> Result<String, ReportError> {
    let tr = |v: f64| if log { v.max(1e-300).log10() } else { v };
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, (760, 480)).into_drawing_area();
        root.fill(&WHITE).map_err(svg_err)?;
        let (x0, x1) = range(points.iter().map(|p| tr(p.0)));
        let (y0, y1) = range(points.iter().map(|p| tr(p.1)));
        let (xl, yl) = if log {
            ("log10(wall time / s)", "log10(error)")
        } else {
            ("wall time (s)", "error")
        };
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(80)
            .build_cartesian_2d(x0..x1 + 0.25 * (x1 - x0), y0..y1)
            .map_err(svg_err)?;
        chart
            .configure_mesh()
            .x_desc(xl)
            .y_desc(yl)
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .map_err(svg_err)?;
        let blue = COLOURS[0];
        let red = COLOURS[1];
        let mut f: Vec<(f64, f64)> = front
            .iter()
            .map(|&k| (tr(points[k].0), tr(points[k].1)))
            .collect();
        f.sort_by(|a, b| a.0.total_cmp(&b.0));
        chart
            .draw_series(LineSeries::new(f, red.stroke_width(2)))
            .map_err(svg_err)?
            .label("Pareto front")
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], red.stroke_width(2)));
        for (k, (x, y, label)) in points.iter().enumerate() {
            let on = front.contains(&k);
            let c = if on { red } else { blue };
            let p = (tr(*x), tr(*y));
            chart
                .draw_series(std::iter::once(Circle::new(
                    p,
                    5,
                    if on { c.filled() } else { c.stroke_width(2) },
                )))
                .map_err(svg_err)?;
            chart
                .draw_series(std::iter::once(Text::new(
                    label.clone(),
                    p,
                    ("sans-serif", 11).into_font().color(&BLACK),
                )))
                .map_err(svg_err)?;
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(svg_err)?;
        root.present().map_err(svg_err)?;
    }
    Ok(s)
}
