//! `report.html`: one self-contained page (inline CSS, no scripts, no external URLs) with a
//! run's inputs, its summary, its thresholds, its acoustic emission (in the AE mode) and
//! every `*.png` of its folder embedded.

use anyhow::{Context, bail};
use base64::Engine;
use rockdem_lab::atomic::write_atomic;
use serde_json::Value;
use std::fmt::Write;
use std::path::{Path, PathBuf};

const MPA: f64 = 1e6;

/// Fails unless `dir` is a folder.
pub(crate) fn check_dir(dir: &Path) -> anyhow::Result<()> {
    if !dir.is_dir() {
        bail!("{}: no such output folder", dir.display());
    }
    Ok(())
}

/// Reads `dir/summary.json`.
pub(crate) fn read_summary(dir: &Path) -> anyhow::Result<Value> {
    let path = dir.join("summary.json");
    if !path.is_file() {
        bail!("{}: missing (is {} a `rockdem run` output folder?)", path.display(), dir.display());
    }
    let bytes = std::fs::read(&path).with_context(|| format!("reading {}", path.display()))?;
    serde_json::from_slice(&bytes).with_context(|| format!("{}: not valid JSON", path.display()))
}

/// Escapes text for HTML content and attribute values.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

fn num(v: &Value, scale: f64) -> String {
    match v.as_f64() {
        Some(x) => format!("{:.4}", x / scale),
        None => "—".to_string(),
    }
}

fn text(v: &Value) -> String {
    match v {
        Value::String(s) => escape(s),
        Value::Null => "—".to_string(),
        other => escape(&other.to_string()),
    }
}

fn row(html: &mut String, key: &str, value: &str) {
    let _ = writeln!(html, "<tr><th>{}</th><td>{value}</td></tr>", escape(key));
}

pub(crate) const STYLE: &str = "body{font-family:sans-serif;max-width:60em;margin:2em auto;padding:0 1em;color:#222}\
table{border-collapse:collapse;margin:1em 0}th,td{border:1px solid #ccc;padding:.3em .6em;text-align:left}\
th{background:#f4f4f4}figure{margin:1.5em 0}img{max-width:100%;border:1px solid #ddd}\
figcaption{font-style:italic;color:#555}.warn{color:#a40}";

/// Writes `dir/report.html` from the outputs of a `rockdem run` in `dir` and returns its path.
pub fn write_report(dir: &Path) -> anyhow::Result<PathBuf> {
    check_dir(dir)?;
    let s = read_summary(dir)?;
    let mut html = String::new();
    let title = format!("rockdem {} — seed {}", text(&s["test"]), text(&s["seed"]));
    let _ = writeln!(
        html,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{title}</title>\n\
         <style>{STYLE}</style>\n</head>\n<body>\n<h1>{title}</h1>"
    );

    match s["runs"].as_array() {
        Some(runs) => series(&mut html, &s, runs),
        None => test(&mut html, &s),
    }
    images(&mut html, dir)?;
    inputs(&mut html, dir)?;
    html.push_str("</body>\n</html>\n");

    let path = dir.join("report.html");
    write_atomic(&path, html.as_bytes()).with_context(|| format!("writing {}", path.display()))?;
    Ok(path)
}

