//! Crack initiation (CI) and crack
//! damage (CD) from a cumulative crack or AE-hit count against stress (or strain,
//! displacement, time), with [`rockdem_analysis::count_thresholds`]: a BIC-selected
//! continuous piecewise-linear fit of the count up to the peak stress, thresholds read from
//! its slope sequence (transient bursts rejected) and moving-block bootstrap intervals.
//! `to_json` gives the `CountThresholds` of the analysis (SI)
//! with a few keys naming the file and columns (docs/outputs.md).
//!
//! Units: the stress column is read in its bracketed unit, else in `--units`, else in Pa; the
//! count is a plain number. The abscissa (`--x`, default the stress column) is read in its
//! bracketed unit, which may be a pressure, a length, a time or a plain number (`[-]`, `[%]`);
//! a bare name is SI, its kind guessed from the suffix only to label it (`_pa` pressure, `_m`
//! length, `_s` time, else a plain number), so the `history.csv` of `rockdem run` needs no
//! option. Pressures print in MPa and bare lengths in mm.

use crate::format::sig;
use crate::table::{self, Column, Table, TableError, UnitSource};
use crate::units::Kind;
use anyhow::anyhow;
use rockdem_analysis::count_thresholds::{self, AnalysisError, CountOptions, CountThresholds};
use serde_json::{Value, json};
use std::path::{Path, PathBuf};

/// The abscissa as read: its column, its kind and how to print it.
#[derive(Clone, Debug)]
pub struct Abscissa {
    /// The column, SI.
    pub column: Column,
    /// What it measures.
    pub kind: Kind,
    /// Whether it is the stress column itself.
    pub is_stress: bool,
}

impl Abscissa {
    /// SI value of one printed unit, and the unit's label (MPa for pressures).
    pub fn display(&self) -> (f64, String) {
        match (&self.column.unit, self.kind) {
            (_, Kind::Pressure) => (1e6, "MPa".into()),
            (UnitSource::Bracket(u) | UnitSource::Default(u), _) => (self.column.scale, u.clone()),
            (UnitSource::Si, Kind::Length) => (1e-3, "mm".into()),
            (UnitSource::Si, Kind::Time) => (1.0, "s".into()),
            (UnitSource::Si, _) => (1.0, String::new()),
        }
    }

    /// `v` (SI) in the printed unit, with the unit.
    pub fn show(&self, v: f64) -> String {
        let (scale, label) = self.display();
        if label.is_empty() { sig(v / scale) } else { format!("{} {label}", sig(v / scale)) }
    }
}

/// Everything the command found.
#[derive(Clone, Debug)]
pub struct Thresholds {
    /// The count column.
    pub count: Column,
    /// The stress column, SI.
    pub stress: Column,
    /// The abscissa.
    pub x: Abscissa,
    /// The analysis.
    pub result: CountThresholds,
    /// Row (line of the file) of the peak stress.
    pub peak_row: u64,
}

/// The kind a bare column name suggests by its suffix.
fn bare_kind(name: &str) -> Kind {
    let lower = name.to_ascii_lowercase();
    if lower.ends_with("_pa") {
        Kind::Pressure
    } else if lower.ends_with("_m") {
        Kind::Length
    } else if lower.ends_with("_s") {
        Kind::Time
    } else {
        Kind::Dimensionless
    }
}

/// Reads the abscissa: a bracketed unit of any kind the command accepts, else SI.
fn read_abscissa(table: &Table, name: &str) -> Result<Abscissa, TableError> {
    let header = &table.headers()[table.index_of(name)?];
    if header.unit.is_none() {
        let column = table.column(name, Kind::Dimensionless, None)?;
        let kind = bare_kind(&column.name);
        return Ok(Abscissa { column, kind, is_stress: false });
    }
    let kinds = [Kind::Pressure, Kind::Length, Kind::Time, Kind::Dimensionless];
    for kind in kinds {
        match table.column(name, kind, None) {
            Ok(column) => return Ok(Abscissa { column, kind, is_stress: false }),
            // A problem in a cell (it has a row) is the same whatever the kind.
            Err(e) if e.row.is_some() => return Err(e),
            Err(_) => {}
        }
    }
    let unit = header.unit.clone().unwrap_or_default();
    Err(TableError {
        file: table.file().to_path_buf(),
        row: None,
        column: Some(header.name.clone()),
        message: format!(
            "unit [{unit}]: expected a pressure (Pa, kPa, MPa, GPa), a length (m, mm, µm), a time (s, ms) \
             or a plain number ([-], [%])"
        ),
    })
}

/// `col` up to and including its `end`-th value.
fn head(col: &Column, end: usize) -> Column {
    let mut c = col.clone();
    c.values.truncate(end + 1);
    c.rows.truncate(end + 1);
    c
}

/// What to read and how to fit it: the options of `rockdem thresholds` and of a study's
/// laboratory record.
#[derive(Clone, Debug)]
pub struct Request {
    /// CSV file of one test.
    pub file: PathBuf,
    /// Column of the cumulative crack (or AE-hit) count.
    pub count: String,
    /// Column of the stress that locates the peak.
    pub stress: String,
    /// Column of the abscissa (default: the stress column).
    pub x: Option<String>,
    /// Unit of a stress column without a [unit] (default Pa).
    pub units: Option<String>,
    /// Largest number of segments BIC may choose (1 to 6).
    pub max_segments: usize,
    /// Seed of the bootstrap (default: the analysis's).
    pub seed: Option<u64>,
}

