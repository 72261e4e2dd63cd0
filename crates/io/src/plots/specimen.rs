//! The specimen drawn to scale: discs, bonds, cracks by mode, walls, and the
//! acoustic-emission events of the AE mode.

use super::*;

/// Width of the specimen figure's PNG (pixels); its height follows the specimen's aspect.
pub const SPECIMEN_WIDTH: u32 = 1200;

/// Layout of the specimen figure (pixels): margin, axis label areas, height limits.
const SPEC_MARGIN: u32 = 20;
const SPEC_X_LABELS: u32 = 50;
const SPEC_Y_LABELS: u32 = 90;
const SPEC_HEIGHT: Range<u32> = 300..2400;

/// Colours of the specimen figure.
const DISC_FILL: RGBColor = RGBColor(215, 215, 215);
const DISC_EDGE: RGBColor = RGBColor(120, 120, 120);
const BOND: RGBColor = RGBColor(50, 50, 50);
const TENSION: RGBColor = RGBColor(220, 20, 20);
const SHEAR: RGBColor = RGBColor(20, 60, 230);

/// Colours of the AE events by source type: apart from the cracks' red and blue.
const AE_TENSILE: RGBColor = RGBColor(245, 130, 0);
const AE_SHEAR: RGBColor = RGBColor(140, 0, 170);
const AE_IMPLOSIVE: RGBColor = RGBColor(0, 150, 70);
const AE_UNDETERMINED: RGBColor = RGBColor(90, 90, 90);
/// Radii of the event circles (pixels), from the smallest magnitude to the largest.
const AE_RADIUS: Range<f64> = 3.0..18.0;

/// A straight segment between two points (plot units).
type Segment = [(f64, f64); 2];

/// Vertices of the polygon a disc is drawn as.
const DISC_SIDES: usize = 24;

/// A crack as the specimen figure draws it: what a [`BondBreakEvent`] or a row of
/// `cracks.csv` says of its place, orientation and mode.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CrackSegment {
    /// Tension or shear.
    pub mode: BreakMode,
    /// Centre of the broken bond (m).
    pub centre: [f64; 2],
    /// Unit normal of the bond plane; the crack runs across it.
    pub normal: [f64; 2],
    /// Length of the broken bond (m).
    pub length: f64,
}

impl From<&BondBreakEvent> for CrackSegment {
    fn from(e: &BondBreakEvent) -> Self {
        CrackSegment {
            mode: e.mode,
            centre: [e.position.x, e.position.y],
            normal: [e.normal.x, e.normal.y],
            length: e.length,
        }
    }
}

/// An acoustic-emission event as the specimen figure draws it: what an [`AeEvent`] or a
/// row of `events.csv` says of its place, size and mechanism.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EventMark {
    /// Centroid of the event (m).
    pub centre: [f64; 2],
    /// Moment magnitude Mw (−∞ for no moment).
    pub magnitude: f64,
    /// Source type from the R-ratio.
    pub source: SourceType,
}

impl From<&AeEvent> for EventMark {
    fn from(e: &AeEvent) -> Self {
        EventMark { centre: [e.centroid.x, e.centroid.y], magnitude: e.magnitude, source: e.source }
    }
}

/// Circle radii (pixels) of events of magnitudes `mw`: linear in Mw between the smallest and
/// the largest finite one, [`AE_RADIUS`]; the smallest for events without a finite Mw.
fn event_radii(mw: &[f64]) -> Vec<f64> {
    let finite = mw.iter().copied().filter(|m| m.is_finite());
    let (lo, hi) = finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), m| (a.min(m), b.max(m)));
    mw.iter()
        .map(|&m| {
            let f = if m.is_finite() && hi > lo { (m - lo) / (hi - lo) } else { 0.0 };
            AE_RADIUS.start + f * (AE_RADIUS.end - AE_RADIUS.start)
        })
        .collect()
}

/// How the discs of the specimen figure are filled.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DiscColour {
    /// All light grey, so the cracks stand out.
    Plain,
    /// By the magnitude of each disc's displacement during the test (viridis, 0 to the
    /// largest), which shows the failure mechanism: sliding blocks, a shear band.
    Displacement,
}

/// The top of the displacement colour scale: the 99th percentile, so that a few grains
/// thrown out of a broken specimen do not wash out the colours of everything else.
fn colour_scale_top(u: &[f64]) -> f64 {
    let mut v: Vec<f64> = u.iter().copied().filter(|v| v.is_finite()).collect();
    v.sort_by(f64::total_cmp);
    v.get((0.99 * v.len().saturating_sub(1) as f64).round() as usize).copied().unwrap_or(0.0)
}

/// Legend swatches of the displacement scale.
const SWATCHES: usize = 5;

