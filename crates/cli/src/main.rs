//! `rockdem`: the command line of the virtual rock laboratory.

use clap::{Parser, Subcommand};
use rockdem::{bench, calibrate, envelope, genesis, replot, run, study, sweep, thresholds};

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
    /// Sweep material and test parameters over a grid or a Latin hypercube with several seeds
    /// per point (docs/sweep.md): every test resumably, in parallel or over MPI ranks, then
    /// results.csv, points.csv, a figure per output and parameter, and one report.
    Sweep(sweep::SweepArgs),
    /// Redraw every figure of a `rockdem run` output folder from its files, and write its
    /// report.html (one self-contained page) again.
    Plot(replot::PlotArgs),
}

impl Command {
    /// The `--threads` of a command that farms tests, which the serving MPI ranks take too.
    #[cfg_attr(not(feature = "mpi"), allow(dead_code))]
    fn farm_threads(&self) -> Option<usize> {
        match self {
            Command::Calibrate(a) => a.runs.threads,
            Command::Study(a) => a.runs.threads,
            Command::Sweep(a) => a.runs.threads,
            _ => None,
        }
    }
}

fn main() -> anyhow::Result<()> {
    rockdem_lab::memory::return_freed_memory();
    let command = Cli::parse().command;
    #[cfg(feature = "mpi")]
    if rockdem::farm::mpi::launched() {
        // Every rank parses the same command line; rank 0 runs it and the others serve its
        // tasks until it is done (docs/farm.md).
        let _universe = rockdem::farm::mpi::initialize()?;
        let result = match rockdem::farm::mpi::rank() {
            0 => dispatch(command),
            _ => rockdem::farm::mpi::serve(command.farm_threads()),
        };
        // A failed rank may leave others waiting on it: end the whole job, with the message.
        if let Err(e) = &result {
            rockdem::farm::mpi::abort(e);
        }
        rockdem::farm::mpi::stop_serving();
        return result;
    }
    dispatch(command)
}

fn dispatch(command: Command) -> anyhow::Result<()> {
    match command {
        Command::Bench(args) => bench::run(&args),
        Command::Calibrate(args) => calibrate::run(&args),
        Command::Genesis(args) => genesis::run(&args),
        Command::Run(args) => run::run(&args),
        Command::Envelope(args) => envelope::run(&args),
        Command::Thresholds(args) => thresholds::run(&args),
        Command::Study(args) => study::run(&args),
        Command::Sweep(args) => sweep::run(&args),
        Command::Plot(args) => replot::run(&args),
    }
}
