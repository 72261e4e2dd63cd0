//! One test file run end to end, for every front end: the specimen (genesis, writing
//! `genesis-report.json`, or a saved one), each test the loading stands for (one, or one per σ3
//! of a biaxial list), the rate check, and the outputs of [`outputs`] into the output folder.
//! What is shown on the way (a progress line, a Python callback) is the caller's
//! [`Observer`]. Without an output folder nothing is written and the summaries are returned
//! all the same, for a notebook.

use crate::machine::Machine;
use crate::test_file::{Loading, SpecimenSource, TestFile, sigma3_dir};
use crate::toml_errors::read_config;
use crate::{material_file, outputs, vtk};
use anyhow::{Context, bail};
use rockdem_lab::atomic::write_atomic;
use rockdem_lab::machines::outcome::{Outcome, Progress};
use rockdem_lab::material::Material;
use rockdem_lab::specimen::Specimen;
use serde_json::json;
use std::path::{Path, PathBuf};

/// A relative change of the peak at half the rate from this on is a warning: the 2 % the
/// examples' and the calibration's default rates are chosen to meet (issue 15).
pub const RATE_CHANGE_LIMIT: f64 = 0.02;

/// Largest move of CI or CD (points of the peak) at half the loading rate for the thresholds
/// to count as converged in the rate (issue 16).
pub const THRESHOLD_MOVE_LIMIT: f64 = 2.0;

/// What the run does besides the tests themselves.
#[derive(Clone, Copy, Debug, Default)]
pub struct Options {
    /// Repeat each test at half the loading rate into `half-rate/`.
    pub check_rate: bool,
    /// A VTK snapshot of every N-th loading record (overrides `record.vtk_every`).
    pub vtk_every: Option<u64>,
}

/// What a front end is told while the run goes on. Every method does nothing by default.
pub trait Observer {
    /// Genesis of `material` in the test file's shape starts.
    fn genesis_started(&mut self, _material: &Material, _tf: &TestFile) {}
    /// The specimen is ready (made or read), before any test.
    fn specimen_ready(&mut self, _specimen: &Specimen, _made: bool) {}
    /// A progress record of the running test.
    fn progress(&mut self, _job: &Job, _p: &Progress) {}
    /// The running test has ended, well or not.
    fn test_ended(&mut self) {}
}

/// One test of the run: where its outputs go (relative to DIR) and, in a series, its σ3.
pub struct Job {
    /// Its folder relative to the output folder (empty for a single test).
    pub dir: PathBuf,
    /// σ3 of a biaxial test (Pa).
    pub sigma3: Option<f64>,
    /// The machine and its settings.
    pub machine: Machine,
}

/// The tests a loading stands for: one, or one per σ3 of a biaxial list.
pub fn jobs_of(loading: &Loading) -> Vec<Job> {
    match loading {
        Loading::Biaxial { sigma3, list: true, .. } => sigma3
            .iter()
            .map(|&c| Job {
                dir: PathBuf::from(sigma3_dir(c)),
                sigma3: Some(c),
                machine: Machine::at(loading, Some(c)),
            })
            .collect(),
        Loading::Biaxial { sigma3, list: false, .. } => {
            vec![Job { dir: PathBuf::new(), sigma3: Some(sigma3[0]), machine: Machine::at(loading, None) }]
        }
        _ => vec![Job { dir: PathBuf::new(), sigma3: None, machine: Machine::at(loading, None) }],
    }
}

/// One finished test: its outcome, its summary (as written to `summary.json`) and, with the
/// rate check, how it compared at half the rate.
pub struct Ran {
    /// Everything the machine returned.
    pub outcome: Outcome,
    /// The summary with its threshold analyses.
    pub summary: serde_json::Value,
    /// The check at half the loading rate, when asked for.
    pub rate_check: Option<RateCheck>,
}

