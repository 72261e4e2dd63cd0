//! `rockdem study STUDY.toml --out DIR [--resume] [--threads N]`: the whole crack-threshold
//! study of a rock over many specimens (docs/study.md). For every seed it runs each test of
//! the study file (the UCS, the Brazilian, the biaxial series at the laboratory's σ3, the
//! direct shear at each σn), writes each into `DIR/seed_<n>/<test>/` as `rockdem run` would,
//! and then the study's tables, figures and report ([`crate::study_tables`]).
//!
//! The tests run in parallel, one per worker thread, and each is journalled in
//! `DIR/journal.jsonl` once its folder is complete, so a killed study loses no finished test
//! and `--resume` runs only the others. The journal starts with a fingerprint of every input
//! file: a study whose files changed is not resumed into results of the old ones. Each test is
//! deterministic and independent of the others, so the outputs do not depend on the thread
//! count or on how often the study was resumed.

use crate::pool::{JOURNAL, ManyRuns};
use crate::run::Machine;
use crate::study_file::{self, MaterialSource, StudyFile};
use crate::test_file::{SpecimenSource, Test, sigma3_dir};
use crate::{calibrate, calibration_report, outputs, study_tables};
use anyhow::{Context, bail};
use rayon::prelude::*;
use rockdem_lab::atomic::write_atomic;
use rockdem_lab::json_lines::JsonLines;
use rockdem_lab::shape::Shape;
use rockdem_lab::specimen::Specimen;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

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
    /// A test whose folder is complete.
    Done { job: String },
}

/// One test of the study: a test of the study file at one seed and condition.
#[derive(Clone, Debug, PartialEq)]
pub struct Job {
    /// Specimen seed.
    pub seed: u64,
    /// Which test.
    pub test: Test,
    /// σ3 of a biaxial test, σn of a direct shear (Pa).
    pub condition: Option<f64>,
    /// Its folder, relative to the output folder.
    pub dir: PathBuf,
}

/// The folder of a direct shear at σn: `sigman_0.51MPa`.
pub fn sigman_dir(sigma_n: f64) -> String {
    sigma3_dir(sigma_n).replacen("sigma3", "sigman", 1)
}

/// Every test of the study, seed by seed, in the order of the study file's tests.
pub fn jobs(study: &StudyFile) -> Vec<Job> {
    let mut out = Vec::new();
    for &seed in &study.seeds {
        for t in &study.tests {
            for &condition in &t.conditions {
                let mut dir = PathBuf::from(format!("seed_{seed}")).join(t.file.test.name());
                match (t.file.test, condition) {
                    (Test::Biaxial, Some(c)) => dir.push(sigma3_dir(c)),
                    (Test::DirectShear, Some(c)) => dir.push(sigman_dir(c)),
                    _ => {}
                }
                out.push(Job { seed, test: t.file.test, condition, dir });
            }
        }
    }
    out
}

/// The journal key of a job: its folder with `/` separators.
fn key(job: &Job) -> String {
    job.dir.components().map(|c| c.as_os_str().to_string_lossy()).collect::<Vec<_>>().join("/")
}

/// A CRC-32 over the names and bytes of every input file, in hex.
fn fingerprint(files: &[(String, PathBuf)]) -> anyhow::Result<String> {
    let mut h = crc32fast::Hasher::new();
    for (name, path) in files {
        let bytes = std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
        h.update(name.as_bytes());
        h.update(&(bytes.len() as u64).to_le_bytes());
        h.update(&bytes);
    }
    Ok(format!("{:08x}", h.finalize()))
}

/// Opens (with `--resume`) or starts the journal; returns it and the finished jobs' keys. A
/// resumed journal must start with the fingerprint of the files now.
fn journal(args: &ManyRuns, fingerprint: &str) -> anyhow::Result<(JsonLines<Entry>, Vec<String>)> {
    let mut journal: JsonLines<Entry> = args.journal("study")?;
    let path = args.out.join(JOURNAL);
    match journal.entries().first() {
        None if !args.resume => journal.append(Entry::Study { fingerprint: fingerprint.into() })?,
        Some(Entry::Study { fingerprint: f }) if f != fingerprint => bail!(
            "{}: the study's files have changed since this journal was started (fingerprint {f}, now \
             {fingerprint}): its results are not those of the files now; choose another --out",
            path.display()
        ),
        Some(Entry::Study { .. }) => {}
        _ => bail!("{}: the journal does not start with the study's fingerprint", path.display()),
    }
    let done = journal
        .entries()
        .iter()
        .filter_map(|e| match e {
            Entry::Done { job } => Some(job.clone()),
            Entry::Study { .. } => None,
        })
        .collect();
    Ok((journal, done))
}

