//! Threshold diagnostics: the segmented regression of the crack count that placed CI and CD,
//! so a user can judge the fit instead of trusting two numbers.

use super::*;
use rockdem_analysis::count_thresholds::CountThresholds;

/// The cumulative count (`count_col`) against `x_col` up to the peak (black) and a quarter
/// of that range after it (grey, not fitted), the BIC-selected segmented fit over it (blue) with its breakpoints
/// (dashed), CI and CD as vertical lines inside shaded bands of their 95 % bootstrap
/// intervals, and any rejected transient bursts shaded grey. Writes `<out_stem>.png` and
/// `<out_stem>.svg`.
pub fn threshold_diagnostics(
    h: &History,
    x_col: &str,
    count_col: &str,
    t: &CountThresholds,
    out_stem: &Path,
) -> anyhow::Result<()> {
    let x = h.column(x_col).ok_or_else(|| anyhow!("the history has no column {x_col:?}"))?;
    let c = h.column(count_col).ok_or_else(|| anyhow!("the history has no column {count_col:?}"))?;
    let ax = axis(x_col);
    let split = (t.peak_index + 1).min(x.len());
    let fitted = scaled_pairs(&x[..split], &c[..split], ax.scale, 1.0);
    let (x0, x1) = (fitted.first().map_or(0.0, |p| p.0), fitted.last().map_or(0.0, |p| p.0));
    // A little of the post-peak count, for context: all of it would dwarf the fitted part.
    let after: Vec<(f64, f64)> =
        scaled_pairs(&x[split.saturating_sub(1)..], &c[split.saturating_sub(1)..], ax.scale, 1.0)
            .into_iter()
            .take_while(|p| p.0 <= x1 + 0.25 * (x1 - x0))
            .collect();
    // The fit is piecewise linear: its value at the ends and at each breakpoint draws it.
    let knots =
        std::iter::once(x0).chain(t.fit.breakpoints.iter().map(|b| b * ax.scale)).chain(std::iter::once(x1));
    let fit: Vec<(f64, f64)> = knots.map(|u| (u, t.fit.predict(u / ax.scale))).collect();
    let band = |label: &str, th: &Option<rockdem_analysis::count_thresholds::Threshold>| {
        th.as_ref().map(|th| Band {
            label: format!(
                "{label} {:.3} MPa ({:.0} % of peak), 95 % interval",
                th.stress * 1e-6,
                th.percent_of_peak
            ),
            at: th.abscissa * ax.scale,
            range: (th.interval.0 * ax.scale, th.interval.1 * ax.scale),
        })
    };
    let fig = DiagnosticsFigure {
        x_range: padded_range(fitted.iter().chain(&after).map(|p| p.0)),
        y_range: padded_range(fitted.iter().chain(&after).map(|p| p.1).chain([0.0])),
        fit_label: format!("segmented fit, {} segments, R² = {:.4}", t.fit.segments(), t.fit.r_squared()),
        breakpoints: t.fit.breakpoints.iter().map(|b| b * ax.scale).collect(),
        bands: [band("CI", &t.ci), band("CD", &t.cd)].into_iter().flatten().collect(),
        bursts: t.rejected_bursts.iter().map(|b| (b.start * ax.scale, b.end * ax.scale)).collect(),
        fitted,
        after,
        fit,
        x_label: ax.label,
        y_label: count_col.replace('_', " "),
    };
    render(out_stem, |r| fig.draw(r), |r| fig.draw(r))
}

/// A threshold and its confidence interval on the abscissa (plot units).
struct Band {
    label: String,
    at: f64,
    range: (f64, f64),
}

/// What [`threshold_diagnostics`] draws, in plot units.
struct DiagnosticsFigure {
    fitted: Vec<(f64, f64)>,
    after: Vec<(f64, f64)>,
    fit: Vec<(f64, f64)>,
    fit_label: String,
    breakpoints: Vec<f64>,
    bands: Vec<Band>,
    bursts: Vec<(f64, f64)>,
    x_range: Range<f64>,
    y_range: Range<f64>,
    x_label: String,
    y_label: String,
}

const BURST: RGBColor = RGBColor(160, 160, 160);

impl DiagnosticsFigure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> anyhow::Result<()> {
        let (x_range, y_range) = (self.x_range.clone(), self.y_range.clone());
        let (y0, y1) = (y_range.start, y_range.end);
        root.fill(&WHITE).map_err(plot_err)?;
        let mut chart = chart(root, x_range, y_range, &self.x_label, &self.y_label)?;
        for (b, colour) in self.bands.iter().zip(PALETTE.iter()) {
            let style = colour.mix(0.18).filled();
            chart
                .draw_series([Rectangle::new([(b.range.0, y0), (b.range.1, y1)], style)])
                .map_err(plot_err)?
                .label(b.label.as_str())
                .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 20, y + 6)], style));
            chart
                .draw_series(LineSeries::new([(b.at, y0), (b.at, y1)], colour.stroke_width(2)))
                .map_err(plot_err)?;
        }
        if !self.bursts.is_empty() {
            let style = BURST.mix(0.25).filled();
            chart
                .draw_series(self.bursts.iter().map(|&(a, b)| Rectangle::new([(a, y0), (b, y1)], style)))
                .map_err(plot_err)?
                .label("rejected transient burst")
                .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 20, y + 6)], style));
        }
        for &b in &self.breakpoints {
            chart
                .draw_series(DashedLineSeries::new([(b, y0), (b, y1)], 4, 6, BLACK.mix(0.5).stroke_width(1)))
                .map_err(plot_err)?;
        }
        chart
            .draw_series(LineSeries::new(self.after.iter().copied(), BURST.stroke_width(2)))
            .map_err(plot_err)?
            .label("after the peak (not fitted)")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BURST.stroke_width(2)));
        chart
            .draw_series(LineSeries::new(self.fitted.iter().copied(), BLACK.stroke_width(2)))
            .map_err(plot_err)?
            .label("count up to the peak")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(2)));
        chart
            .draw_series(LineSeries::new(self.fit.iter().copied(), BLUE.stroke_width(3)))
            .map_err(plot_err)?
            .label(self.fit_label.as_str())
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE.stroke_width(3)));
        legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
        Ok(())
    }
}
