//! The tables of a sweep, from its tests' folders: `results.csv` (one row per test),
//! `points.csv` (mean ± sd over each point's seeds), `timings.csv` (where and how long each
//! test ran: the only file that depends on the machine) and `summary.json`. Every number
//! comes from a test's own `summary.json` and `genesis-report.json`, so the tables are those
//! of the folders, however the tests were farmed.

use crate::report::read_summary;
use crate::study_tables::{Stat, cell, csv_text, reading, stat_cells};
use crate::sweep_file::SweepFile;
use crate::sweep_plan::{Entry, Job, Ran};
use anyhow::Context;
use rockdem_lab::atomic::write_atomic;
use serde_json::Value;
use std::path::Path;

/// A per-test output: its CSV column, its figure label, and how it is read from the test's
/// summary and genesis report.
pub struct Output {
    /// The name in `collect`.
    pub name: &'static str,
    /// The column in results.csv (SI units in the name).
    pub column: &'static str,
    /// The axis label of its figure, and the factor from the column's unit to the label's.
    pub label: &'static str,
    /// Column unit to axis unit.
    pub scale: f64,
    read: fn(&Value, &Value) -> Option<f64>,
}

fn threshold(s: &Value, source: &str, k: &str, percent: bool) -> Option<f64> {
    reading(s, source, k).map(|r| if percent { r.percent_of_peak } else { r.stress_pa })
}

/// Every output of a test, in results.csv order.
pub const OUTPUTS: [Output; 16] = [
    Output {
        name: "peak",
        column: "peak_pa",
        label: "peak strength (MPa)",
        scale: 1e-6,
        read: |s, _| s["peak_strength_pa"].as_f64(),
    },
    Output {
        name: "residual",
        column: "residual_pa",
        label: "residual shear strength (MPa)",
        scale: 1e-6,
        read: |s, _| s["conditions"]["residual_shear_stress_pa"].as_f64(),
    },
    Output {
        name: "ci_stress",
        column: "ci_pa",
        label: "CI (MPa)",
        scale: 1e-6,
        read: |s, _| threshold(s, "cracks", "ci", false),
    },
    Output {
        name: "ci",
        column: "ci_percent",
        label: "CI (% of peak)",
        scale: 1.0,
        read: |s, _| threshold(s, "cracks", "ci", true),
    },
    Output {
        name: "cd_stress",
        column: "cd_pa",
        label: "CD (MPa)",
        scale: 1e-6,
        read: |s, _| threshold(s, "cracks", "cd", false),
    },
    Output {
        name: "cd",
        column: "cd_percent",
        label: "CD (% of peak)",
        scale: 1.0,
        read: |s, _| threshold(s, "cracks", "cd", true),
    },
    Output {
        name: "ci_ae_stress",
        column: "ci_ae_pa",
        label: "CI by AE (MPa)",
        scale: 1e-6,
        read: |s, _| threshold(s, "ae_events", "ci", false),
    },
    Output {
        name: "ci_ae",
        column: "ci_ae_percent",
        label: "CI by AE (% of peak)",
        scale: 1.0,
        read: |s, _| threshold(s, "ae_events", "ci", true),
    },
    Output {
        name: "cd_ae_stress",
        column: "cd_ae_pa",
        label: "CD by AE (MPa)",
        scale: 1e-6,
        read: |s, _| threshold(s, "ae_events", "cd", false),
    },
    Output {
        name: "cd_ae",
        column: "cd_ae_percent",
        label: "CD by AE (% of peak)",
        scale: 1.0,
        read: |s, _| threshold(s, "ae_events", "cd", true),
    },
    Output {
        name: "cracks",
        column: "cracks_total",
        label: "cracks",
        scale: 1.0,
        read: |s, _| s["cracks"]["total"].as_f64(),
    },
    Output {
        name: "cracks_tension",
        column: "cracks_tension",
        label: "tensile cracks",
        scale: 1.0,
        read: |s, _| s["cracks"]["tension"].as_f64(),
    },
    Output {
        name: "cracks_shear",
        column: "cracks_shear",
        label: "shear cracks",
        scale: 1.0,
        read: |s, _| s["cracks"]["shear"].as_f64(),
    },
    Output {
        name: "dilation",
        column: "dilation_angle_deg",
        label: "dilation angle (°)",
        scale: 1.0,
        read: |s, _| s["moduli"]["dilation_angle_deg"].as_f64(),
    },
    Output {
        name: "porosity",
        column: "porosity",
        label: "porosity",
        scale: 1.0,
        read: |_, g| g["porosity"].as_f64(),
    },
    Output {
        name: "particles",
        column: "particles",
        label: "grains",
        scale: 1.0,
        read: |_, g| g["particles"].as_f64(),
    },
];

