//! `rockdem envelope FILE.csv --sigma3 COL --sigma1 COL`: strength envelopes of triaxial
//! (biaxial) peak strengths, one test per row: linear Mohr-Coulomb, intact Hoek-Brown and
//! the equivalent Mohr-Coulomb of the Hoek-Brown fit up to σ3max (Hoek, Carranza-Torres &
//! Corkum 2002). Results are printed in MPa and degrees; `--json` prints them as the JSON
//! documented in docs/outputs.md.
//!
//! Columns with a bracketed unit (`sigma3 [MPa]`) are read in it; columns without one in
//! `--units` if given, else in pascals (SI), so `envelope.csv` of `rockdem run` (columns
//! `sigma3_pa`, `sigma1_peak_pa`) needs no option.

use clap::Args;
use rockdem_io::envelope::{self, Envelopes, local_mi};
use rockdem_io::format::sig;
use rockdem_io::table::{Column, UnitSource};
use std::fmt::Write as _;
use std::path::PathBuf;

/// Options of `rockdem envelope`.
#[derive(Args, Debug)]
pub struct EnvelopeArgs {
    /// CSV file of peak strengths: a header row, then one test per row.
    pub file: PathBuf,
    /// Column of the confining stress σ3 (its name, with or without the [unit]).
    #[arg(long)]
    pub sigma3: String,
    /// Column of the major principal stress at peak σ1.
    #[arg(long)]
    pub sigma1: String,
    /// Unit of the stress columns whose names carry no [unit] (e.g. MPa). Default: Pa (SI).
    #[arg(long)]
    pub units: Option<String>,
    /// Upper end of the σ3 range of the equivalent Mohr-Coulomb (default σci/4 of the
    /// Hoek-Brown fit). With a unit (5MPa); a bare number is in --units, or Pa without it.
    #[arg(long)]
    pub sigma3_max: Option<String>,
    /// Print the results as JSON (keys in docs/outputs.md) instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Also draw the tests and the fitted criteria as PLOT.png and PLOT.svg.
    #[arg(long, value_name = "PLOT")]
    pub plot: Option<PathBuf>,
}

/// Runs the command.
pub fn run(args: &EnvelopeArgs) -> anyhow::Result<()> {
    let (env, warnings) = envelope::read(
        &args.file,
        &args.sigma3,
        &args.sigma1,
        args.units.as_deref(),
        args.sigma3_max.as_deref(),
    )?;
    for w in &warnings {
        eprintln!("warning: {w}");
    }
    if let Some(stem) = &args.plot {
        let points: Vec<(f64, f64)> =
            env.sigma3.values.iter().copied().zip(env.sigma1.values.iter().copied()).collect();
        rockdem_io::figures::envelope_with(&points, Some(&env.mc), env.hb.as_ref().ok(), stem)?;
    }
    if args.json {
        crate::stdout::print(&format!(
            "{}\n",
            serde_json::to_string_pretty(&envelope::to_json(&args.file, &env))?
        ))?;
    } else {
        crate::stdout::print(&format_table(args, &env))?;
    }
    Ok(())
}

fn mpa(v: f64) -> f64 {
    v / 1e6 + 0.0
}

/// How the columns were read, in words.
fn read_as(c: &Column) -> String {
    match &c.unit {
        UnitSource::Bracket(u) => format!("`{}` in {u}", c.name),
        UnitSource::Default(u) => format!("`{}` in {u} (--units)", c.name),
        UnitSource::Si => format!("`{}` in Pa", c.name),
    }
}