/// Reads the file and finds the thresholds.
pub fn read(req: &Request) -> anyhow::Result<Thresholds> {
    table::pressure_units(req.units.as_deref())?;
    let table = Table::read(&req.file)?;
    let count = table.column(&req.count, Kind::Dimensionless, None)?;
    let stress = table.column(&req.stress, Kind::Pressure, req.units.as_deref())?;
    let x = match &req.x {
        Some(name) if table.index_of(name)? != table.index_of(&req.stress)? => read_abscissa(&table, name)?,
        _ => Abscissa { column: stress.clone(), kind: Kind::Pressure, is_stress: true },
    };
    analyse(count, stress, x, req.max_segments, req.seed)
}

/// Finds the thresholds of columns however they were read (a file, or arrays from Python),
/// after checking them in their own words (row and column, not index).
pub fn analyse(
    count: Column,
    stress: Column,
    x: Abscissa,
    max_segments: usize,
    seed: Option<u64>,
) -> anyhow::Result<Thresholds> {
    if !(1..=6).contains(&max_segments) {
        anyhow::bail!("--max-segments {max_segments}: expected 1 to 6");
    }
    if count.values.len() != stress.values.len() || x.column.values.len() != stress.values.len() {
        anyhow::bail!(
            "{}: the count, stress and abscissa have {}, {} and {} values: expected one of each per record",
            stress.file.display(),
            count.values.len(),
            stress.values.len(),
            x.column.values.len()
        );
    }
    if stress.values.is_empty() {
        anyhow::bail!("{}: no records", stress.file.display());
    }
    let s = &stress.values;
    let peak = (0..s.len()).fold(0, |b, i| if s[i] > s[b] { i } else { b });
    let peak_row = stress.rows[peak];
    let up_to_peak = |e: TableError, hint: &str| anyhow!("{e} before the peak stress (row {peak_row}){hint}");
    let hint = if x.is_stress {
        "; the stress is the abscissa, pass --x with a strain, displacement or time column"
    } else {
        ""
    };
    table::require_non_decreasing(&head(&x.column, peak)).map_err(|e| up_to_peak(e, hint))?;
    let c = &count.values;
    if let Some(i) = (1..=peak).find(|&i| c[i] < c[i - 1]) {
        let e = count.error_at(
            i,
            format!(
                "{} is below {} on row {}: a cumulative count must not decrease",
                c[i],
                c[i - 1],
                count.rows[i - 1]
            ),
        );
        return Err(up_to_peak(e, ""));
    }

    let mut options = CountOptions { max_segments, ..CountOptions::default() };
    if let Some(seed) = seed {
        options.seed = seed;
    }
    let result = count_thresholds::count_thresholds(&x.column.values, c, s, &options)
        .map_err(|e| explain(&e, &x, &count, peak_row))?;
    Ok(Thresholds { count, stress, x, result, peak_row })
}

/// An analysis error in the words of the file.
fn explain(e: &AnalysisError, x: &Abscissa, count: &Column, peak_row: u64) -> anyhow::Error {
    let file = x.column.file.display();
    match *e {
        AnalysisError::TooFewPoints { got, need } => anyhow!(
            "{file}: only {got} rows up to the peak stress (row {peak_row}); the segmented fit needs at least \
             {need}"
        ),
        AnalysisError::NoSpread { .. } => anyhow!(
            "{file}: column `{}`: every row up to the peak stress (row {peak_row}) has the same value, so no \
             count rate can be fitted",
            x.column.name
        ),
        AnalysisError::AbscissaNotMonotone { index, .. } => anyhow!(x.column.error_at(index, e.to_string())),
        AnalysisError::CountDecreasing { index, .. } => anyhow!(count.error_at(index, e.to_string())),
        _ => anyhow!("{file}: {e}"),
    }
}

fn column_json(c: &Column, bare: &str) -> Value {
    let unit = match &c.unit {
        UnitSource::Bracket(u) | UnitSource::Default(u) => u.as_str(),
        UnitSource::Si => bare,
    };
    json!({ "name": c.name, "unit": unit })
}

/// The `CountThresholds` of the analysis (SI) with the file, the columns and the peak row.
pub fn to_json(file: &Path, t: &Thresholds) -> anyhow::Result<Value> {
    let mut v = serde_json::to_value(&t.result)?;
    let bare = match t.x.kind {
        Kind::Pressure => "Pa",
        Kind::Length => "m",
        Kind::Time => "s",
        _ => "",
    };
    if let Value::Object(map) = &mut v {
        map.insert("file".into(), json!(file.display().to_string()));
        map.insert("count_column".into(), column_json(&t.count, ""));
        map.insert("stress_column".into(), column_json(&t.stress, "Pa"));
        map.insert("x_column".into(), column_json(&t.x.column, bare));
        map.insert("x_kind".into(), json!(kind_name(t.x.kind)));
        map.insert("peak_row".into(), json!(t.peak_row));
    }
    Ok(v)
}

fn kind_name(k: Kind) -> &'static str {
    match k {
        Kind::Pressure => "pressure",
        Kind::Length => "length",
        Kind::Time => "time",
        _ => "dimensionless",
    }
}
