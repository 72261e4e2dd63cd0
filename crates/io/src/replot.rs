//! Every figure of a finished test redrawn from the files in its folder (`summary.json`,
//! `history.csv`, `cracks.csv`, `final.rds`, `events.csv` in the AE mode; `envelope.csv` for
//! a biaxial series) and its `report.html` written again, so that a user can restyle without
//! rerunning (`rockdem plot`); and the readers of those files.

use crate::csv_rows::CsvRows;
use crate::figures::{self, TestFigures};
use crate::plots::CrackSegment;
use crate::report::{check_dir, read_summary, write_report};
use anyhow::{Context, anyhow, bail};
use rockdem_analysis::count_thresholds::CountThresholds;
use rockdem_analysis::envelope::{HoekBrown, MohrCoulomb};
use rockdem_engine::contact::flat_joint::BreakMode;
use rockdem_lab::machines::analysis::Chosen;
use rockdem_lab::machines::record::History;
use rockdem_lab::specimen::Specimen;
use serde_json::Value;
use std::path::{Path, PathBuf};

/// Redraws the figures of the run in `dir` (and of each test of a series) and rewrites its
/// report; returns the report's path.
pub fn plot(dir: &Path) -> anyhow::Result<PathBuf> {
    check_dir(dir)?;
    let summary = read_summary(dir)?;
    match summary["runs"].as_array() {
        Some(runs) => plot_series(dir, &summary, runs)?,
        None => plot_test(dir, &summary)?,
    }
    write_report(dir)
}

/// A biaxial series: each confinement's folder, then the envelope.
fn plot_series(dir: &Path, summary: &Value, runs: &[Value]) -> anyhow::Result<()> {
    for r in runs {
        let sub = r["dir"]
            .as_str()
            .filter(|d| !d.is_empty())
            .ok_or_else(|| anyhow!("{}: a run of `runs` has no `dir`", dir.join("summary.json").display()))?;
        plot(&dir.join(sub))?;
    }
    let table = read_history(&dir.join("envelope.csv"))?;
    let col = |name: &str| {
        table
            .column(name)
            .ok_or_else(|| anyhow!("{}: no column `{name}`", dir.join("envelope.csv").display()))
    };
    let points: Vec<(f64, f64)> = col("sigma3_pa")?.into_iter().zip(col("sigma1_peak_pa")?).collect();
    let fit = &summary["envelope_fit"];
    let mc: Option<MohrCoulomb> = serde_json::from_value(fit["mohr_coulomb"].clone()).ok();
    let hb: Option<HoekBrown> = serde_json::from_value(fit["hoek_brown"].clone()).ok();
    figures::envelope_with(&points, mc.as_ref(), hb.as_ref(), &dir.join("envelope"))
}

/// One test: its history and threshold analysis, its final state and cracks when kept.
fn plot_test(dir: &Path, summary: &Value) -> anyhow::Result<()> {
    let history = read_history(&dir.join("history.csv"))?;
    let th = &summary["thresholds"];
    let cols: Vec<&str> =
        th["columns"].as_array().map(|a| a.iter().filter_map(Value::as_str).collect()).unwrap_or_default();
    let columns = match cols[..] {
        [x, count, stress] => Some([x, count, stress]),
        [] if th.is_null() => None,
        _ => bail!("{}: `thresholds.columns` is not [x, count, stress]", dir.join("summary.json").display()),
    };
    let count: Option<CountThresholds> = threshold_part(th, "count", dir)?;
    // Folders written before the reported thresholds had methods have no `chosen`.
    let chosen: Option<Chosen> = threshold_part(th, "chosen", dir)?;
    let rds = dir.join("final.rds");
    let specimen = if rds.is_file() {
        Some(Specimen::read(&rds).with_context(|| rds.display().to_string())?)
    } else {
        None
    };
    let cracks_path = dir.join("cracks.csv");
    let cracks = if cracks_path.is_file() { read_cracks(&cracks_path)? } else { Vec::new() };
    let events_path = dir.join("events.csv");
    let events =
        if events_path.is_file() { crate::events_csv::read_event_marks(&events_path)? } else { Vec::new() };
    figures::draw(
        dir,
        &TestFigures {
            test: summary["test"].as_str().unwrap_or_default(),
            history: &history,
            columns,
            count: count.as_ref(),
            chosen: chosen.as_ref(),
            world: specimen.as_ref().map(|s| &s.world),
            cracks: &cracks,
            events: &events,
        },
    )
}

/// `thresholds.<key>` of the summary in `dir`, `None` when it is null or absent.
fn threshold_part<T: serde::de::DeserializeOwned>(
    th: &Value,
    key: &str,
    dir: &Path,
) -> anyhow::Result<Option<T>> {
    if th[key].is_null() {
        return Ok(None);
    }
    let part = serde_json::from_value(th[key].clone()).with_context(|| {
        format!("{}: `thresholds.{key}` is malformed", dir.join("summary.json").display())
    })?;
    Ok(Some(part))
}

/// Reads a CSV of numbers with a header row (`history.csv`, `envelope.csv`) into a
/// [`History`]; empty cells become NaN.
pub fn read_history(path: &Path) -> anyhow::Result<History> {
    if !path.is_file() {
        bail!("{}: missing", path.display());
    }
    let mut reader = csv::Reader::from_path(path).with_context(|| format!("reading {}", path.display()))?;
    let columns: Vec<String> = reader
        .headers()
        .with_context(|| format!("{}: no header", path.display()))?
        .iter()
        .map(str::to_string)
        .collect();
    let mut rows = Vec::new();
    for (i, record) in reader.records().enumerate() {
        let record = record.with_context(|| format!("{}: row {}", path.display(), i + 2))?;
        let row = record
            .iter()
            .zip(&columns)
            .map(|(v, name)| {
                let v = v.trim();
                if v.is_empty() {
                    Ok(f64::NAN)
                } else {
                    v.parse::<f64>().map_err(|_| {
                        anyhow!("{}: row {}, column `{name}`: `{v}` is not a number", path.display(), i + 2)
                    })
                }
            })
            .collect::<anyhow::Result<Vec<f64>>>()?;
        rows.push(row);
    }
    Ok(History { columns, rows })
}

/// Reads the cracks of a `cracks.csv` back for the specimen figures.
pub fn read_cracks(path: &Path) -> anyhow::Result<Vec<CrackSegment>> {
    let file = CsvRows::read(path)?;
    let [x, y, mode, nx, ny, len] =
        ["x_m", "y_m", "mode", "normal_x", "normal_y", "length_m"].map(|c| file.column(c));
    let (x, y, mode, nx, ny, len) = (x?, y?, mode?, nx?, ny?, len?);
    file.rows()
        .map(|r| {
            let mode = match r.text(mode) {
                "tension" => BreakMode::Tension,
                "shear" => BreakMode::Shear,
                _ => return Err(r.bad(mode, "is not tension or shear")),
            };
            Ok(CrackSegment {
                mode,
                centre: [r.number(x)?, r.number(y)?],
                normal: [r.number(nx)?, r.number(ny)?],
                length: r.number(len)?,
            })
        })
        .collect()
}
