//! `rockdem calibrate CALIBRATION.toml --out DIR [--resume]`: finds the micro-parameters that
//! make the virtual tests match laboratory targets (docs/calibration.md), journalling every
//! test in `DIR/journal.jsonl` so that a killed calibration continues with `--resume`. The
//! tests of each evaluation are farmed over the threads or the MPI ranks ([`crate::farm`]).

use crate::farm::task::{CalibrationTask, Reply, Task};
use crate::farm::{Backend, drive, longest_first};
use crate::pool::ManyRuns;
use anyhow::Context;
use rockdem_io::calibration_file;
use rockdem_io::calibration_report::{self, Accuracy, Inputs, TargetRow};
use rockdem_lab::calibration::driver::{Calibrated, Lab, LabFailure, calibrate};
use rockdem_lab::calibration::journal::{EvaluationRecord, Journal};
use rockdem_lab::calibration::target::TestId;
use rockdem_lab::calibration::virtual_lab::{MaterialLab, TestResult};
use std::cell::RefCell;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Arguments of `rockdem calibrate`.
#[derive(clap::Args, Debug)]
pub struct CalibrateArgs {
    /// Calibration file (docs/calibration.md).
    pub file: PathBuf,
    /// The output folder (the journal, the calibrated material, summary.json, report.html),
    /// resuming and threads.
    #[command(flatten)]
    pub runs: ManyRuns,
}

/// Runs the command.
pub fn run(cal: &CalibrateArgs) -> anyhow::Result<()> {
    let quiet = cal.runs.quiet;
    let mut observe = |r: &EvaluationRecord| {
        if !quiet {
            eprintln!("{}", evaluation_line(r));
        }
    };
    let done = calibrate_file(&cal.file, &cal.runs, &mut observe)?;
    let mut table = String::new();
    for row in &done.accuracy.targets {
        table.push_str(&format!("{}\n", target_line(row)));
    }
    crate::stdout::print(&format!(
        "calibration of {} ({:?} after {} evaluations):\n{table}  mean |error| {:.2} %, max |error| {:.2} %\n\
         outputs: {} ({}, summary.json, report.html)\n",
        cal.file.display(),
        done.calibrated.stop,
        done.calibrated.history.len(),
        done.accuracy.mean_abs_error_percent,
        done.accuracy.max_abs_error_percent,
        cal.runs.out.display(),
        calibration_report::MATERIAL_FILE,
    ))
}

/// A finished calibration: its result and how well it meets the targets.
pub struct Done {
    /// The best point, the history and why it stopped.
    pub calibrated: Calibrated,
    /// Its error against each target.
    pub accuracy: Accuracy,
    /// `summary.json`, as written.
    pub summary: serde_json::Value,
}

/// Calibrates `file` into `args.out` (journal, calibrated material, summary.json, report.html),
/// telling `observe` of each evaluation: the command's work, for every front end.
pub fn calibrate_file(
    file: &Path,
    args: &ManyRuns,
    observe: &mut dyn FnMut(&EvaluationRecord),
) -> anyhow::Result<Done> {
    let started = Instant::now();
    let cf = calibration_file::load(file)?;
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create the output folder {}", args.out.display()))?;
    let mut journal: Journal = args.journal("calibration")?;
    let backend = RefCell::new(Backend::new(args.threads, &args.out)?);
    let lab = MaterialLab {
        start: cf.material.clone(),
        ties: cf.ties,
        parameters: cf.problem.varied.iter().map(|v| v.parameter).collect(),
        lab: cf.lab.clone(),
    };
    let farmed = FarmedLab { lab, backend };
    let calibrated = calibrate(&cf.problem, &farmed, &mut journal, observe)
        .with_context(|| format!("the calibration of {} failed", file.display()))?;
    let material_text = calibration_report::material_file(
        &cf.material_text,
        &cf.material,
        &cf.ties,
        &cf.path,
        &cf.problem,
        &calibrated,
    )?;
    let calibration_text =
        std::fs::read_to_string(&cf.path).with_context(|| format!("cannot read {}", cf.path.display()))?;
    let summary = calibration_report::write(
        &args.out,
        &Inputs {
            calibration_file: &cf.path,
            calibration_text: &calibration_text,
            problem: &cf.problem,
            calibrated: &calibrated,
            material_text: &material_text,
            session_s: started.elapsed().as_secs_f64(),
        },
    )?;
    let accuracy = Accuracy::of(&cf.problem.targets, &calibrated.best);
    Ok(Done { calibrated, accuracy, summary })
}