/// A test file read with its material, before anything is run or written, so that a bad
/// file costs nothing.
pub struct Prepared {
    /// The test file's name for messages: its path, or what stands for it.
    pub name: String,
    /// The test file.
    pub file: TestFile,
    /// Its material, for genesis.
    pub material: Option<Material>,
    /// The input files as read, for each output folder's `inputs/`: `test.toml` and, for
    /// genesis, `material.toml`.
    pub inputs: Vec<(String, Vec<u8>)>,
}

/// Reads the test file at `path` and its material file.
pub fn prepare(path: &Path) -> anyhow::Result<Prepared> {
    let f = read_config(path, "test file")?;
    let file = crate::test_file::parse(&f.text, &f.name, &f.base)?;
    with_material(f.name, file, f.text)
}

/// Reads a test file from `text`, named `name` in messages, its paths relative to `base`.
pub fn prepare_text(text: &str, name: &str, base: &Path) -> anyhow::Result<Prepared> {
    let file = crate::test_file::parse(text, name, base)?;
    with_material(name.to_string(), file, text.to_string())
}

/// The prepared run of `file` (whose text is `text`), with its material read once, for
/// genesis and for the copies in `inputs/`.
fn with_material(name: String, file: TestFile, text: String) -> anyhow::Result<Prepared> {
    let mut inputs = vec![("test.toml".to_string(), text.into_bytes())];
    let material = match &file.specimen {
        SpecimenSource::Genesis { material, .. } => {
            let (material, text) = material_file::load_with_text(material)?;
            inputs.push(("material.toml".to_string(), text.into_bytes()));
            Some(material)
        }
        SpecimenSource::File(_) => None,
    };
    Ok(Prepared { name, file, material, inputs })
}

/// Everything a run made.
pub struct Finished {
    /// The specimen the tests started from.
    pub specimen: Specimen,
    /// The tests, in order.
    pub jobs: Vec<Job>,
    /// Their results, one per job.
    pub results: Vec<Ran>,
}

impl Finished {
    /// What a user must be told about the results, each a sentence: the quasi-static
    /// checks, a Brazilian split off the centre, and a rate check that failed.
    pub fn warnings(&self) -> Vec<String> {
        let jobs = &self.jobs;
        let mut out = Vec::new();
        for (job, ran) in jobs.iter().zip(&self.results) {
            let at = job
                .sigma3
                .filter(|_| jobs.len() > 1)
                .map(|s| format!(" (σ3 = {} MPa)", crate::format::round_sig(s * 1e-6)));
            let at = at.unwrap_or_default();
            for w in &ran.outcome.summary.quasi_static.warnings {
                out.push(format!("{w}{at}"));
            }
            let c = &ran.outcome.summary.conditions;
            if let (Some(0.0), Some(along)) = (c.get("central_split"), c.get("split_origin_along_over_r")) {
                out.push(format!(
                    "the split started {along:.2} R from the centre along the loaded diameter, beyond the \
                     central half: invalid by the ISRM method (its strength is the tensile stress at the centre){at}"
                ));
            }
            if let Some(rc) = &ran.rate_check {
                for (name, moved) in rc.moved_thresholds() {
                    out.push(format!(
                        "at half the loading rate {name} moved by {moved:+.1} points of the peak (limit \
                         ±{THRESHOLD_MOVE_LIMIT:.0}){at}: the thresholds are not rate-independent; lower the loading rate"
                    ));
                }
                if !rc.ok() {
                    out.push(format!(
                        "at half the loading rate the peak changed by {:+.1} % (limit ±{:.0} %){at}: the test \
                         is not rate-independent; lower the loading rate",
                        100.0 * rc.relative_change,
                        100.0 * RATE_CHANGE_LIMIT
                    ));
                }
            }
        }
        out
    }
}

