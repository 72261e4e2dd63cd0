//! Threshold diagnostics: the segmented regression of the crack count that placed CI and CD,
//! and the count rate it reads them from, so a user can judge the fit instead of trusting
//! two numbers.

use super::*;
use rockdem_analysis::count_thresholds::CountThresholds;
use rockdem_lab::machines::analysis::{Chosen, Method};

/// Size of the two-panel figure (pixels): the count above, its rate below.
pub const THRESHOLDS_SIZE: (u32, u32) = (1200, 1100);

/// Above: the cumulative count (`count_col`) against `x_col` up to the peak (black) and a
/// quarter of that range after it (grey, not fitted), the BIC-selected segmented fit (blue)
/// with its breakpoints (dashed), CI and CD from the count in shaded bands of their 95 %
/// bootstrap intervals, any threshold the count did not give drawn where its fallback method
/// put it (`chosen`), and rejected transient bursts shaded grey. Below: the count rate, as
/// measured over windows of the fit's minimum segment length (grey) and as fitted (blue), with
/// the same thresholds and bursts. Every threshold's legend names its method. Writes
/// `<out_stem>.png` and `<out_stem>.svg`.
pub fn threshold_diagnostics(
    h: &History,
    x_col: &str,
    count_col: &str,
    t: &CountThresholds,
    chosen: Option<&Chosen>,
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
    let knots: Vec<f64> = std::iter::once(x0)
        .chain(t.fit.breakpoints.iter().map(|b| b * ax.scale))
        .chain(std::iter::once(x1))
        .collect();
    let fit: Vec<(f64, f64)> = knots.iter().map(|&u| (u, t.fit.predict(u / ax.scale))).collect();
    // Its rate is a step per segment, in counts per plot unit of the abscissa.
    let fit_rate: Vec<(f64, f64)> = knots
        .windows(2)
        .zip(&t.fit.slopes)
        .flat_map(|(w, s)| [(w[0], s / ax.scale), (w[1], s / ax.scale)])
        .collect();
    let rate = measured_rate(&fitted, t.fit.min_len.max(3));
    let band = |label: &str, th: &Option<rockdem_analysis::count_thresholds::Threshold>| {
        th.as_ref().map(|th| Band {
            label: format!(
                "{label} {:.3} MPa ({:.0} % of peak), {}, 95 % interval",
                th.stress * 1e-6,
                th.percent_of_peak,
                Method::CrackCount.label()
            ),
            at: th.abscissa * ax.scale,
            range: (th.interval.0 * ax.scale, th.interval.1 * ax.scale),
        })
    };
    let fallbacks = chosen
        .into_iter()
        .flat_map(|ch| [("CI", &ch.ci), ("CD", &ch.cd)])
        .filter_map(|(label, p)| {
            let p = p.as_ref().filter(|p| p.method != Method::CrackCount && p.abscissa.is_finite())?;
            Some((
                format!(
                    "{label} {:.3} MPa ({:.0} % of peak), {} (none from the count)",
                    p.stress * 1e-6,
                    p.percent_of_peak,
                    p.method.label()
                ),
                p.abscissa * ax.scale,
            ))
        })
        .collect();
    let fig = DiagnosticsFigure {
        x_range: padded_range(fitted.iter().chain(&after).map(|p| p.0)),
        y_range: padded_range(fitted.iter().chain(&after).map(|p| p.1).chain([0.0])),
        rate_range: padded_range(rate.iter().chain(&fit_rate).map(|p| p.1).chain([0.0])),
        fit_label: format!("segmented fit, {} segments, R² = {:.4}", t.fit.segments(), t.fit.r_squared()),
        breakpoints: t.fit.breakpoints.iter().map(|b| b * ax.scale).collect(),
        bands: [band("CI", &t.ci), band("CD", &t.cd)].into_iter().flatten().collect(),
        fallbacks,
        bursts: t.rejected_bursts.iter().map(|b| (b.start * ax.scale, b.end * ax.scale)).collect(),
        fitted,
        after,
        fit,
        rate,
        fit_rate,
        rate_label: format!("count rate (per {})", ax.unit()),
        x_label: ax.label,
        y_label: count_col.replace('_', " "),
    };
    render_sized(out_stem, THRESHOLDS_SIZE, |r| fig.draw(r), |r| fig.draw(r))
}

