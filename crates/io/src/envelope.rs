//! Strength envelopes of triaxial
//! (biaxial) peak strengths, one test per row: linear Mohr-Coulomb, intact Hoek-Brown and
//! the equivalent Mohr-Coulomb of the Hoek-Brown fit up to σ3max (Hoek, Carranza-Torres &
//! Corkum 2002). `to_json` gives them as the JSON of
//! docs/outputs.md, in MPa and degrees.
//!
//! Columns with a bracketed unit (`sigma3 [MPa]`) are read in it; columns without one in
//! `--units` if given, else in pascals (SI), so `envelope.csv` of `rockdem run` (columns
//! `sigma3_pa`, `sigma1_peak_pa`) needs no option.

use crate::format::sig;
use crate::table::{Column, Table, UnitSource};
use crate::units::{self, Kind};
use anyhow::{anyhow, bail};
use rockdem_analysis::envelope::{
    self, EnvelopeError, EquivalentMc, HoekBrown, MohrCoulomb, equivalent_mohr_coulomb,
};
use serde_json::{Value, json};
use std::path::Path;

/// The fitted envelopes and the columns they were fitted to, in SI and radians.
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

/// Reads columns `sigma3` and `sigma1` of `file` (a bare name in `units`, else Pa) and fits
/// the envelopes, up to `sigma3_max` (with a unit; a bare number in `units`); also returns the
/// warnings.
pub fn read(
    file: &Path,
    sigma3: &str,
    sigma1: &str,
    units: Option<&str>,
    sigma3_max: Option<&str>,
) -> anyhow::Result<(Envelopes, Vec<String>)> {
    let scale = crate::table::pressure_units(units)?;
    let sigma3_max = sigma3_max.map(|text| parse_sigma3_max(text, scale, units)).transpose()?;
    let table = Table::read(file)?;
    let sigma3 = table.column(sigma3, Kind::Pressure, units)?;
    let sigma1 = table.column(sigma1, Kind::Pressure, units)?;
    fit(sigma3, sigma1, sigma3_max)
}

/// Fits the envelopes to columns however they were read (a file, or arrays from Python), up
/// to `sigma3_max` (Pa; default σci/4 of the Hoek-Brown fit); also returns the warnings.
pub fn fit(
    sigma3: Column,
    sigma1: Column,
    sigma3_max: Option<f64>,
) -> anyhow::Result<(Envelopes, Vec<String>)> {
    if sigma3.values.len() != sigma1.values.len() {
        bail!(
            "{}: {} values of σ3 and {} of σ1: expected one of each per test",
            sigma3.file.display(),
            sigma3.values.len(),
            sigma1.values.len()
        );
    }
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

fn mpa(v: f64) -> f64 {
    v / 1e6 + 0.0
}

/// The local Hoek-Brown mi of each test, from the fitted σci.
pub fn local_mi(env: &Envelopes) -> Vec<Option<f64>> {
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
pub fn to_json(file: &Path, env: &Envelopes) -> Value {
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
        "file": file.display().to_string(),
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
