//! The CSV tables a test writes (`history.csv`, `cracks.csv`, `events.csv`) as Python dicts
//! of columns: numeric columns as numpy arrays, text columns as lists. They are made from the
//! very bytes the command line writes, so the arrays and the files cannot disagree.

use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// `csv` (a header row, then records) as a dict of columns, in file order.
pub fn columns<'py>(py: Python<'py>, csv: &[u8]) -> anyhow::Result<Bound<'py, PyDict>> {
    let mut reader = csv::Reader::from_reader(csv);
    let names: Vec<String> = reader.headers()?.iter().map(str::to_string).collect();
    let mut cells: Vec<Vec<String>> = vec![Vec::new(); names.len()];
    for record in reader.records() {
        for (column, cell) in cells.iter_mut().zip(record?.iter()) {
            column.push(cell.to_string());
        }
    }
    let dict = PyDict::new(py);
    for (name, column) in names.iter().zip(cells) {
        let numbers: Option<Vec<f64>> = column.iter().map(|c| c.parse::<f64>().ok()).collect();
        match numbers {
            Some(v) => dict.set_item(name, v.into_pyarray(py))?,
            None => dict.set_item(name, column)?,
        }
    }
    Ok(dict)
}
