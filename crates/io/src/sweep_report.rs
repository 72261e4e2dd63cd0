//! A sweep's figures (each collected output against each varied parameter, and against the
//! achieved porosity when the packing is varied) and its self-contained `report.html`.

use crate::plots::{PointSeries, sweep_points};
use crate::report::{embed_figures, escape, page_head};
use crate::sweep_file::{Design, Knob, SweepFile, Target, Varied};
use crate::sweep_tables::{OUTPUTS, PointStats, Row, output};
use crate::units::Kind;
use anyhow::Context;
use rockdem_lab::atomic::write_atomic;
use std::fmt::Write as _;
use std::path::Path;

/// A parameter's axis: its label and the factor from SI to the label's unit.
fn axis(v: &Varied) -> (String, f64) {
    let (unit, f) = match v.kind {
        Some(Kind::Length) => (" (mm)", 1e3),
        Some(Kind::Pressure) => (" (MPa)", 1e-6),
        Some(Kind::Angle) => (" (°)", 180.0 / std::f64::consts::PI),
        Some(Kind::Velocity) => (" (m/s)", 1.0),
        Some(Kind::StrainRate) => (" (1/s)", 1.0),
        _ => ("", 1.0),
    };
    (format!("{}{unit}", v.name), f)
}

/// Whether a parameter changes the packing (and so the porosity).
fn packs(v: &Varied) -> bool {
    matches!(&v.knob, Knob::Set(Target::Material, k) if k.starts_with("packing.")) || v.name == "grain_size"
}

/// The column of the achieved porosity in [`OUTPUTS`].
fn porosity_index() -> usize {
    OUTPUTS.iter().position(|o| o.name == "porosity").expect("porosity is an output")
}

/// One figure's series: points grouped by the parameters other than `skip` (one line each on
/// a grid), x from `x_of`.
fn series(
    sweep: &SweepFile,
    points: &[PointStats],
    rows: &[Row],
    k: usize,
    skip: &[usize],
    x_of: &dyn Fn(&PointStats) -> Option<f64>,
    scale: f64,
) -> Vec<PointSeries> {
    let mut out: Vec<(Vec<f64>, PointSeries)> = Vec::new();
    for p in points {
        let (Some(x), Some(s)) = (x_of(p), p.stats[k]) else { continue };
        let group: Vec<f64> =
            p.values.iter().enumerate().filter(|(j, _)| !skip.contains(j)).map(|(_, &v)| v).collect();
        let seeds: Vec<f64> = rows
            .iter()
            .filter(|r| r.job.point == p.point)
            .filter_map(|r| r.values[k])
            .map(|v| v * scale)
            .collect();
        let label = sweep
            .varied
            .iter()
            .enumerate()
            .filter(|(j, _)| !skip.contains(j))
            .map(|(j, v)| {
                let (name, f) = axis(v);
                format!("{name} = {}", round(p.values[j] * f))
            })
            .collect::<Vec<_>>()
            .join(", ");
        let point = (x, s.mean * scale, s.sd * scale, seeds);
        match out.iter_mut().find(|(g, _)| *g == group) {
            Some((_, s)) => s.points.push(point),
            None => out.push((group, PointSeries { label, points: vec![point] })),
        }
    }
    let mut s: Vec<PointSeries> = out.into_iter().map(|(_, s)| s).collect();
    for line in &mut s {
        line.points.sort_by(|a, b| a.0.total_cmp(&b.0));
    }
    s
}

fn round(v: f64) -> String {
    format!("{}", (v * 1e4).round() / 1e4)
}