/// Runs the prepared test file; writes its outputs into `out` when given.
pub fn run(
    p: Prepared,
    out: Option<&Path>,
    options: Options,
    observer: &mut dyn Observer,
) -> anyhow::Result<Finished> {
    let Prepared { name, file: tf, material, inputs } = p;
    if let Some(out) = out {
        std::fs::create_dir_all(out)
            .with_context(|| format!("cannot create the output folder {}", out.display()))?;
    }
    let specimen = make_specimen(&tf, material, out, observer)?;
    if let Err(need) = tf.test.check_shape(&specimen.shape) {
        bail!(
            "{name}: the {} test needs {need}, but the specimen is a {}",
            tf.test.name(),
            crate::shape::describe_shape(&specimen.shape)
        );
    }
    observer.specimen_ready(&specimen, matches!(tf.specimen, SpecimenSource::Genesis { .. }));

    if let Some(out) = out {
        outputs::write_input_bytes(out, &inputs)?;
    }
    let jobs = jobs_of(&tf.loading);
    let test = |job: &Job, dir: Option<PathBuf>, observer: &mut dyn Observer| -> anyhow::Result<Ran> {
        let outcome = run_job(&name, &tf, job, &specimen, dir.as_deref(), options, observer)?;
        let summary = match &dir {
            Some(dir) => {
                outputs::write_input_bytes(dir, &inputs)?;
                outputs::write(dir, &outcome)?
            }
            None => outputs::summary(&outcome)?,
        };
        Ok(Ran { outcome, summary, rate_check: None })
    };
    let mut results = Vec::new();
    for job in &jobs {
        results.push(test(job, out.map(|o| o.join(&job.dir)), observer)?);
    }
    if options.check_rate {
        for (full, job) in results.iter_mut().zip(jobs_of(&tf.loading.half_rate())) {
            let half = test(&job, out.map(|o| o.join("half-rate").join(&job.dir)), observer)?;
            let rc =
                RateCheck::new(full.outcome.summary.peak_strength_pa, half.outcome.summary.peak_strength_pa)
                    .with_thresholds(&reported(&full.summary), &reported(&half.summary));
            full.summary["rate_check"] = rc.json();
            if let Some(out) = out {
                outputs::write_summary(&out.join(&job.dir), &full.summary)?;
            }
            full.rate_check = Some(rc);
        }
    }
    if let (Loading::Biaxial { list: true, .. }, Some(out)) = (&tf.loading, out) {
        write_series(out, &jobs, &results)?;
    }
    Ok(Finished { specimen, jobs, results })
}

/// Genesis (writing `genesis-report.json` into `out`) or a saved specimen.
fn make_specimen(
    tf: &TestFile,
    material: Option<Material>,
    out: Option<&Path>,
    observer: &mut dyn Observer,
) -> anyhow::Result<Specimen> {
    match &tf.specimen {
        SpecimenSource::File(path) => {
            Specimen::read(path).with_context(|| format!("cannot read the specimen {}", path.display()))
        }
        SpecimenSource::Genesis { material: file, shape, seed } => {
            let m = match material {
                Some(m) => m,
                None => material_file::load(file)?,
            };
            observer.genesis_started(&m, tf);
            let specimen = rockdem_lab::genesis::genesis(&m, *shape, *seed)
                .with_context(|| format!("genesis of {} failed", file.display()))?;
            if let Some(out) = out {
                let path = out.join("genesis-report.json");
                write_atomic(&path, &serde_json::to_vec_pretty(&specimen.report)?)
                    .with_context(|| format!("cannot write {}", path.display()))?;
            }
            Ok(specimen)
        }
    }
}

