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

use anyhow::Context;
use clap::Args;
use rockdem_analysis::count_thresholds::Threshold;
use rockdem_io::format::sig;
use rockdem_io::table::{Column, UnitSource};
use rockdem_io::thresholds::{self, Request, Thresholds};
use rockdem_io::units::Kind;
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

/// Runs the command.
pub fn run(args: &ThresholdsArgs) -> anyhow::Result<()> {
    let t = thresholds::read(&args.request())?;
    if args.json {
        let json = thresholds::to_json(&args.file, &t).context("the thresholds as JSON")?;
        crate::stdout::print(&format!("{}\n", serde_json::to_string_pretty(&json)?))?;
    } else {
        crate::stdout::print(&format_table(args, &t))?;
    }
    Ok(())
}

impl ThresholdsArgs {
    /// What to read and fit.
    pub fn request(&self) -> Request {
        Request {
            file: self.file.clone(),
            count: self.count.clone(),
            stress: self.stress.clone(),
            x: self.x.clone(),
            units: self.units.clone(),
            max_segments: self.max_segments,
            seed: self.seed,
        }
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
