//! `rockdem bench`: particle-steps per second of the stepping loop on the benchmark scene.

use anyhow::{Context, bail};
use clap::{Args, ValueEnum};
use rockdem_analysis::elastic::median;
use rockdem_lab::bench::{self, BenchScene};
use rockdem_lab::specimen::Specimen;
use serde::Serialize;
use std::path::PathBuf;
use std::time::Instant;

/// Contact law of the benchmark.
#[derive(Clone, Copy, Debug, ValueEnum, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum BenchLaw {
    /// Linear springs with Coulomb friction.
    Linear,
    /// Flat joints (N = 2, 98 % bonded, the rest slit) on all touching pairs.
    FlatJoint,
    /// Parallel bonds beside the linear law on all touching pairs.
    ParallelBond,
}

impl From<BenchLaw> for bench::BenchLaw {
    fn from(law: BenchLaw) -> Self {
        match law {
            BenchLaw::Linear => bench::BenchLaw::Linear,
            BenchLaw::FlatJoint => bench::BenchLaw::FlatJoint,
            BenchLaw::ParallelBond => bench::BenchLaw::ParallelBond,
        }
    }
}

/// Options of `rockdem bench`.
#[derive(Args, Debug)]
pub struct BenchArgs {
    /// Contact law between the discs.
    #[arg(long, value_enum, default_value = "linear")]
    law: BenchLaw,
    /// Number of discs (radii uniform in [0.4, 0.6] mm).
    #[arg(long, default_value_t = 10_000)]
    particles: usize,
    /// Steps to time (after packing), in each round.
    #[arg(long, default_value_t = 10_000)]
    steps: u64,
    /// Timed rounds of `--steps` each, one after the other on the same packed scene; the
    /// figure is their median. A shared machine's speed drifts over minutes, and a million
    /// grains take minutes to pack, so rounds on one packing are the cheap way to a median.
    #[arg(long, default_value_t = 1)]
    rounds: usize,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Seed of the packing.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Step a saved specimen (`rockdem genesis --out`) as it lies, free and at rest,
    /// instead of the packed scene: the speed of your own model, and the yardstick a test
    /// on that specimen is measured against (a test adds its machine to the same steps).
    #[arg(long, conflicts_with_all = ["law", "particles", "seed"])]
    specimen: Option<PathBuf>,
    /// Also pack a reference scene of this many discs (same law and seed) and time a round of
    /// it before each main round, of as many grain-steps: a shared machine's speed swings by
    /// 2 × within minutes, and only rounds timed in the same minutes give the ratio of two
    /// sizes (a million grains against 10,000, per thread, say). Not with `--specimen`,
    /// whose laws the scene could not match.
    #[arg(long, conflicts_with = "specimen")]
    against: Option<usize>,
    /// Print the result as JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct BenchResult {
    /// The scene's law; `null` for a specimen, whose laws are its own.
    law: Option<BenchLaw>,
    /// The specimen file stepped, if any.
    specimen: Option<PathBuf>,
    particles: usize,
    contacts: usize,
    active_contacts: usize,
    bonded_contacts: usize,
    bond_breaks: usize,
    steps: u64,
    rounds: usize,
    threads: usize,
    rebuilds: u64,
    dt_s: f64,
    packing_s: f64,
    /// Stepping time of all rounds (s).
    stepping_s: f64,
    /// The median of `round_particle_steps_per_second`.
    particle_steps_per_second: f64,
    /// Each round's particle-steps per second, in order.
    round_particle_steps_per_second: Vec<f64>,
    /// The process's resident memory once the scene has stepped (bytes), where the platform
    /// tells: grains, contacts, bonds and the cell lists, plus the process's own few MB.
    resident_bytes: Option<u64>,
    /// `resident_bytes` per grain: the memory layout's cost, meaningful at large counts.
    resident_bytes_per_grain: Option<f64>,
    /// With `--against`: the reference scene's rounds, each timed just before the main
    /// scene's round of the same number.
    reference: Option<Reference>,
}

/// The reference scene of `--against`.
#[derive(Serialize)]
struct Reference {
    particles: usize,
    /// Runs of `--steps` steps a round, each from the packed state: as many grain-steps as
    /// a main round.
    repeats: usize,
    particle_steps_per_second: f64,
    round_particle_steps_per_second: Vec<f64>,
    /// The median over the rounds of the main round's figure over the reference round's.
    ratio: f64,
}

/// Times `rounds` rounds of `steps` steps of `world`, calling `between` before each round:
/// particle-steps per second of each round and their total time (s).
fn timed_rounds(
    world: &mut rockdem_engine::World,
    steps: u64,
    rounds: usize,
    mut between: impl FnMut() -> anyhow::Result<()>,
) -> anyhow::Result<(Vec<f64>, f64)> {
    let per_round = world.particles.len() as f64 * steps as f64;
    let (mut figures, mut total) = (Vec::with_capacity(rounds), 0.0);
    for _ in 0..rounds {
        between()?;
        let t = Instant::now();
        world.run(steps).context("stepping the benchmark scene")?;
        let s = t.elapsed().as_secs_f64();
        total += s;
        figures.push(per_round / s);
    }
    Ok((figures, total))
}

