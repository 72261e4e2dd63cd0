//! The figures: a synthetic history, count analysis and envelope render to a non-blank
//! 1200×800 PNG and an SVG with the axis labels as text; a tiny specimen renders 1200 px wide
//! with its cracks in red and blue, and coloured by displacement.

#[path = "support/paths.rs"]
mod paths;
use paths::scratch;
mod common;

use common::R;

use glam::DVec2;
use rockdem_analysis::count_thresholds::{CountOptions, count_thresholds};
use rockdem_engine::contact::flat_joint::BreakMode;
use rockdem_engine::{BondBreakEvent, BondKind, StepParams, World};
use rockdem_io::plots::{
    CrackSegment, DiscColour, EventMark, Mark, PNG_SIZE, SPECIMEN_WIDTH, THRESHOLDS_SIZE, envelope_plot,
    shear_curves, specimen_plot, stress_curve, threshold_diagnostics,
};
use rockdem_lab::acoustic::tensor::SourceType;
use rockdem_lab::machines::analysis::{Chosen, Method, Pick};
use rockdem_lab::machines::record::History;
use std::collections::HashSet;
use std::path::Path;

/// Decodes the PNG: its size and its RGB pixels.
fn decode_png(path: &Path) -> ((u32, u32), Vec<[u8; 3]>) {
    let decoder = png::Decoder::new(std::fs::File::open(path).unwrap());
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb);
    let pixels = buf[..info.buffer_size()].chunks(3).map(|c| [c[0], c[1], c[2]]).collect();
    ((info.width, info.height), pixels)
}

/// Decodes the PNG and checks its size and that it is not blank.
fn check_png(path: &Path) {
    check_png_sized(path, PNG_SIZE);
}

/// Decodes the PNG and checks that it has `size` and is not blank.
fn check_png_sized(path: &Path, size: (u32, u32)) {
    let (got, pixels) = decode_png(path);
    assert_eq!(got, size);
    let bytes = pixels.concat();
    let colours: HashSet<&[u8; 3]> = pixels.iter().collect();
    assert!(colours.len() >= 5, "only {} distinct colours", colours.len());
    let n = bytes.len() as f64;
    let mean = bytes.iter().map(|&b| b as f64).sum::<f64>() / n;
    let var = bytes.iter().map(|&b| (b as f64 - mean).powi(2)).sum::<f64>() / n;
    assert!(var > 0.0);
}

/// Checks that the SVG is a whole document containing each of `texts`.
fn check_svg(path: &Path, texts: &[&str]) {
    let svg = std::fs::read_to_string(path).unwrap();
    assert!(svg.trim_start().starts_with("<svg"), "{}", &svg[..svg.len().min(200)]);
    assert!(svg.trim_end().ends_with("</svg>"));
    assert!(svg.contains("<text"));
    for t in texts {
        assert!(svg.contains(t), "no {t:?} in the SVG");
    }
}

