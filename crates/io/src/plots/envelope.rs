//! The strength envelope: tests and fitted criteria in the (σ3, σ1) plane.

use super::*;

/// The strength envelope: the tests' `points` (σ3, σ1 in Pa, plotted in MPa) as markers, the
/// `laboratory` peaks the tests are compared with (a calibration's targets; empty for none)
/// as markers of their own, and each labelled line (a fitted criterion, σ3, σ1 in Pa) as a
/// curve. With laboratory points beside them the tests are labelled "virtual tests", so the
/// two series are told apart. Writes `<out_stem>.png` and `<out_stem>.svg`.
pub fn envelope_plot(
    points: &[(f64, f64)],
    errors: &[f64],
    laboratory: &[(f64, f64)],
    lines: &[(String, Vec<(f64, f64)>)],
    out_stem: &Path,
) -> anyhow::Result<()> {
    let finite = |p: &&(f64, f64)| p.0.is_finite() && p.1.is_finite();
    let to_mpa = |p: &(f64, f64)| (p.0 / MPA, p.1 / MPA);
    let fig = EnvelopeFigure {
        bars: points
            .iter()
            .zip(errors)
            .filter(|(p, e)| finite(p) && e.is_finite() && **e > 0.0)
            .map(|(p, e)| (p.0 / MPA, (p.1 - e) / MPA, (p.1 + e) / MPA))
            .collect(),
        points: points.iter().filter(finite).map(to_mpa).collect(),
        laboratory: laboratory.iter().filter(finite).map(to_mpa).collect(),
        lines: lines
            .iter()
            .map(|(l, pts)| (l.as_str(), pts.iter().filter(finite).map(to_mpa).collect()))
            .collect(),
    };
    render(out_stem, |r| fig.draw(r), |r| fig.draw(r))
}

/// What [`envelope_plot`] draws, in MPa.
struct EnvelopeFigure<'a> {
    points: Vec<(f64, f64)>,
    /// Error bars of the points: σ3 and σ1 ± one standard deviation over the seeds.
    bars: Vec<(f64, f64, f64)>,
    laboratory: Vec<(f64, f64)>,
    lines: Vec<(&'a str, Vec<(f64, f64)>)>,
}

impl EnvelopeFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> anyhow::Result<()> {
        let all = || {
            self.points.iter().chain(&self.laboratory).chain(self.lines.iter().flat_map(|(_, p)| p.iter()))
        };
        let x_range = padded_range(all().map(|p| p.0).chain([0.0]));
        let y_range = padded_range(all().map(|p| p.1).chain([0.0]));
        root.fill(&WHITE).map_err(plot_err)?;
        let mut chart = chart(root, x_range, y_range, "σ3 (MPa)", "σ1 (MPa)")?;
        for ((label, pts), colour) in self.lines.iter().zip(PALETTE.iter().cycle()) {
            chart
                .draw_series(LineSeries::new(pts.iter().copied(), colour.stroke_width(2)))
                .map_err(plot_err)?
                .label(*label)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2)));
        }
        if !self.laboratory.is_empty() {
            // Hollow squares, larger than the tests' dots, so a test on its laboratory value
            // shows inside one.
            let square = || Rectangle::new([(-8, -8), (8, 8)], BLACK.stroke_width(2));
            chart
                .draw_series(self.laboratory.iter().map(|&p| EmptyElement::at(p) + square()))
                .map_err(plot_err)?
                .label("laboratory")
                .legend(move |(x, y)| EmptyElement::at((x + 10, y)) + square());
        }
        chart
            .draw_series(
                self.bars
                    .iter()
                    .map(|&(x, lo, hi)| PathElement::new(vec![(x, lo), (x, hi)], BLUE.stroke_width(2))),
            )
            .map_err(plot_err)?;
        let label = match (self.laboratory.is_empty(), self.bars.is_empty()) {
            (true, _) => "tests",
            (false, true) => "virtual tests",
            (false, false) => "virtual tests (mean ± sd over the seeds)",
        };
        chart
            .draw_series(self.points.iter().map(|&p| Circle::new(p, 6, BLUE.filled())))
            .map_err(plot_err)?
            .label(label)
            .legend(|(x, y)| Circle::new((x + 10, y), 6, BLUE.filled()));
        legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
        Ok(())
    }
}
