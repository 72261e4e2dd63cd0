//! `rockdem`: the command line of the virtual rock laboratory.

use clap::{Parser, Subcommand};
use rockdem::{bench, calibrate, envelope, genesis, replot, run, study, thresholds};

/// rockdem — a 2D bonded-particle virtual rock laboratory.
#[derive(Parser)]
#[command(version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Measure stepping speed on a dense packing of discs compressed between two platens.
    Bench(bench::BenchArgs),
    /// Calibrate micro-parameters against laboratory targets (docs/calibration.md): staged
    /// start, joint refinement, a resumable journal, the calibrated material and a report.
    Calibrate(calibrate::CalibrateArgs),
    /// Make a bonded specimen of a material in a shape, and report how it came out.
    Genesis(genesis::GenesisArgs),
    /// Run a laboratory test described in a test file (docs/test-file.md) and write its
    /// summary, history, cracks and final state to an output folder.
    Run(run::RunArgs),
    /// Fit strength envelopes (Mohr-Coulomb, Hoek-Brown, equivalent Mohr-Coulomb) to the
    /// peak strengths of a triaxial series in a CSV file (docs/outputs.md).
    Envelope(envelope::EnvelopeArgs),
    /// Find crack initiation (CI) and crack damage (CD) from a cumulative crack count against
    /// stress (or strain, displacement, time) in a CSV file (docs/outputs.md).
    Thresholds(thresholds::ThresholdsArgs),
    /// Run a whole crack-threshold study over many specimen seeds (docs/study.md): the UCS,
    /// Brazilian, biaxial series and direct shear of every seed, resumably and in parallel,
    /// then the tables against the laboratory, the thresholds with their seed spread, the
    /// figures and one report.
    Study(study::StudyArgs),
    /// Redraw every figure of a `rockdem run` output folder from its files, and write its
    /// report.html (one self-contained page) again.
    Plot(replot::PlotArgs),
}

fn main() -> anyhow::Result<()> {
    match Cli::parse().command {
        Command::Bench(args) => bench::run(&args),
        Command::Calibrate(args) => calibrate::run(&args),
        Command::Genesis(args) => genesis::run(&args),
        Command::Run(args) => run::run(&args),
        Command::Envelope(args) => envelope::run(&args),
        Command::Thresholds(args) => thresholds::run(&args),
        Command::Study(args) => study::run(&args),
        Command::Plot(args) => replot::run(&args),
    }
}
