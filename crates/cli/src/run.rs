//! `rockdem run TEST.toml --out DIR`: one laboratory test (or a biaxial series) from a test
//! file: genesis of the specimen (or a saved one), the test machine, and its outputs.
//!
//! DIR receives `summary.json`, `history.csv`, `cracks.csv`, `final.rds` and, after genesis,
//! `genesis-report.json`. A biaxial series (`confinement = [...]`) puts each test in
//! `DIR/sigma3_<value>MPa/` and writes `DIR/envelope.csv` and a `DIR/summary.json` that
//! lists them. `--check-rate` repeats the test at half the loading rate in `DIR/half-rate/`
//! and adds `rate_check` to the summaries (brief §2.6, check 3). `--vtk-every N` (or
//! `record.vtk_every`) adds a ParaView time series of the loading to each test's folder.

use crate::progress::Display;
use clap::Args;
use rockdem_io::format::round_sig;
use rockdem_io::shape::describe_shape;
use rockdem_io::test_file::{Loading, SpecimenSource, Test, TestFile};
use rockdem_io::test_run::{self, Job, Observer, Options, Ran};
use rockdem_lab::machines::outcome::{Progress, Summary};
use rockdem_lab::material::Material;
use rockdem_lab::specimen::Specimen;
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

/// Runs the test file.
pub fn run(args: &RunArgs) -> anyhow::Result<()> {
    let prepared = test_run::prepare(&args.test)?;
    let (_, pool) = crate::pool::pool(args.threads)?;
    let options = Options { check_rate: args.check_rate, vtk_every: args.vtk_every };
    let tf = prepared.file.clone();
    let mut terminal = Terminal { args, tf: &tf, display: None };
    let finished = pool.install(|| test_run::run(prepared, Some(&args.out), options, &mut terminal))?;
    print!("{}", result_table(&tf, &finished.jobs, &finished.results));
    for w in finished.warnings() {
        eprintln!("warning: {w}");
    }
    println!("outputs: {}", args.out.display());
    Ok(())
}

/// The terminal's view of a run: the genesis table, the header line and the progress line.
struct Terminal<'a> {
    args: &'a RunArgs,
    tf: &'a TestFile,
    display: Option<Display>,
}

impl Observer for Terminal<'_> {
    fn genesis_started(&mut self, material: &Material, tf: &TestFile) {
        if let (false, SpecimenSource::Genesis { shape, seed, .. }) = (self.args.quiet, &tf.specimen) {
            eprintln!("genesis of \"{}\": {}, seed {seed} …", material.name, describe_shape(shape));
        }
    }

    fn specimen_ready(&mut self, specimen: &Specimen, made: bool) {
        if made {
            if !self.args.quiet {
                eprint!(
                    "{}",
                    crate::genesis::format_report(&specimen.report, &specimen.material, &specimen.shape)
                );
            }
            for w in &specimen.report.warnings {
                eprintln!("warning: {w}");
            }
        }
        println!("{}", header(self.tf, specimen, &self.args.out));
    }

    fn progress(&mut self, _job: &Job, p: &Progress) {
        self.display.get_or_insert_with(|| Display::new(self.args.quiet)).update(p);
    }

    fn test_ended(&mut self) {
        if let Some(d) = self.display.take() {
            d.finish();
        }
    }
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
fn result_table(tf: &TestFile, jobs: &[Job], results: &[Ran]) -> String {
    let mut s = String::new();
    let row = |s: &mut String, label: &str, value: String| {
        let _ = writeln!(s, "  {label:<28}{value}");
    };
    for (job, ran) in jobs.iter().zip(results) {
        let (o, rc) = (&ran.outcome, &ran.rate_check);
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
        if let Some(&n) = sum.conditions.get("escaped_grains").filter(|&&n| n > 0.0) {
            row(&mut s, "escaped grains", format!("{n} (stopped outside the machine, docs/test-file.md)"));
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
        for (job, r) in jobs.iter().zip(results) {
            let _ = writeln!(
                s,
                "  {:>10}  {:>14.4}",
                mpa(job.sigma3.unwrap_or(0.0)),
                r.outcome.summary.peak_strength_pa * 1e-6
            );
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summary_keys_read_in_their_units() {
        assert_eq!(format_keyed("youngs_modulus_secant_pa", 5.96e9).1, "5.9600 GPa");
        assert_eq!(format_keyed("shear_stiffness_pa_per_m", 2e9).1, "2.0000 GPa/m");
        assert_eq!(format_keyed("dilation_angle_deg", 7.0).1, "7.00 deg");
        assert_eq!(format_keyed("poissons_ratio", 0.15), ("poissons ratio".into(), "0.1500".into()));
    }
}
