//! The stress curve of a test with its crack counts and thresholds.

use super::*;

/// A threshold drawn on the stress curve: a horizontal line at its stress and a vertical one
/// at its abscissa, labelled with the stress and its percentage of the peak.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mark<'a> {
    /// "CI", "CD", "peak".
    pub label: &'a str,
    /// Where the analysis placed it, in the SI unit of the abscissa column.
    pub x: f64,
    /// Its stress (Pa).
    pub stress: f64,
    /// Its stress as a percentage of the peak, shown when given.
    pub percent_of_peak: Option<f64>,
    /// The method that gave it, shown when given.
    pub method: Option<&'a str>,
}

/// The stress curve of a test: `stress_col` (Pa, plotted in MPa) against `x_col` (SI, plotted
/// in the unit its name implies), with the cumulative tensile and shear cracks
/// (`cracks_tension`, `cracks_shear`, when the history has them) on a secondary axis, and the
/// `marks`. The marks sit at the analysis's abscissa, not where the curve first reaches their
/// stress: on a curve with a pre-peak drop the two differ. Writes `<out_stem>.png` and
/// `<out_stem>.svg`.
pub fn stress_curve(
    h: &History,
    x_col: &str,
    stress_col: &str,
    marks: &[Mark],
    out_stem: &Path,
) -> anyhow::Result<()> {
    let x = h.column(x_col).ok_or_else(|| anyhow!("the history has no column {x_col:?}"))?;
    let s = h.column(stress_col).ok_or_else(|| anyhow!("the history has no column {stress_col:?}"))?;
    let (ax, ay) = (axis(x_col), axis(stress_col));
    let xy = scaled_pairs(&x, &s, ax.scale, ay.scale);
    let cracks: Vec<(&str, Vec<(f64, f64)>)> =
        [("tensile cracks", "cracks_tension"), ("shear cracks", "cracks_shear")]
            .into_iter()
            .filter_map(|(label, col)| Some((label, scaled_pairs(&x, &h.column(col)?, ax.scale, 1.0))))
            .collect();
    let marks: Vec<(String, (f64, f64))> = marks
        .iter()
        .filter(|m| m.x.is_finite() && m.stress.is_finite())
        .map(|m| {
            let level = m.stress * ay.scale;
            let by = m.method.map(|w| format!(", {w}")).unwrap_or_default();
            let text = match m.percent_of_peak {
                Some(p) => format!("{} {level:.3} MPa ({p:.0} % of peak{by})", m.label),
                None => format!("{} {level:.3} MPa{by}", m.label),
            };
            (text, (m.x * ax.scale, level))
        })
        .collect();

    let x_range = padded_range(xy.iter().map(|p| p.0));
    let y_range = padded_range(xy.iter().map(|p| p.1).chain(marks.iter().map(|m| m.1.1)).chain([0.0]));
    let c_max = cracks.iter().flat_map(|(_, p)| p.iter().map(|q| q.1)).fold(0.0, f64::max);
    let fig = StressFigure {
        xy,
        cracks,
        marks,
        x_range,
        y_range,
        c_range: 0.0..(1.05 * c_max).max(1.0),
        x_label: ax.label,
        y_label: ay.label,
    };
    render(out_stem, |r| fig.draw(r), |r| fig.draw(r))
}

/// What [`stress_curve`] draws, in plot units.
struct StressFigure<'a> {
    xy: Vec<(f64, f64)>,
    cracks: Vec<(&'a str, Vec<(f64, f64)>)>,
    /// Label text and the mark's (x, stress).
    marks: Vec<(String, (f64, f64))>,
    x_range: Range<f64>,
    y_range: Range<f64>,
    c_range: Range<f64>,
    x_label: String,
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
            .x_desc(self.x_label.as_str())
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
        for ((text, (at, level)), colour) in self.marks.iter().zip(PALETTE.iter().cycle()) {
            let style = colour.stroke_width(1);
            let (at, level) = (*at, *level);
            chart
                .draw_series(DashedLineSeries::new([(x_range.start, level), (at, level)], 8, 6, style))
                .map_err(plot_err)?;
            chart
                .draw_series(DashedLineSeries::new([(at, y_range.start), (at, level)], 8, 6, style))
                .map_err(plot_err)?;
            // The value goes in the legend, where labels cannot collide with the curve or
            // each other; the point carries only its name.
            chart
                .draw_series([Circle::new((at, level), 5, colour.filled())])
                .map_err(plot_err)?
                .label(text.as_str())
                .legend(move |(x, y)| Circle::new((x + 10, y), 5, colour.filled()));
            let tag = text.split(' ').next().unwrap_or_default().to_string();
            let font = (FONT, 18).into_font().color(colour).pos(Pos::new(HPos::Right, VPos::Bottom));
            chart.draw_series([Text::new(tag, (at, level), font)]).map_err(plot_err)?;
        }
        legend(&mut chart, SeriesLabelPosition::LowerRight)?;
        Ok(())
    }
}
