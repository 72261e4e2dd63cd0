//! `rockdem.calibrate`: the calibration of `rockdem calibrate`, resumable from its journal.

use crate::supervise::supervise;
use pyo3::prelude::*;
use rockdem::pool::ManyRuns;
use std::path::PathBuf;

/// Calibrates the calibration file `path` into the folder `out` exactly as
/// `rockdem calibrate` does (journal, calibrated material, summary.json, report.html);
/// `progress` gets each evaluation as a dict. Returns the summary.
#[pyfunction]
#[pyo3(signature = (path, out, resume = false, threads = None, progress = None))]
pub fn calibrate<'py>(
    py: Python<'py>,
    path: PathBuf,
    out: PathBuf,
    resume: bool,
    threads: Option<usize>,
    progress: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let runs = ManyRuns { out, resume, threads, quiet: true };
    let summary = supervise(py, progress, |updates| {
        let mut observe = |r: &rockdem_lab::calibration::journal::EvaluationRecord| {
            if let Ok(v) = serde_json::to_value(r) {
                updates.send(v);
            }
        };
        Ok(rockdem::calibrate::calibrate_file(&path, &runs, &mut observe)?.summary)
    })?;
    Ok(pythonize::pythonize(py, &summary)?)
}
