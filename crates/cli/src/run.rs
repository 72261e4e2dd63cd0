//! `rockdem run TEST.toml --out DIR`: one laboratory test (or a biaxial series) from a test
//! file: genesis of the specimen (or a saved one), the test machine, and its outputs.
//!
//! DIR receives `summary.json`, `history.csv`, `cracks.csv`, `final.rds` and, after genesis,
//! `genesis-report.json`. A biaxial series (`confinement = [...]`) puts each test in
//! `DIR/sigma3_<value>MPa/` and writes `DIR/envelope.csv` and a `DIR/summary.json` that
//! lists them. `--check-rate` repeats the test at half the loading rate in `DIR/half-rate/`
//! and adds `rate_check` to the summaries (brief §2.6, check 3). `--vtk-every N` (or
//! `record.vtk_every`) adds a ParaView time series of the loading to each test's folder.

use crate::genesis::{describe_shape, round_sig};
use crate::progress::Display;
use crate::test_file::{self, Loading, SpecimenSource, Test, TestFile, sigma3_dir};
use crate::{outputs, vtk};
use anyhow::{Context, bail};
use clap::Args;
use rockdem_engine::EngineError;
use rockdem_lab::atomic::write_atomic;
use rockdem_lab::machines::brazilian::{self, BrazilianSettings};
use rockdem_lab::machines::compression::{self, CompressionSettings};
use rockdem_lab::machines::direct_shear::{self, DirectShearSettings};
use rockdem_lab::machines::direct_tension::{self, DirectTensionSettings};
use rockdem_lab::machines::outcome::{Outcome, Progress, Summary};
use rockdem_lab::material::Material;
use rockdem_lab::specimen::Specimen;
use serde_json::json;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Options of `rockdem run`.
#[derive(Args, Debug)]
pub struct RunArgs {
    /// Test file (TOML with units; see docs/test-file.md).
    pub test: PathBuf,
    /// Output folder (created if missing; files in it are replaced).
    #[arg(long)]
    pub out: PathBuf,
    /// No progress line and no genesis table (warnings and the result are still printed).
    #[arg(long)]
    pub quiet: bool,
    /// Worker threads (default: all cores). The result does not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Repeat the test at half the loading rate into DIR/half-rate/ and report how much the
    /// peak changed (a change of 5 % or more means the rate is too high).
    #[arg(long)]
    pub check_rate: bool,
    /// Write a VTK snapshot of the first loading record and of every N-th after it into
    /// DIR/vtk/, listed in DIR/series.pvd for ParaView (overrides `record.vtk_every`).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
    pub vtk_every: Option<u64>,
}

/// A relative change of the peak at half the rate from this on is a warning: the 2 % the
/// examples' and the calibration's default rates are chosen to meet (issue 15).
pub const RATE_CHANGE_LIMIT: f64 = 0.02;

/// Largest move of CI or CD (points of the peak) at half the loading rate for the thresholds
/// to count as converged in the rate (issue 16).
pub const THRESHOLD_MOVE_LIMIT: f64 = 2.0;

/// One machine run with its settings: data, so that a farmed test can be sent to another
/// process ([`crate::farm`]).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Machine {
    /// UCS or biaxial compression.
    Compression(CompressionSettings),
    /// Brazilian disc.
    Brazilian(BrazilianSettings),
    /// Direct tension.
    DirectTension(DirectTensionSettings),
    /// Direct shear (CNL or CNS).
    DirectShear(DirectShearSettings),
}

impl Machine {
    /// The machine of `loading` at one condition of a study: σ3 of a biaxial test, σn (the
    /// initial one under CNS) of a direct shear; `None` keeps the file's.
    pub fn at(loading: &Loading, condition: Option<f64>) -> Machine {
        match (loading, condition) {
            (Loading::Ucs(s), _) => Machine::Compression(*s),
            (Loading::Biaxial { settings, sigma3, .. }, c) => {
                Machine::Compression(CompressionSettings { confinement: c.unwrap_or(sigma3[0]), ..*settings })
            }
            (Loading::Brazilian(s), _) => Machine::Brazilian(s.clone()),
            (Loading::DirectTension(s), _) => Machine::DirectTension(s.clone()),
            (Loading::DirectShear(s), c) => Machine::DirectShear(DirectShearSettings {
                normal_stress: c.unwrap_or(s.normal_stress),
                ..s.clone()
            }),
        }
    }

