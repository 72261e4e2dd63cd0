//! `rockdem envelope FILE.csv --sigma3 COL --sigma1 COL`: strength envelopes of triaxial
//! (biaxial) peak strengths, one test per row: linear Mohr-Coulomb, intact Hoek-Brown and
//! the equivalent Mohr-Coulomb of the Hoek-Brown fit up to σ3max (Hoek, Carranza-Torres &
//! Corkum 2002). Results are printed in MPa and degrees; `--json` prints them as the JSON
//! documented in docs/outputs.md.
//!
//! Columns with a bracketed unit (`sigma3 [MPa]`) are read in it; columns without one in
//! `--units` if given, else in pascals (SI), so `envelope.csv` of `rockdem run` (columns
//! `sigma3_pa`, `sigma1_peak_pa`) needs no option.

use crate::table::{Column, Table, UnitSource};
use crate::units::{self, Kind};
use anyhow::{anyhow, bail};
use clap::Args;
use rockdem_analysis::envelope::{
    self, EnvelopeError, EquivalentMc, HoekBrown, MohrCoulomb, equivalent_mohr_coulomb,
};
use serde_json::{Value, json};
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

/// All results of the command, in SI and radians.
#[derive(Clone, Debug)]
pub struct Envelopes {
    /// σ3 column.
    pub sigma3: Column,
    /// σ1 column.
    pub sigma1: Column,
    /// The Mohr-Coulomb fit.
    pub mc: MohrCoulomb,
    /// The Hoek-Brown fit, or why there is none.
    pub hb: Result<HoekBrown, String>,
    /// The equivalent Mohr-Coulomb and whether σ3max was the default σci/4.
    pub equivalent: Option<(EquivalentMc, bool)>,
}

/// Runs the command.
pub fn run(args: &EnvelopeArgs) -> anyhow::Result<()> {
    let (env, warnings) = compute(args)?;
    for w in &warnings {
        eprintln!("warning: {w}");
    }
    if let Some(stem) = &args.plot {
        let points: Vec<(f64, f64)> =
            env.sigma3.values.iter().copied().zip(env.sigma1.values.iter().copied()).collect();
        crate::figures::envelope_with(&points, Some(&env.mc), env.hb.as_ref().ok(), stem)?;
    }
    if args.json {
        crate::stdout::print(&format!("{}\n", serde_json::to_string_pretty(&to_json(args, &env))?))?;
    } else {
        crate::stdout::print(&format_table(args, &env))?;
    }
    Ok(())
}

/// SI value of one `--units`, checked to be a pressure.
fn default_scale(units: Option<&str>) -> anyhow::Result<f64> {
    let Some(u) = units else { return Ok(1.0) };
    units::parse(&format!("1 {u}"), Kind::Pressure).map_err(|e| anyhow!("--units {u}: {}", e.expectation()))
}

/// Reads the file and fits the envelopes; also returns the warnings.
pub fn compute(args: &EnvelopeArgs) -> anyhow::Result<(Envelopes, Vec<String>)> {
    let scale = default_scale(args.units.as_deref())?;
    let sigma3_max = args
        .sigma3_max
        .as_deref()
        .map(|text| parse_sigma3_max(text, scale, args.units.as_deref()))
        .transpose()?;
    let table = Table::read(&args.file)?;
    let sigma3 = table.column(&args.sigma3, Kind::Pressure, args.units.as_deref())?;
    let sigma1 = table.column(&args.sigma1, Kind::Pressure, args.units.as_deref())?;
    let mut warnings = Vec::new();
    for col in [&sigma3, &sigma1] {
        if let Some(hint) = unit_hint(col) {
            warnings.push(format!(
                "column `{}` has no [unit] and no --units was given, so it is read in Pa; if it is in {hint}, \
                 pass --units {hint}",
                col.name
            ));
        }
    }

    let (s3, s1) = (&sigma3.values, &sigma1.values);
    let mc = envelope::mohr_coulomb(s3, s1).map_err(|e| explain(&e, &sigma3, &sigma1))?;
    let hb = envelope::hoek_brown(s3, s1).map_err(|e| explain(&e, &sigma3, &sigma1).to_string());
    let equivalent = match &hb {
        Ok(hb) => {
            let (s3max, default) = match sigma3_max {
                Some(v) => (v, false),
                None => (envelope::default_sigma3_max(hb), true),
            };
            let top = s3.iter().fold(0.0f64, |a, &b| a.max(b));
            if s3max > top * (1.0 + 1e-9) {
                warnings.push(format!(
                    "σ3max = {} MPa is above the largest σ3 tested ({} MPa): the equivalent Mohr-Coulomb \
                     extrapolates the Hoek-Brown fit",
                    sig(s3max * 1e-6),
                    sig(top * 1e-6)
                ));
            }
            Some((equivalent_mohr_coulomb(hb, s3max), default))
        }
        Err(e) => {
            warnings.push(format!("no Hoek-Brown fit, so no equivalent Mohr-Coulomb: {e}"));
            None
        }
    };
    Ok((Envelopes { sigma3, sigma1, mc, hb, equivalent }, warnings))
}

