//! Every figure of a tiny UCS and a tiny direct shear run: drawn by `rockdem run`, non-blank
//! PNGs of the right size and SVGs that parse, drawn again identically by `rockdem plot DIR`
//! from the folder's files, and embedded in a `report.html` that loads nothing from outside.

#[path = "support/paths.rs"]
mod paths;
use paths::{assert_no_temporaries, scratch};

#[path = "support/tiny_runs.rs"]
mod tiny_runs;

use rockdem_io::plots::{PNG_SIZE, SPECIMEN_WIDTH, THRESHOLDS_SIZE};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn rockdem(args: &[&std::ffi::OsStr]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rockdem")).args(args).output().expect("rockdem runs")
}

/// The figures of a test's folder and whether each is a full-size figure (or the specimen,
/// 1200 px wide and as tall as its aspect needs).
fn figures(test: &str) -> Vec<(&'static str, bool)> {
    let mut f = vec![("stress", true), ("thresholds", true), ("specimen", false), ("displacement", false)];
    if test == "direct_shear" {
        f.push(("shear", true));
    }
    f
}

/// Checks that `<stem>.png` decodes to a non-blank image of the right size and `<stem>.svg`
/// parses as XML with an `<svg>` root; returns the PNG's bytes.
fn check_figure(dir: &Path, stem: &str, full_size: bool) -> Vec<u8> {
    let png_path = dir.join(format!("{stem}.png"));
    let bytes = std::fs::read(&png_path).unwrap_or_else(|e| panic!("{}: {e}", png_path.display()));
    let mut reader = png::Decoder::new(std::io::Cursor::new(&bytes)).read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    if full_size {
        let want = if stem == "thresholds" { THRESHOLDS_SIZE } else { PNG_SIZE };
        assert_eq!((info.width, info.height), want, "{stem}.png");
    } else {
        assert_eq!(info.width, SPECIMEN_WIDTH, "{stem}.png");
    }
    let px = &buf[..info.buffer_size()];
    let mean = px.iter().map(|&b| b as f64).sum::<f64>() / px.len() as f64;
    let var = px.iter().map(|&b| (b as f64 - mean).powi(2)).sum::<f64>() / px.len() as f64;
    assert!(var > 100.0, "{stem}.png is nearly blank (pixel variance {var})");
    let svg = std::fs::read_to_string(dir.join(format!("{stem}.svg"))).unwrap();
    let doc = roxmltree::Document::parse(&svg).unwrap_or_else(|e| panic!("{stem}.svg: {e}"));
    assert_eq!(doc.root_element().tag_name().name(), "svg", "{stem}.svg");
    bytes
}

/// Checks that the report is one page that loads nothing from outside itself.
fn check_report(dir: &Path, test: &str) {
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    // The page without its embedded images' data, which is base64 and may hold "//".
    let text: String = html
        .split("base64,")
        .enumerate()
        .map(|(k, part)| if k == 0 { part } else { part.split_once('"').map_or("", |(_, rest)| rest) })
        .collect();
    for bad in ["http:", "https:", "src=\"//", "href=\"//", "<script", "<link", "url(", "<iframe", "@import"]
    {
        assert!(!text.contains(bad), "report.html has {bad}");
    }
    let srcs: Vec<&str> = html.split("src=\"").skip(1).collect();
    assert_eq!(srcs.len(), figures(test).len(), "one embedded image per figure");
    assert!(srcs.iter().all(|s| s.starts_with("data:image/png;base64,")), "an image is not embedded");
    assert!(html.contains(test) && html.contains("seed 3"), "no title");
    assert!(html.contains("peak strength (MPa)") && html.contains("CI"), "no summary or thresholds");
    assert!(html.contains("<h2>Inputs</h2>") && html.contains("[record]"), "no inputs");
    for (stem, _) in figures(test) {
        assert!(html.contains(&format!("<b>{stem}</b>")), "no caption for {stem}");
    }
}