#[test]
fn stress_curve_renders_png_and_svg() {
    let mut h = History::new(&["axial_strain", "deviator_stress_pa", "cracks_tension", "cracks_shear"]);
    for i in 0..=200 {
        let e = i as f64 * 1e-5;
        let s =
            60e6 * (1.0 - (-(e / 8e-4)).exp()) * if i > 150 { 1.0 - (i - 150) as f64 / 100.0 } else { 1.0 };
        let c = if i > 80 { ((i - 80) as f64).powi(2) / 10.0 } else { 0.0 };
        h.push(vec![e, s, c.floor(), (c / 3.0).floor()]);
    }
    let dir = scratch("stress");
    let stem = dir.join("ucs.stress");
    let mark = |label, x, stress, percent_of_peak| Mark { label, x, stress, percent_of_peak, method: None };
    let marks = [
        mark("CI", 4e-4, 25e6, Some(45.0)),
        mark("CD", 9e-4, 45e6, Some(82.0)),
        mark("peak", 1.5e-3, 55e6, None),
    ];
    stress_curve(&h, "axial_strain", "deviator_stress_pa", &marks, &stem).unwrap();
    check_png(&dir.join("ucs.stress.png"));
    check_svg(
        &dir.join("ucs.stress.svg"),
        &[
            "axial strain",
            "deviator stress (MPa)",
            "cumulative cracks",
            "CD 45.000 MPa (82 % of peak)",
            "peak 55.000 MPa",
        ],
    );
    // A history without crack columns, and a missing column.
    let mut bare = History::new(&["x", "s"]);
    bare.push(vec![0.0, 0.0]);
    bare.push(vec![1.0, 1e6]);
    stress_curve(&bare, "x", "s", &[], &dir.join("bare")).unwrap();
    check_png(&dir.join("bare.png"));
    assert!(stress_curve(&bare, "x", "nope", &[], &dir.join("bad")).is_err());
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn envelope_renders_png_and_svg() {
    let points = [(0.0, 60e6), (5e6, 85e6), (10e6, 105e6), (20e6, 140e6)];
    let fit: Vec<(f64, f64)> = (0..=25).map(|i| (i as f64 * 1e6, 62e6 + 4.0 * i as f64 * 1e6)).collect();
    let dir = scratch("envelope");
    envelope_plot(&points, &[], &[], &[("Mohr-Coulomb".to_string(), fit.clone())], &dir.join("envelope"))
        .unwrap();
    check_png(&dir.join("envelope.png"));
    check_svg(&dir.join("envelope.svg"), &["σ3 (MPa)", "σ1 (MPa)", "Mohr-Coulomb", "tests"]);
    // Beside laboratory peaks, the tests are the virtual ones.
    let lab = [(0.0, 58e6), (10e6, 108e6)];
    envelope_plot(&points, &[], &lab, &[("Mohr-Coulomb".to_string(), fit.clone())], &dir.join("against"))
        .unwrap();
    check_png(&dir.join("against.png"));
    check_svg(&dir.join("against.svg"), &["laboratory", "virtual tests"]);
    // With the seeds' spread, each virtual test gets an error bar: one more line per point.
    let sd = [2e6, 3e6, 0.0, 4e6];
    envelope_plot(&points, &sd, &lab, &[("Mohr-Coulomb".to_string(), fit)], &dir.join("bars")).unwrap();
    let lines = |name: &str| std::fs::read_to_string(dir.join(name)).unwrap().matches("<polyline").count();
    assert_eq!(lines("bars.svg"), lines("against.svg") + 3, "a bar for each point with a spread");
    check_svg(&dir.join("bars.svg"), &["mean ± sd over the seeds"]);
    std::fs::remove_dir_all(dir).unwrap();
}

/// Four discs in a row on a floor, the first two joined by a flat joint.
fn world() -> World {
    let w =
        common::jointed_row(StepParams::default(), &[R, 0.9 * R, R, 0.8 * R], 1.95 * R, (-2.0 * R, 8.0 * R));
    assert!(w.contacts().iter().any(|c| c.law.is_bonded()));
    w
}

fn crack(mode: BreakMode, position: DVec2) -> BondBreakEvent {
    BondBreakEvent {
        step: 7,
        time: 1e-6,
        contact: 1,
        particle1: 1,
        particle2: 2,
        wall: false,
        kind: BondKind::FlatJoint,
        element: 0,
        mode,
        position,
        normal: DVec2::new(1.0, 0.0),
        length: 1.5e-3,
        sigma: 0.0,
        tau: 1e6,
        energy: 2.5e-9,
    }
}

fn is_red(p: &[u8; 3]) -> bool {
    p[0] > 180 && p[1] < 80 && p[2] < 80
}

fn is_blue(p: &[u8; 3]) -> bool {
    p[2] > 180 && p[0] < 80 && p[1] < 100
}

#[test]
fn specimen_renders_discs_bonds_and_cracks() {
    let w = world();
    let cracks: Vec<CrackSegment> =
        [crack(BreakMode::Tension, DVec2::new(2.9 * R, R)), crack(BreakMode::Shear, DVec2::new(4.9 * R, R))]
            .iter()
            .map(CrackSegment::from)
            .collect();
    let dir = scratch("specimen");
    specimen_plot(&w, &cracks, &[], DiscColour::Plain, &dir.join("specimen")).unwrap();
    let ((width, height), pixels) = decode_png(&dir.join("specimen.png"));
    assert_eq!(width, SPECIMEN_WIDTH);
    // A wide, short specimen: a short figure, within the height limits.
    assert!((300..800).contains(&height), "height {height}");
    check_png_sized(&dir.join("specimen.png"), (width, height));
    let (red, blue) =
        (pixels.iter().filter(|p| is_red(p)).count(), pixels.iter().filter(|p| is_blue(p)).count());
    assert!(red > 50 && blue > 50, "{red} red and {blue} blue pixels");
    check_svg(
        &dir.join("specimen.svg"),
        &[
            "x (mm)",
            "y (mm)",
            "tensile cracks (1)",
            "shear cracks (1)",
            "walls (1)",
            "intact bonds (1)",
            "discs (4)",
        ],
    );

    // Without cracks there is neither red nor blue.
    specimen_plot(&w, &[], &[], DiscColour::Plain, &dir.join("intact")).unwrap();
    let ((width, _), pixels) = decode_png(&dir.join("intact.png"));
    assert_eq!(width, SPECIMEN_WIDTH);
    assert!(!pixels.iter().any(|p| is_red(p) || is_blue(p)));
    let svg = std::fs::read_to_string(dir.join("intact.svg")).unwrap();
    assert!(!svg.contains("cracks"));

    // A tall specimen is clamped in height but stays 1200 px wide.
    let mut tall = World::new(StepParams::default(), w.ball_ball);
    for i in 0..40 {
        tall.add_disc(DVec2::new(0.0, 2.0 * R * i as f64), R, 2500.0);
    }
    specimen_plot(&tall, &[], &[], DiscColour::Plain, &dir.join("tall")).unwrap();
    let ((width, height), _) = decode_png(&dir.join("tall.png"));
    assert_eq!(width, SPECIMEN_WIDTH);
    assert!(height <= 2400, "height {height}");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn specimen_shows_ae_events_by_source_type_sized_by_magnitude() {
    let w = world();
    let event = |x: f64, magnitude: f64, source| EventMark { centre: [x * R, R], magnitude, source };
    let events = [
        event(1.0, -6.5, SourceType::Tensile),
        event(3.0, -5.0, SourceType::Tensile),
        event(5.0, -6.0, SourceType::Shear),
        event(7.0, f64::NEG_INFINITY, SourceType::Undetermined),
    ];
    let dir = scratch("specimen-events");
    specimen_plot(&w, &[], &events, DiscColour::Plain, &dir.join("specimen")).unwrap();
    let (_, pixels) = decode_png(&dir.join("specimen.png"));
    let orange = pixels.iter().filter(|p| p[0] > 200 && (100..170).contains(&p[1]) && p[2] < 60).count();
    let purple = pixels.iter().filter(|p| (100..180).contains(&p[0]) && p[1] < 40 && p[2] > 130).count();
    assert!(orange > 50 && purple > 20, "{orange} orange and {purple} purple pixels");
    check_svg(
        &dir.join("specimen.svg"),
        &["AE tensile events (2), size by Mw", "AE shear events (1)", "AE undetermined events (1)"],
    );
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn shear_curves_render_png_and_svg() {
    let cols =
        ["shear_displacement_m", "normal_displacement_m", "normal_stress_pa", "normal_stress_target_pa"];
    let mut h = History::new(&cols);
    for i in 0..=200 {
        let u = i as f64 * 1e-5;
        let dilation = -2e-5 * (u / 2e-4).min(1.0) + 0.1 * (u - 2e-4).max(0.0);
        let s = 5e6 * (1.0 - (-(i as f64) / 10.0).exp()) + 1e5 * (i as f64 * 0.3).sin();
        h.push(vec![u, dilation, s, 5e6]);
    }
    let dir = scratch("shear");
    shear_curves(&h, &dir.join("shear")).unwrap();
    check_png(&dir.join("shear.png"));
    check_svg(
        &dir.join("shear.svg"),
        &["shear displacement (mm)", "dilation (mm)", "normal stress (MPa)", "target"],
    );
    // Without the target column, and with a missing column.
    let mut bare = History::new(&cols[..3]);
    bare.push(vec![0.0, 0.0, 1e6]);
    bare.push(vec![1e-3, 1e-5, 1e6]);
    shear_curves(&bare, &dir.join("bare")).unwrap();
    check_png(&dir.join("bare.png"));
    assert!(!std::fs::read_to_string(dir.join("bare.svg")).unwrap().contains("target"));
    assert!(shear_curves(&History::new(&cols[..2]), &dir.join("bad")).is_err());
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn displacement_colours_discs_from_dark_to_yellow() {
    let mut w = world();
    // Only the last disc has moved: it alone is drawn in the top colour of viridis.
    let last = w.particles.disp.len() - 1;
    w.particles.disp[last] = DVec2::new(3e-4, 4e-4);
    let dir = scratch("displacement");
    specimen_plot(&w, &[], &[], DiscColour::Displacement, &dir.join("u")).unwrap();
    let (_, pixels) = decode_png(&dir.join("u.png"));
    let count = |c: [u8; 3]| pixels.iter().filter(|p| **p == c).count();
    // Viridis at 0 is (68, 1, 84) and at 1 (254, 232, 37).
    assert!(count([68, 1, 84]) > 500, "no unmoved discs drawn");
    assert!(count([254, 232, 37]) > 500, "no moved disc drawn");
    check_svg(&dir.join("u.svg"), &["|u| ≥ 0.500 mm", "|u| 0.000 mm"]);
    assert!(!std::fs::read_to_string(dir.join("u.svg")).unwrap().contains("intact bonds"));
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn threshold_diagnostics_draw_the_fit_and_the_intervals() {
    // A count with a quiet start, a steady rise from x = 0.4 and a faster one from x = 0.8,
    // with the stress rising to its peak at the last row.
    let mut h = History::new(&["x", "cracks_total", "stress_pa"]);
    for i in 0..=300 {
        let x = i as f64 / 300.0;
        let c = (200.0 * (x - 0.4).max(0.0) + 1200.0 * (x - 0.8).max(0.0)).floor();
        h.push(vec![x, c, 1e6 * (1.0 + x)]);
    }
    let col = |n| h.column(n).unwrap();
    let t = count_thresholds(&col("x"), &col("cracks_total"), &col("stress_pa"), &CountOptions::default())
        .unwrap();
    let (ci, cd) = (t.ci.as_ref().unwrap(), t.cd.as_ref().unwrap());
    assert!((ci.abscissa - 0.4).abs() < 0.02 && (cd.abscissa - 0.8).abs() < 0.02, "{ci:?} {cd:?}");
    let dir = scratch("thresholds");
    threshold_diagnostics(&h, "x", "cracks_total", &t, None, &dir.join("thresholds")).unwrap();
    check_png_sized(&dir.join("thresholds.png"), THRESHOLDS_SIZE);
    check_svg(
        &dir.join("thresholds.svg"),
        &[
            "cracks total",
            "segmented fit, 3 segments",
            "95 % interval",
            "count up to the peak",
            "count rate",
            "fitted rate",
        ],
    );
    let svg = std::fs::read_to_string(dir.join("thresholds.svg")).unwrap();
    assert!(svg.contains(&format!("CI {:.3} MPa", ci.stress * 1e-6)), "no CI label");
    assert!(svg.contains(&format!("CD {:.3} MPa", cd.stress * 1e-6)), "no CD label");
    assert!(svg.contains("crack count"), "no method named");
    // A threshold from a fallback method is drawn where it put it, with the method named.
    let fallback = Pick {
        abscissa: 0.9,
        stress: 1.9e6,
        percent_of_peak: 95.0,
        method: Method::VolumetricStrainReversal,
        fallback_because: Some("crack count: CD: none".into()),
    };
    let chosen = Chosen { ci: None, cd: Some(fallback), why_not: Vec::new() };
    threshold_diagnostics(&h, "x", "cracks_total", &t, Some(&chosen), &dir.join("fallback")).unwrap();
    check_svg(&dir.join("fallback.svg"), &["CD 1.900 MPa (95 % of peak), volumetric strain reversal"]);
    assert!(threshold_diagnostics(&h, "x", "nope", &t, None, &dir.join("bad")).is_err());
    std::fs::remove_dir_all(dir).unwrap();
}
