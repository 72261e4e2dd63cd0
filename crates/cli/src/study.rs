//! `rockdem study STUDY.toml --out DIR [--resume] [--threads N]`: the whole crack-threshold
//! study of a rock over many specimens (docs/study.md). For every seed it runs each test of
//! the study file (the UCS, the Brazilian, the biaxial series at the laboratory's σ3, the
//! direct shear at each σn), writes each into `DIR/seed_<n>/<test>/` as `rockdem run` would,
//! and then the study's tables, figures and report ([`rockdem_io::study_tables`]).
//!
//! The tests run in parallel, one per worker thread, and each is journalled in
//! `DIR/journal.jsonl` once its folder is complete, so a killed study loses no finished test
//! and `--resume` runs only the others. The journal starts with a fingerprint of every input
//! file: a study whose files changed is not resumed into results of the old ones. Each test is
//! deterministic and independent of the others, so the outputs do not depend on the thread
//! count or on how often the study was resumed.

use crate::calibrate;
use crate::farm::task::{Reply, Task, TestTask};
use crate::farm::{Backend, drive, longest_first};
use crate::pool::{JOURNAL, ManyRuns, Stamped, fingerprint};
use anyhow::{Context, bail};
use rockdem_io::machine::Machine;
use rockdem_io::study_file::{self, MaterialSource, StudyFile};
use rockdem_io::study_plan::{Job, jobs};
use rockdem_io::test_file::{SpecimenSource, Test};
use rockdem_io::{calibration_report, outputs, study_tables};
use rockdem_lab::json_lines::JsonLines;
use rockdem_lab::shape::Shape;
use std::path::{Path, PathBuf};

/// Options of `rockdem study`.
#[derive(clap::Args, Debug)]
pub struct StudyArgs {
    /// Study file (docs/study.md).
    pub file: PathBuf,
    /// The output folder (a folder per seed and test, the journal, summary.json, the CSV
    /// tables, the figures, report.html), resuming and threads.
    #[command(flatten)]
    pub runs: ManyRuns,
}

/// One line of the journal.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
enum Entry {
    /// The first line: the fingerprint of the input files.
    Study { fingerprint: String },
    /// A test whose folder is complete, and where it ran (for `timings.csv`).
    Done {
        /// The job's key.
        job: String,
        /// The host.
        #[serde(default)]
        host: String,
        /// The MPI rank (0 locally).
        #[serde(default)]
        rank: usize,
    },
}

/// The journal key of a job: its folder with `/` separators.
fn key(job: &Job) -> String {
    job.dir.components().map(|c| c.as_os_str().to_string_lossy()).collect::<Vec<_>>().join("/")
}

impl Stamped for Entry {
    fn stamp(fingerprint: String) -> Entry {
        Entry::Study { fingerprint }
    }

    fn fingerprint(&self) -> Option<&str> {
        match self {
            Entry::Study { fingerprint } => Some(fingerprint),
            Entry::Done { .. } => None,
        }
    }
}

/// Opens (with `--resume`) or starts the journal; returns it and the finished jobs' keys.
fn journal(args: &ManyRuns, fingerprint: &str) -> anyhow::Result<(JsonLines<Entry>, Vec<String>)> {
    let journal: JsonLines<Entry> = args.stamped_journal("study", fingerprint)?;
    let done = journal
        .entries()
        .iter()
        .filter_map(|e| match e {
            Entry::Done { job, .. } => Some(job.clone()),
            Entry::Study { .. } => None,
        })
        .collect();
    Ok((journal, done))
}

/// Runs the command.
pub fn run(study_args: &StudyArgs) -> anyhow::Result<()> {
    let args = &study_args.runs;
    let study = study_file::load(&study_args.file)?;
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create the output folder {}", args.out.display()))?;
    let fp = fingerprint(&study.inputs)?;
    let (mut journal, done) = journal(args, &fp)?;
    let material = match &study.material {
        MaterialSource::Material(p) => p.clone(),
        MaterialSource::Calibration(c) => {
            let out = args.out.join("calibration");
            let resume = out.join(JOURNAL).is_file();
            calibrate::run(&calibrate::CalibrateArgs {
                file: c.clone(),
                runs: ManyRuns { out: out.clone(), resume, threads: args.threads, quiet: args.quiet },
            })?;
            out.join(calibration_report::MATERIAL_FILE)
        }
    };
    let all = jobs(&study);
    let pending: Vec<&Job> = all.iter().filter(|j| !done.contains(&key(j))).collect();
    let mut backend = Backend::new(args.threads, &args.out)?;
    if !args.quiet {
        eprintln!(
            "rockdem study: {} tests over {} seeds ({} finished before), {} → {}",
            all.len(),
            study.seeds.len(),
            all.len() - pending.len(),
            backend.describe(),
            args.out.display()
        );
    }
    run_pending(&mut backend, args, &study, &material, &pending, &mut journal, all.len())?;
    outputs::write_inputs(&args.out, &named(&study.inputs))?;
    let places: Vec<(String, usize)> = all
        .iter()
        .map(|j| {
            journal
                .entries()
                .iter()
                .find_map(|e| match e {
                    Entry::Done { job, host, rank } if *job == key(j) => Some((host.clone(), *rank)),
                    _ => None,
                })
                .unwrap_or_default()
        })
        .collect();
    study_tables::write(&args.out, &study, &all, &places)?;
    if !args.quiet {
        println!("outputs: {}", args.out.display());
    }
    Ok(())
}

