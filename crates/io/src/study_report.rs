//! The figures of a study and its `report.html`: one self-contained page (inline CSS, the
//! figures embedded) with the Table-4-style comparison, the envelope with every seed's peaks
//! and both Hoek-Brown fits, the direct-shear curves of every seed with CI and CD, the
//! threshold tables, the direct shear's difference from the UCS and the literature's values.

use crate::figures::criterion_lines;
use crate::plots::{self, SeedCurve};
use crate::replot::read_history;
use crate::report::{embed_figures, escape, page_head};
use crate::study_file::StudyFile;
use crate::study_plan::sigman_dir;
use crate::study_tables::{Ran, Reading, Stat, StudyTables};
use crate::test_file::Test;
use anyhow::Context;
use rockdem_lab::atomic::write_atomic;
use std::fmt::Write as _;
use std::path::Path;

/// How far past the latest peak the direct-shear figure reaches, as a multiple of that
/// peak's displacement: far enough to show the drop, near enough to see the pre-peak
/// cracking where CI and CD are.
const SHEAR_FIGURE_REACH: f64 = 3.0;

/// Draws the figures and writes `report.html` into `dir`.
pub fn write(dir: &Path, study: &StudyFile, ran: &[Ran], t: &StudyTables) -> anyhow::Result<()> {
    let mut figures: Vec<(String, String)> = Vec::new();
    if !t.envelope_points.is_empty() {
        envelope(dir, t)?;
        figures.push((
            "envelope".into(),
            "strength envelope: every seed's peaks, the laboratory's, and the Hoek-Brown fit of each".into(),
        ));
    }
    for st in study.tests.iter().filter(|s| s.file.test == Test::DirectShear) {
        for &c in &st.conditions {
            let sn = c.expect("a direct shear has its σn");
            let stem = format!("direct-shear_{}", sigman_dir(sn));
            let runs: Vec<&Ran> =
                ran.iter().filter(|r| r.job.test == Test::DirectShear && r.job.condition == c).collect();
            shear_figure(dir, &runs, &stem)?;
            figures.push((
                stem,
                format!(
                    "direct shear at σn = {} MPa: shear stress and cumulative cracks against shear displacement, one \
                     curve per seed; CI ● and CD ▲ as each seed's summary reports them",
                    sn * 1e-6
                ),
            ));
        }
    }
    let html = page(dir, study, ran, t, &figures)?;
    let path = dir.join("report.html");
    write_atomic(&path, html.as_bytes()).with_context(|| format!("cannot write {}", path.display()))
}

fn envelope(dir: &Path, t: &StudyTables) -> anyhow::Result<()> {
    let points: Vec<(f64, f64)> = t.envelope_points.iter().map(|p| (p.1, p.2)).collect();
    let all: Vec<(f64, f64)> = points.iter().chain(&t.laboratory_points).copied().collect();
    let mut lines = Vec::new();
    for (who, hb) in [("laboratory", &t.hoek_brown.0), ("model, all seeds", &t.hoek_brown.1)] {
        for (label, curve) in criterion_lines(&all, None, hb.as_ref()) {
            lines.push((format!("{who}, {label}"), curve));
        }
    }
    plots::envelope_plot(&points, &[], &t.laboratory_points, &lines, &dir.join("envelope"))
}

/// The direct-shear figure of the runs at one σn.
fn shear_figure(dir: &Path, runs: &[&Ran], stem: &str) -> anyhow::Result<()> {
    let mut curves = Vec::new();
    let (mut reach, mut end): (f64, f64) = (0.0, 0.0);
    for r in runs {
        let h = read_history(&dir.join(&r.job.dir).join("history.csv"))?;
        let col = |n: &str| h.column(n).with_context(|| format!("{}: no column {n}", r.job.dir.display()));
        let (x, tau, n) = (col("shear_displacement_m")?, col("shear_stress_pa")?, col("cracks_total")?);
        let peak = (0..tau.len()).fold(0, |b, i| if tau[i] > tau[b] { i } else { b });
        reach = reach.max(x.get(peak).copied().unwrap_or(0.0) * 1e3);
        end = end.max(x.iter().copied().filter(|v| v.is_finite()).fold(0.0, f64::max) * 1e3);
        let pair = |y: &[f64], s: f64| x.iter().zip(y).map(|(&a, &b)| (a * 1e3, b * s)).collect::<Vec<_>>();
        let mark = |k: &str| r.summary["thresholds"]["chosen"][k]["abscissa"].as_f64().map(|a| a * 1e3);
        curves.push(SeedCurve {
            label: format!("seed {}", r.job.seed),
            stress: pair(&tau, 1e-6),
            count: pair(&n, 1.0),
            ci: mark("ci"),
            cd: mark("cd"),
        });
    }
    let x_max = if reach > 0.0 { (SHEAR_FIGURE_REACH * reach).min(end) } else { end.max(1e-3) };
    plots::seed_curves(&curves, x_max, &dir.join(stem))
}

