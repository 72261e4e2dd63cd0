//! `rockdem thresholds FILE.csv --count COL --stress COL`: crack initiation (CI) and crack
//! damage (CD) from a cumulative crack or AE-hit count against stress (or strain,
//! displacement, time), with [`rockdem_analysis::count_thresholds`]: a BIC-selected
//! continuous piecewise-linear fit of the count up to the peak stress, thresholds read from
//! its slope sequence (transient bursts rejected) and moving-block bootstrap intervals.
//! Stresses are printed in MPa; `--json` prints the `CountThresholds` of the analysis (SI)
//! with a few keys naming the file and columns, documented in docs/outputs.md.
//!
//! Units: the stress column is read in its bracketed unit, else in `--units`, else in Pa; the
//! count is a plain number. The abscissa (`--x`, default the stress column) is read in its
//! bracketed unit, which may be a pressure, a length, a time or a plain number (`[-]`, `[%]`);
//! a bare name is SI, its kind guessed from the suffix only to label it (`_pa` pressure, `_m`
//! length, `_s` time, else a plain number), so the `history.csv` of `rockdem run` needs no
//! option. Pressures print in MPa and bare lengths in mm.

use crate::envelope::sig;
use crate::table::{self, Column, Table, TableError, UnitSource};
use crate::units::{self, Kind};
use anyhow::anyhow;
use clap::Args;
use rockdem_analysis::count_thresholds::{self, AnalysisError, CountOptions, CountThresholds, Threshold};
use serde_json::{Value, json};
use std::fmt::Write as _;
use std::path::PathBuf;