fn named(inputs: &[(String, PathBuf)]) -> Vec<(&str, &Path)> {
    inputs.iter().map(|(n, p)| (n.as_str(), p.as_path())).collect()
}

/// The shape of a job's specimen: its test file's.
fn shape_of(study: &StudyFile, test: Test) -> Shape {
    let t = study.tests.iter().find(|t| t.file.test == test).expect("a job's test is in the study");
    match &t.file.specimen {
        SpecimenSource::Genesis { shape, .. } => *shape,
        SpecimenSource::File(_) => unreachable!("study test files are read with genesis"),
    }
}

/// Farms the pending jobs over the back end, longest first, journalling each once its
/// folder is written.
fn run_pending(
    backend: &mut Backend,
    args: &ManyRuns,
    study: &StudyFile,
    material_path: &Path,
    pending: &[&Job],
    journal: &mut JsonLines<Entry>,
    total: usize,
) -> anyhow::Result<()> {
    let material = rockdem_io::material_file::load(material_path)?;
    let material_bytes =
        std::fs::read(material_path).with_context(|| format!("cannot read {}", material_path.display()))?;
    // Each test file once, however many seeds and conditions run it.
    let test_bytes = study
        .tests
        .iter()
        .map(|t| std::fs::read(&t.path).with_context(|| format!("cannot read {}", t.path.display())))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let mut tasks = Vec::new();
    for job in pending {
        let k =
            study.tests.iter().position(|t| t.file.test == job.test).expect("a job's test is in the study");
        tasks.push(Task::Test(Box::new(TestTask {
            material: material.clone(),
            shape: shape_of(study, job.test),
            seed: job.seed,
            machine: Machine::at(&study.tests[k].file.loading, job.condition),
            dir: job.dir.clone(),
            inputs: vec![
                ("test.toml".into(), test_bytes[k].clone()),
                ("material.toml".into(), material_bytes.clone()),
            ],
        })));
    }
    let costs: Vec<f64> = pending.iter().map(|j| cost(j)).collect();
    let mut n = total - pending.len();
    drive(backend, &tasks, &longest_first(&costs), &mut |f| {
        let job = pending[f.task];
        let reply = match f.reply {
            Ok(Reply::Test(r)) => r,
            Ok(Reply::Calibration(_)) => bail!("a study test gave a calibration result"),
            Err(why) => bail!(
                "the {} test of seed {} ({}) failed: {why}",
                job.test.name(),
                job.seed,
                job.dir.display()
            ),
        };
        journal.append(Entry::Done { job: key(job), host: f.host, rank: f.rank })?;
        n += 1;
        if !args.quiet {
            eprintln!(
                "[{n}/{total}] {}: peak {:.4} MPa, {} cracks, {:.0} s",
                job.dir.display(),
                reply.peak_pa * 1e-6,
                reply.cracks,
                f.wall_clock_s
            );
        }
        Ok(())
    })
}

/// A rough relative cost of a job, to start the long ones first, from the example study's
/// timings on one thread (BENCHMARKS.md): a direct shear, which slides a long way past its
/// peak, and a biaxial test at 4 MPa take 4–6 minutes, confined compression the less the
/// lower σ3 (about 2 minutes unconfined), a UCS 1.5 minutes and a Brazilian disc seconds.
fn cost(job: &Job) -> f64 {
    match job.test {
        Test::DirectShear => 5.0,
        Test::Biaxial => 2.0 + 0.75 * job.condition.unwrap_or(0.0) * 1e-6,
        _ => 1.0,
    }
}
