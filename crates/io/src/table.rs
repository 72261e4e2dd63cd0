//! Tables of numbers from CSV files: laboratory results and rockdem's own outputs.
//!
//! The first row is the header. A column name may carry its unit in brackets,
//! `shear stress [MPa]`, read with [`crate::units`]; a name without brackets (`sigma3_mpa`,
//! `sigma3_pa`) has no unit the reader trusts, so its values are SI unless the caller gives a
//! default unit (the command line's `--units`). Values are converted to SI when a column is
//! asked for, with the kind of quantity the caller expects, so a label column or an unused
//! column never stops a file from being read.
//!
//! Every error names the file and, where it has them, the row and the column. Rows are
//! lines of the file, counted from 1 with the header as row 1, as an editor shows them.
//! Blank lines and lines starting with `#` are skipped; cells are trimmed.

use crate::units::{self, Kind};
use std::fmt;
use std::path::{Path, PathBuf};

/// A problem with a table, with where it is.
#[derive(Clone, Debug, PartialEq)]
pub struct TableError {
    /// The file.
    pub file: PathBuf,
    /// The row (line of the file, the header is row 1), when the problem is in one.
    pub row: Option<u64>,
    /// The column name as written in the header, when the problem is in one.
    pub column: Option<String>,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for TableError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file.display())?;
        match (self.row, &self.column) {
            (Some(r), Some(c)) => write!(f, ": row {r}, column `{c}`")?,
            (Some(r), None) => write!(f, ": row {r}")?,
            (None, Some(c)) => write!(f, ": column `{c}`")?,
            (None, None) => {}
        }
        write!(f, ": {}", self.message)
    }
}

impl std::error::Error for TableError {}

/// One column of the header: the name as written, the name without its unit, and the unit.
#[derive(Clone, Debug, PartialEq)]
pub struct Header {
    /// The name as written (trimmed), e.g. `shear stress [MPa]`.
    pub name: String,
    /// The name without the bracketed unit, e.g. `shear stress`.
    pub key: String,
    /// The unit in brackets, e.g. `MPa`, if there is one.
    pub unit: Option<String>,
}

impl Header {
    /// Splits `name [unit]` into the name and the unit.
    pub fn parse(name: &str) -> Header {
        let name = name.trim().trim_start_matches('\u{feff}').trim().to_string();
        if let Some(inner) = name.strip_suffix(']')
            && let Some(open) = inner.rfind('[')
        {
            let key = inner[..open].trim().to_string();
            let unit = inner[open + 1..].trim().to_string();
            return Header { key, unit: Some(unit), name };
        }
        Header { key: name.clone(), unit: None, name }
    }
}

/// Where the unit of a column came from.
#[derive(Clone, Debug, PartialEq)]
pub enum UnitSource {
    /// From the brackets in the column name.
    Bracket(String),
    /// No brackets: the caller's default unit.
    Default(String),
    /// No brackets and no default: SI.
    Si,
}

/// The values of one column in SI units, with the rows they came from.
#[derive(Clone, Debug, PartialEq)]
pub struct Column {
    /// The file the column came from.
    pub file: PathBuf,
    /// The name as written in the header.
    pub name: String,
    /// Where its unit came from.
    pub unit: UnitSource,
    /// SI value of one of the column's units (1 for SI).
    pub scale: f64,
    /// The values, SI.
    pub values: Vec<f64>,
    /// The row (line of the file) of each value.
    pub rows: Vec<u64>,
}

impl Column {
    /// The unit the values were written in, for messages: `MPa`, or `SI`.
    pub fn unit_label(&self) -> &str {
        match &self.unit {
            UnitSource::Bracket(u) | UnitSource::Default(u) => u,
            UnitSource::Si => "SI",
        }
    }

    /// An error at the `i`-th value of this column.
    pub fn error_at(&self, i: usize, message: impl Into<String>) -> TableError {
        TableError {
            file: self.file.clone(),
            row: self.rows.get(i).copied(),
            column: Some(self.name.clone()),
            message: message.into(),
        }
    }
}

