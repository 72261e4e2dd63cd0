//! A sweep's figure of one output against one varied parameter: each point's mean with a bar
//! of ± one seed standard deviation, each seed's value as a small dot, and on a grid one line
//! per combination of the other parameters.

use super::*;

/// One line of points: the other parameters' values in words, and per point (x, mean, sd,
/// the seeds' values), in plot units.
#[derive(Clone, Debug)]
pub struct PointSeries {
    /// Legend text ("" for a single series).
    pub label: String,
    /// (x, mean, sd, seed values).
    pub points: Vec<(f64, f64, f64, Vec<f64>)>,
}

/// Draws the series, joined by lines when `lines` (a grid) and not (a hypercube), into
/// `<out_stem>.png` and `.svg`.
pub fn sweep_points(
    series: &[PointSeries],
    x_desc: &str,
    y_desc: &str,
    lines: bool,
    out_stem: &Path,
) -> anyhow::Result<()> {
    render(
        out_stem,
        |r| draw_points(series, x_desc, y_desc, lines, r),
        |r| draw_points(series, x_desc, y_desc, lines, r),
    )
}

fn draw_points<DB: DrawingBackend>(
    series: &[PointSeries],
    x_desc: &str,
    y_desc: &str,
    lines: bool,
    root: &DrawingArea<DB, Shift>,
) -> anyhow::Result<()> {
    root.fill(&WHITE).map_err(plot_err)?;
    let all = || series.iter().flat_map(|s| s.points.iter());
    let x = padded_range(all().map(|p| p.0));
    let y = padded_range(all().flat_map(|p| [p.1 - p.2, p.1 + p.2].into_iter().chain(p.3.iter().copied())));
    let mut chart = chart(root, x, y, x_desc, y_desc)?;
    for (s, colour) in series.iter().zip(PALETTE.iter().cycle()) {
        let means: Vec<(f64, f64)> = s.points.iter().map(|p| (p.0, p.1)).collect();
        if lines {
            let drawn = chart
                .draw_series(LineSeries::new(means.iter().copied(), colour.stroke_width(2)))
                .map_err(plot_err)?;
            if !s.label.is_empty() {
                drawn.label(s.label.as_str()).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
                });
            }
        }
        chart
            .draw_series(
                s.points.iter().map(|p| {
                    ErrorBar::new_vertical(p.0, p.1 - p.2, p.1, p.1 + p.2, colour.stroke_width(2), 12)
                }),
            )
            .map_err(plot_err)?;
        chart.draw_series(means.iter().map(|&m| Circle::new(m, 6, colour.filled()))).map_err(plot_err)?;
        chart
            .draw_series(
                s.points.iter().flat_map(|p| {
                    p.3.iter().map(move |&v| Circle::new((p.0, v), 4, colour.mix(0.6).filled()))
                }),
            )
            .map_err(plot_err)?;
    }
    if lines && series.iter().any(|s| !s.label.is_empty()) {
        legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    }
    Ok(())
}
