//! The direct-shear dilation and normal-stress curves.

use super::*;

/// A labelled, coloured curve (plot units).
type Curve<'a> = (&'a str, &'a [(f64, f64)], RGBColor);

/// The direct-shear curves against the shear displacement (`shear_displacement_m`, in mm):
/// above, the dilation (`normal_displacement_m`, in mm); below, the normal stress
/// (`normal_stress_pa`, in MPa) with its target (`normal_stress_target_pa`) when the history
/// has it. Writes `<out_stem>.png` and `<out_stem>.svg`.
pub fn shear_curves(h: &History, out_stem: &Path) -> anyhow::Result<()> {
    let col = |name: &str| h.column(name).ok_or_else(|| anyhow!("the history has no column {name:?}"));
    let x = col("shear_displacement_m")?;
    let series = |values: &[f64], unit: f64| -> Vec<(f64, f64)> {
        x.iter()
            .zip(values)
            .map(|(&x, &v)| (x * 1e3, v / unit))
            .filter(|(x, v)| x.is_finite() && v.is_finite())
            .collect()
    };
    let fig = ShearFigure {
        dilation: series(&col("normal_displacement_m")?, 1e-3),
        stress: series(&col("normal_stress_pa")?, MPA),
        target: h.column("normal_stress_target_pa").map(|t| series(&t, MPA)),
    };
    render(out_stem, |r| fig.draw(r), |r| fig.draw(r))
}

/// What [`shear_curves`] draws: displacements in mm, stresses in MPa.
struct ShearFigure {
    dilation: Vec<(f64, f64)>,
    stress: Vec<(f64, f64)>,
    target: Option<Vec<(f64, f64)>>,
}

impl ShearFigure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> anyhow::Result<()> {
        root.fill(&WHITE).map_err(plot_err)?;
        let target = self.target.as_deref().unwrap_or(&[]);
        let x_range = padded_range(self.dilation.iter().chain(&self.stress).chain(target).map(|p| p.0));
        let panels = root.split_evenly((2, 1));
        let curves: [(&str, Vec<Curve>); 2] = [
            ("dilation (mm)", vec![("dilation", &self.dilation, BLUE)]),
            (
                "normal stress (MPa)",
                // The target first, so the measured stress on top of it stays visible.
                self.target
                    .as_deref()
                    .map(|t| ("target", t, RED))
                    .into_iter()
                    .chain([("normal stress", self.stress.as_slice(), BLUE)])
                    .collect(),
            ),
        ];
        for ((y_label, lines), (area, last)) in curves.iter().zip(panels.iter().zip([false, true])) {
            let y_range = padded_range(lines.iter().flat_map(|(_, p, _)| p.iter().map(|q| q.1)).chain([0.0]));
            let x_desc = if last { "shear displacement (mm)" } else { "" };
            let mut chart = chart(area, x_range.clone(), y_range, x_desc, y_label)?;
            for &(label, pts, colour) in lines {
                chart
                    .draw_series(LineSeries::new(pts.iter().copied(), colour.stroke_width(2)))
                    .map_err(plot_err)?
                    .label(label)
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
                    });
            }
            if lines.len() > 1 {
                legend(&mut chart, SeriesLabelPosition::LowerRight)?;
            }
        }
        Ok(())
    }
}
