//! `rockdem`: the command line of the virtual rock laboratory.

mod bench;

use clap::{Parser, Subcommand};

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
}

fn main() -> anyhow::Result<()> {
    match Cli::parse().command {
        Command::Bench(args) => bench::run(&args),
    }
}