/// Runs a tiny test in the scratch folder `name`, checks every figure and the report (and the
/// folder with `extra`), then deletes them and checks that `rockdem plot` draws the same
/// figures again from the files of the folder.
fn figures_are_drawn_and_redrawn(
    name: &str,
    test: &str,
    run: fn(&Path) -> (PathBuf, Output),
    extra: fn(&Path),
) {
    let dir = scratch(name);
    let (out_dir, out) = run(&dir);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let first: Vec<Vec<u8>> =
        figures(test).iter().map(|&(s, full)| check_figure(&out_dir, s, full)).collect();
    check_report(&out_dir, test);

    for (stem, _) in figures(test) {
        for ext in ["png", "svg"] {
            std::fs::remove_file(out_dir.join(format!("{stem}.{ext}"))).unwrap();
        }
    }
    std::fs::remove_file(out_dir.join("report.html")).unwrap();
    let out = rockdem(&["plot".as_ref(), out_dir.as_os_str()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    for ((stem, full), png) in figures(test).into_iter().zip(first) {
        // history.csv and cracks.csv keep every value exactly, final.rds the whole state.
        assert!(check_figure(&out_dir, stem, full) == png, "{stem}.png redrawn differently");
    }
    check_report(&out_dir, test);
    extra(&out_dir);
    assert_no_temporaries(&out_dir);
    std::fs::remove_dir_all(dir).unwrap();
}

/// A folder without the acoustic-emission mode has no trace of it.
fn no_ae(dir: &Path) {
    assert!(!dir.join("events.csv").exists());
    let summary = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    assert!(!summary.contains("acoustic") && !summary.contains("ae_events"));
}

/// The AE mode's files: `events.csv` with a row per event, the count in `history.csv`, the
/// catalogue in `summary.json`, the events on the specimen figure and in the report.
fn ae_outputs(dir: &Path) {
    let events = std::fs::read_to_string(dir.join("events.csv")).unwrap();
    let mut lines = events.lines();
    assert_eq!(lines.next().unwrap(), rockdem_io::events_csv::EVENT_COLUMNS.join(","));
    let rows = lines.count();
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let a = &summary["acoustic"];
    assert!(rows > 0, "no AE events");
    assert_eq!(a["events"].as_u64(), Some(rows as u64));
    assert_eq!(a["cracks_in_events"], summary["cracks"]["total"]);
    assert_eq!(a["settings"]["local_damping"].as_f64(), Some(0.2));
    let history = std::fs::read_to_string(dir.join("history.csv")).unwrap();
    let header = history.lines().next().unwrap();
    assert!(header.ends_with(",ae_events,ae_event_rate_per_strain"), "{header}");
    let svg = std::fs::read_to_string(dir.join("specimen.svg")).unwrap();
    assert!(svg.contains("size by Mw"), "no events on the specimen figure");
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    assert!(html.contains("<h2>Acoustic emission</h2>") && html.contains("b-value"));
}

#[test]
fn every_figure_of_a_tiny_ucs_test_is_drawn_and_redrawn() {
    figures_are_drawn_and_redrawn("ucs", "ucs", tiny_runs::run_tiny_ucs, no_ae);
}

#[test]
fn every_figure_of_a_tiny_ucs_test_with_acoustic_emission_is_drawn_and_redrawn() {
    figures_are_drawn_and_redrawn("ucs-ae", "ucs", tiny_runs::run_tiny_ucs_ae, ae_outputs);
}

#[test]
fn every_figure_of_a_tiny_direct_shear_test_is_drawn_and_redrawn() {
    figures_are_drawn_and_redrawn("direct_shear", "direct_shear", tiny_runs::run_tiny_shear, no_ae);
}

#[test]
fn envelope_draws_the_laboratory_series_with_its_fits() {
    let dir = scratch("envelope");
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/data/synthetic-rock/triaxial.csv");
    let stem = dir.join("lab-envelope");
    let out = rockdem(&[
        "envelope".as_ref(),
        data.as_os_str(),
        "--sigma3".as_ref(),
        "sigma3_mpa".as_ref(),
        "--sigma1".as_ref(),
        "sigma1_peak_mpa".as_ref(),
        "--units".as_ref(),
        "MPa".as_ref(),
        "--plot".as_ref(),
        stem.as_os_str(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    check_figure(&dir, "lab-envelope", true);
    let svg = std::fs::read_to_string(dir.join("lab-envelope.svg")).unwrap();
    assert!(svg.contains("Mohr-Coulomb: c =") && svg.contains("Hoek-Brown: σci ="), "no fits in the legend");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_missing_folder_is_named_without_a_panic() {
    let missing = scratch("missing").join("no-such-run");
    let out = rockdem(&["plot".as_ref(), missing.as_os_str()]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("no-such-run") && !err.contains("panicked"), "{err}");
}

#[test]
fn a_folder_without_a_summary_names_the_file() {
    let dir = scratch("empty");
    let out = rockdem(&["plot".as_ref(), dir.as_os_str()]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("summary.json") && !err.contains("panicked"), "{err}");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn text_is_escaped() {
    assert_eq!(rockdem_io::report::escape("<a href=\"x\">&'"), "&lt;a href=&quot;x&quot;&gt;&amp;&#39;");
}