/// One line per evaluation: its number, stage, RMS relative error and elapsed time, or why
/// its tests could not run.
fn evaluation_line(r: &EvaluationRecord) -> String {
    let measured = r.achieved.iter().filter(|a| a.is_some()).count();
    let result = match &r.failed {
        Some(why) => format!("not testable: {why}"),
        None => format!(
            "RMS error {:>6.2} % over {measured} target(s){}",
            100.0 * r.objective.sqrt(),
            if r.complete { " (all)" } else { "" }
        ),
    };
    format!("evaluation {:>3} {:<12} {result}  [{:.0} s]", r.index, r.stage, r.elapsed_s)
}

/// One target of the result table: laboratory value, model mean ± spread, error.
fn target_line(r: &TargetRow) -> String {
    let d = &r.display;
    format!(
        "  {:<28} lab {:>9.4} {unit:<4} model {:>9.4} ± {:<8.4} error {:>+7.2} %",
        r.property,
        d.target,
        d.achieved,
        d.sd,
        r.error_percent,
        unit = d.unit
    )
}

/// The calibration's virtual lab with its tests farmed over the back end.
struct FarmedLab {
    lab: MaterialLab,
    backend: RefCell<Backend>,
}

impl Lab for FarmedLab {
    fn run(&self, x: &[f64], jobs: &[(TestId, u64)]) -> Result<Vec<TestResult>, LabFailure> {
        let material = self.lab.material(x);
        material.validate().map_err(|e| LabFailure::Untestable(e.to_string()))?;
        let tasks: Vec<Task> = jobs
            .iter()
            .map(|&(test, seed)| {
                Task::Calibration(Box::new(CalibrationTask {
                    material: material.clone(),
                    lab: self.lab.lab.clone(),
                    test,
                    seed,
                }))
            })
            .collect();
        let costs: Vec<f64> = jobs.iter().map(|(t, _)| cost(*t)).collect();
        let mut results: Vec<Option<TestResult>> = vec![None; jobs.len()];
        let mut failed = None;
        let mut backend = self.backend.borrow_mut();
        drive(&mut *backend, &tasks, &longest_first(&costs), &mut |f| {
            match f.reply {
                Ok(Reply::Calibration(r)) => results[f.task] = Some(r),
                Ok(Reply::Test(_)) => anyhow::bail!("a calibration task gave a test folder"),
                Err(why) => drop(failed.get_or_insert(why)),
            }
            Ok(())
        })
        .map_err(|e| LabFailure::Stopped(format!("{e:#}")))?;
        // A test stopped on request is no failure of the material: nothing is journalled.
        if rockdem_lab::machines::interrupt::requested() {
            return Err(LabFailure::Stopped("interrupted".into()));
        }
        if let Some(why) = failed {
            return Err(LabFailure::Untestable(why));
        }
        Ok(results.into_iter().map(|r| r.expect("every task is committed")).collect())
    }
}

/// A rough relative cost of a calibration test, to start the long ones first: confined
/// compression the longer the higher σ3, the disc and the bar short (the example study's
/// timings, BENCHMARKS.md).
fn cost(test: TestId) -> f64 {
    match test {
        TestId::Compression { sigma3 } => 2.0 + 0.75 * sigma3 * 1e-6,
        TestId::Brazilian => 0.1,
        TestId::DirectTension => 0.5,
    }
}