/// Runs the command.
pub fn run(study_args: &StudyArgs) -> anyhow::Result<()> {
    let args = &study_args.runs;
    let study = study_file::load(&study_args.file)?;
    let (threads, pool) = crate::pool::pool(args.threads)?;
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create the output folder {}", args.out.display()))?;
    let fp = fingerprint(&study.inputs)?;
    let (journal, done) = journal(args, &fp)?;
    let material = match &study.material {
        MaterialSource::Material(p) => p.clone(),
        MaterialSource::Calibration(c) => {
            let out = args.out.join("calibration");
            let resume = out.join(JOURNAL).is_file();
            calibrate::run(&calibrate::CalibrateArgs {
                file: c.clone(),
                runs: ManyRuns { out: out.clone(), resume, threads: Some(threads), quiet: args.quiet },
            })?;
            out.join(calibration_report::MATERIAL_FILE)
        }
    };
    let all = jobs(&study);
    let pending: Vec<&Job> = all.iter().filter(|j| !done.contains(&key(j))).collect();
    if !args.quiet {
        eprintln!(
            "rockdem study: {} tests over {} seeds ({} finished before), {threads} threads → {}",
            all.len(),
            study.seeds.len(),
            all.len() - pending.len(),
            args.out.display()
        );
    }
    pool.install(|| {
        run_pending(args, &study, &material, &pending, journal, all.len() - pending.len(), all.len())
    })?;
    outputs::write_inputs(&args.out, &named(&study.inputs))?;
    study_tables::write(&args.out, &study, &all)?;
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

/// Makes the specimens the pending jobs need (one per shape and seed), then runs the jobs, in
/// parallel, journalling each once its folder is written.
fn run_pending(
    args: &ManyRuns,
    study: &StudyFile,
    material_path: &Path,
    pending: &[&Job],
    journal: JsonLines<Entry>,
    finished_before: usize,
    total: usize,
) -> anyhow::Result<()> {
    let material = crate::material_file::load(material_path)?;
    let mut needed: Vec<(Shape, u64)> = Vec::new();
    for j in pending {
        let k = (shape_of(study, j.test), j.seed);
        if !needed.contains(&k) {
            needed.push(k);
        }
    }
    let specimens: Vec<Specimen> = needed
        .par_iter()
        .map(|&(shape, seed)| {
            rockdem_lab::genesis::genesis(&material, shape, seed)
                .with_context(|| format!("genesis of {} for seed {seed} failed", material_path.display()))
        })
        .collect::<anyhow::Result<_>>()?;
    let journal = Mutex::new((journal, finished_before));
    // The longest tests first, taken in turn by one worker per thread, so that the last
    // ones to finish are short.
    let mut order: Vec<&Job> = pending.to_vec();
    order.sort_by(|a, b| cost(b).total_cmp(&cost(a)));
    let next = AtomicUsize::new(0);
    let run_one = |job: &Job| -> anyhow::Result<()> {
        let k = needed.iter().position(|&n| n == (shape_of(study, job.test), job.seed)).expect("made above");
        let t = study.tests.iter().find(|t| t.file.test == job.test).expect("a job's test is in the study");
        let machine = Machine::at(&t.file.loading, job.condition);
        let dir = args.out.join(&job.dir);
        let outcome = machine.run(specimens[k].clone(), &mut |_| {}).with_context(|| {
            format!("the {} test of seed {} ({}) failed", job.test.name(), job.seed, job.dir.display())
        })?;
        std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
        let report = dir.join("genesis-report.json");
        write_atomic(&report, &serde_json::to_vec_pretty(&specimens[k].report)?)
            .with_context(|| format!("cannot write {}", report.display()))?;
        outputs::write(&dir, &outcome)?;
        outputs::write_inputs(&dir, &[("test.toml", t.path.as_path()), ("material.toml", material_path)])?;
        let mut guard = journal.lock().map_err(|_| anyhow::anyhow!("a test thread panicked"))?;
        let (j, n) = &mut *guard;
        j.append(Entry::Done { job: key(job) })?;
        *n += 1;
        if !args.quiet {
            eprintln!(
                "[{n}/{total}] {}: peak {:.4} MPa, {} cracks, {:.0} s",
                job.dir.display(),
                outcome.summary.peak_strength_pa * 1e-6,
                outcome.summary.cracks.total,
                outcome.summary.wall_clock_s
            );
        }
        Ok(())
    };
    (0..rayon::current_num_threads()).into_par_iter().with_max_len(1).try_for_each(|_| {
        loop {
            let i = next.fetch_add(1, Ordering::Relaxed);
            let Some(job) = order.get(i) else { return Ok(()) };
            if let Err(e) = run_one(job) {
                // The other workers finish the test they are on and take no other.
                next.store(order.len(), Ordering::Relaxed);
                return Err(e);
            }
        }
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