/// The specimen: discs as circles (filled by `colour`), intact bonds (contacts whose law is
/// bonded) as thin dark lines between the disc centres (plain fill only), `cracks` as segments of their length
/// across their normal (red: tension, blue: shear), the walls (platens, shear box) as
/// thick black lines, and `events` as open circles at their centroids, sized by Mw and
/// coloured by source type, at equal scale on both axes (mm). Writes `<out_stem>.png`
/// ([`SPECIMEN_WIDTH`] wide) and `<out_stem>.svg`.
pub fn specimen_plot(
    w: &World,
    cracks: &[CrackSegment],
    events: &[EventMark],
    colour: DiscColour,
    out_stem: &Path,
) -> anyhow::Result<()> {
    const MM: f64 = 1e3;
    let p = &w.particles;
    let u: Vec<f64> = p.disp.iter().map(|d| d.length() * MM).collect();
    let u_max = colour_scale_top(&u);
    let fill = |k: usize| match colour {
        DiscColour::Plain => DISC_FILL,
        DiscColour::Displacement if u[k].is_finite() => {
            ViridisRGB.get_color_normalized(u[k], 0.0, u_max.max(f64::MIN_POSITIVE))
        }
        DiscColour::Displacement => DISC_FILL,
    };
    let discs: Vec<((f64, f64), f64, RGBColor)> = p
        .pos
        .iter()
        .zip(&p.radius)
        .enumerate()
        .map(|(k, (c, &r))| ((c.x * MM, c.y * MM), r * MM, fill(k)))
        .filter(|((x, y), r, _)| x.is_finite() && y.is_finite() && r.is_finite())
        .collect();
    let swatches = match colour {
        DiscColour::Plain => Vec::new(),
        DiscColour::Displacement => (0..SWATCHES)
            .map(|k| {
                let v = u_max * k as f64 / (SWATCHES - 1) as f64;
                let at_least = if k == SWATCHES - 1 { "≥ " } else { "" };
                let c = ViridisRGB.get_color_normalized(v, 0.0, u_max.max(f64::MIN_POSITIVE));
                (format!("|u| {at_least}{v:.3} mm"), c)
            })
            .collect(),
    };
    // Over coloured discs the bond network hides the colours; the cracks stay.
    let bonds: Vec<Segment> = w
        .contacts()
        .iter()
        .filter(|c| colour == DiscColour::Plain && !c.is_wall() && c.law.is_bonded())
        .filter_map(|c| {
            let (a, b) = (p.pos.get(c.i as usize)?, p.pos.get(c.j as usize)?);
            Some([(a.x * MM, a.y * MM), (b.x * MM, b.y * MM)])
        })
        .collect();
    let segment = |e: &CrackSegment| {
        let half = 0.5 * e.length * MM;
        let (tx, ty) = (-e.normal[1], e.normal[0]);
        let (cx, cy) = (e.centre[0] * MM, e.centre[1] * MM);
        [(cx - half * tx, cy - half * ty), (cx + half * tx, cy + half * ty)]
    };
    let finite = |s: &Segment| s.iter().all(|q| q.0.is_finite() && q.1.is_finite());
    let cracks_of = |mode: BreakMode| -> Vec<Segment> {
        cracks.iter().filter(|e| e.mode == mode).map(segment).filter(finite).collect()
    };
    let walls: Vec<Segment> =
        w.walls.iter().map(|k| [(k.a.x * MM, k.a.y * MM), (k.b.x * MM, k.b.y * MM)]).filter(finite).collect();
    let (tension, shear) = (cracks_of(BreakMode::Tension), cracks_of(BreakMode::Shear));
    let radii = event_radii(&events.iter().map(|e| e.magnitude).collect::<Vec<_>>());
    let events: Vec<((f64, f64), f64, SourceType)> = events
        .iter()
        .zip(radii)
        .map(|(e, r)| ((e.centre[0] * MM, e.centre[1] * MM), r, e.source))
        .filter(|((x, y), _, _)| x.is_finite() && y.is_finite())
        .collect();

    // The bounding box of everything drawn, then a size and ranges at equal scale.
    let xs = discs
        .iter()
        .flat_map(|((x, _), r, _)| [x - r, x + r])
        .chain(walls.iter().chain(&tension).chain(&shear).flat_map(|s| [s[0].0, s[1].0]));
    let ys = discs
        .iter()
        .flat_map(|((_, y), r, _)| [y - r, y + r])
        .chain(walls.iter().chain(&tension).chain(&shear).flat_map(|s| [s[0].1, s[1].1]));
    let (x_range, y_range) = (padded_range(xs), padded_range(ys));
    let plot_w = (SPECIMEN_WIDTH - 2 * SPEC_MARGIN - SPEC_Y_LABELS) as f64;
    let (dx, dy) = (x_range.end - x_range.start, y_range.end - y_range.start);
    let frame = 2 * SPEC_MARGIN + SPEC_X_LABELS;
    let height = ((plot_w * dy / dx).round() as u32 + frame).clamp(SPEC_HEIGHT.start, SPEC_HEIGHT.end);
    let plot_h = (height - frame) as f64;
    // Widen whichever range is short of the plot's aspect, about its centre.
    let widen = |r: Range<f64>, span: f64| {
        let c = 0.5 * (r.start + r.end);
        (c - 0.5 * span)..(c + 0.5 * span)
    };
    let scale = (dx / plot_w).max(dy / plot_h);
    let fig = SpecimenFigure {
        discs,
        swatches,
        bonds,
        tension,
        shear,
        walls,
        events,
        x_range: widen(x_range, scale * plot_w),
        y_range: widen(y_range, scale * plot_h),
    };
    render_sized(out_stem, (SPECIMEN_WIDTH, height), |r| fig.draw(r), |r| fig.draw(r))
}

