//! Every figure of a test's output folder, drawn from what the folder keeps (the history, the
//! threshold analysis, the final state, the crack catalogue, the AE events), so that `rockdem run` and
//! `rockdem plot` draw the same figures from the same inputs.

use crate::plots::{self, CrackSegment, DiscColour, EventMark, Mark};
use rockdem_analysis::count_thresholds::CountThresholds;
use rockdem_analysis::envelope::{self, HoekBrown, MohrCoulomb};
use rockdem_engine::World;
use rockdem_lab::machines::analysis::{Chosen, Pick};
use rockdem_lab::machines::record::History;
use std::path::Path;

/// What the figures of one test are drawn from.
pub struct TestFigures<'a> {
    /// The test ("ucs", "direct_shear", …).
    pub test: &'a str,
    /// The recorded history.
    pub history: &'a History,
    /// The history columns of the threshold analysis: abscissa, count, stress.
    pub columns: Option<[&'a str; 3]>,
    /// CI, CD and the peak from the crack count, when the analysis found them.
    pub count: Option<&'a CountThresholds>,
    /// The reported CI and CD, each with its method.
    pub chosen: Option<&'a Chosen>,
    /// The final state, for the specimen figures.
    pub world: Option<&'a World>,
    /// The crack catalogue.
    pub cracks: &'a [CrackSegment],
    /// The acoustic-emission events (none outside the AE mode).
    pub events: &'a [EventMark],
}

/// The marks of the stress curve: the reported CI and CD with their percentages of the peak
/// and their methods, and the peak at its row.
pub fn marks<'a>(chosen: &'a Chosen, count: Option<&CountThresholds>, x: &[f64]) -> Vec<Mark<'a>> {
    let at = |label, p: &'a Pick| Mark {
        label,
        x: p.abscissa,
        stress: p.stress,
        percent_of_peak: Some(p.percent_of_peak),
        method: Some(p.method.label()),
    };
    let mut marks: Vec<Mark> = [("CI", &chosen.ci), ("CD", &chosen.cd)]
        .into_iter()
        .filter_map(|(label, p)| p.as_ref().map(|p| at(label, p)))
        .collect();
    if let Some(c) = count
        && let Some(&x) = x.get(c.peak_index)
    {
        marks.push(Mark { label: "peak", x, stress: c.peak_stress, percent_of_peak: None, method: None });
    }
    marks
}

/// Writes the figures of one test into `dir`: `stress` (with the thresholds), `thresholds`
/// (the segmented fit of the count), `specimen` (the final state with its cracks and AE
/// events) and `displacement` (coloured by displacement), and `shear` for a direct shear
/// test; each as PNG and SVG. A
/// figure whose inputs are missing is left out.
pub fn draw(dir: &Path, f: &TestFigures) -> anyhow::Result<()> {
    if let Some([x, count, stress]) = f.columns {
        let xs = f.history.column(x).unwrap_or_default();
        let marks = f.chosen.map(|ch| marks(ch, f.count, &xs)).unwrap_or_default();
        plots::stress_curve(f.history, x, stress, &marks, &dir.join("stress"))?;
        if let Some(c) = f.count {
            plots::threshold_diagnostics(f.history, x, count, c, f.chosen, &dir.join("thresholds"))?;
        }
    }
    if let Some(w) = f.world {
        plots::specimen_plot(w, f.cracks, f.events, DiscColour::Plain, &dir.join("specimen"))?;
        plots::specimen_plot(w, f.cracks, &[], DiscColour::Displacement, &dir.join("displacement"))?;
    }
    if f.test == "direct_shear" {
        plots::shear_curves(f.history, &dir.join("shear"))?;
    }
    Ok(())
}

/// Points of the fitted criteria for the envelope figure: from σ3 = 0 to 15 % past the
/// largest σ3 tested (Pa).
pub(crate) fn criterion_lines(
    points: &[(f64, f64)],
    mc: Option<&MohrCoulomb>,
    hb: Option<&HoekBrown>,
) -> Vec<(String, Vec<(f64, f64)>)> {
    const N: usize = 100;
    let top = 1.15 * points.iter().map(|p| p.0).fold(0.0, f64::max);
    let curve = |f: &dyn Fn(f64) -> f64| -> Vec<(f64, f64)> {
        (0..=N).map(|k| top * k as f64 / N as f64).map(|s3| (s3, f(s3))).collect()
    };
    let mut lines = Vec::new();
    if let Some(mc) = mc {
        lines.push((
            format!(
                "Mohr-Coulomb: c = {:.2} MPa, φ = {:.1}°, R² = {:.3}",
                mc.cohesion * 1e-6,
                mc.phi.to_degrees(),
                mc.r_squared
            ),
            curve(&|s3| mc.sigma1(s3)),
        ));
    }
    if let Some(hb) = hb {
        lines.push((
            format!(
                "Hoek-Brown: σci = {:.1} MPa, mi = {:.2}, R² = {:.3}",
                hb.sigma_ci * 1e-6,
                hb.mi,
                hb.r_squared
            ),
            curve(&|s3| hb.sigma1(s3)),
        ));
    }
    lines
}

/// The strength envelope figure `<out_stem>.png`/`.svg`: the tests (σ3, σ1 at peak, Pa) with
/// the given fits over them.
pub fn envelope_with(
    points: &[(f64, f64)],
    mc: Option<&MohrCoulomb>,
    hb: Option<&HoekBrown>,
    out_stem: &Path,
) -> anyhow::Result<()> {
    plots::envelope_plot(points, &[], &[], &criterion_lines(points, mc, hb), out_stem)
}

/// [`envelope_with`] the Mohr-Coulomb and Hoek-Brown fits of `points`, each drawn when it can
/// be fitted (Mohr-Coulomb needs 2 confinements, Hoek-Brown 3).
pub fn envelope_of(points: &[(f64, f64)], out_stem: &Path) -> anyhow::Result<()> {
    let (s3, s1): (Vec<f64>, Vec<f64>) = points.iter().copied().unzip();
    let mc = envelope::mohr_coulomb(&s3, &s1).ok();
    let hb = envelope::hoek_brown(&s3, &s1).ok();
    envelope_with(points, mc.as_ref(), hb.as_ref(), out_stem)
}
