//! `rockdem sweep SWEEP.toml --out DIR [--resume] [--threads N]`: a parameter sweep of one
//! test over a grid or a Latin hypercube of material and test values, several seeds per point
//! (docs/sweep.md). Every test is written into `DIR/point_<i>/seed_<s>/` as `rockdem run`
//! writes it, farmed over the threads or the MPI ranks ([`crate::farm`]) and journalled once
//! its folder is complete; then the tables, the figures and the report
//! ([`rockdem_io::sweep_tables`]).
//!
//! A test that fails (a packing that does not converge at an extreme value, an unstable run)
//! is journalled as failed with its reason and the sweep goes on: in a campaign of hundreds of
//! tests, one corner of the parameter space should not cost the rest. The outputs do not
//! depend on the back end, the thread or rank count, or how often the sweep was resumed.

use crate::farm::task::{Reply, Task, TestTask};
use crate::farm::{Backend, drive, longest_first};
use crate::pool::{ManyRuns, Stamped, fingerprint};
use anyhow::Context;
use rockdem_io::sweep_file::{self, SweepFile};
use rockdem_io::sweep_plan::{Entry, Job, Ran, jobs};
use rockdem_io::{outputs, sweep_tables};
use rockdem_lab::json_lines::JsonLines;
use std::path::{Path, PathBuf};

/// Options of `rockdem sweep`.
#[derive(clap::Args, Debug)]
pub struct SweepArgs {
    /// Sweep file (docs/sweep.md).
    pub file: PathBuf,
    /// The output folder (a folder per point and seed, the journal, results.csv, points.csv,
    /// timings.csv, the figures, report.html), resuming and threads.
    #[command(flatten)]
    pub runs: ManyRuns,
}

impl Stamped for Entry {
    fn stamp(fingerprint: String) -> Entry {
        Entry::Sweep { fingerprint }
    }

    fn fingerprint(&self) -> Option<&str> {
        match self {
            Entry::Sweep { fingerprint } => Some(fingerprint),
            _ => None,
        }
    }
}

/// Runs the command.
pub fn run(sweep_args: &SweepArgs) -> anyhow::Result<()> {
    let args = &sweep_args.runs;
    let sweep = sweep_file::load(&sweep_args.file)?;
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create the output folder {}", args.out.display()))?;
    let mut journal: JsonLines<Entry> = args.stamped_journal("sweep", &fingerprint(&sweep.inputs)?)?;
    let all = jobs(&sweep);
    let finished: Vec<String> = journal
        .entries()
        .iter()
        .filter_map(|e| match e {
            Entry::Done { job, .. } | Entry::Failed { job, .. } => Some(job.clone()),
            Entry::Sweep { .. } => None,
        })
        .collect();
    let pending: Vec<&Job> = all.iter().filter(|j| !finished.contains(&j.dir)).collect();
    let mut backend = Backend::new(args.threads, &args.out)?;
    if !args.quiet {
        eprintln!(
            "rockdem sweep: {} points × {} seeds = {} tests ({} finished before), {} → {}",
            sweep.points.len(),
            sweep.seeds.len(),
            all.len(),
            all.len() - pending.len(),
            backend.describe(),
            args.out.display()
        );
    }
    let tasks: Vec<Task> = pending.iter().map(|j| task(&sweep, j)).collect();
    let costs: Vec<f64> = pending.iter().map(|j| cost(&sweep, j)).collect();
    let mut n = all.len() - pending.len();
    drive(&mut backend, &tasks, &longest_first(&costs), &mut |f| {
        let job = pending[f.task];
        let ran = Ran { host: f.host, rank: f.rank, wall_clock_s: f.wall_clock_s };
        n += 1;
        let line = match f.reply {
            Ok(Reply::Test(r)) => {
                journal.append(Entry::Done { job: job.dir.clone(), ran })?;
                format!("peak {:.4} MPa, {} cracks", r.peak_pa * 1e-6, r.cracks)
            }
            Ok(Reply::Calibration(_)) => anyhow::bail!("a sweep test gave a calibration result"),
            Err(why) => {
                journal.append(Entry::Failed { job: job.dir.clone(), why: why.clone(), ran })?;
                format!("FAILED: {why}")
            }
        };
        if !args.quiet {
            eprintln!("[{n}/{}] {}: {line}, {:.0} s", all.len(), job.dir, f.wall_clock_s);
        }
        Ok(())
    })?;
    let named: Vec<(&str, &Path)> = sweep.inputs.iter().map(|(n, p)| (n.as_str(), p.as_path())).collect();
    outputs::write_inputs(&args.out, &named)?;
    sweep_tables::write(&args.out, &sweep, &all, journal.entries())?;
    if !args.quiet {
        println!("outputs: {}", args.out.display());
    }
    Ok(())
}

/// The farm's task of a job: the point's material and machine, its seed, and the point's
/// files for the folder's `inputs/`.
fn task(sweep: &SweepFile, job: &Job) -> Task {
    let p = &sweep.points[job.point];
    Task::Test(Box::new(TestTask {
        material: p.material.clone(),
        shape: sweep.shape,
        seed: job.seed,
        machine: p.machine.clone(),
        dir: PathBuf::from(&job.dir),
        inputs: vec![
            ("test.toml".into(), p.test_text.clone().into_bytes()),
            ("material.toml".into(), p.material_text.clone().into_bytes()),
        ],
    }))
}

/// A job's relative cost, to start the long ones first: the specimen's grain count
/// (vessel area over D_avg²), which sets the cost of a step and, through the resolution,
/// the number of steps.
fn cost(sweep: &SweepFile, job: &Job) -> f64 {
    let v = sweep.shape.vessel();
    let d = sweep.points[job.point].material.grains.mean_diameter();
    v.x * v.y / (d * d)
}
