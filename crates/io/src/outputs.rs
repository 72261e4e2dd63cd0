//! The files every test writes into its output folder: `summary.json`, `history.csv`,
//! `cracks.csv` (and `events.csv` in the acoustic-emission mode), the final state as
//! `final.rds`, the figures of [`figures::draw`], the final
//! state for ParaView as `final_{particles,bonds,cracks,walls}.vt*`, and last the
//! self-contained `report.html` that shows them. Each is
//! written atomically, so a killed run leaves either the previous file or the new one, never
//! half of one.

use crate::plots::{CrackSegment, EventMark};
use crate::{events_csv, figures, vtk};
use anyhow::Context;
use rockdem_engine::BondBreakEvent;
use rockdem_lab::atomic::write_atomic;
use rockdem_lab::machines::analysis;
use rockdem_lab::machines::outcome::Outcome;
use rockdem_lab::machines::record::History;
use std::path::Path;

/// Columns of `cracks.csv`, units in the names.
pub const CRACK_COLUMNS: [&str; 15] = [
    "step",
    "time_s",
    "x_m",
    "y_m",
    "mode",
    "kind",
    "particle1",
    "particle2",
    "element",
    "normal_x",
    "normal_y",
    "length_m",
    "sigma_pa",
    "tau_pa",
    "energy_j",
];

/// A test's summary with its threshold analyses (`thresholds`: crack initiation and damage
/// from the crack count, and the strain-based methods of compression tests) and, in the AE
/// mode, the summary of its event catalogue (`acoustic`).
fn summary_with(
    outcome: &Outcome,
    analyses: &Option<analysis::Analyses>,
) -> anyhow::Result<serde_json::Value> {
    let mut summary = serde_json::to_value(&outcome.summary)?;
    summary["thresholds"] = serde_json::to_value(analyses)?;
    if let Some(c) = &outcome.acoustic {
        summary["acoustic"] = serde_json::to_value(&c.summary)?;
    }
    Ok(summary)
}

/// A test's summary as [`write`] writes it to `summary.json`, without writing anything.
pub fn summary(outcome: &Outcome) -> anyhow::Result<serde_json::Value> {
    summary_with(outcome, &analysis::analyse(outcome))
}

/// Writes all outputs of a test into `dir` (created if missing), and returns the summary it
/// wrote to `summary.json`.
pub fn write(dir: &Path, outcome: &Outcome) -> anyhow::Result<serde_json::Value> {
    std::fs::create_dir_all(dir)
        .with_context(|| format!("cannot create the output folder {}", dir.display()))?;
    let analyses = analysis::analyse(outcome);
    let summary = summary_with(outcome, &analyses)?;
    write_file(&dir.join("summary.json"), &serde_json::to_vec_pretty(&summary)?)?;
    let cracks: Vec<CrackSegment> = outcome.cracks.iter().map(CrackSegment::from).collect();
    let events: Vec<EventMark> =
        outcome.acoustic.iter().flat_map(|c| c.events.iter().map(EventMark::from)).collect();
    figures::draw(
        dir,
        &figures::TestFigures {
            test: &outcome.summary.test,
            history: &outcome.history,
            columns: analyses.as_ref().map(|a| a.columns),
            count: analyses.as_ref().and_then(|a| a.count.as_ref()),
            chosen: analyses.as_ref().map(|a| &a.chosen),
            world: Some(&outcome.specimen.world),
            cracks: &cracks,
            events: &events,
        },
    )?;
    vtk::write_state(dir, "final", &outcome.specimen.world, &outcome.cracks)?;
    write_file(&dir.join("history.csv"), &history_csv(&outcome.history)?)?;
    write_file(&dir.join("cracks.csv"), &cracks_csv(&outcome.cracks)?)?;
    if let Some(c) = &outcome.acoustic {
        write_file(&dir.join("events.csv"), &events_csv::events_csv(&c.events)?)?;
    }
    let path = dir.join("final.rds");
    outcome.specimen.write(&path).with_context(|| format!("cannot write {}", path.display()))?;
    crate::report::write_report(dir)?;
    Ok(summary)
}