    /// Runs the test on `specimen`.
    pub fn run(
        &self,
        specimen: Specimen,
        progress: &mut dyn FnMut(Progress),
    ) -> Result<Outcome, EngineError> {
        match self {
            Machine::Compression(s) => compression::run(specimen, s, progress),
            Machine::Brazilian(s) => brazilian::run(specimen, s, progress),
            Machine::DirectTension(s) => direct_tension::run(specimen, s, progress),
            Machine::DirectShear(s) => direct_shear::run(specimen, s, progress),
        }
    }
}

/// One test of the run: where its outputs go (relative to DIR) and, in a series, its σ3.
struct Job {
    dir: PathBuf,
    sigma3: Option<f64>,
    machine: Machine,
}

/// The tests a loading stands for: one, or one per σ3 of a biaxial list.
fn jobs_of(loading: &Loading) -> Vec<Job> {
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

/// Runs the test file.
pub fn run(args: &RunArgs) -> anyhow::Result<()> {
    let tf = test_file::load(&args.test)?;
    // The material is read before anything is written, so a bad one costs nothing.
    let material = match &tf.specimen {
        SpecimenSource::Genesis { material, .. } => Some(crate::material_file::load(material)?),
        SpecimenSource::File(_) => None,
    };
    let (_, pool) = crate::pool::pool(args.threads)?;
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create the output folder {}", args.out.display()))?;
    pool.install(|| run_file(args, &tf, material))
}

fn run_file(args: &RunArgs, tf: &TestFile, material: Option<Material>) -> anyhow::Result<()> {
    let specimen = make_specimen(args, tf, material)?;
    if let Err(need) = tf.test.check_shape(&specimen.shape) {
        bail!(
            "{}: the {} test needs {need}, but the specimen is a {}",
            args.test.display(),
            tf.test.name(),
            describe_shape(&specimen.shape)
        );
    }
    println!("{}", header(tf, &specimen, &args.out));

    let jobs = jobs_of(&tf.loading);
    let mut inputs = vec![("test.toml", args.test.as_path())];
    if let SpecimenSource::Genesis { material, .. } = &tf.specimen {
        inputs.push(("material.toml", material.as_path()));
    }
    outputs::write_inputs(&args.out, &inputs)?;
    let mut results: Vec<(Outcome, Option<RateCheck>)> = Vec::new();
    let mut summaries = Vec::new();
    for job in &jobs {
        let dir = args.out.join(&job.dir);
        let outcome = run_job(args, tf, job, &specimen, &dir)?;
        outputs::write_inputs(&dir, &inputs)?;
        summaries.push(outputs::write(&dir, &outcome)?);
        results.push((outcome, None));
    }
    if args.check_rate {
        let half_dir = args.out.join("half-rate");
        let runs = results.iter_mut().zip(&mut summaries);
        for (((full, check), summary), job) in runs.zip(jobs_of(&tf.loading.half_rate())) {
            let dir = half_dir.join(&job.dir);
            let half = run_job(args, tf, &job, &specimen, &dir)?;
            outputs::write_inputs(&dir, &inputs)?;
            let half_summary = outputs::write(&dir, &half)?;
            let rc = RateCheck::new(full.summary.peak_strength_pa, half.summary.peak_strength_pa)
                .with_thresholds(&reported(summary), &reported(&half_summary));
            summary["rate_check"] = rc.json();
            outputs::write_summary(&args.out.join(&job.dir), summary)?;
            *check = Some(rc);
        }
    }
    if let Loading::Biaxial { list: true, .. } = tf.loading {
        write_series(&args.out, &jobs, &results)?;
    }

    print!("{}", result_table(tf, &jobs, &results));
    for (job, (outcome, check)) in jobs.iter().zip(&results) {
        let at = job.sigma3.filter(|_| jobs.len() > 1).map(|s| format!(" (σ3 = {} MPa)", mpa(s)));
        let at = at.unwrap_or_default();
        for w in &outcome.summary.quasi_static.warnings {
            eprintln!("warning: {w}{at}");
        }
        let c = &outcome.summary.conditions;
        if let (Some(0.0), Some(along)) = (c.get("central_split"), c.get("split_origin_along_over_r")) {
            eprintln!(
                "warning: the split started {along:.2} R from the centre along the loaded diameter, beyond the \
                 central half: invalid by the ISRM method (its strength is the tensile stress at the centre){at}"
            );
        }
        if let Some(rc) = check {
            for (name, moved) in rc.moved_thresholds() {
                eprintln!(
                    "warning: at half the loading rate {name} moved by {moved:+.1} points of the peak (limit \
                     ±{THRESHOLD_MOVE_LIMIT:.0}){at}: the thresholds are not rate-independent; lower the loading rate"
                );
            }
        }
        if let Some(rc) = check
            && !rc.ok()
        {
            eprintln!(
                "warning: at half the loading rate the peak changed by {:+.1} % (limit ±{:.0} %){at}: the test is \
                 not rate-independent; lower the loading rate",
                100.0 * rc.relative_change,
                100.0 * RATE_CHANGE_LIMIT
            );
        }
    }
    println!("outputs: {}", args.out.display());
    Ok(())
}

/// Genesis (writing `genesis-report.json`) or a saved specimen.
fn make_specimen(args: &RunArgs, tf: &TestFile, material_read: Option<Material>) -> anyhow::Result<Specimen> {
    match (&tf.specimen, material_read) {
        (SpecimenSource::File(path), _) => {
            Specimen::read(path).with_context(|| format!("cannot read the specimen {}", path.display()))
        }
        (SpecimenSource::Genesis { material, shape, seed }, m) => {
            let m = match m {
                Some(m) => m,
                None => crate::material_file::load(material)?,
            };
            if !args.quiet {
                eprintln!("genesis of \"{}\": {}, seed {seed} …", m.name, describe_shape(shape));
            }
            let specimen = rockdem_lab::genesis::genesis(&m, *shape, *seed)
                .with_context(|| format!("genesis of {} failed", material.display()))?;
            let path = args.out.join("genesis-report.json");
            write_atomic(&path, &serde_json::to_vec_pretty(&specimen.report)?)
                .with_context(|| format!("cannot write {}", path.display()))?;
            if !args.quiet {
                eprint!("{}", crate::genesis::format_report(&specimen.report, &m, shape));
            }
            for w in &specimen.report.warnings {
                eprintln!("warning: {w}");
            }
            Ok(specimen)
        }
    }
}

/// Runs one test on a copy of the specimen, with the progress line and, if asked for, the
/// VTK time series of its loading into `dir`, the test's output folder.
fn run_job(
    args: &RunArgs,
    tf: &TestFile,
    job: &Job,
    specimen: &Specimen,
    dir: &Path,
) -> anyhow::Result<Outcome> {
    let display = Display::new(args.quiet);
    let mut series = args.vtk_every.or(tf.vtk_every).map(|every| vtk::Series::new(dir, every));
    // The machine cannot be stopped from here: the first failed snapshot ends the series
    // and is reported once the test is over.
    let mut series_error = None;
    let mut progress = |p: Progress| {
        display.update(&p);
        if p.phase == "loading"
            && series_error.is_none()
            && let Some(s) = &mut series
            && let Err(e) = s.record(p.world, p.cracks)
        {
            series_error = Some(e);
        }
    };
    let result = job.machine.run(specimen.clone(), &mut progress);
    display.finish();
    let what = match job.sigma3 {
        Some(s) => format!("the {} test at σ3 = {} MPa", tf.test.name(), mpa(s)),
        None => format!("the {} test", tf.test.name()),
    };
    let series_error = series_error.map(|e| e.context(format!("the VTK time series of {what}")));
    match (result, series_error) {
        (Ok(outcome), None) => Ok(outcome),
        (Ok(_), Some(e)) => Err(e),
        (Err(test), series_error) => {
            if let Some(e) = series_error {
                eprintln!("error: {e:#}");
            }
            Err(test).with_context(|| format!("{what} of {} failed", args.test.display()))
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

    fn json(&self) -> serde_json::Value {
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
    fn describe_thresholds(&self) -> String {
        ["CI", "CD"]
            .into_iter()
            .zip(self.thresholds)
            .filter_map(|(name, t)| t.map(|(a, b)| format!(", {name} {b:.1} % ({:+.1})", b - a)))
            .collect()
    }
}

/// `DIR/envelope.csv` and `DIR/summary.json` of a biaxial series.
fn write_series(dir: &Path, jobs: &[Job], results: &[(Outcome, Option<RateCheck>)]) -> anyhow::Result<()> {
    let points: Vec<(f64, f64)> = jobs
        .iter()
        .zip(results)
        .map(|(j, (o, _))| (j.sigma3.unwrap_or(0.0), o.summary.peak_strength_pa))
        .collect();
    outputs::write_envelope(dir, &points)?;
    let runs: Vec<serde_json::Value> = jobs
        .iter()
        .zip(results)
        .map(|(j, (o, rc))| {
            let mut v = json!({
                "sigma3_pa": j.sigma3.unwrap_or(0.0),
                "sigma1_peak_pa": o.summary.peak_strength_pa,
                "dir": j.dir.display().to_string(),
                "cracks": o.summary.cracks,
                "steps": o.summary.steps,
                "wall_clock_s": o.summary.wall_clock_s,
                "quasi_static_ok": o.summary.quasi_static.ok,
            });
            if let Some(rc) = rc {
                v["rate_check"] = rc.json();
            }
            v
        })
        .collect();
    let first = &results[0].0.summary;
    let summary = json!({
        "test": "biaxial",
        "seed": first.seed,
        "envelope": "envelope.csv",
        "envelope_fit": envelope_fit(&points),
        "runs": runs,
        "wall_clock_s": results.iter().map(|(o, _)| o.summary.wall_clock_s).sum::<f64>(),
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

/// `v` in MPa with at most 6 significant decimals and no trailing zeros.
fn mpa(v: f64) -> String {
    round_sig(v * 1e-6)
}

/// The one-line header: test, conditions, specimen, rate, output folder.
fn header(tf: &TestFile, specimen: &Specimen, out: &Path) -> String {
    let conditions = match &tf.loading {
        Loading::Biaxial { sigma3, .. } => {
            let list: Vec<String> = sigma3.iter().map(|&s| mpa(s)).collect();
            format!(" at σ3 = {} MPa", list.join(", "))
        }
        Loading::DirectShear(s) => match s.normal_stiffness {
            Some(k) => {
                format!(" at σn0 = {} MPa, CNS k = {} GPa/m", mpa(s.normal_stress), round_sig(k * 1e-9))
            }
            None => format!(" at σn = {} MPa (CNL)", mpa(s.normal_stress)),
        },
        _ => String::new(),
    };
    format!(
        "rockdem run: {}{conditions} on \"{}\", {} of {} grains, seed {}, {} → {}",
        tf.test.name(),
        specimen.material.name,
        describe_shape(&specimen.shape),
        specimen.report.particles,
        specimen.report.seed,
        tf.loading.rate(),
        out.display()
    )
}

/// A summary value with a unit suffix, in the units people read: `_pa` in MPa (GPa for
/// moduli), `_pa_per_m` in GPa/m, `_deg` in degrees.
fn format_keyed(key: &str, v: f64) -> (String, String) {
    if let Some(name) = key.strip_suffix("_pa_per_m") {
        (name.replace('_', " "), format!("{:.4} GPa/m", v * 1e-9))
    } else if let Some(name) = key.strip_suffix("_pa") {
        if name.contains("modulus") {
            (name.replace('_', " "), format!("{:.4} GPa", v * 1e-9))
        } else {
            (name.replace('_', " "), format!("{:.4} MPa", v * 1e-6))
        }
    } else if let Some(name) = key.strip_suffix("_deg") {
        (name.replace('_', " "), format!("{v:.2} deg"))
    } else {
        (key.replace('_', " "), format!("{v:.4}"))
    }
}

/// The name the test gives its peak.
fn peak_name(test: Test) -> &'static str {
    match test {
        Test::Ucs => "UCS",
        Test::Biaxial => "σ1 at peak",
        Test::Brazilian => "Brazilian tensile strength",
        Test::DirectTension => "tensile strength",
        Test::DirectShear => "peak shear stress",
    }
}

/// The result table: per test, the peak, the moduli, the cracks, the steps and the
/// wall-clock time; for a series, also the envelope.
fn result_table(tf: &TestFile, jobs: &[Job], results: &[(Outcome, Option<RateCheck>)]) -> String {
    let mut s = String::new();
    let row = |s: &mut String, label: &str, value: String| {
        let _ = writeln!(s, "  {label:<28}{value}");
    };
    for (job, (o, rc)) in jobs.iter().zip(results) {
        let sum: &Summary = &o.summary;
        match job.sigma3 {
            Some(s3) if jobs.len() > 1 => {
                let _ = writeln!(s, "σ3 = {} MPa ({}):", mpa(s3), job.dir.display());
            }
            _ => {
                let _ = writeln!(s, "result:");
            }
        }
        row(&mut s, peak_name(tf.test), format!("{:.4} MPa", sum.peak_strength_pa * 1e-6));
        for (k, &v) in &sum.moduli {
            let (name, value) = format_keyed(k, v);
            row(&mut s, &name, value);
        }
        if let Some(along) = sum.conditions.get("split_origin_along_over_r") {
            let valid =
                if sum.conditions.get("central_split") == Some(&1.0) { "central" } else { "off-centre" };
            row(&mut s, "split origin", format!("{along:.2} R from the centre ({valid}, ISRM)"));
        }
        let c = &sum.cracks;
        row(
            &mut s,
            "cracks",
            format!(
                "{} ({} tension, {} shear), {} before the peak",
                c.total, c.tension, c.shear, sum.cracks_before_peak
            ),
        );
        if let Some(cat) = &o.acoustic {
            let a = &cat.summary;
            let types: Vec<String> =
                a.source_types.iter().filter(|(_, n)| **n > 0).map(|(k, n)| format!("{n} {k}")).collect();
            row(&mut s, "AE events", format!("{} ({})", a.events, types.join(", ")));
            let b = match &a.b_value {
                Some(b) => format!(
                    "{:.2} ± {:.2} ({} events from Mc {:.2})",
                    b.b, b.uncertainty_aki, b.events, b.completeness
                ),
                None => a.b_value_error.clone().unwrap_or_default(),
            };
            row(&mut s, "AE b-value", b);
        }
        row(&mut s, "steps", format!("{} of {:.3e} s", sum.steps, sum.timestep_s));
        let qs = &sum.quasi_static;
        row(
            &mut s,
            "quasi-static",
            format!(
                "{} (inertial number {:.2e}, KE/SE {:.2e})",
                if qs.ok { "yes" } else { "no" },
                qs.inertial_number,
                qs.kinetic_to_strain_energy
            ),
        );
        if let Some(rc) = rc {
            row(
                &mut s,
                "at half the rate",
                format!(
                    "{:.4} MPa ({:+.2} %){}",
                    rc.peak_half_pa * 1e-6,
                    100.0 * rc.relative_change,
                    rc.describe_thresholds()
                ),
            );
        }
        row(&mut s, "wall-clock", format!("{:.1} s", sum.wall_clock_s));
    }
    if jobs.len() > 1 {
        let _ = writeln!(s, "envelope (envelope.csv):\n  {:>10}  {:>14}", "σ3 MPa", "σ1 peak MPa");
        for (job, (o, _)) in jobs.iter().zip(results) {
            let _ = writeln!(
                s,
                "  {:>10}  {:>14.4}",
                mpa(job.sigma3.unwrap_or(0.0)),
                o.summary.peak_strength_pa * 1e-6
            );
        }
    }
    s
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

    #[test]
    fn summary_keys_read_in_their_units() {
        assert_eq!(format_keyed("youngs_modulus_secant_pa", 5.96e9).1, "5.9600 GPa");
        assert_eq!(format_keyed("shear_stiffness_pa_per_m", 2e9).1, "2.0000 GPa/m");
        assert_eq!(format_keyed("dilation_angle_deg", 7.0).1, "7.00 deg");
        assert_eq!(format_keyed("poissons_ratio", 0.15), ("poissons ratio".into(), "0.1500".into()));
    }
}