/// What [`specimen_plot`] draws, in mm.
struct SpecimenFigure {
    /// Centre, radius and fill.
    discs: Vec<((f64, f64), f64, RGBColor)>,
    /// Legend entries of the fill scale, when it means something.
    swatches: Vec<(String, RGBColor)>,
    bonds: Vec<Segment>,
    tension: Vec<Segment>,
    shear: Vec<Segment>,
    walls: Vec<Segment>,
    /// AE events: centroid, circle radius (pixels) and source type.
    events: Vec<((f64, f64), f64, SourceType)>,
    x_range: Range<f64>,
    y_range: Range<f64>,
}

impl SpecimenFigure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> anyhow::Result<()> {
        root.fill(&WHITE).map_err(plot_err)?;
        let mut chart = ChartBuilder::on(root)
            .margin(SPEC_MARGIN)
            .x_label_area_size(SPEC_X_LABELS)
            .y_label_area_size(SPEC_Y_LABELS)
            .build_cartesian_2d(self.x_range.clone(), self.y_range.clone())
            .map_err(plot_err)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("x (mm)")
            .y_desc("y (mm)")
            .label_style((FONT, 18))
            .axis_desc_style((FONT, 22))
            .draw()
            .map_err(plot_err)?;
        let outline = |&((x, y), r, _): &((f64, f64), f64, RGBColor)| -> Vec<(f64, f64)> {
            (0..DISC_SIDES)
                .map(|k| {
                    let a = std::f64::consts::TAU * k as f64 / DISC_SIDES as f64;
                    (x + r * a.cos(), y + r * a.sin())
                })
                .collect()
        };
        if !self.discs.is_empty() {
            chart
                .draw_series(self.discs.iter().map(|d| Polygon::new(outline(d), d.2.filled())))
                .map_err(plot_err)?
                .label(format!("discs ({})", self.discs.len()))
                .legend(|(x, y)| Circle::new((x + 10, y), 6, DISC_FILL.filled().stroke_width(1)));
            for (label, c) in &self.swatches {
                let style = c.filled();
                chart
                    .draw_series(std::iter::empty::<Circle<(f64, f64), u32>>())
                    .map_err(plot_err)?
                    .label(label.as_str())
                    .legend(move |(x, y)| Circle::new((x + 10, y), 6, style));
            }
            chart
                .draw_series(self.discs.iter().map(|d| {
                    let mut pts = outline(d);
                    pts.push(pts[0]);
                    PathElement::new(pts, DISC_EDGE.stroke_width(1))
                }))
                .map_err(plot_err)?;
        }
        let lines: [(&str, &[Segment], RGBColor, u32); 4] = [
            ("intact bonds", &self.bonds, BOND, 1),
            ("tensile cracks", &self.tension, TENSION, 3),
            ("shear cracks", &self.shear, SHEAR, 3),
            ("walls", &self.walls, BLACK, 4),
        ];
        for (label, segs, colour, width) in lines {
            if segs.is_empty() {
                continue;
            }
            let style = colour.stroke_width(width);
            chart
                .draw_series(segs.iter().map(|s| PathElement::new(s.to_vec(), style)))
                .map_err(plot_err)?
                .label(format!("{label} ({})", segs.len()))
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
        }
        for kind in SourceType::ALL {
            let colour = match kind {
                SourceType::Tensile => AE_TENSILE,
                SourceType::Shear => AE_SHEAR,
                SourceType::Implosive => AE_IMPLOSIVE,
                SourceType::Undetermined => AE_UNDETERMINED,
            };
            let of_kind: Vec<_> = self.events.iter().filter(|e| e.2 == kind).collect();
            if of_kind.is_empty() {
                continue;
            }
            let style = colour.stroke_width(2);
            chart
                .draw_series(of_kind.iter().map(|&&(c, r, _)| Circle::new(c, r.round() as u32, style)))
                .map_err(plot_err)?
                .label(format!("AE {} events ({}), size by Mw", kind.name(), of_kind.len()))
                .legend(move |(x, y)| Circle::new((x + 10, y), 6, style));
        }
        legend(&mut chart, SeriesLabelPosition::UpperRight)?;
        Ok(())
    }
}