/// A value in the unit people read: MPa (GPa for a modulus), degrees, or a plain number.
fn show(property: &str, unit: &str, v: f64) -> String {
    match (unit, property) {
        ("Pa", "youngs_modulus") => format!("{:.3} GPa", v * 1e-9),
        ("Pa", _) => format!("{:.3} MPa", v * 1e-6),
        ("rad", _) => format!("{:.2}°", v.to_degrees()),
        _ => format!("{v:.3}"),
    }
}

fn pm(s: Option<Stat>, f: impl Fn(f64) -> String) -> String {
    s.map(|s| format!("{} ± {} (n = {})", f(s.mean), f(s.sd), s.n)).unwrap_or_else(|| "–".into())
}

fn opt(v: Option<f64>, f: impl Fn(f64) -> String) -> String {
    v.map(f).unwrap_or_else(|| "–".into())
}

fn reading(r: &Option<Reading>) -> String {
    match r {
        Some(r) => {
            format!("{:.3} MPa, {:.1} % ({})", r.stress_pa * 1e-6, r.percent_of_peak, escape(&r.method))
        }
        None => "–".into(),
    }
}

fn page(
    dir: &Path,
    study: &StudyFile,
    ran: &[Ran],
    t: &StudyTables,
    figures: &[(String, String)],
) -> anyhow::Result<String> {
    let mut h = page_head(&format!("rockdem study: {}", study.path.display()));
    let seeds: Vec<String> = t.seeds.iter().map(u64::to_string).collect();
    let _ = writeln!(h, "<p>{} tests over the seeds {}.</p>", ran.len(), seeds.join(", "));

    h.push_str("<h2>The laboratory and the model (mean ± sd over seeds)</h2>\n<table><tr><th>property</th><th>test</th><th>laboratory</th><th>model</th><th>error</th></tr>\n");
    for r in &t.properties {
        let f = |v| show(r.property, r.unit, v);
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            r.property,
            r.from,
            opt(r.laboratory, f),
            pm(r.model, f),
            opt(r.error_percent, |e| format!("{e:+.1} %"))
        );
    }
    let _ = writeln!(
        h,
        "</table>\n<p>Mean absolute error: {}.{}</p>",
        opt(t.mean_absolute_error_percent, |e| format!("{e:.2} %")),
        if t.invalid_brazilian_seeds.is_empty() {
            String::new()
        } else {
            let s: Vec<String> = t.invalid_brazilian_seeds.iter().map(u64::to_string).collect();
            format!(
                " The Brazilian discs of seeds {} did not split from the centre (ISRM) and are left out of the \
                 tensile strength.",
                s.join(", ")
            )
        }
    );
    h.push_str("<table><tr><th>σ3</th><th>σ1 laboratory</th><th>σ1 model</th><th>error</th><th>local mi laboratory</th><th>local mi model</th></tr>\n");
    for p in &t.peaks {
        let mpa = |v: f64| format!("{:.2} MPa", v * 1e-6);
        let _ = writeln!(
            h,
            "<tr><td>{:.2} MPa</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            p.sigma3_pa * 1e-6,
            opt(p.laboratory_pa, mpa),
            pm(p.model_pa, mpa),
            opt(p.error_percent, |e| format!("{e:+.1} %")),
            opt(p.local_mi.0, |m| format!("{m:.1}")),
            opt(p.local_mi.1, |m| format!("{m:.1}"))
        );
    }
    h.push_str("</table>\n<h2>Crack thresholds (% of each specimen's peak)</h2>\n<table><tr><th>test</th><th>source</th><th>CI</th><th>CD</th><th>CI stress</th><th>CD stress</th></tr>\n");
    let label = |test: &str, c: Option<f64>| match c {
        Some(c) => format!("{test} at σn = {:.3} MPa", c * 1e-6),
        None => test.to_string(),
    };
    let pct = |v: f64| format!("{v:.1} %");
    let mpa = |v: f64| format!("{:.3} MPa", v * 1e-6);
    for s in &t.thresholds {
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            label(s.test, s.condition_pa),
            s.source,
            pm(s.ci_percent, pct),
            pm(s.cd_percent, pct),
            pm(s.ci_pa, mpa),
            pm(s.cd_pa, mpa)
        );
    }
    h.push_str("</table>\n<table><tr><th>test</th><th>source</th><th>seed</th><th>peak</th><th>CI</th><th>CD</th></tr>\n");
    for s in &t.thresholds {
        for sd in &s.seeds {
            let _ = writeln!(
                h,
                "<tr><td>{}</td><td>{}</td><td>{}</td><td>{:.3} MPa</td><td>{}</td><td>{}</td></tr>",
                label(s.test, s.condition_pa),
                s.source,
                sd.seed,
                sd.peak_pa * 1e-6,
                reading(&sd.ci),
                reading(&sd.cd)
            );
        }
    }
    h.push_str("</table>\n<h3>Direct shear less UCS, the same seeds (points of the peak)</h3>\n<table><tr><th>σn</th><th>source</th><th>threshold</th><th>mean ± sd</th><th>95 % interval</th></tr>\n");
    for d in &t.differences {
        let _ = writeln!(
            h,
            "<tr><td>{:.3} MPa</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            d.normal_stress_pa * 1e-6,
            d.source,
            d.threshold,
            d.points
                .map(|p| format!("{:+.1} ± {:.1} (n = {})", p.mean, p.sd, p.n))
                .unwrap_or_else(|| "–".into()),
            d.interval_95.map(|(a, b)| format!("{a:+.1} to {b:+.1}")).unwrap_or_else(|| "–".into())
        );
    }
    h.push_str("</table>\n");
    if !t.laboratory_thresholds.is_empty() {
        h.push_str("<h3>Laboratory records (the same analysis, AE hits)</h3>\n<table><tr><th>test</th><th>file</th><th>peak</th><th>CI</th><th>CD</th><th>why not</th></tr>\n");
        for l in &t.laboratory_thresholds {
            let _ = writeln!(
                h,
                "<tr><td>{}</td><td>{}</td><td>{:.3} MPa</td><td>{}</td><td>{}</td><td>{}</td></tr>",
                l.test,
                escape(&l.file),
                l.peak_pa * 1e-6,
                reading(&l.ci),
                reading(&l.cd),
                escape(&l.why_not.join("; "))
            );
        }
        h.push_str("</table>\n");
    }
    h.push_str("<h3>Published values</h3>\n<table><tr><th>test</th><th>source</th><th>material</th><th>CI</th><th>CD</th></tr>\n");
    for l in &t.literature {
        let cd = if l.cd_percent.0 == l.cd_percent.1 {
            format!("{:.0} %", l.cd_percent.0)
        } else {
            format!("{:.0}–{:.0} %", l.cd_percent.0, l.cd_percent.1)
        };
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{:.0} %</td><td>{cd}</td></tr>",
            l.test,
            escape(l.reference),
            escape(l.material),
            l.ci_percent
        );
    }
    h.push_str("</table>\n");
    embed_figures(&mut h, dir, figures)?;
    h.push_str("<h2>Tests</h2>\n<p>Each folder is a <code>rockdem run</code> output folder with its own report.html.</p>\n<ul>\n");
    for r in ran {
        let d = r.job.dir.display().to_string();
        let _ = writeln!(
            h,
            "<li>{}: peak {:.4} MPa</li>",
            escape(&d),
            r.summary["peak_strength_pa"].as_f64().unwrap_or(f64::NAN) * 1e-6
        );
    }
    h.push_str("</ul>\n</body></html>\n");
    Ok(h)
}