/// Options of `rockdem thresholds`.
#[derive(Args, Debug)]
pub struct ThresholdsArgs {
    /// CSV file of one test: a header row, then one record per row (e.g. a history.csv).
    pub file: PathBuf,
    /// Column of the cumulative crack (or AE-hit) count.
    #[arg(long)]
    pub count: String,
    /// Column of the stress (axial, deviator or shear) that locates the peak.
    #[arg(long)]
    pub stress: String,
    /// Column of the abscissa the count is fitted against (strain, displacement, time).
    /// Default: the stress column.
    #[arg(long)]
    pub x: Option<String>,
    /// Unit of the stress column when its name carries no [unit] (e.g. MPa). Default: Pa (SI).
    #[arg(long)]
    pub units: Option<String>,
    /// Largest number of segments BIC may choose (1 to 6).
    #[arg(long, default_value_t = 6)]
    pub max_segments: usize,
    /// Seed of the bootstrap: the same seed gives the same intervals.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Print the results as JSON (keys in docs/outputs.md) instead of a table.
    #[arg(long)]
    pub json: bool,
}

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
    fn display(&self) -> (f64, String) {
        match (&self.column.unit, self.kind) {
            (_, Kind::Pressure) => (1e6, "MPa".into()),
            (UnitSource::Bracket(u) | UnitSource::Default(u), _) => (self.column.scale, u.clone()),
            (UnitSource::Si, Kind::Length) => (1e-3, "mm".into()),
            (UnitSource::Si, Kind::Time) => (1.0, "s".into()),
            (UnitSource::Si, _) => (1.0, String::new()),
        }
    }

    /// `v` (SI) in the printed unit, with the unit.
    fn show(&self, v: f64) -> String {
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

/// Runs the command.
pub fn run(args: &ThresholdsArgs) -> anyhow::Result<()> {
    let t = compute(args)?;
    if args.json {
        crate::stdout::print(&format!("{}\n", serde_json::to_string_pretty(&to_json(args, &t)?)?))?;
    } else {
        crate::stdout::print(&format_table(args, &t))?;
    }
    Ok(())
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

/// Reads the file and finds the thresholds.
pub fn compute(args: &ThresholdsArgs) -> anyhow::Result<Thresholds> {
    if let Some(u) = &args.units {
        units::parse(&format!("1 {u}"), Kind::Pressure)
            .map_err(|e| anyhow!("--units {u}: {}", e.expectation()))?;
    }
    if !(1..=6).contains(&args.max_segments) {
        anyhow::bail!("--max-segments {}: expected 1 to 6", args.max_segments);
    }
    let table = Table::read(&args.file)?;
    let count = table.column(&args.count, Kind::Dimensionless, None)?;
    let stress = table.column(&args.stress, Kind::Pressure, args.units.as_deref())?;
    let x = match &args.x {
        Some(name) if table.index_of(name)? != table.index_of(&args.stress)? => read_abscissa(&table, name)?,
        _ => Abscissa { column: stress.clone(), kind: Kind::Pressure, is_stress: true },
    };

    // The analysis's own checks, in the words of the file (row and column, not index).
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

    let mut options = CountOptions { max_segments: args.max_segments, ..CountOptions::default() };
    if let Some(seed) = args.seed {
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

fn mpa(v: f64) -> f64 {
    v / 1e6 + 0.0
}

fn read_as(c: &Column, bare: &str) -> String {
    match &c.unit {
        UnitSource::Bracket(u) => format!("`{}` in {u}", c.name),
        UnitSource::Default(u) => format!("`{}` in {u} (--units)", c.name),
        UnitSource::Si => format!("`{}` {bare}", c.name),
    }
}

/// The results as a table for the terminal.
pub fn format_table(args: &ThresholdsArgs, t: &Thresholds) -> String {
    let r = &t.result;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "crack thresholds of {}: {} of {} rows up to the peak stress {} MPa (row {})",
        args.file.display(),
        r.peak_index + 1,
        t.stress.values.len(),
        sig(mpa(r.peak_stress)),
        t.peak_row
    );
    let abscissa = if t.x.is_stress {
        "the stress".to_string()
    } else {
        let bare = match t.x.kind {
            Kind::Length => "in m (SI)",
            Kind::Time => "in s (SI)",
            Kind::Pressure => "in Pa (SI)",
            _ => "as a plain number",
        };
        read_as(&t.x.column, bare)
    };
    let _ = writeln!(
        s,
        "  count `{}`, stress {}, abscissa {abscissa}",
        t.count.name,
        read_as(&t.stress, "in Pa")
    );

    let fit = &r.fit;
    let (xs, xl) = t.x.display();
    let per = if xl.is_empty() { String::new() } else { format!(" per {xl}") };
    let _ = writeln!(
        s,
        "\nsegmented fit of the count up to the peak: {} segment(s) chosen by BIC (at most {}), R² {:.4}",
        fit.segments(),
        args.max_segments,
        fit.r_squared()
    );
    let breaks: Vec<String> = fit.breakpoints.iter().map(|&b| t.x.show(b)).collect();
    // Rounding-level slopes (an exactly flat count) print as 0.
    let top = fit.slopes.iter().fold(0.0f64, |a, &v| a.max(v.abs()));
    let rate = |v: f64| if v.abs() <= 1e-9 * top { "0".to_string() } else { sig(v * xs) };
    let slopes: Vec<String> = fit.slopes.iter().map(|&v| rate(v)).collect();
    let _ =
        writeln!(s, "  breakpoints  {}", if breaks.is_empty() { "none".into() } else { breaks.join(", ") });
    let _ = writeln!(s, "  slopes       {} (count{per})", slopes.join(", "));

    let row = |s: &mut String, name: &str, th: &Option<Threshold>| {
        let Some(th) = th else {
            let _ = writeln!(s, "\n{name}: not found");
            return;
        };
        let _ = writeln!(s, "\n{name}");
        let _ = writeln!(s, "  {:<22}{} MPa", "stress", sig(mpa(th.stress)));
        let _ = writeln!(s, "  {:<22}{}%", "of peak stress", sig(th.percent_of_peak));
        if !t.x.is_stress {
            let _ = writeln!(s, "  {:<22}{}", "abscissa", t.x.show(th.abscissa));
        }
        let (lo, hi) = th.stress_interval;
        let _ = writeln!(s, "  {:<22}{} to {} MPa", "95% bootstrap, stress", sig(mpa(lo)), sig(mpa(hi)));
        if !t.x.is_stress {
            let (lo, hi) = th.interval;
            let _ = writeln!(s, "  {:<22}{} to {}", "95% bootstrap, x", t.x.show(lo), t.x.show(hi));
        }
    };
    row(&mut s, "crack initiation CI", &r.ci);
    row(&mut s, "crack damage CD", &r.cd);

    if !r.rejected_bursts.is_empty() {
        let _ = writeln!(s, "\nrejected as transient bursts (the rate rose, then fell back):");
        for b in &r.rejected_bursts {
            let _ = writeln!(
                s,
                "  {} to {}: rate {} after {}, then {}",
                t.x.show(b.start),
                t.x.show(b.end),
                rate(b.slope),
                rate(b.slope_before),
                rate(b.slope_after)
            );
        }
    }
    if !r.why_not.is_empty() {
        let _ = writeln!(s, "\nwhy a threshold is missing:");
        for w in &r.why_not {
            let _ = writeln!(s, "  {w}");
        }
    }
    s
}

fn column_json(c: &Column, bare: &str) -> Value {
    let unit = match &c.unit {
        UnitSource::Bracket(u) | UnitSource::Default(u) => u.as_str(),
        UnitSource::Si => bare,
    };
    json!({ "name": c.name, "unit": unit })
}

/// The `CountThresholds` of the analysis (SI) with the file, the columns and the peak row.
pub fn to_json(args: &ThresholdsArgs, t: &Thresholds) -> anyhow::Result<Value> {
    let mut v = serde_json::to_value(&t.result)?;
    let bare = match t.x.kind {
        Kind::Pressure => "Pa",
        Kind::Length => "m",
        Kind::Time => "s",
        _ => "",
    };
    if let Value::Object(map) = &mut v {
        map.insert("file".into(), json!(args.file.display().to_string()));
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