/// The results as a table for the terminal.
pub fn format_table(args: &EnvelopeArgs, env: &Envelopes) -> String {
    let mut s = String::new();
    let (s3, s1) = (&env.sigma3.values, &env.sigma1.values);
    let lo = s3.iter().fold(f64::INFINITY, |a, &b| a.min(b));
    let hi = s3.iter().fold(0.0f64, |a, &b| a.max(b));
    let _ = writeln!(
        s,
        "strength envelope of {}: {} tests, σ3 from {} to {} MPa",
        args.file.display(),
        s3.len(),
        sig(mpa(lo)),
        sig(mpa(hi))
    );
    let _ = writeln!(s, "  read {} and {}", read_as(&env.sigma3), read_as(&env.sigma1));
    let row = |s: &mut String, label: &str, value: String| {
        let _ = writeln!(s, "  {label:<24}{value}");
    };

    let mc = &env.mc;
    let _ = writeln!(s, "\nMohr-Coulomb: σ1 = σc + k·σ3, least squares on σ1");
    row(&mut s, "cohesion c", format!("{} MPa", sig(mpa(mc.cohesion))));
    row(&mut s, "friction angle φ", format!("{}°", sig(mc.phi.to_degrees())));
    row(&mut s, "σc (intercept)", format!("{} MPa", sig(mpa(mc.ucs))));
    row(&mut s, "k (slope)", sig(mc.slope));
    row(&mut s, "R²", format!("{:.4}", mc.r_squared));
    row(&mut s, "T0 = σc/k", format!("{} MPa  (uniaxial tension, σ1 = 0)", sig(mpa(mc.tensile_strength))));
    row(&mut s, "c·cot φ", format!("{} MPa  (apex, σ1 = σ3)", sig(mpa(mc.tensile_apex))));

    let _ = writeln!(s, "\nHoek-Brown, intact rock (s = 1, a = 0.5): σ1 = σ3 + σci·√(mi·σ3/σci + 1)");
    match &env.hb {
        Ok(hb) => {
            let pm = |v: f64, se: f64, unit: &str| format!("{} ± {}{unit}", sig(v), sig(se));
            row(&mut s, "σci", pm(mpa(hb.sigma_ci), mpa(hb.sigma_ci_std_error), " MPa"));
            row(&mut s, "mi", pm(hb.mi, hb.mi_std_error, ""));
            row(&mut s, "R²", format!("{:.4}", hb.r_squared));
            row(&mut s, "rms residual", format!("{} MPa", sig(mpa(hb.rms_residual))));
            row(&mut s, "σt", format!("{} MPa  (uniaxial tension, σ1 = 0)", sig(mpa(hb.tensile_strength))));
            row(&mut s, "σci/mi", format!("{} MPa  (apex, σ1 = σ3)", sig(mpa(hb.tensile_apex))));
            row(&mut s, "iterations", hb.iterations.to_string());
        }
        Err(e) => {
            let _ = writeln!(s, "  not fitted: {e}");
        }
    }

    if let Some((eq, default)) = &env.equivalent {
        let why = if *default { " (σci/4)" } else { "" };
        let _ = writeln!(
            s,
            "\nequivalent Mohr-Coulomb (Hoek, Carranza-Torres & Corkum 2002), σ3 up to {} MPa{why}",
            sig(mpa(eq.sigma3_max))
        );
        row(&mut s, "cohesion c'", format!("{} MPa", sig(mpa(eq.cohesion))));
        row(&mut s, "friction angle φ'", format!("{}°", sig(eq.phi.to_degrees())));
        row(&mut s, "σc'", format!("{} MPa", sig(mpa(eq.ucs))));
        row(
            &mut s,
            "T0' = σc'/k'",
            format!("{} MPa  (uniaxial tension, σ1 = 0)", sig(mpa(eq.tensile_strength))),
        );
    }

    let _ = writeln!(
        s,
        "\n  {:>5} {:>10} {:>10} {:>10} {:>10} {:>10}",
        "row", "σ3 (MPa)", "σ1 (MPa)", "MC σ1", "HB σ1", "local mi"
    );
    let local = local_mi(env);
    for i in 0..s3.len() {
        let hb = env.hb.as_ref().map_or("–".to_string(), |hb| sig(mpa(hb.sigma1(s3[i]))));
        let _ = writeln!(
            s,
            "  {:>5} {:>10} {:>10} {:>10} {:>10} {:>10}",
            env.sigma3.rows[i],
            sig(mpa(s3[i])),
            sig(mpa(s1[i])),
            sig(mpa(mc.sigma1(s3[i]))),
            hb,
            local[i].map_or("–".to_string(), sig)
        );
    }
    if env.hb.is_ok() {
        let _ = writeln!(
            s,
            "  local mi = (σci/σ3)·[((σ1 − σ3)/σci)² − 1] with the fitted σci: it falls with σ3 on a concave \
             envelope, rises on a convex one"
        );
    }
    s
}