/// Checks that a column never decreases (an abscissa such as a strain or a time), naming
/// the first row where it does.
pub fn require_non_decreasing(col: &Column) -> Result<(), TableError> {
    for i in 1..col.values.len() {
        if col.values[i] < col.values[i - 1] {
            let (now, before) = (col.values[i] / col.scale, col.values[i - 1] / col.scale);
            return Err(col.error_at(
                i,
                format!("{now} is below {before} on row {}: the column must not decrease", col.rows[i - 1]),
            ));
        }
    }
    Ok(())
}

/// One data row: its line in the file and its cells (trimmed).
#[derive(Clone, Debug)]
struct Row {
    line: u64,
    cells: Vec<String>,
}

/// A CSV table: the header and the data rows as text, converted on request.
#[derive(Clone, Debug)]
pub struct Table {
    file: PathBuf,
    headers: Vec<Header>,
    rows: Vec<Row>,
}

/// Plain-number units a bracket may hold: `[-]`, `[1]`, `[]` and `[%]`.
fn dimensionless_scale(unit: &str) -> Option<f64> {
    match unit {
        "" | "-" | "1" => Some(1.0),
        "%" => Some(0.01),
        _ => None,
    }
}

/// SI value of one `unit` of `kind`, or why it is not one.
fn unit_scale(unit: &str, kind: Kind) -> Result<f64, String> {
    if let Some(scale) = dimensionless_scale(unit) {
        return if kind == Kind::Dimensionless {
            Ok(scale)
        } else {
            Err(format!("expected {}: `{unit}` is dimensionless", kind.expected()))
        };
    }
    units::parse(&format!("1 {unit}"), kind).map_err(|e| e.expectation())
}

/// Line (1-based) on which a record that ends at byte `end` (after its terminator) starts:
/// the line of its last byte less the line breaks inside its quoted cells.
fn start_line(bytes: &[u8], end: u64, record: &csv::ByteRecord) -> u64 {
    let mut body = &bytes[..(end as usize).min(bytes.len())];
    if let Some(rest) = body.strip_suffix(b"\n") {
        body = rest;
    }
    let last = 1 + body.iter().filter(|&&b| b == b'\n').count() as u64;
    let inside: usize = record.iter().map(|f| f.iter().filter(|&&b| b == b'\n').count()).sum();
    last - inside as u64
}

impl Table {
    /// Reads a CSV file.
    pub fn read(path: &Path) -> Result<Table, TableError> {
        let bytes = std::fs::read(path).map_err(|e| TableError {
            file: path.to_path_buf(),
            row: None,
            column: None,
            message: format!("cannot read the file: {e}"),
        })?;
        Table::parse(path, &bytes)
    }

    /// Reads CSV text; `file` names it in errors.
    pub fn parse(file: &Path, bytes: &[u8]) -> Result<Table, TableError> {
        let err = |row: Option<u64>, message: String| TableError {
            file: file.to_path_buf(),
            row,
            column: None,
            message,
        };
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(false)
            .flexible(true)
            .comment(Some(b'#'))
            .from_reader(bytes);
        // Each record with the line it starts on; the csv crate's own positions do not count
        // the comment and blank lines skipped before a record.
        let mut records = Vec::new();
        let mut record = csv::ByteRecord::new();
        loop {
            match reader.read_byte_record(&mut record) {
                Ok(true) => {}
                Ok(false) => break,
                Err(e) => return Err(err(e.position().map(|p| p.line()), e.to_string())),
            }
            let line = start_line(bytes, reader.position().byte(), &record);
            let mut cells = Vec::with_capacity(record.len());
            for field in &record {
                let text = std::str::from_utf8(field)
                    .map_err(|_| err(Some(line), "the text is not UTF-8".to_string()))?;
                cells.push(text.trim().to_string());
            }
            records.push(Row { line, cells });
        }
        let mut records = records.into_iter();
        let Some(header) = records.next().filter(|h| h.cells.iter().any(|c| !c.is_empty())) else {
            return Err(err(None, "the file is empty: expected a header row, then one row per test".into()));
        };
        let headers: Vec<Header> = header.cells.iter().map(|c| Header::parse(c)).collect();
        for (i, h) in headers.iter().enumerate() {
            if h.name.is_empty() {
                return Err(err(Some(header.line), format!("column {} of the header has no name", i + 1)));
            }
            if let Some(j) = headers[..i].iter().position(|o| o.key == h.key) {
                return Err(err(
                    Some(header.line),
                    format!("column `{}` appears twice (columns {} and {})", h.key, j + 1, i + 1),
                ));
            }
        }
        let rows: Vec<Row> = records.collect();
        if let Some(row) = rows.iter().find(|r| r.cells.len() != headers.len()) {
            let n = row.cells.len();
            let message =
                format!("{n} cell{}, but the header has {}", if n == 1 { "" } else { "s" }, headers.len());
            return Err(err(Some(row.line), message));
        }
        if rows.is_empty() {
            return Err(err(None, "no data rows under the header".into()));
        }
        Ok(Table { file: file.to_path_buf(), headers, rows })
    }