/// `--sigma3-max`: a pressure with a unit, or a bare number in the `--units`.
fn parse_sigma3_max(text: &str, scale: f64, units: Option<&str>) -> anyhow::Result<f64> {
    let value = match text.trim().parse::<f64>() {
        Ok(v) => v * scale,
        Err(_) => units::parse(text, Kind::Pressure).map_err(|e| anyhow!("--sigma3-max {e}"))?,
    };
    if !value.is_finite() || value < 0.0 {
        let unit = units.unwrap_or("Pa");
        bail!("--sigma3-max {text}: expected a confining stress ≥ 0 (a bare number is in {unit})");
    }
    Ok(value)
}

/// A unit a column name without brackets seems to end in (`sigma3_mpa` → MPa), when it was
/// read as Pa.
fn unit_hint(col: &Column) -> Option<&'static str> {
    if col.unit != UnitSource::Si {
        return None;
    }
    let suffix = col.name.rsplit(['_', ' ', '-', '(']).next()?.trim_end_matches(')').to_ascii_lowercase();
    match suffix.as_str() {
        "kpa" => Some("kPa"),
        "mpa" => Some("MPa"),
        "gpa" => Some("GPa"),
        _ => None,
    }
}

/// An envelope error in the words of the file: rows and columns instead of point indices.
fn explain(e: &EnvelopeError, sigma3: &Column, sigma1: &Column) -> anyhow::Error {
    let in_unit = |c: &Column, v: f64| format!("{} {}", v / c.scale, c.unit_label());
    let at = |i: usize| sigma3.error_at(i, "");
    match *e {
        EnvelopeError::NegativeSigma3 { index, sigma3: v } => anyhow!(sigma3.error_at(
            index,
            format!("σ3 = {} is negative (tension); the envelopes are fitted to σ3 ≥ 0", in_unit(sigma3, v))
        )),
        EnvelopeError::Sigma1BelowSigma3 { index, sigma3: v3, sigma1: v1 } => {
            let where_ = at(index);
            anyhow!(
                "{}: row {}: σ1 (`{}`) = {} is below σ3 (`{}`) = {}",
                where_.file.display(),
                where_.row.unwrap_or(0),
                sigma1.name,
                in_unit(sigma1, v1),
                sigma3.name,
                in_unit(sigma3, v3)
            )
        }
        EnvelopeError::NonFinite { index, .. } => {
            let where_ = at(index);
            anyhow!("{}: row {}: {e}", where_.file.display(), where_.row.unwrap_or(0))
        }
        EnvelopeError::NoSpread { sigma3: v } => anyhow!(
            "{}: every test has σ3 = {}; an envelope needs at least two confinements",
            sigma3.file.display(),
            in_unit(sigma3, v)
        ),
        _ => anyhow!("{}: {e}", sigma3.file.display()),
    }
}