/// Draws the figures and writes `report.html`.
pub fn write(dir: &Path, sweep: &SweepFile, rows: &[Row], points: &[PointStats]) -> anyhow::Result<()> {
    let grid = sweep.design == Design::Grid;
    let mut figures = Vec::new();
    let porosity = porosity_index();
    for name in &sweep.collect {
        let o = output(name);
        let k = OUTPUTS.iter().position(|x| x.name == o.name).expect("an output");
        for (j, v) in sweep.varied.iter().enumerate() {
            let (x_desc, f) = axis(v);
            let s = series(sweep, points, rows, k, &[j], &|p| Some(p.values[j] * f), o.scale);
            let stem = format!("{}_vs_{}", o.name, v.name.replace('.', "_"));
            sweep_points(&s, &x_desc, o.label, grid, &dir.join(&stem))?;
            figures.push((
                stem,
                format!("{} against {}: mean ± sd over the seeds (dots: each seed)", o.label, x_desc),
            ));
        }
        let packing: Vec<usize> = (0..sweep.varied.len()).filter(|&j| packs(&sweep.varied[j])).collect();
        if !packing.is_empty() {
            let s = series(sweep, points, rows, k, &packing, &|p| p.stats[porosity].map(|s| s.mean), o.scale);
            let stem = format!("{}_vs_porosity", o.name);
            // A scatter: the achieved porosity is a measured value, not a grid's axis.
            sweep_points(&s, "achieved porosity (mean over seeds)", o.label, false, &dir.join(&stem))?;
            figures.push((stem, format!("{} against the specimens' achieved porosity", o.label)));
        }
    }
    let html = page(dir, sweep, rows, points, &figures)?;
    let path = dir.join("report.html");
    write_atomic(&path, html.as_bytes()).with_context(|| format!("cannot write {}", path.display()))
}

fn page(
    dir: &Path,
    sweep: &SweepFile,
    rows: &[Row],
    points: &[PointStats],
    figures: &[(String, String)],
) -> anyhow::Result<String> {
    let mut h = page_head(&format!("rockdem sweep: {}", sweep.path.display()));
    let failed: Vec<&Row> = rows.iter().filter(|r| r.failed.is_some()).collect();
    let _ = writeln!(
        h,
        "<p>The {} test at {} points ({}) × {} seeds: {} tests, {} failed. Tables: results.csv (one row per test), \
         points.csv (mean ± sd per point), timings.csv.</p>",
        sweep.test.name(),
        sweep.points.len(),
        match sweep.design {
            Design::Grid => "a grid".to_string(),
            Design::LatinHypercube { samples, seed } =>
                format!("a Latin hypercube of {samples}, seed {seed}"),
        },
        sweep.seeds.len(),
        rows.len(),
        failed.len()
    );
    h.push_str("<h2>Points (mean ± sd over the seeds)</h2>\n<table><tr><th>point</th>");
    for v in &sweep.varied {
        let _ = write!(h, "<th>{}</th>", escape(&axis(v).0));
    }
    h.push_str("<th>tests</th>");
    for name in &sweep.collect {
        let _ = write!(h, "<th>{}</th>", escape(output(name).label));
    }
    h.push_str("<th>porosity</th></tr>\n");
    for p in points {
        let _ = write!(h, "<tr><td>{}</td>", p.point);
        for (v, &x) in sweep.varied.iter().zip(&p.values) {
            let _ = write!(h, "<td>{}</td>", round(x * axis(v).1));
        }
        let _ = write!(h, "<td>{}/{}</td>", p.ok, sweep.seeds.len());
        let cols = sweep.collect.iter().map(|n| output(n)).chain([output("porosity")]);
        for o in cols {
            let k = OUTPUTS.iter().position(|x| x.name == o.name).expect("an output");
            let cell = p.stats[k]
                .map(|s| format!("{:.4} ± {:.4}", s.mean * o.scale, s.sd * o.scale))
                .unwrap_or_else(|| "–".into());
            let _ = write!(h, "<td>{cell}</td>");
        }
        h.push_str("</tr>\n");
    }
    h.push_str("</table>\n");
    if !failed.is_empty() {
        h.push_str("<h2>Failed tests</h2>\n<ul>\n");
        for r in &failed {
            let _ =
                writeln!(h, "<li>{}: {}</li>", escape(&r.job.dir), escape(r.failed.as_deref().unwrap_or("")));
        }
        h.push_str("</ul>\n");
    }
    embed_figures(&mut h, dir, figures)?;
    h.push_str("<h2>Tests</h2>\n<p>Each folder is a <code>rockdem run</code> output folder with its own report.html; its inputs/ hold the point's material and test files.</p>\n</body></html>\n");
    Ok(h)
}
