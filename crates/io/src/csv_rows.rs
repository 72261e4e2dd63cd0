//! CSV files read back for the figures (`cracks.csv`, `events.csv`): columns found by name,
//! and every bad cell reported with its file, row and column.

use anyhow::{Context, anyhow};
use std::path::Path;

/// A whole CSV file with its header.
pub struct CsvRows {
    path: String,
    headers: csv::StringRecord,
    records: Vec<csv::StringRecord>,
}

/// One data row of a [`CsvRows`]; `row` is its 1-based line number in the file.
pub struct Row<'a> {
    file: &'a CsvRows,
    record: &'a csv::StringRecord,
    /// Line number in the file (the header is line 1).
    pub row: usize,
}

impl CsvRows {
    /// Reads `path` whole.
    pub fn read(path: &Path) -> anyhow::Result<Self> {
        let name = path.display().to_string();
        let mut reader = csv::Reader::from_path(path).with_context(|| format!("reading {name}"))?;
        let headers = reader.headers().with_context(|| format!("{name}: no header"))?.clone();
        let records = reader
            .records()
            .enumerate()
            .map(|(i, r)| r.with_context(|| format!("{name}: row {}", i + 2)))
            .collect::<anyhow::Result<_>>()?;
        Ok(CsvRows { path: name, headers, records })
    }

    /// Index of the column `name`.
    pub fn column(&self, name: &str) -> anyhow::Result<usize> {
        self.headers
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| anyhow!("{}: no column `{name}`", self.path))
    }

    /// The data rows in file order.
    pub fn rows(&self) -> impl Iterator<Item = Row<'_>> {
        self.records.iter().enumerate().map(|(i, record)| Row { file: self, record, row: i + 2 })
    }
}

impl Row<'_> {
    /// The trimmed text of column `k` ("" when the row is short).
    pub fn text(&self, k: usize) -> &str {
        self.record.get(k).unwrap_or("").trim()
    }

    /// Column `k` as a number.
    pub fn number(&self, k: usize) -> anyhow::Result<f64> {
        self.text(k).parse::<f64>().map_err(|_| self.bad(k, "is not a number"))
    }

    /// The error for column `k`, whose text `what` (e.g. "is not tension or shear").
    pub fn bad(&self, k: usize, what: &str) -> anyhow::Error {
        let column = self.file.headers.get(k).unwrap_or("?");
        anyhow!("{}: row {}, column `{column}`: `{}` {what}", self.file.path, self.row, self.text(k))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_and_errors_name_the_file_row_and_column() {
        let path = std::env::temp_dir().join(format!("rockdem-csv-rows-{}.csv", std::process::id()));
        std::fs::write(&path, "x_m,mode\n0.5, shear \nabc,tension\n").unwrap();
        let file = CsvRows::read(&path).unwrap();
        let (x, mode) = (file.column("x_m").unwrap(), file.column("mode").unwrap());
        let rows: Vec<Row> = file.rows().collect();
        assert_eq!((rows[0].row, rows[0].number(x).unwrap(), rows[0].text(mode)), (2, 0.5, "shear"));
        let e = rows[1].number(x).unwrap_err().to_string();
        assert!(e.ends_with("csv: row 3, column `x_m`: `abc` is not a number"), "{e}");
        assert!(e.starts_with(&path.display().to_string()), "{e}");
        let e = file.column("y_m").unwrap_err().to_string();
        assert!(e.ends_with("no column `y_m`"), "{e}");
        std::fs::remove_file(&path).unwrap();
    }
}
