//! `rockdem plot DIR`: redraws every figure of a finished `rockdem run` from the files in its
//! folder and writes `report.html` again ([`rockdem_io::replot`]).

use rockdem_io::replot::plot;
use std::path::PathBuf;

/// Arguments of `rockdem plot`.
#[derive(clap::Args, Debug)]
pub struct PlotArgs {
    /// Output folder of a `rockdem run` (with `history.csv` and `summary.json`, or the
    /// `envelope.csv` of a biaxial series).
    pub dir: PathBuf,
}

/// Runs `rockdem plot`: the figures again, then the report.
pub fn run(args: &PlotArgs) -> anyhow::Result<()> {
    let report = plot(&args.dir)?;
    println!("redrew the figures in {} and wrote {}", args.dir.display(), report.display());
    Ok(())
}