    /// The file the table came from.
    pub fn file(&self) -> &Path {
        &self.file
    }

    /// The columns of the header.
    pub fn headers(&self) -> &[Header] {
        &self.headers
    }

    /// Number of data rows.
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// Whether there are no data rows (never, for a table that was read).
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// The column names as written, for messages: `a, b [MPa], c`.
    pub fn names(&self) -> String {
        self.headers.iter().map(|h| h.name.as_str()).collect::<Vec<_>>().join(", ")
    }

    /// Index of the column called `name`: its name as written, or without its bracketed unit
    /// (`shear stress` finds `shear stress [MPa]`), or that ignoring case.
    pub fn index_of(&self, name: &str) -> Result<usize, TableError> {
        let want = Header::parse(name);
        let found = self
            .headers
            .iter()
            .position(|h| h.name == want.name)
            .or_else(|| self.headers.iter().position(|h| want.unit.is_none() && h.key == want.key))
            .or_else(|| {
                self.headers.iter().position(|h| {
                    h.name.eq_ignore_ascii_case(&want.name)
                        || (want.unit.is_none() && h.key.eq_ignore_ascii_case(&want.key))
                })
            });
        found.ok_or_else(|| TableError {
            file: self.file.clone(),
            row: None,
            column: None,
            message: format!("no column `{name}`; the columns are: {}", self.names()),
        })
    }

    /// The column called `name` as numbers of `kind`, in SI. A bracketed unit must be of
    /// `kind`; without one the values are in `default_unit` if given, else SI. Every cell must
    /// be a finite number.
    pub fn column(&self, name: &str, kind: Kind, default_unit: Option<&str>) -> Result<Column, TableError> {
        let i = self.index_of(name)?;
        let header = &self.headers[i];
        let col_err = |row: Option<u64>, message: String| TableError {
            file: self.file.clone(),
            row,
            column: Some(header.name.clone()),
            message,
        };
        let (unit, scale) = match (&header.unit, default_unit) {
            (Some(u), _) => {
                let scale = unit_scale(u, kind).map_err(|m| col_err(None, format!("unit [{u}]: {m}")))?;
                (UnitSource::Bracket(u.clone()), scale)
            }
            (None, Some(u)) => {
                let scale = unit_scale(u, kind).map_err(|m| {
                    col_err(None, format!("no [unit] in the name; the default unit {u}: {m}"))
                })?;
                (UnitSource::Default(u.to_string()), scale)
            }
            (None, None) => (UnitSource::Si, 1.0),
        };
        let mut values = Vec::with_capacity(self.rows.len());
        let mut rows = Vec::with_capacity(self.rows.len());
        for row in &self.rows {
            let cell = row.cells.get(i).map_or("", String::as_str);
            let value: f64 = match cell.parse() {
                Ok(v) => v,
                Err(_) if cell.is_empty() => {
                    return Err(col_err(Some(row.line), "the cell is empty; expected a number".into()));
                }
                Err(_) => return Err(col_err(Some(row.line), format!("`{cell}` is not a number"))),
            };
            if !value.is_finite() {
                return Err(col_err(Some(row.line), format!("`{cell}` is not a finite number")));
            }
            values.push(value * scale);
            rows.push(row.line);
        }
        Ok(Column { file: self.file.clone(), name: header.name.clone(), unit, scale, values, rows })
    }
}

