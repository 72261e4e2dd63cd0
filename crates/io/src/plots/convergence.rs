//! The convergence of a calibration: the error of every evaluation and the best so far.

use super::*;
use rockdem_lab::calibration::journal::EvaluationRecord;

/// The error plotted for an objective: its square root in %, the weighted RMS relative error
/// of the targets measured, in the unit of the report's error column.
fn rms_percent(objective: f64) -> f64 {
    100.0 * objective.max(0.0).sqrt()
}

/// The convergence figure of a calibration: each evaluation's weighted RMS relative error
/// (100·√objective, %) against its index, coloured by stage (filled when every target was
/// measured, hollow when only its stage's were), with the running best of the complete
/// evaluations as a step line and the best one ringed. Writes `<out_stem>.png` and
/// `<out_stem>.svg`.
///
/// The error axis is logarithmic and in %: the staged start begins tens of percent off and
/// the refinement works at a percent or less, so a linear axis would flatten all of the
/// refinement into its bottom line, while a percentage reads directly against the report's
/// error column (√ of the objective, a mean squared relative error that nobody reads).
/// Errors of 0 are drawn at the bottom of the axis.
pub fn convergence_plot(history: &[EvaluationRecord], out_stem: &Path) -> anyhow::Result<()> {
    let mut stages: Vec<&str> = Vec::new();
    for r in history {
        if !stages.contains(&r.stage.as_str()) {
            stages.push(&r.stage);
        }
    }
    let errors: Vec<f64> = history.iter().map(|r| rms_percent(r.objective)).collect();
    let positive = || errors.iter().copied().filter(|e| e.is_finite() && *e > 0.0);
    let top = positive().fold(f64::NAN, f64::max);
    let bottom = positive().fold(f64::NAN, f64::min);
    // Whole decades, so the ticks run from a labelled 1, 10 or 100 to another.
    let (bottom, top) = if top.is_finite() {
        (10f64.powf((bottom / 1.2).log10().floor()), 10f64.powf((top * 1.2).log10().ceil()))
    } else {
        (0.1, 100.0)
    };
    let floor = |e: f64| if e.is_finite() { e.max(bottom) } else { top };
    let mut best: Vec<(f64, f64)> = Vec::new();
    for (r, &e) in history.iter().zip(&errors).filter(|(r, _)| r.complete) {
        let x = r.index as f64;
        match best.last().map(|p| p.1) {
            Some(b) if e >= b => {}
            Some(b) => best.extend([(x, b), (x, floor(e))]),
            None => best.push((x, floor(e))),
        }
    }
    let best_index = history
        .iter()
        .zip(&errors)
        .filter(|(r, _)| r.complete)
        .min_by(|a, b| a.1.total_cmp(b.1))
        .map(|(r, &e)| (r.index as f64, floor(e)));
    let last = history.last().map_or(1.0, |r| r.index as f64);
    if let Some(&(x, b)) = best.last()
        && last > x
    {
        best.push((last, b));
    }
    let fig = ConvergenceFigure {
        points: history
            .iter()
            .zip(&errors)
            .map(|(r, &e)| {
                let stage = stages.iter().position(|s| *s == r.stage).unwrap_or(0);
                (r.index as f64, floor(e), stage, r.complete)
            })
            .collect(),
        stages,
        best,
        best_index,
        x_range: -0.5..(last + 0.5).max(1.0),
        y_range: bottom..top,
    };
    render(out_stem, |r| fig.draw(r), |r| fig.draw(r))
}

/// What [`convergence_plot`] draws: points (index, error %, stage, complete).
struct ConvergenceFigure<'a> {
    points: Vec<(f64, f64, usize, bool)>,
    stages: Vec<&'a str>,
    best: Vec<(f64, f64)>,
    best_index: Option<(f64, f64)>,
    x_range: Range<f64>,
    y_range: Range<f64>,
}

impl ConvergenceFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> anyhow::Result<()> {
        root.fill(&WHITE).map_err(plot_err)?;
        let mut chart = ChartBuilder::on(root)
            .margin(20)
            .x_label_area_size(60)
            .y_label_area_size(90)
            .build_cartesian_2d(self.x_range.clone(), self.y_range.clone().log_scale())
            .map_err(plot_err)?;
        chart
            .configure_mesh()
            .x_desc("evaluation")
            .y_desc("RMS error of the targets measured (%)")
            .x_label_formatter(&|x| format!("{x:.0}"))
            // Every 1-9 of each decade is a tick; 1, 2 and 5 are labelled, as on log paper.
            .y_labels(40)
            .y_label_formatter(&|y| {
                let mantissa = *y / 10f64.powf(y.log10().floor());
                let labelled = [1.0, 2.0, 5.0, 10.0].iter().any(|m| (mantissa - m).abs() < 1e-6);
                if labelled { crate::format::sig(*y) } else { String::new() }
            })
            .label_style((FONT, 18))
            .axis_desc_style((FONT, 22))
            .draw()
            .map_err(plot_err)?;
        let colour = |stage: usize| PALETTE[stage % PALETTE.len()];
        for (k, stage) in self.stages.iter().enumerate() {
            let c = colour(k);
            let mine = self.points.iter().filter(|p| p.2 == k);
            chart
                .draw_series(mine.map(|&(x, y, _, complete)| {
                    let style = if complete { c.filled() } else { c.stroke_width(2) };
                    Circle::new((x, y), 6, style)
                }))
                .map_err(plot_err)?
                .label(*stage)
                .legend(move |(x, y)| Circle::new((x + 10, y), 6, c.filled()));
        }
        if self.points.iter().any(|p| !p.3) {
            // A legend entry only: what the hollow markers mean.
            chart
                .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
                .map_err(plot_err)?
                .label("hollow: only the stage's targets measured")
                .legend(|(x, y)| Circle::new((x + 10, y), 6, BLACK.stroke_width(2)));
        }
        if !self.best.is_empty() {
            chart
                .draw_series(LineSeries::new(self.best.iter().copied(), BLACK.stroke_width(2)))
                .map_err(plot_err)?
                .label("best so far (complete evaluations)")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(2)));
        }
        if let Some(p) = self.best_index {
            chart
                .draw_series([Circle::new(p, 12, BLACK.stroke_width(3))])
                .map_err(plot_err)?
                .label(format!("calibrated: evaluation {:.0}", p.0))
                .legend(|(x, y)| Circle::new((x + 10, y), 9, BLACK.stroke_width(3)));
        }
        legend(&mut chart, SeriesLabelPosition::UpperRight)?;
        Ok(())
    }
}
