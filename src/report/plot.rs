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

/// Font sizes (px at the plots' 760 px width; a report shows them at up to that size).
const TITLE_PX: u32 = 20;
const AXIS_PX: u32 = 17;
const TICK_PX: u32 = 15;
const LEGEND_PX: u32 = 15;

/// Tick labels for an axis from lo to hi: enough decimals that ticks a tenth of the range
/// apart read differently, scientific notation for very small or large values.
fn ticks(lo: f64, hi: f64) -> impl Fn(&f64) -> String {
    let step = ((hi - lo).abs() / 10.0).max(1e-300);
    let big = lo.abs().max(hi.abs());
    move |v: &f64| {
        // Zero, also as the sum of float steps (1.1e-19 for 0).
        if v.abs() < step * 1e-6 {
            return "0".into();
        }
        if !(1e-3..1e5).contains(&big) {
            // Significant digits enough to tell steps apart.
            let digits = ((big / step).log10().ceil() as usize).clamp(1, 6);
            format!("{:.*e}", digits.saturating_sub(1).max(1), v)
        } else {
            let decimals = (-(step.log10().floor()) as i64).max(0) as usize;
            format!("{v:.decimals$}")
        }
    }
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
            .caption(title, ("sans-serif", TITLE_PX))
            .margin(14)
            .x_label_area_size(52)
            .y_label_area_size(92)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(svg_err)?;
        let (fx, fy) = (ticks(x0, x1), ticks(y0, y1));
        chart
            .configure_mesh()
            .x_desc(xlabel)
            .y_desc(ylabel)
            .x_label_formatter(&fx)
            .y_label_formatter(&fy)
            .label_style(("sans-serif", TICK_PX))
            .axis_desc_style(("sans-serif", AXIS_PX))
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
            .label_font(("sans-serif", LEGEND_PX))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(svg_err)?;
        root.present().map_err(svg_err)?;
    }
    Ok(s)
}

/// Error against cost: every setting as a point, the Pareto-optimal ones filled red, joined
/// by the front and labelled (the others are hollow blue, named in the report's table).
/// `log`: (x, y) on log axes, whose ticks read as the values themselves (values must be
/// > 0).
pub fn pareto(
    title: &str,
    points: &[(f64, f64, String)],
    front: &[usize],
    log: (bool, bool),
) -> Result<String, ReportError> {
    let trx = |v: f64| if log.0 { v.max(1e-300).log10() } else { v };
    let try_ = |v: f64| if log.1 { v.max(1e-300).log10() } else { v };
    let tick = |on: bool| {
        move |v: &f64| {
            if on {
                super::fmt(10f64.powf(*v))
            } else {
                super::fmt(*v)
            }
        }
    };
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, (760, 500)).into_drawing_area();
        root.fill(&WHITE).map_err(svg_err)?;
        let (x0, x1) = range(points.iter().map(|p| trx(p.0)));
        let (y0, y1) = range(points.iter().map(|p| try_(p.1)));
        let scale = |on: bool| if on { ", log scale" } else { "" };
        let xl = format!("wall time (s{})", scale(log.0));
        let yl = format!("error (relative{})", scale(log.1));
        // Room on the right and at the top for the front's labels.
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", TITLE_PX))
            .margin(14)
            .x_label_area_size(52)
            .y_label_area_size(92)
            .build_cartesian_2d(
                x0..x1 + 0.35 * (x1 - x0),
                y0 - 0.06 * (y1 - y0)..y1 + 0.08 * (y1 - y0),
            )
            .map_err(svg_err)?;
        let (fx, fy) = (tick(log.0), tick(log.1));
        chart
            .configure_mesh()
            .x_desc(xl)
            .y_desc(yl)
            .x_label_formatter(&fx)
            .y_label_formatter(&fy)
            .label_style(("sans-serif", TICK_PX))
            .axis_desc_style(("sans-serif", AXIS_PX))
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .map_err(svg_err)?;
        let pts: Vec<(f64, f64, &str)> = points
            .iter()
            .map(|(x, y, l)| (trx(*x), try_(*y), l.as_str()))
            .collect();
        draw_pareto_points(&mut chart, &pts, front)?;
        chart
            .configure_series_labels()
            .label_font(("sans-serif", LEGEND_PX))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(svg_err)?;
        root.present().map_err(svg_err)?;
    }
    Ok(s)
}

