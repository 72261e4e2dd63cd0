//! The direct-shear figure of a study: shear stress and cumulative crack count against shear
//! displacement, one curve per specimen seed, with each seed's CI and CD marked, as the
//! published direct-shear study draws its specimens.

use super::*;

/// One specimen's curves, in plot units (mm, MPa, cracks), and its thresholds' abscissae.
#[derive(Clone, Debug)]
pub struct SeedCurve {
    /// The legend text, e.g. "seed 3".
    pub label: String,
    /// (shear displacement, shear stress).
    pub stress: Vec<(f64, f64)>,
    /// (shear displacement, cumulative cracks).
    pub count: Vec<(f64, f64)>,
    /// Shear displacement at CI, if reported.
    pub ci: Option<f64>,
    /// Shear displacement at CD, if reported.
    pub cd: Option<f64>,
}

/// Draws the curves up to `x_max` (mm): above the shear stress, below the crack count; CI as
/// a filled circle and CD as a filled triangle on both, in the seed's colour. Writes
/// `<out_stem>.png` and `<out_stem>.svg`.
pub fn seed_curves(curves: &[SeedCurve], x_max: f64, out_stem: &Path) -> anyhow::Result<()> {
    let clip = |pts: &[(f64, f64)]| pts.iter().copied().filter(|p| p.0 <= x_max).collect::<Vec<_>>();
    let fig: Vec<SeedCurve> = curves
        .iter()
        .map(|c| SeedCurve { stress: clip(&c.stress), count: clip(&c.count), ..c.clone() })
        .collect();
    render(out_stem, |r| draw(&fig, x_max, r), |r| draw(&fig, x_max, r))
}

/// The y of a polyline at `x` (linear between its points; `None` outside them).
fn at(pts: &[(f64, f64)], x: f64) -> Option<f64> {
    let i = pts.iter().position(|p| p.0 >= x)?;
    if i == 0 {
        return (pts[0].0 == x).then_some(pts[0].1);
    }
    let ((x0, y0), (x1, y1)) = (pts[i - 1], pts[i]);
    Some(if x1 > x0 { y0 + (x - x0) / (x1 - x0) * (y1 - y0) } else { y1 })
}

fn draw<DB: DrawingBackend>(
    curves: &[SeedCurve],
    x_max: f64,
    root: &DrawingArea<DB, Shift>,
) -> anyhow::Result<()> {
    root.fill(&WHITE).map_err(plot_err)?;
    let panels = root.split_evenly((2, 1));
    let x_range = 0.0..x_max;
    type Pick = fn(&SeedCurve) -> &[(f64, f64)];
    let picks: [(&str, Pick); 2] = [("shear stress (MPa)", |c| &c.stress), ("cracks", |c| &c.count)];
    for ((y_desc, pick), (area, last)) in picks.iter().zip(panels.iter().zip([false, true])) {
        let y_range = padded_range(curves.iter().flat_map(|c| pick(c).iter().map(|p| p.1)).chain([0.0]));
        let x_desc = if last { "shear displacement (mm)" } else { "" };
        let mut chart = chart(area, x_range.clone(), y_range, x_desc, y_desc)?;
        for (c, colour) in curves.iter().zip(PALETTE.iter().cycle()) {
            let pts = pick(c);
            chart
                .draw_series(LineSeries::new(pts.iter().copied(), colour.stroke_width(2)))
                .map_err(plot_err)?
                .label(c.label.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2)));
            let marks = |x: Option<f64>| x.and_then(|x| at(pts, x).map(|y| (x, y)));
            chart.draw_series(marks(c.ci).map(|p| Circle::new(p, 7, colour.filled()))).map_err(plot_err)?;
            chart
                .draw_series(marks(c.cd).map(|p| TriangleMarker::new(p, 9, colour.filled())))
                .map_err(plot_err)?;
        }
        if !last {
            legend(&mut chart, SeriesLabelPosition::UpperRight)?;
        }
    }
    Ok(())
}
