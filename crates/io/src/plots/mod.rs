//! Figures of a test: the stress curve with its crack counts and thresholds, the strength
//! envelope, the direct-shear dilation and normal-stress curves, each written as `<stem>.png`
//! (1200×800) and `<stem>.svg`, and the specimen with its bonds, cracks and AE events (1200
//! px wide, as tall as its aspect needs).
//!
//! The font (DejaVu Sans) is compiled in and registered as "sans-serif", so text renders on a
//! machine without fonts. Both files are rendered in memory and written atomically.

mod convergence;
mod envelope;
mod seed_curves;
mod shear;
mod specimen;
mod stress;
mod sweep_points;
mod thresholds;

pub use convergence::convergence_plot;
pub use envelope::envelope_plot;
pub use seed_curves::{SeedCurve, seed_curves};
pub use shear::shear_curves;
pub use specimen::{CrackSegment, DiscColour, EventMark, SPECIMEN_WIDTH, specimen_plot};
pub use stress::{Mark, stress_curve};
pub use sweep_points::{PointSeries, sweep_points};
pub use thresholds::{THRESHOLDS_SIZE, threshold_diagnostics};

use anyhow::{Context, anyhow};
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::FontStyle;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use rockdem_engine::contact::flat_joint::BreakMode;
use rockdem_engine::{BondBreakEvent, World};
use rockdem_lab::acoustic::monitor::AeEvent;
use rockdem_lab::acoustic::tensor::SourceType;
use rockdem_lab::atomic::write_atomic;
use rockdem_lab::machines::record::History;
use std::fmt::Debug;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// Size of the PNG figures (pixels).
pub const PNG_SIZE: (u32, u32) = (1200, 800);

const FONT: &str = "sans-serif";
const MPA: f64 = 1e6;

/// Registers the compiled-in DejaVu Sans as "sans-serif", once.
fn register_font() -> anyhow::Result<()> {
    static DONE: OnceLock<Result<(), String>> = OnceLock::new();
    DONE.get_or_init(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, include_bytes!("../../assets/DejaVuSans.ttf"))
            .map_err(|_| "the compiled-in DejaVu Sans font is invalid".to_string())
    })
    .clone()
    .map_err(|e| anyhow!(e))
}

fn plot_err<E: Debug>(e: E) -> anyhow::Error {
    anyhow!("plotting failed: {e:?}")
}

/// Draws the legend of a chart in the house style at `position`.
fn legend<'a, DB, CT>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
) -> anyhow::Result<()>
where
    DB: DrawingBackend + 'a,
    CT: CoordTranslate,
{
    chart
        .configure_series_labels()
        .position(position)
        .label_font((FONT, 18))
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(plot_err)
}

/// `<stem>.<ext>`, keeping any dots already in the stem.
fn with_ext(stem: &Path, ext: &str) -> PathBuf {
    let mut s = stem.as_os_str().to_owned();
    s.push(".");
    s.push(ext);
    PathBuf::from(s)
}

/// Renders a figure of [`PNG_SIZE`] into a PNG and an SVG in memory and writes both
/// atomically: `png` and `svg` draw the same figure on the two backends.
fn render(
    out_stem: &Path,
    png: impl FnOnce(&DrawingArea<BitMapBackend, Shift>) -> anyhow::Result<()>,
    svg: impl FnOnce(&DrawingArea<SVGBackend, Shift>) -> anyhow::Result<()>,
) -> anyhow::Result<()> {
    render_sized(out_stem, PNG_SIZE, png, svg)
}

/// [`render`] at a given size (pixels).
fn render_sized(
    out_stem: &Path,
    size: (u32, u32),
    png: impl FnOnce(&DrawingArea<BitMapBackend, Shift>) -> anyhow::Result<()>,
    svg: impl FnOnce(&DrawingArea<SVGBackend, Shift>) -> anyhow::Result<()>,
) -> anyhow::Result<()> {
    register_font()?;
    let (w, h) = size;

    let mut rgb = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
        png(&root)?;
        root.present().map_err(plot_err)?;
    }
    let mut png_bytes = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut png_bytes, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut writer = enc.write_header().context("encoding the PNG")?;
        writer.write_image_data(&rgb).context("encoding the PNG")?;
    }

    let mut svg_text = String::new();
    {
        let root = SVGBackend::with_string(&mut svg_text, size).into_drawing_area();
        svg(&root)?;
        root.present().map_err(plot_err)?;
    }

    for (path, bytes) in
        [(with_ext(out_stem, "png"), png_bytes.as_slice()), (with_ext(out_stem, "svg"), svg_text.as_bytes())]
    {
        write_atomic(&path, bytes).with_context(|| format!("writing {}", path.display()))?;
    }
    Ok(())
}

/// The range of `values` (finite ones), padded by 5 % each side; `0..1` if there are none.
fn padded_range(values: impl IntoIterator<Item = f64>) -> Range<f64> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.into_iter().filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if lo > hi {
        return 0.0..1.0;
    }
    let pad = if hi > lo { 0.05 * (hi - lo) } else { 0.5 * lo.abs().max(1.0) };
    (lo - pad)..(hi + pad)
}

/// Colours of the marks and envelope lines, in turn.
const PALETTE: [RGBColor; 6] = [
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
    RGBColor(140, 86, 75),
];

/// How a history column is shown on an axis: a readable label with its plot unit, and the
/// factor from the column's SI unit to it.
pub(crate) struct Axis {
    pub(crate) label: String,
    pub(crate) scale: f64,
}

impl Axis {
    /// The plot unit in the label ("MPa", "mm"), or "unit" for a plain number.
    pub(crate) fn unit(&self) -> &str {
        self.label.rsplit_once('(').map_or("unit", |(_, u)| u.trim_end_matches(')'))
    }
}

/// The axis of a history column, from the unit in its name: `_pa` in MPa, `_m` in mm, any
/// other name as a plain number (strains).
pub(crate) fn axis(column: &str) -> Axis {
    let words = |base: &str| base.replace('_', " ");
    if let Some(base) = column.strip_suffix("_pa") {
        Axis { label: format!("{} (MPa)", words(base)), scale: 1e-6 }
    } else if let Some(base) = column.strip_suffix("_m") {
        Axis { label: format!("{} (mm)", words(base)), scale: 1e3 }
    } else {
        Axis { label: words(column), scale: 1.0 }
    }
}

/// The finite (x, y) pairs of two history columns, each scaled to its plot unit.
fn scaled_pairs(x: &[f64], y: &[f64], sx: f64, sy: f64) -> Vec<(f64, f64)> {
    x.iter().zip(y).map(|(&x, &y)| (x * sx, y * sy)).filter(|(x, y)| x.is_finite() && y.is_finite()).collect()
}

/// A chart in the house layout (margins, label areas, fonts) over `x` × `y`, on linear axes,
/// with its mesh and axis descriptions drawn.
fn chart<'a, DB: DrawingBackend + 'a>(
    root: &'a DrawingArea<DB, Shift>,
    x: Range<f64>,
    y: Range<f64>,
    x_desc: &str,
    y_desc: &str,
) -> anyhow::Result<ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>> {
    let mut chart = ChartBuilder::on(root)
        .margin(20)
        .x_label_area_size(60)
        .y_label_area_size(90)
        .build_cartesian_2d(x, y)
        .map_err(plot_err)?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .label_style((FONT, 18))
        .axis_desc_style((FONT, 22))
        .draw()
        .map_err(plot_err)?;
    Ok(chart)
}