/// `v` with 4 significant digits, without trailing zeros.
pub fn sig(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{}", v + 0.0);
    }
    let digits = (3 - v.abs().log10().floor() as i32).max(0) as usize;
    let s = format!("{v:.digits$}");
    let s = if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.') } else { &s };
    if s == "-0" { "0".into() } else { s.to_string() }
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

/// The local mi of each test with the fitted σci (none without a Hoek-Brown fit, or at σ3 = 0).
fn local_mi(env: &Envelopes) -> Vec<Option<f64>> {
    match &env.hb {
        Ok(hb) => envelope::local_mi(hb.sigma_ci, &env.sigma3.values, &env.sigma1.values),
        Err(_) => vec![None; env.sigma3.values.len()],
    }
}

fn unit_json(c: &Column) -> Value {
    match &c.unit {
        UnitSource::Bracket(u) | UnitSource::Default(u) => json!(u),
        UnitSource::Si => json!("Pa"),
    }
}

/// The results as the JSON of docs/outputs.md: stresses in MPa, angles in degrees.
pub fn to_json(args: &EnvelopeArgs, env: &Envelopes) -> Value {
    let mc = &env.mc;
    let (s3, s1) = (&env.sigma3.values, &env.sigma1.values);
    let hb = env.hb.as_ref().ok();
    let local = local_mi(env);
    let data: Vec<Value> = (0..s3.len())
        .map(|i| {
            json!({
                "row": env.sigma3.rows[i],
                "sigma3_mpa": mpa(s3[i]),
                "sigma1_mpa": mpa(s1[i]),
                "mohr_coulomb_sigma1_mpa": mpa(mc.sigma1(s3[i])),
                "hoek_brown_sigma1_mpa": hb.map(|hb| mpa(hb.sigma1(s3[i]))),
                "local_mi": local[i],
            })
        })
        .collect();
    json!({
        "file": args.file.display().to_string(),
        "sigma3_column": { "name": env.sigma3.name, "unit": unit_json(&env.sigma3) },
        "sigma1_column": { "name": env.sigma1.name, "unit": unit_json(&env.sigma1) },
        "points": s3.len(),
        "mohr_coulomb": {
            "cohesion_mpa": mpa(mc.cohesion),
            "phi_deg": mc.phi.to_degrees(),
            "ucs_mpa": mpa(mc.ucs),
            "slope": mc.slope,
            "r_squared": mc.r_squared,
            "tensile_strength_mpa": mpa(mc.tensile_strength),
            "tensile_apex_mpa": mpa(mc.tensile_apex),
        },
        "hoek_brown": hb.map(|hb| json!({
            "sigma_ci_mpa": mpa(hb.sigma_ci),
            "sigma_ci_std_error_mpa": mpa(hb.sigma_ci_std_error),
            "mi": hb.mi,
            "mi_std_error": hb.mi_std_error,
            "r_squared": hb.r_squared,
            "rms_residual_mpa": mpa(hb.rms_residual),
            "iterations": hb.iterations,
            "tensile_strength_mpa": mpa(hb.tensile_strength),
            "tensile_apex_mpa": mpa(hb.tensile_apex),
        })),
        "hoek_brown_error": env.hb.as_ref().err(),
        "equivalent_mohr_coulomb": env.equivalent.as_ref().map(|(eq, default)| json!({
            "sigma3_max_mpa": mpa(eq.sigma3_max),
            "sigma3_max_default": default,
            "sigma3n": eq.sigma3n,
            "cohesion_mpa": mpa(eq.cohesion),
            "phi_deg": eq.phi.to_degrees(),
            "ucs_mpa": mpa(eq.ucs),
            "slope": eq.slope,
            "tensile_strength_mpa": mpa(eq.tensile_strength),
            "tensile_apex_mpa": mpa(eq.tensile_apex),
        })),
        "data": data,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn four_significant_digits() {
        assert_eq!(sig(12.3456), "12.35");
        assert_eq!(sig(0.0012346), "0.001235");
        assert_eq!(sig(33.40), "33.4");
        assert_eq!(sig(12345.6), "12346");
        assert_eq!(sig(-0.0), "0");
        assert_eq!(sig(4.0), "4");
    }
}