/// A label's width in pixels at the legend's font: DejaVu Sans, as Chromium renders these
/// SVGs, averages 0.45 of the font size per glyph on the sweeps' labels (a 48-glyph label
/// measured 324 px at 15 px); 0.47 leaves a margin.
fn label_width(label: &str) -> i32 {
    (0.47 * LEGEND_PX as f64 * label.chars().count() as f64).ceil() as i32
}

type Chart<'a, 'b> = ChartContext<
    'a,
    SVGBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// The Pareto plot's points (already on the axes' scales, with their labels): the front as a
/// red line of filled, labelled points, the others hollow blue.
fn draw_pareto_points(
    chart: &mut Chart,
    points: &[(f64, f64, &str)],
    front: &[usize],
) -> Result<(), ReportError> {
    let blue = COLOURS[0];
    let red = COLOURS[1];
    let mut f: Vec<(f64, f64)> = front.iter().map(|&k| (points[k].0, points[k].1)).collect();
    f.sort_by(|a, b| a.0.total_cmp(&b.0));
    chart
        .draw_series(LineSeries::new(f, red.stroke_width(2)))
        .map_err(svg_err)?
        .label("Pareto front (labelled)")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], red.stroke_width(2)));
    let others: Vec<(f64, f64)> = (0..points.len())
        .filter(|k| !front.contains(k))
        .map(|k| (points[k].0, points[k].1))
        .collect();
    chart
        .draw_series(
            others
                .into_iter()
                .map(|p| Circle::new(p, 5, blue.stroke_width(2))),
        )
        .map_err(svg_err)?
        .label("other settings (see the table)")
        .legend(move |(x, y)| Circle::new((x + 10, y), 5, blue.stroke_width(2)));
    // The front, labelled left to right, alternately above and below its point so that
    // neighbours' labels do not overlap.
    // A label that would run past the plot's right edge ends at its point instead.
    let mut order: Vec<usize> = front.to_vec();
    order.sort_by(|&a, &b| points[a].0.total_cmp(&points[b].0));
    let right = chart.plotting_area().get_pixel_range().0.end;
    for (n, &k) in order.iter().enumerate() {
        let (x, y, label) = points[k];
        chart
            .draw_series(std::iter::once(Circle::new((x, y), 6, red.filled())))
            .map_err(svg_err)?;
        let dy = if n % 2 == 0 { -22 } else { 8 };
        let width = label_width(label);
        let dx = if chart.backend_coord(&(x, y)).0 + 9 + width > right {
            -9 - width
        } else {
            9
        };
        chart
            .draw_series(std::iter::once(
                EmptyElement::at((x, y))
                    + Text::new(
                        label.to_string(),
                        (dx, dy),
                        ("sans-serif", LEGEND_PX).into_font().color(&BLACK),
                    ),
            ))
            .map_err(svg_err)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    /// The rightmost point's label ends left of its point instead of running past the
    /// 760 px figure (it was cut off in the extremes reports); the others start right of
    /// theirs.
    #[test]
    fn a_label_at_the_right_edge_stays_inside_the_figure() {
        let long = "external youngs_modulus=5000000.0 viscosity=10.0";
        let pts = vec![
            (0.016, 0.78, "native a".to_string()),
            (0.095, 0.18, "native b".to_string()),
            (1.9, 0.0, long.to_string()),
        ];
        let svg = super::pareto("t", &pts, &[0, 1, 2], (true, false)).unwrap();
        let x_of = |label: &str| -> f64 {
            let at = svg.find(label).expect("the label is drawn");
            let tag = &svg[svg[..at].rfind("<text").unwrap()..at];
            tag.split(" x=\"")
                .nth(1)
                .and_then(|r| r.split('"').next())
                .and_then(|v| v.parse().ok())
                .expect("the text's x")
        };
        let (x, w) = (x_of(long), super::label_width(long) as f64);
        assert!(x >= 0.0 && x + w <= 760.0, "x {x}, width {w}");
        // Left of the point: it ends before the rightmost of the three labels' starts would.
        assert!(x < x_of("native b"), "{x}");
    }
}