/// The summary and thresholds of one test.
fn test(html: &mut String, s: &Value) {
    html.push_str("<h2>Summary</h2>\n<table>\n");
    row(html, "peak strength (MPa)", &num(&s["peak_strength_pa"], MPA));
    if let Some(m) = s["moduli"].as_object() {
        for (k, v) in m {
            let (k, scale) = if let Some(base) = k.strip_suffix("_pa") {
                (format!("{base} (GPa)"), 1e9)
            } else if let Some(base) = k.strip_suffix("_pa_per_m") {
                (format!("{base} (GPa/m)"), 1e9)
            } else if let Some(base) = k.strip_suffix("_deg") {
                (format!("{base} (°)"), 1.0)
            } else {
                (k.clone(), 1.0)
            };
            let k = k.replace('_', " ");
            row(html, &k, &num(v, scale));
        }
    }
    if let Some(c) = s["cracks"].as_object() {
        for (k, v) in c {
            row(html, &format!("cracks: {k}"), &text(v));
        }
    }
    row(html, "cracks before the peak", &text(&s["cracks_before_peak"]));
    row(html, "steps", &text(&s["steps"]));
    row(html, "time step (s)", &s["timestep_s"].as_f64().map_or("—".into(), |t| format!("{t:.4e}")));
    row(html, "wall-clock (s)", &num(&s["wall_clock_s"], 1.0));
    let q = &s["quasi_static"];
    let verdict = match q["ok"].as_bool() {
        Some(true) => "yes",
        Some(false) => "NO",
        None => "—",
    };
    row(
        html,
        "quasi-static",
        &format!(
            "{verdict} (inertial number {}, KE/SE {})",
            q["inertial_number"].as_f64().map_or("—".into(), |v| format!("{v:.3e}")),
            q["kinetic_to_strain_energy"].as_f64().map_or("—".into(), |v| format!("{v:.3e}"))
        ),
    );
    for w in q["warnings"].as_array().into_iter().flatten() {
        let _ = writeln!(html, "<tr><th>warning</th><td class=\"warn\">{}</td></tr>", text(w));
    }
    html.push_str("</table>\n");
    thresholds(html, &s["thresholds"]);
    if !s["acoustic"].is_null() {
        acoustic(html, &s["acoustic"]);
    }
}

/// The acoustic-emission catalogue: events, source types, b-value, CI and CD from the
/// event count, and the settings that made them.
fn acoustic(html: &mut String, a: &Value) {
    html.push_str("<h2>Acoustic emission</h2>\n<table>\n");
    row(html, "events", &text(&a["events"]));
    row(html, "bond breaks in them", &text(&a["cracks_in_events"]));
    if let Some(types) = a["source_types"].as_object() {
        for (k, v) in types {
            row(html, &format!("source type: {k}"), &text(v));
        }
    }
    let b = &a["b_value"];
    if b.is_null() {
        row(html, "b-value", &text(&a["b_value_error"]));
    } else {
        let f = |v: &Value| v.as_f64().map_or("—".into(), |x| format!("{x:.3}"));
        row(
            html,
            "b-value (Aki 1965)",
            &format!(
                "{} ± {} (Aki), ± {} (Shi &amp; Bolt), {} events from Mc = {}",
                f(&b["b"]),
                f(&b["uncertainty_aki"]),
                f(&b["uncertainty_shi_bolt"]),
                text(&b["events"]),
                f(&b["completeness"])
            ),
        );
    }
    for (label, key) in [("CI from the event count", "ci"), ("CD from the event count", "cd")] {
        let t = &a["count"][key];
        let value = if t.is_null() {
            if a["count"].is_null() { text(&a["count_error"]) } else { "not found".into() }
        } else {
            format!("{} MPa ({} % of peak)", num(&t["stress"], MPA), num(&t["percent_of_peak"], 1.0))
        };
        row(html, label, &value);
    }
    let st = &a["settings"];
    row(html, "local damping", &text(&st["local_damping"]));
    row(html, "spatial window (mm)", &num(&a["spatial_window_m"], 1e-3));
    row(html, "shear-wave speed (m/s)", &num(&a["shear_wave_speed_m_per_s"], 1.0));
    row(html, "temporal window (source crossings)", &text(&st["temporal_factor"]));
    row(html, "moment thickness factor t_AE/t", &text(&a["thickness_factor"]));
    row(
        html,
        "R-ratio thresholds (%)",
        &format!(
            "tensile > {}, implosive < {}",
            text(&st["tensile_threshold"]),
            text(&st["implosive_threshold"])
        ),
    );
    html.push_str("</table>\n");
}