/// Runs one test on a copy of the specimen, with the observer and, if asked for, the VTK
/// time series of its loading into `dir`, the test's output folder.
fn run_job(
    name: &str,
    tf: &TestFile,
    job: &Job,
    specimen: &Specimen,
    dir: Option<&Path>,
    options: Options,
    observer: &mut dyn Observer,
) -> anyhow::Result<Outcome> {
    let every = options.vtk_every.or(tf.vtk_every);
    let mut series = dir.zip(every).map(|(dir, every)| vtk::Series::new(dir, every));
    // The machine cannot be stopped from here: the first failed snapshot ends the series
    // and is reported once the test is over.
    let mut series_error = None;
    let mut progress = |p: Progress| {
        observer.progress(job, &p);
        if p.phase == "loading"
            && series_error.is_none()
            && let Some(s) = &mut series
            && let Err(e) = s.record(p.world, p.cracks)
        {
            series_error = Some(e);
        }
    };
    let result = job.machine.run(specimen.clone(), &mut progress);
    observer.test_ended();
    let what = match job.sigma3 {
        Some(s) => format!("the {} test at σ3 = {} MPa", tf.test.name(), crate::format::round_sig(s * 1e-6)),
        None => format!("the {} test", tf.test.name()),
    };
    let series_error = series_error.map(|e| e.context(format!("the VTK time series of {what}")));
    match (result, series_error) {
        (Ok(outcome), None) => Ok(outcome),
        (Ok(_), Some(e)) => Err(e),
        (Err(test), series_error) => {
            let test = anyhow::Error::new(test).context(format!("{what} of {name} failed"));
            Err(match series_error {
                Some(e) => anyhow::anyhow!("{test:#}; and {e:#}"),
                None => test,
            })
        }
    }
}

/// The reported CI and CD of a test, in % of its peak.
fn reported(summary: &serde_json::Value) -> [Option<f64>; 2] {
    ["ci", "cd"].map(|k| summary["thresholds"]["chosen"][k]["percent_of_peak"].as_f64())
}

/// The peak, and CI and CD, at the full and at half the loading rate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RateCheck {
    /// Peak strength at the file's rate (Pa).
    pub peak_full_pa: f64,
    /// Peak strength at half of it (Pa).
    pub peak_half_pa: f64,
    /// (half − full)/full.
    pub relative_change: f64,
    /// CI and CD in % of the peak at the full and at half the rate, where both runs report
    /// them.
    pub thresholds: [Option<(f64, f64)>; 2],
}

impl RateCheck {
    /// The check from the two peaks.
    pub fn new(peak_full_pa: f64, peak_half_pa: f64) -> Self {
        RateCheck {
            peak_full_pa,
            peak_half_pa,
            relative_change: (peak_half_pa - peak_full_pa) / peak_full_pa,
            thresholds: [None, None],
        }
    }

    /// With the CI and CD (% of the peak) of the two runs.
    pub fn with_thresholds(self, full: &[Option<f64>; 2], half: &[Option<f64>; 2]) -> Self {
        let pair = |k: usize| full[k].zip(half[k]);
        RateCheck { thresholds: [pair(0), pair(1)], ..self }
    }

    /// Whether the peak changed by less than [`RATE_CHANGE_LIMIT`].
    pub fn ok(&self) -> bool {
        self.relative_change.abs() < RATE_CHANGE_LIMIT
    }

    /// The thresholds that moved by more than [`THRESHOLD_MOVE_LIMIT`] points: name and move.
    pub fn moved_thresholds(&self) -> Vec<(&'static str, f64)> {
        ["CI", "CD"]
            .into_iter()
            .zip(self.thresholds)
            .filter_map(|(name, t)| t.map(|(a, b)| (name, b - a)))
            .filter(|(_, d)| d.abs() > THRESHOLD_MOVE_LIMIT)
            .collect()
    }

    /// The `rate_check` of the summaries.
    pub fn json(&self) -> serde_json::Value {
        let pair = |t: Option<(f64, f64)>| {
            t.map(|(a, b)| json!({"full_percent": a, "half_percent": b, "moved_points": b - a}))
        };
        json!({
            "peak_full_pa": self.peak_full_pa,
            "peak_half_pa": self.peak_half_pa,
            "relative_change": self.relative_change,
            "ci": pair(self.thresholds[0]),
            "cd": pair(self.thresholds[1]),
        })
    }

    /// The thresholds at half the rate for the result table: "CI 78.7 % (+0.4)".
    pub fn describe_thresholds(&self) -> String {
        ["CI", "CD"]
            .into_iter()
            .zip(self.thresholds)
            .filter_map(|(name, t)| t.map(|(a, b)| format!(", {name} {b:.1} % ({:+.1})", b - a)))
            .collect()
    }
}

