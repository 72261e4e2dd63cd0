//! The stress curve of a test with its crack counts and thresholds.

use super::*;

/// The first `x` at which the curve reaches `level`, interpolated between rows.
fn first_crossing(xy: &[(f64, f64)], level: f64) -> Option<f64> {
    let first = xy.first()?;
    if first.1 >= level {
        return Some(first.0);
    }
    xy.windows(2).find(|p| p[0].1 < level && p[1].1 >= level).map(|p| {
        let t = (level - p[0].1) / (p[1].1 - p[0].1);
        p[0].0 + t * (p[1].0 - p[0].0)
    })
}

/// The stress curve of a test: `stress_col` (Pa, plotted in MPa) against `x_col`, with the
/// cumulative tensile and shear cracks (`cracks_tension`, `cracks_shear`, when the history
/// has them) on a secondary axis, and each mark (label, stress in Pa: crack initiation, crack
/// damage, peak) as a horizontal line at its stress and a vertical line where the curve first
/// reaches it. Writes `<out_stem>.png` and `<out_stem>.svg`.
pub fn stress_curve(
    h: &History,
    x_col: &str,
    stress_col: &str,
    x_label: &str,
    marks: &[(&str, f64)],
    out_stem: &Path,
) -> anyhow::Result<()> {
    let x = h.column(x_col).ok_or_else(|| anyhow!("the history has no column {x_col:?}"))?;
    let s = h.column(stress_col).ok_or_else(|| anyhow!("the history has no column {stress_col:?}"))?;
    let xy: Vec<(f64, f64)> = x
        .iter()
        .zip(&s)
        .map(|(&x, &s)| (x, s / MPA))
        .filter(|(x, s)| x.is_finite() && s.is_finite())
        .collect();
    let cracks: Vec<(&str, Vec<(f64, f64)>)> =
        [("tensile cracks", "cracks_tension"), ("shear cracks", "cracks_shear")]
            .into_iter()
            .filter_map(|(label, col)| {
                let c = h.column(col)?;
                let pts =
                    x.iter().zip(&c).map(|(&x, &c)| (x, c)).filter(|(x, c)| x.is_finite() && c.is_finite());
                Some((label, pts.collect()))
            })
            .collect();
    let marks: Vec<(String, f64, Option<f64>)> = marks
        .iter()
        .filter(|(_, v)| v.is_finite())
        .map(|&(label, v)| (label.to_string(), v / MPA, first_crossing(&xy, v / MPA)))
        .collect();

    let x_range = padded_range(xy.iter().map(|p| p.0));
    let y_range = padded_range(xy.iter().map(|p| p.1).chain(marks.iter().map(|m| m.1)).chain([0.0]));
    let c_max = cracks.iter().flat_map(|(_, p)| p.iter().map(|q| q.1)).fold(0.0, f64::max);
    let fig = StressFigure {
        xy,
        cracks,
        marks,
        x_range,
        y_range,
        c_range: 0.0..(1.05 * c_max).max(1.0),
        x_label,
        y_label: format!("{stress_col} (MPa)"),
    };
    render(out_stem, |r| fig.draw(r), |r| fig.draw(r))
}

/// What [`stress_curve`] draws, in plot units (stress in MPa).
struct StressFigure<'a> {
    xy: Vec<(f64, f64)>,
    cracks: Vec<(&'a str, Vec<(f64, f64)>)>,
    /// Label, stress, the first `x` the curve reaches it.
    marks: Vec<(String, f64, Option<f64>)>,
    x_range: Range<f64>,
    y_range: Range<f64>,
    c_range: Range<f64>,
    x_label: &'a str,
    y_label: String,
}

impl StressFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> anyhow::Result<()> {
        let (x_range, y_range) = (self.x_range.clone(), self.y_range.clone());
        root.fill(&WHITE).map_err(plot_err)?;
        let mut chart = ChartBuilder::on(root)
            .margin(20)
            .x_label_area_size(60)
            .y_label_area_size(90)
            .right_y_label_area_size(if self.cracks.is_empty() { 0 } else { 90 })
            .build_cartesian_2d(x_range.clone(), y_range.clone())
            .map_err(plot_err)?
            .set_secondary_coord(x_range.clone(), self.c_range.clone());
        chart
            .configure_mesh()
            .x_desc(self.x_label)
            .y_desc(self.y_label.as_str())
            .label_style((FONT, 18))
            .axis_desc_style((FONT, 22))
            .draw()
            .map_err(plot_err)?;
        if !self.cracks.is_empty() {
            chart
                .configure_secondary_axes()
                .y_desc("cumulative cracks")
                .label_style((FONT, 18))
                .axis_desc_style((FONT, 22))
                .draw()
                .map_err(plot_err)?;
        }
        chart
            .draw_series(LineSeries::new(self.xy.iter().copied(), BLUE.stroke_width(2)))
            .map_err(plot_err)?
            .label("stress")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE.stroke_width(2)));
        for ((label, pts), colour) in self.cracks.iter().zip([RGBColor(230, 120, 0), RGBColor(110, 110, 110)])
        {
            chart
                .draw_secondary_series(LineSeries::new(pts.iter().copied(), colour.stroke_width(1)))
                .map_err(plot_err)?
                .label(*label)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(1)));
        }
        for ((label, level, at), colour) in self.marks.iter().zip(PALETTE.iter().cycle()) {
            let style = colour.stroke_width(1);
            chart
                .draw_series(LineSeries::new([(x_range.start, *level), (x_range.end, *level)], style))
                .map_err(plot_err)?;
            if let Some(at) = at {
                chart
                    .draw_series(LineSeries::new([(*at, y_range.start), (*at, *level)], style))
                    .map_err(plot_err)?;
            }
            let text = format!("{label} = {level:.3} MPa");
            let anchor = (at.unwrap_or(x_range.start), *level);
            chart
                .draw_series([Text::new(text, anchor, (FONT, 18).into_font().color(colour))])
                .map_err(plot_err)?;
        }
        legend(&mut chart, SeriesLabelPosition::LowerRight)?;
        Ok(())
    }
}