/// SI value of one of the `--units` that stress columns without a `[unit]` are read in (1,
/// Pa, without it), checked to be a pressure.
pub fn pressure_units(units: Option<&str>) -> anyhow::Result<f64> {
    let Some(u) = units else { return Ok(1.0) };
    units::parse(&format!("1 {u}"), Kind::Pressure)
        .map_err(|e| anyhow::anyhow!("--units {u}: {}", e.expectation()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(text: &str) -> Result<Table, TableError> {
        Table::parse(Path::new("t.csv"), text.as_bytes())
    }

    #[test]
    fn bracket_units_are_read_and_converted_to_si() {
        let t = table("x [mm], shear stress [MPa], n\n1, 2.5, 3\n2, 3.5, 4\n").unwrap();
        let x = t.column("x", Kind::Length, None).unwrap();
        assert_eq!(x.values, [1e-3, 2e-3]);
        assert_eq!(x.unit, UnitSource::Bracket("mm".into()));
        let tau = t.column("shear stress [MPa]", Kind::Pressure, Some("kPa")).unwrap();
        assert_eq!(tau.values, [2.5e6, 3.5e6]);
        assert_eq!(tau.rows, [2, 3]);
        // No brackets: the default unit, else SI.
        assert_eq!(t.column("n", Kind::Pressure, Some("kPa")).unwrap().values, [3e3, 4e3]);
        assert_eq!(t.column("N", Kind::Pressure, None).unwrap().values, [3.0, 4.0]);
    }

    #[test]
    fn plain_number_units() {
        let t = table("strain [%],ratio [-]\n0.5,1\n").unwrap();
        assert_eq!(t.column("strain", Kind::Dimensionless, None).unwrap().values, [0.005]);
        assert_eq!(t.column("ratio", Kind::Dimensionless, None).unwrap().values, [1.0]);
        let e = t.column("ratio", Kind::Pressure, None).unwrap_err();
        assert!(e.message.contains("dimensionless"), "{e}");
    }

    #[test]
    fn errors_name_the_file_row_and_column() {
        let t = table("a,b [furlong],c\n1,2,3\n# a comment\n\n4,x,5\n6,,7\n").unwrap();
        let e = t.column("b", Kind::Length, None).unwrap_err();
        assert_eq!(
            e.to_string(),
            "t.csv: column `b [furlong]`: unit [furlong]: expected a length (m, mm, µm/um, cm): unknown unit `furlong`"
        );
        let t = table("a,b,c\n1,2,3\n# a comment\n\n4,x,5\n6,,7\n").unwrap();
        let e = t.column("b", Kind::Pressure, None).unwrap_err();
        assert_eq!(e.to_string(), "t.csv: row 5, column `b`: `x` is not a number");
        let e = t.column("zz", Kind::Pressure, None).unwrap_err();
        assert_eq!(e.to_string(), "t.csv: no column `zz`; the columns are: a, b, c");
        let e = table("a,b\n1,2\n3\n").unwrap_err();
        assert_eq!(e.to_string(), "t.csv: row 3: 1 cell, but the header has 2");
        // Lines are counted as an editor does: comments, blank lines and quoted line breaks.
        let t = table("# lab file\n\na,b\n\"x\ny\",1\n# note\n\n2,q\n3,4").unwrap();
        assert_eq!(t.column("b", Kind::Pressure, None).unwrap_err().row, Some(8));
        let t = table("a,b\n1,2\n3,z").unwrap();
        assert_eq!(t.column("b", Kind::Pressure, None).unwrap_err().row, Some(3));
        let t = table("a,b\r\n1,2\r\n3,z\r\n").unwrap();
        assert_eq!(t.column("b", Kind::Pressure, None).unwrap_err().row, Some(3));
        assert!(table("").unwrap_err().message.contains("empty"));
        assert!(table("a,b\n").unwrap_err().message.contains("no data rows"));
        assert!(table("a,a [MPa]\n1,2\n").unwrap_err().message.contains("appears twice"));
        let t = table("a,c\n1,inf\n").unwrap();
        assert!(t.column("c", Kind::Pressure, None).unwrap_err().message.contains("finite"));
    }

    #[test]
    fn a_decreasing_abscissa_is_named() {
        let t = table("t [ms],y\n1,0\n2,0\n1.5,0\n").unwrap();
        let c = t.column("t", Kind::Time, None).unwrap();
        let e = require_non_decreasing(&c).unwrap_err();
        assert_eq!(
            e.to_string(),
            "t.csv: row 4, column `t [ms]`: 1.5 is below 2 on row 3: the column must not decrease"
        );
        let ok = t.column("y", Kind::Dimensionless, None).unwrap();
        assert!(require_non_decreasing(&ok).is_ok());
    }
}