/// A biaxial series: one row per confinement, linked to its own report, and the envelope fits.
fn series(html: &mut String, s: &Value, runs: &[Value]) {
    html.push_str(
        "<h2>Tests</h2>\n<table>\n<tr><th>σ3 (MPa)</th><th>σ1 at peak (MPa)</th><th>cracks</th>\
         <th>quasi-static</th><th>report</th></tr>\n",
    );
    for r in runs {
        let dir = r["dir"].as_str().unwrap_or_default();
        let link = format!("<a href=\"{0}/report.html\">{0}</a>", escape(dir));
        let qs = match r["quasi_static_ok"].as_bool() {
            Some(true) => "yes",
            Some(false) => "NO",
            None => "—",
        };
        let _ = writeln!(
            html,
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{qs}</td><td>{link}</td></tr>",
            num(&r["sigma3_pa"], MPA),
            num(&r["sigma1_peak_pa"], MPA),
            text(&r["cracks"]["total"]),
        );
    }
    html.push_str("</table>\n<h2>Strength envelope</h2>\n<table>\n");
    let fit = &s["envelope_fit"];
    let (mc, hb, eq) = (&fit["mohr_coulomb"], &fit["hoek_brown"], &fit["equivalent_mohr_coulomb"]);
    let deg = |v: &Value| v.as_f64().map_or("—".into(), |r| format!("{:.2}", r.to_degrees()));
    row(html, "Mohr-Coulomb c (MPa)", &num(&mc["cohesion"], MPA));
    row(html, "Mohr-Coulomb φ (°)", &deg(&mc["phi"]));
    row(html, "Mohr-Coulomb UCS (MPa)", &num(&mc["ucs"], MPA));
    row(html, "Mohr-Coulomb R²", &num(&mc["r_squared"], 1.0));
    row(html, "Hoek-Brown σci (MPa)", &num(&hb["sigma_ci"], MPA));
    row(html, "Hoek-Brown mi", &num(&hb["mi"], 1.0));
    row(html, "Hoek-Brown R²", &num(&hb["r_squared"], 1.0));
    row(html, "equivalent Mohr-Coulomb c′ (MPa), σ3max = σci/4", &num(&eq["cohesion"], MPA));
    row(html, "equivalent Mohr-Coulomb φ′ (°)", &deg(&eq["phi"]));
    html.push_str("</table>\n");
    for e in fit["errors"].as_array().into_iter().flatten() {
        let _ = writeln!(html, "<p class=\"warn\">{}</p>", text(e));
    }
}