/// Runs the benchmark and prints its figure.
pub fn run(args: &BenchArgs) -> anyhow::Result<()> {
    if args.particles < 2 {
        bail!("--particles {}: expected at least 2 discs", args.particles);
    }
    if let Some(n) = args.against
        && n < 2
    {
        bail!("--against {n}: expected at least 2 discs");
    }
    if args.steps == 0 {
        bail!("--steps 0: expected at least 1 step to time");
    }
    if args.rounds == 0 {
        bail!("--rounds 0: expected at least 1 timed round");
    }
    let threads = args.threads.unwrap_or_else(rayon::current_num_threads);
    if threads == 0 {
        bail!("--threads 0: expected at least 1 thread");
    }
    let pool =
        rayon::ThreadPoolBuilder::new().num_threads(threads).build().context("starting the thread pool")?;
    let result = pool.install(|| -> anyhow::Result<BenchResult> {
        let t0 = Instant::now();
        let mut world = match &args.specimen {
            Some(path) => Specimen::read(path).context("reading the specimen to step")?.world,
            None => {
                let scene = BenchScene { particles: args.particles, seed: args.seed, law: args.law.into() };
                bench::build(scene).context("packing the benchmark scene")?
            }
        };
        world.refresh()?;
        let packing_s = t0.elapsed().as_secs_f64();
        // The reference steps `--steps` from its packed state again and again, on a fresh
        // copy each time, until it has done as many grain-steps as a main round: it stays in
        // the bench's own strain window however many rounds run.
        let mut reference = match args.against {
            Some(n) => {
                let scene = BenchScene { particles: n, seed: args.seed, law: args.law.into() };
                let mut w = bench::build(scene).context("packing the reference scene")?;
                w.refresh()?;
                let repeats = (world.particles.len() as f64 / n as f64).round().max(1.0) as usize;
                Some((w, repeats, Vec::with_capacity(args.rounds)))
            }
            None => None,
        };
        let rebuilds0 = world.rebuilds();
        let (rounds, stepping_s) = timed_rounds(&mut world, args.steps, args.rounds, || {
            if let Some((packed, repeats, figures)) = &mut reference {
                let mut seconds = 0.0;
                for _ in 0..*repeats {
                    seconds += timed_rounds(&mut packed.clone(), args.steps, 1, || Ok(()))?.1;
                }
                figures.push((packed.particles.len() * *repeats) as f64 * args.steps as f64 / seconds);
            }
            Ok(())
        })?;
        let reference = reference.map(|(w, repeats, figures)| {
            let mut ratios: Vec<f64> = rounds.iter().zip(&figures).map(|(a, b)| a / b).collect();
            Reference {
                particles: w.particles.len(),
                repeats,
                particle_steps_per_second: median(&mut figures.clone()),
                ratio: median(&mut ratios),
                round_particle_steps_per_second: figures,
            }
        });
        let bond_breaks = world.take_events().len();
        let resident_bytes = memory_stats::memory_stats().map(|m| m.physical_mem as u64);
        Ok(BenchResult {
            law: args.specimen.is_none().then_some(args.law),
            specimen: args.specimen.clone(),
            particles: world.particles.len(),
            contacts: world.contacts().len(),
            active_contacts: world.contacts().iter().filter(|c| c.law.is_active()).count(),
            bonded_contacts: world.contacts().iter().filter(|c| c.law.is_bonded()).count(),
            bond_breaks,
            steps: args.steps,
            rounds: args.rounds,
            threads,
            rebuilds: world.rebuilds() - rebuilds0,
            dt_s: world.dt()?,
            packing_s,
            stepping_s,
            particle_steps_per_second: median(&mut rounds.clone()),
            round_particle_steps_per_second: rounds,
            resident_bytes,
            resident_bytes_per_grain: resident_bytes.map(|b| b as f64 / world.particles.len() as f64),
            reference,
        })
    })?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&result)?);
    } else {
        let r = &result.round_particle_steps_per_second;
        let spread = if r.len() > 1 {
            let (lo, hi) = r.iter().fold((f64::INFINITY, 0.0_f64), |(lo, hi), &x| (lo.min(x), hi.max(x)));
            format!(" (median of {} rounds, {lo:.3e} to {hi:.3e})", r.len())
        } else {
            String::new()
        };
        println!(
            "{:.3e} particle-steps/s{spread}  ({} discs, {} contacts ({} loaded, {} bonded, {} breaks), {} × {} steps in {:.2} s, {} thread(s), {} rebuilds, {})",
            result.particle_steps_per_second,
            result.particles,
            result.contacts,
            result.active_contacts,
            result.bonded_contacts,
            result.bond_breaks,
            result.rounds,
            result.steps,
            result.stepping_s,
            result.threads,
            result.rebuilds,
            match &result.specimen {
                Some(path) => format!("specimen {}", path.display()),
                None => format!("law {:?}", args.law),
            }
        );
        if let Some(r) = &result.reference {
            println!(
                "{:.3e} particle-steps/s on the reference scene of {} discs ({} runs of {} steps a round); main / reference, round by round: median {:.3}",
                r.particle_steps_per_second, r.particles, r.repeats, result.steps, r.ratio
            );
        }
    }
    Ok(())
}