/// Copies the run's input files into `dir/inputs/` under the given names (`test.toml`,
/// `material.toml`), so the folder says what produced it and the report can show it.
pub fn write_inputs(dir: &Path, files: &[(&str, &Path)]) -> anyhow::Result<()> {
    let mut read = Vec::new();
    for (name, source) in files {
        let bytes = std::fs::read(source).with_context(|| format!("cannot read {}", source.display()))?;
        read.push((name.to_string(), bytes));
    }
    write_input_bytes(dir, &read)
}

/// Writes input files already read, (name, bytes), into `dir/inputs/`.
pub fn write_input_bytes(dir: &Path, files: &[(String, Vec<u8>)]) -> anyhow::Result<()> {
    let folder = dir.join("inputs");
    std::fs::create_dir_all(&folder).with_context(|| format!("cannot create {}", folder.display()))?;
    for (name, bytes) in files {
        write_file(&folder.join(name), bytes)?;
    }
    Ok(())
}

fn write_file(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    write_atomic(path, bytes).with_context(|| format!("cannot write {}", path.display()))
}

/// The history as CSV, full precision (shortest round-trip form of each value).
pub fn history_csv(h: &History) -> anyhow::Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(&h.columns)?;
    for row in &h.rows {
        w.write_record(row.iter().map(|v| v.to_string()))?;
    }
    Ok(w.into_inner()?)
}

/// The crack catalogue as CSV, one row per bond break.
pub fn cracks_csv(cracks: &[BondBreakEvent]) -> anyhow::Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(CRACK_COLUMNS)?;
    for e in cracks {
        let mode = match e.mode {
            rockdem_engine::contact::flat_joint::BreakMode::Tension => "tension",
            rockdem_engine::contact::flat_joint::BreakMode::Shear => "shear",
        };
        let kind = match e.kind {
            rockdem_engine::BondKind::FlatJoint => "flat_joint",
            rockdem_engine::BondKind::ParallelBond => "parallel_bond",
        };
        w.write_record([
            e.step.to_string(),
            e.time.to_string(),
            e.position.x.to_string(),
            e.position.y.to_string(),
            mode.to_string(),
            kind.to_string(),
            e.particle1.to_string(),
            if e.wall { format!("wall{}", e.particle2) } else { e.particle2.to_string() },
            e.element.to_string(),
            e.normal.x.to_string(),
            e.normal.y.to_string(),
            e.length.to_string(),
            e.sigma.to_string(),
            e.tau.to_string(),
            e.energy.to_string(),
        ])?;
    }
    Ok(w.into_inner()?)
}

/// Rewrites `dir/summary.json` with `summary` (a test's summary with more fields, such as
/// `rate_check`, or the summary of a series of tests).
pub fn write_summary(dir: &Path, summary: &serde_json::Value) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir)
        .with_context(|| format!("cannot create the output folder {}", dir.display()))?;
    write_file(&dir.join("summary.json"), &serde_json::to_vec_pretty(summary)?)
}

/// Columns of `envelope.csv`, the strength envelope of a biaxial series.
pub const ENVELOPE_COLUMNS: [&str; 2] = ["sigma3_pa", "sigma1_peak_pa"];

/// Writes `dir/envelope.csv`, one row (σ3, σ1 at peak) per confinement in Pa, and the
/// envelope figure with its fits.
pub fn write_envelope(dir: &Path, points: &[(f64, f64)]) -> anyhow::Result<()> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(ENVELOPE_COLUMNS)?;
    for (s3, s1) in points {
        w.write_record([s3.to_string(), s1.to_string()])?;
    }
    write_file(&dir.join("envelope.csv"), &w.into_inner()?)?;
    figures::envelope_of(points, &dir.join("envelope"))
}
