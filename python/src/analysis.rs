//! `rockdem.thresholds` and `rockdem.envelope` on arrays: the analyses of `rockdem thresholds`
//! and `rockdem envelope`, with their checks, messages and JSON, on columns made from the
//! arrays instead of read from a CSV file.

use crate::errors::IntoPy;
use numpy::PyReadonlyArray1;
use pyo3::prelude::*;
use rockdem_io::table::{Column, UnitSource};
use rockdem_io::thresholds::Abscissa;
use rockdem_io::units::Kind;
use std::path::{Path, PathBuf};

/// What the arrays are called in messages, where a file's name would be.
const ORIGIN: &str = "the arrays";

/// An array as an SI column named `name`; its "rows" are the array indices.
fn column(name: &str, values: PyReadonlyArray1<'_, f64>) -> Column {
    let values = values.as_array().to_vec();
    Column {
        file: PathBuf::from(ORIGIN),
        name: name.to_string(),
        unit: UnitSource::Si,
        scale: 1.0,
        rows: (0..values.len() as u64).collect(),
        values,
    }
}

/// Crack initiation and crack damage from a cumulative crack (or AE-hit) count against the
/// stress (Pa) and, when given, an abscissa (strain, displacement or time, in SI): the JSON
/// of `rockdem thresholds --json` as a dict.
#[pyfunction]
#[pyo3(signature = (count, stress, x = None, max_segments = 6, seed = None))]
pub fn thresholds<'py>(
    py: Python<'py>,
    count: PyReadonlyArray1<'py, f64>,
    stress: PyReadonlyArray1<'py, f64>,
    x: Option<PyReadonlyArray1<'py, f64>>,
    max_segments: usize,
    seed: Option<u64>,
) -> PyResult<Bound<'py, PyAny>> {
    let count = column("count", count);
    let stress = column("stress", stress);
    let x = match x {
        Some(x) => Abscissa { column: column("x", x), kind: Kind::Dimensionless, is_stress: false },
        None => Abscissa { column: stress.clone(), kind: Kind::Pressure, is_stress: true },
    };
    let found =
        py.detach(|| rockdem_io::thresholds::analyse(count, stress, x, max_segments, seed)).py_err()?;
    let json = rockdem_io::thresholds::to_json(Path::new(ORIGIN), &found).py_err()?;
    Ok(pythonize::pythonize(py, &json)?)
}

/// Mohr-Coulomb, Hoek-Brown and the equivalent Mohr-Coulomb up to `sigma3_max` (Pa; default
/// σci/4) fitted to peak strengths σ1 at confinements σ3 (Pa): the JSON of
/// `rockdem envelope --json` as a dict, with the warnings under `warnings`.
#[pyfunction]
#[pyo3(signature = (sigma3, sigma1, sigma3_max = None))]
pub fn envelope<'py>(
    py: Python<'py>,
    sigma3: PyReadonlyArray1<'py, f64>,
    sigma1: PyReadonlyArray1<'py, f64>,
    sigma3_max: Option<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    let (s3, s1) = (column("sigma3", sigma3), column("sigma1", sigma1));
    let (env, warnings) = rockdem_io::envelope::fit(s3, s1, sigma3_max).py_err()?;
    let mut json = rockdem_io::envelope::to_json(Path::new(ORIGIN), &env);
    json["warnings"] = serde_json::json!(warnings);
    Ok(pythonize::pythonize(py, &json)?)
}