/// The count rate over windows of `window` points, at each window's centre (plot units).
fn measured_rate(points: &[(f64, f64)], window: usize) -> Vec<(f64, f64)> {
    points
        .windows(window)
        .filter_map(|w| {
            let (a, b) = (w[0], w[w.len() - 1]);
            (b.0 > a.0).then(|| (0.5 * (a.0 + b.0), (b.1 - a.1) / (b.0 - a.0)))
        })
        .collect()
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
    rate: Vec<(f64, f64)>,
    fit_rate: Vec<(f64, f64)>,
    rate_label: String,
    breakpoints: Vec<f64>,
    bands: Vec<Band>,
    /// Thresholds from a fallback method: legend text and abscissa.
    fallbacks: Vec<(String, f64)>,
    bursts: Vec<(f64, f64)>,
    x_range: Range<f64>,
    y_range: Range<f64>,
    rate_range: Range<f64>,
    x_label: String,
    y_label: String,
}

const BURST: RGBColor = RGBColor(160, 160, 160);

impl DiagnosticsFigure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> anyhow::Result<()> {
        root.fill(&WHITE).map_err(plot_err)?;
        let (_, height) = root.dim_in_pixel();
        let (upper, lower) = root.split_vertically(height * 3 / 5);
        self.draw_count(&upper)?;
        self.draw_rate(&lower)
    }

    fn draw_count<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> anyhow::Result<()> {
        let (y0, y1) = (self.y_range.start, self.y_range.end);
        let mut chart =
            chart(area, self.x_range.clone(), self.y_range.clone(), &self.x_label, &self.y_label)?;
        self.draw_marks(&mut chart, (y0, y1), true)?;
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
        legend(&mut chart, SeriesLabelPosition::UpperLeft)
    }

    fn draw_rate<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> anyhow::Result<()> {
        let (y0, y1) = (self.rate_range.start, self.rate_range.end);
        let mut chart =
            chart(area, self.x_range.clone(), self.rate_range.clone(), &self.x_label, &self.rate_label)?;
        self.draw_marks(&mut chart, (y0, y1), false)?;
        chart
            .draw_series(LineSeries::new(self.rate.iter().copied(), BURST.stroke_width(1)))
            .map_err(plot_err)?
            .label("measured rate")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BURST.stroke_width(2)));
        chart
            .draw_series(LineSeries::new(self.fit_rate.iter().copied(), BLUE.stroke_width(3)))
            .map_err(plot_err)?
            .label("fitted rate (the segments' slopes)")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE.stroke_width(3)));
        legend(&mut chart, SeriesLabelPosition::UpperLeft)
    }

    /// The thresholds, their intervals and the bursts over `y` of a panel; the legend entries
    /// on the count panel only.
    fn draw_marks<DB: DrawingBackend>(
        &self,
        chart: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
        (y0, y1): (f64, f64),
        labelled: bool,
    ) -> anyhow::Result<()> {
        for (b, colour) in self.bands.iter().zip(PALETTE.iter()) {
            let style = colour.mix(0.18).filled();
            let band = chart
                .draw_series([Rectangle::new([(b.range.0, y0), (b.range.1, y1)], style)])
                .map_err(plot_err)?;
            if labelled {
                band.label(b.label.as_str())
                    .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 20, y + 6)], style));
            }
            chart
                .draw_series(LineSeries::new([(b.at, y0), (b.at, y1)], colour.stroke_width(2)))
                .map_err(plot_err)?;
        }
        for ((text, at), colour) in self.fallbacks.iter().zip(PALETTE.iter().skip(2)) {
            let line = chart
                .draw_series(DashedLineSeries::new([(*at, y0), (*at, y1)], 10, 5, colour.stroke_width(3)))
                .map_err(plot_err)?;
            if labelled {
                line.label(text.as_str()).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(3))
                });
            }
        }
        if !self.bursts.is_empty() {
            let style = BURST.mix(0.25).filled();
            let bursts = chart
                .draw_series(self.bursts.iter().map(|&(a, b)| Rectangle::new([(a, y0), (b, y1)], style)))
                .map_err(plot_err)?;
            if labelled {
                bursts
                    .label("rejected transient burst")
                    .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 20, y + 6)], style));
            }
        }
        Ok(())
    }
}