/// `DIR/envelope.csv` and `DIR/summary.json` of a biaxial series.
fn write_series(dir: &Path, jobs: &[Job], results: &[Ran]) -> anyhow::Result<()> {
    let points: Vec<(f64, f64)> = jobs
        .iter()
        .zip(results)
        .map(|(j, r)| (j.sigma3.unwrap_or(0.0), r.outcome.summary.peak_strength_pa))
        .collect();
    outputs::write_envelope(dir, &points)?;
    let runs: Vec<serde_json::Value> = jobs
        .iter()
        .zip(results)
        .map(|(j, r)| {
            let o = &r.outcome;
            let mut v = json!({
                "sigma3_pa": j.sigma3.unwrap_or(0.0),
                "sigma1_peak_pa": o.summary.peak_strength_pa,
                "dir": j.dir.display().to_string(),
                "cracks": o.summary.cracks,
                "steps": o.summary.steps,
                "wall_clock_s": o.summary.wall_clock_s,
                "quasi_static_ok": o.summary.quasi_static.ok,
            });
            if let Some(rc) = &r.rate_check {
                v["rate_check"] = rc.json();
            }
            v
        })
        .collect();
    let first = &results[0].outcome.summary;
    let summary = json!({
        "test": "biaxial",
        "seed": first.seed,
        "envelope": "envelope.csv",
        "envelope_fit": envelope_fit(&points),
        "runs": runs,
        "wall_clock_s": results.iter().map(|r| r.outcome.summary.wall_clock_s).sum::<f64>(),
    });
    outputs::write_summary(dir, &summary)
}

/// The strength envelopes of a series (Pa, radians): Mohr-Coulomb, Hoek-Brown with 3 or
/// more confinements, and its equivalent Mohr-Coulomb up to σci/4 (Hoek et al. 2002); each
/// `null` when it cannot be fitted, with the reason under `errors`.
fn envelope_fit(points: &[(f64, f64)]) -> serde_json::Value {
    use rockdem_analysis::envelope;
    let (s3, s1): (Vec<f64>, Vec<f64>) = points.iter().copied().unzip();
    let mut errors = Vec::new();
    let mc = envelope::mohr_coulomb(&s3, &s1).map_err(|e| errors.push(format!("Mohr-Coulomb: {e}"))).ok();
    let hb = envelope::hoek_brown(&s3, &s1).map_err(|e| errors.push(format!("Hoek-Brown: {e}"))).ok();
    let eq = hb.as_ref().map(|hb| envelope::equivalent_mohr_coulomb(hb, hb.sigma_ci / 4.0));
    json!({ "mohr_coulomb": mc, "hoek_brown": hb, "equivalent_mohr_coulomb": eq, "errors": errors })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rate_check_flags_two_percent() {
        let rc = RateCheck::new(10e6, 10.6e6);
        assert!((rc.relative_change - 0.06).abs() < 1e-12 && !rc.ok());
        assert!(RateCheck::new(10e6, 9.85e6).ok());
        assert!(!RateCheck::new(10e6, 9.75e6).ok());
    }

    #[test]
    fn the_rate_check_flags_thresholds_that_move_more_than_two_points() {
        let rc =
            RateCheck::new(10e6, 10e6).with_thresholds(&[Some(78.3), Some(90.9)], &[Some(78.7), Some(96.4)]);
        let moved = rc.moved_thresholds();
        assert_eq!(moved.len(), 1);
        assert_eq!(moved[0].0, "CD");
        assert!((moved[0].1 - 5.5).abs() < 1e-9);
        assert_eq!(rc.describe_thresholds(), ", CI 78.7 % (+0.4), CD 96.4 % (+5.5)");
        // A threshold missing from either run is not compared.
        let rc = RateCheck::new(10e6, 10e6).with_thresholds(&[Some(50.0), None], &[Some(70.0), Some(90.0)]);
        assert_eq!(rc.moved_thresholds(), [("CI", 20.0)]);
        assert_eq!(rc.thresholds[1], None);
    }
}