/// The output of `name`.
pub fn output(name: &str) -> &'static Output {
    OUTPUTS.iter().find(|o| o.name == name).expect("collect names are checked by the sweep file reader")
}

/// One test's row.
pub struct Row {
    /// The job.
    pub job: Job,
    /// Every output (`None`: not reported by this test), in [`OUTPUTS`] order.
    pub values: Vec<Option<f64>>,
    /// Why it failed, if it did.
    pub failed: Option<String>,
    /// The CI and CD methods (crack count or a named fallback).
    pub methods: [String; 2],
    /// Whether the loading was quasi-static.
    pub quasi_static: Option<bool>,
}

/// Reads every job's folder (or its failure from the journal) and writes the tables, the
/// figures and the report into `dir`.
pub fn write(dir: &Path, sweep: &SweepFile, jobs: &[Job], journal: &[Entry]) -> anyhow::Result<()> {
    let mut rows = Vec::new();
    let mut timings = Vec::new();
    for job in jobs {
        let entry = journal.iter().find_map(|e| match e {
            Entry::Done { job: j, ran } if *j == job.dir => Some((None, ran)),
            Entry::Failed { job: j, why, ran } if *j == job.dir => Some((Some(why.clone()), ran)),
            _ => None,
        });
        let Some((failed, ran)) = entry else { anyhow::bail!("{}: not in the journal", job.dir) };
        timings.push((job.clone(), ran.clone()));
        rows.push(match failed {
            Some(why) => Row {
                job: job.clone(),
                values: vec![None; OUTPUTS.len()],
                failed: Some(why),
                methods: Default::default(),
                quasi_static: None,
            },
            None => row(dir, job)?,
        });
    }
    let file = |name: &str, bytes: &[u8]| {
        let p = dir.join(name);
        write_atomic(&p, bytes).with_context(|| format!("cannot write {}", p.display()))
    };
    file("results.csv", results_csv(sweep, &rows)?.as_bytes())?;
    let points = points(sweep, &rows);
    file("points.csv", points_csv(sweep, &points)?.as_bytes())?;
    file("timings.csv", timings_csv(&timings)?.as_bytes())?;
    let summary = serde_json::json!({
        "sweep": sweep.path.display().to_string(),
        "test": sweep.test.name(),
        "design": format!("{:?}", sweep.design),
        "varied": sweep.varied.iter().map(|v| v.column()).collect::<Vec<_>>(),
        "seeds": sweep.seeds,
        "tests": rows.len(),
        "failed": rows.iter().filter(|r| r.failed.is_some()).count(),
        "points": points.iter().map(|p| serde_json::json!({
            "values": p.values,
            "ok": p.ok,
            "outputs": OUTPUTS.iter().zip(&p.stats).map(|(o, s)| (o.column.to_string(), serde_json::to_value(s).unwrap_or_default())).collect::<serde_json::Map<_, _>>(),
        })).collect::<Vec<_>>(),
    });
    file("summary.json", &serde_json::to_vec_pretty(&summary)?)?;
    crate::sweep_report::write(dir, sweep, &rows, &points)
}