/// The run's input files (`DIR/inputs/*.toml`, copied there by `rockdem run`), verbatim.
fn inputs(html: &mut String, dir: &Path) -> anyhow::Result<()> {
    let folder = dir.join("inputs");
    if !folder.is_dir() {
        return Ok(());
    }
    let mut files: Vec<PathBuf> = std::fs::read_dir(&folder)
        .with_context(|| format!("listing {}", folder.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file())
        .collect();
    files.sort();
    html.push_str("<h2>Inputs</h2>\n");
    for f in files {
        let body = std::fs::read_to_string(&f).with_context(|| format!("reading {}", f.display()))?;
        let name = escape(&f.file_name().unwrap_or_default().to_string_lossy());
        // The test file is short and says what was run; the material is long.
        let open = if name == "test.toml" { " open" } else { "" };
        let _ =
            writeln!(html, "<details{open}><summary>{name}</summary><pre>{}</pre></details>", escape(&body));
    }
    Ok(())
}

fn thresholds(html: &mut String, th: &Value) {
    html.push_str("<h2>Thresholds</h2>\n");
    if th.is_null() {
        html.push_str("<p>No threshold analysis for this test.</p>\n");
        return;
    }
    let x = crate::plots::axis(th["columns"][0].as_str().unwrap_or("abscissa"));
    reported(html, &th["chosen"]);
    let count = &th["count"];
    if count.is_null() {
        let _ = writeln!(html, "<p>Crack-count analysis: {}</p>", text(&th["count_error"]));
    } else {
        let _ = writeln!(
            html,
            "<h3>From the crack count</h3>\n<table>\n<tr><th></th><th>stress (MPa)</th><th>% of peak</th>\
             <th>{}</th></tr>",
            escape(&x.label)
        );
        for (label, key) in [("CI", "ci"), ("CD", "cd")] {
            let t = &count[key];
            if t.is_null() {
                let _ = writeln!(html, "<tr><th>{label}</th><td colspan=\"3\">not found</td></tr>");
            } else {
                let _ = writeln!(
                    html,
                    "<tr><th>{label}</th><td>{}</td><td>{}</td><td>{}</td></tr>",
                    num(&t["stress"], MPA),
                    num(&t["percent_of_peak"], 1.0),
                    t["abscissa"].as_f64().map_or("—".into(), |v| crate::format::sig(v * x.scale))
                );
            }
        }
        let _ = writeln!(
            html,
            "<tr><th>peak</th><td>{}</td><td>100</td><td></td></tr>",
            num(&count["peak_stress"], MPA)
        );
        html.push_str("</table>\n");
        for why in count["why_not"].as_array().into_iter().flatten() {
            let _ = writeln!(html, "<p class=\"warn\">{}</p>", text(why));
        }
    }
    if let Some(strain) = th["strain"].as_object() {
        html.push_str("<h3>From the strains</h3>\n<table>\n<tr><th>method</th><th>result</th></tr>\n");
        for (name, v) in strain {
            strain_outcome(html, name, v);
        }
        html.push_str("</table>\n");
    }
}

/// The CI and CD the test reports, each with its method and, for a fallback, why the count
/// gave none.
fn reported(html: &mut String, chosen: &Value) {
    if chosen.is_null() {
        return;
    }
    html.push_str(
        "<h3>Reported</h3>\n<table>\n<tr><th></th><th>stress (MPa)</th><th>% of peak</th><th>method</th></tr>\n",
    );
    for (label, key) in [("CI", "ci"), ("CD", "cd")] {
        let p = &chosen[key];
        if p.is_null() {
            let _ = writeln!(html, "<tr><th>{label}</th><td colspan=\"3\">not found</td></tr>");
            continue;
        }
        let method = p["method"].as_str().unwrap_or("—").replace('_', " ");
        let because =
            p["fallback_because"].as_str().map(|w| format!(" (fallback: {})", escape(w))).unwrap_or_default();
        let _ = writeln!(
            html,
            "<tr><th>{label}</th><td>{}</td><td>{}</td><td>{}{because}</td></tr>",
            num(&p["stress"], MPA),
            num(&p["percent_of_peak"], 1.0),
            escape(&method)
        );
    }
    html.push_str("</table>\n");
    for why in chosen["why_not"].as_array().into_iter().flatten() {
        let _ = writeln!(html, "<p class=\"warn\">{}</p>", text(why));
    }
}

/// One strain method's `Found`/`NotFound`, or a group of them (the moving point regression).
fn strain_outcome(html: &mut String, name: &str, v: &Value) {
    if let Some(t) = v.get("Found") {
        let _ = writeln!(
            html,
            "<tr><th>{}</th><td>Found: {} MPa ({} % of peak, strain {})</td></tr>",
            escape(name),
            num(&t["stress"], MPA),
            num(&t["percent_of_peak"], 1.0),
            t["strain"].as_f64().map_or("—".into(), |v| format!("{v:.4e}"))
        );
    } else if let Some(n) = v.get("NotFound") {
        let _ = writeln!(html, "<tr><th>{}</th><td>NotFound: {}</td></tr>", escape(name), text(&n["why"]));
    } else if let Some(group) = v.as_object() {
        for (k, sub) in group {
            let label = format!("{name}.{k}");
            if sub.get("Found").is_some() || sub.get("NotFound").is_some() {
                strain_outcome(html, &label, sub);
            } else {
                let _ = writeln!(html, "<tr><th>{}</th><td>{}</td></tr>", escape(&label), text(sub));
            }
        }
    } else {
        let _ = writeln!(html, "<tr><th>{}</th><td>{}</td></tr>", escape(name), text(v));
    }
}

/// The figures `rockdem run` draws, in reading order, with their captions; other PNGs of the
/// folder follow in name order.
const FIGURES: [(&str, &str); 7] = [
    ("stress", "stress and cumulative cracks by mode, with CI, CD and the peak"),
    (
        "thresholds",
        "threshold diagnostics: the segmented fit of the crack count and the 95 % bootstrap intervals of CI and CD",
    ),
    ("shear", "dilation and normal stress against shear displacement"),
    (
        "specimen",
        "the final specimen: intact bonds, tensile cracks (red) and shear cracks (blue), walls, and in the AE \
         mode the events (circles sized by Mw: tensile orange, shear purple, implosive green)",
    ),
    ("displacement", "the final specimen coloured by displacement"),
    ("envelope", "strength envelope: the tests and the fitted criteria"),
    (
        "convergence",
        "calibration convergence: the RMS relative error of the targets at each evaluation, by stage",
    ),
];

pub(crate) fn images(html: &mut String, dir: &Path) -> anyhow::Result<()> {
    let mut pngs: Vec<PathBuf> = std::fs::read_dir(dir)
        .with_context(|| format!("listing {}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file() && p.extension().is_some_and(|e| e.eq_ignore_ascii_case("png")))
        .collect();
    let stem = |p: &PathBuf| p.file_stem().unwrap_or_default().to_string_lossy().into_owned();
    let rank = |p: &PathBuf| FIGURES.iter().position(|(s, _)| *s == stem(p)).unwrap_or(FIGURES.len());
    pngs.sort_by_key(|p| (rank(p), stem(p)));
    if pngs.is_empty() {
        return Ok(());
    }
    html.push_str("<h2>Plots</h2>\n");
    for p in pngs {
        let bytes = std::fs::read(&p).with_context(|| format!("reading {}", p.display()))?;
        let name = stem(&p);
        let caption = match FIGURES.iter().find(|(s, _)| *s == name) {
            Some((_, c)) => format!("<b>{}</b>: {c}", escape(&name)),
            None => format!("<b>{}</b>", escape(&name)),
        };
        let data = base64::engine::general_purpose::STANDARD.encode(&bytes);
        let _ = writeln!(
            html,
            "<figure><img alt=\"{}\" src=\"data:image/png;base64,{data}\"><figcaption>{caption}</figcaption></figure>",
            escape(&name)
        );
    }
    Ok(())
}

/// The head of a many-test command's report page, up to its title.
pub(crate) fn page_head(title: &str) -> String {
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{t}</title><style>\
         body{{font-family:sans-serif;max-width:1250px;margin:2em auto;padding:0 1em}}\
         table{{border-collapse:collapse;margin:1em 0}}td,th{{border:1px solid #bbb;padding:3px 8px;text-align:left}}\
         th{{background:#eee}}img{{max-width:100%}}</style></head><body>\n<h1>{t}</h1>\n",
        t = escape(title)
    )
}

/// Appends a "Figures" section with the PNGs `dir/<stem>.png` inlined, each with its caption.
pub(crate) fn embed_figures(h: &mut String, dir: &Path, figures: &[(String, String)]) -> anyhow::Result<()> {
    if !figures.is_empty() {
        h.push_str("<h2>Figures</h2>\n");
    }
    for (stem, caption) in figures {
        let p = dir.join(format!("{stem}.png"));
        let bytes = std::fs::read(&p).with_context(|| format!("reading {}", p.display()))?;
        let data = base64::engine::general_purpose::STANDARD.encode(&bytes);
        let _ = writeln!(
            h,
            "<figure><img alt=\"{}\" src=\"data:image/png;base64,{data}\"><figcaption>{}</figcaption></figure>",
            escape(stem),
            escape(caption)
        );
    }
    Ok(())
}
