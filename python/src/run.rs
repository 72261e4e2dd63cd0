//! `rockdem.run`: a test file (or the same as a dict) run by `rockdem_io::test_run`, the code
//! behind `rockdem run`, returning each test's summary and tables.

use crate::errors::IntoPy;
use crate::supervise::{Updates, supervise};
use crate::tables::columns;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use rockdem_io::outputs::{cracks_csv, history_csv};
use rockdem_io::test_run::{self, Job, Observer, Options, Prepared};
use rockdem_io::{events_csv, test_file::TestFile};
use rockdem_lab::machines::outcome::Progress;
use rockdem_lab::material::Material;
use rockdem_lab::specimen::Specimen;
use serde_json::json;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// The least time between two progress updates of one test.
const EVERY: Duration = Duration::from_millis(200);

/// Progress as dicts for the callback.
struct Relay {
    updates: Updates,
    last: Option<Instant>,
}

impl Relay {
    fn send(&mut self, v: serde_json::Value) {
        self.updates.send(v);
        self.last = Some(Instant::now());
    }
}

impl Observer for Relay {
    fn genesis_started(&mut self, material: &Material, _tf: &TestFile) {
        self.send(json!({ "phase": "genesis", "material": material.name }));
    }

    fn specimen_ready(&mut self, specimen: &Specimen, _made: bool) {
        self.send(json!({ "phase": "specimen", "grains": specimen.report.particles }));
    }

    fn progress(&mut self, job: &Job, p: &Progress) {
        if self.last.is_some_and(|t| t.elapsed() < EVERY) && p.fraction != Some(1.0) {
            return;
        }
        self.send(json!({
            "phase": p.phase,
            "step": p.step,
            "stress_pa": p.stress,
            "cracks": p.cracks.len(),
            "fraction": p.fraction,
            "sigma3_pa": job.sigma3,
        }));
    }
}

/// Runs a test file (a path, or a dict of the same keys with the same units) and returns the
/// warnings (genesis's, then the tests', as the command line prints them) and one dict per
/// test: `summary`, `history`, `cracks`, `events` (AE mode) and `dir`, its output folder when
/// `out` is given. Called by `rockdem.run`.
#[pyfunction]
#[pyo3(signature = (test, out = None, progress = None, check_rate = false, vtk_every = None, threads = None))]
pub fn run_test<'py>(
    py: Python<'py>,
    test: &Bound<'py, PyAny>,
    out: Option<PathBuf>,
    progress: Option<&Bound<'py, PyAny>>,
    check_rate: bool,
    vtk_every: Option<u64>,
    threads: Option<usize>,
) -> PyResult<(Vec<String>, Bound<'py, PyList>)> {
    let prepared = prepare(test)?;
    let made = matches!(prepared.file.specimen, rockdem_io::test_file::SpecimenSource::Genesis { .. });
    let pool = rockdem::pool::pool(threads).py_err()?.1;
    let options = Options { check_rate, vtk_every };
    let finished = supervise(py, progress, |updates| {
        let mut relay = Relay { updates, last: None };
        pool.install(|| test_run::run(prepared, out.as_deref(), options, &mut relay))
    })?;
    let list = PyList::empty(py);
    for (job, ran) in finished.jobs.iter().zip(&finished.results) {
        let d = PyDict::new(py);
        d.set_item("summary", pythonize::pythonize(py, &ran.summary)?)?;
        d.set_item("history", columns(py, &history_csv(&ran.outcome.history).py_err()?).py_err()?)?;
        d.set_item("cracks", columns(py, &cracks_csv(&ran.outcome.cracks).py_err()?).py_err()?)?;
        let events = match &ran.outcome.acoustic {
            Some(c) => Some(columns(py, &events_csv::events_csv(&c.events).py_err()?).py_err()?),
            None => None,
        };
        d.set_item("events", events)?;
        d.set_item("dir", out.as_ref().map(|o| o.join(&job.dir)))?;
        list.append(d)?;
    }
    let mut warnings = if made { finished.specimen.report.warnings.clone() } else { Vec::new() };
    warnings.extend(finished.warnings());
    Ok((warnings, list))
}

/// The test file read as `rockdem run` reads it: from its path, or from a dict written out as
/// TOML and read by the same reader, its paths relative to the working folder.
fn prepare(test: &Bound<'_, PyAny>) -> PyResult<Prepared> {
    if test.is_instance_of::<PyDict>() {
        let table: toml::Table = pythonize::depythonize(test)
            .map_err(|e| anyhow::anyhow!("the test dict: {e}: expected the keys of a test file"))
            .py_err()?;
        let text = toml::to_string(&table).map_err(|e| anyhow::anyhow!("the test dict: {e}")).py_err()?;
        return test_run::prepare_text(&text, "the test dict", Path::new(".")).py_err();
    }
    test_run::prepare(&test.extract::<PathBuf>()?).py_err()
}