fn row(dir: &Path, job: &Job) -> anyhow::Result<Row> {
    let folder = dir.join(&job.dir);
    let summary = read_summary(&folder)?;
    let path = folder.join("genesis-report.json");
    let genesis: Value = serde_json::from_slice(
        &std::fs::read(&path).with_context(|| format!("cannot read {}", path.display()))?,
    )
    .with_context(|| format!("{}: not valid JSON", path.display()))?;
    let method = |k: &str| reading(&summary, "cracks", k).map(|r| r.method).unwrap_or_default();
    Ok(Row {
        job: job.clone(),
        values: OUTPUTS.iter().map(|o| (o.read)(&summary, &genesis)).collect(),
        failed: None,
        methods: [method("ci"), method("cd")],
        quasi_static: summary["quasi_static"]["ok"].as_bool(),
    })
}

fn results_csv(sweep: &SweepFile, rows: &[Row]) -> anyhow::Result<String> {
    let mut header: Vec<String> = vec!["point".into()];
    header.extend(sweep.varied.iter().map(|v| v.column()));
    header.extend(["seed", "status", "why"].map(String::from));
    header.extend(OUTPUTS.iter().map(|o| o.column.to_string()));
    header.extend(["ci_method", "cd_method", "quasi_static", "folder"].map(String::from));
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    csv_text(
        &header,
        rows.iter().map(|r| {
            let mut cells = vec![r.job.point.to_string()];
            cells.extend(sweep.points[r.job.point].values.iter().map(|&v| cell(Some(v))));
            cells.push(r.job.seed.to_string());
            cells.push(if r.failed.is_some() { "failed" } else { "ok" }.into());
            cells.push(r.failed.clone().unwrap_or_default());
            cells.extend(r.values.iter().map(|&v| cell(v)));
            cells.extend(r.methods.iter().cloned());
            cells.push(r.quasi_static.map(|q| q.to_string()).unwrap_or_default());
            cells.push(r.job.dir.clone());
            cells
        }),
    )
}

/// A point's statistics over its seeds.
pub struct PointStats {
    /// Its index.
    pub point: usize,
    /// Its parameter values (SI).
    pub values: Vec<f64>,
    /// Tests that ran.
    pub ok: usize,
    /// Each output's mean ± sd over the seeds that reported it, in [`OUTPUTS`] order.
    pub stats: Vec<Option<Stat>>,
}

fn points(sweep: &SweepFile, rows: &[Row]) -> Vec<PointStats> {
    (0..sweep.points.len())
        .map(|i| {
            let of: Vec<&Row> = rows.iter().filter(|r| r.job.point == i && r.failed.is_none()).collect();
            PointStats {
                point: i,
                values: sweep.points[i].values.clone(),
                ok: of.len(),
                stats: (0..OUTPUTS.len()).map(|k| Stat::of(of.iter().filter_map(|r| r.values[k]))).collect(),
            }
        })
        .collect()
}

fn points_csv(sweep: &SweepFile, points: &[PointStats]) -> anyhow::Result<String> {
    let mut header: Vec<String> = vec!["point".into()];
    header.extend(sweep.varied.iter().map(|v| v.column()));
    header.push("tests_ok".into());
    for o in &OUTPUTS {
        header.extend([format!("{}_mean", o.column), format!("{}_sd", o.column), format!("{}_n", o.column)]);
    }
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    csv_text(
        &header,
        points.iter().map(|p| {
            let mut cells = vec![p.point.to_string()];
            cells.extend(p.values.iter().map(|&v| cell(Some(v))));
            cells.push(p.ok.to_string());
            for s in &p.stats {
                cells.extend(stat_cells(*s));
            }
            cells
        }),
    )
}

fn timings_csv(timings: &[(Job, Ran)]) -> anyhow::Result<String> {
    csv_text(
        &["folder", "point", "seed", "rank", "host", "wall_clock_s"],
        timings.iter().map(|(j, r)| {
            vec![
                j.dir.clone(),
                j.point.to_string(),
                j.seed.to_string(),
                r.rank.to_string(),
                r.host.clone(),
                cell(Some(r.wall_clock_s)),
            ]
        }),
    )
}
