//! The outputs of `rockdem calibrate` (docs/calibration.md, "Outputs"): the calibrated
//! material file, `summary.json`, the convergence and envelope figures, and `report.html`,
//! one self-contained page that sets the laboratory values beside the model's the way rock
//! mechanics papers do, so a calibration can be judged and cited from its folder alone.

use crate::format::sig;
use crate::material_writer::{self, Origin, quantity_text};
use crate::report::{STYLE, escape, images};
use crate::{figures, plots};
use anyhow::Context;
use rockdem_analysis::envelope::{self, HoekBrown, MohrCoulomb};
use rockdem_lab::atomic::write_atomic;
use rockdem_lab::calibration::driver::{Calibrated, Problem, Stop};
use rockdem_lab::calibration::journal::EvaluationRecord;
use rockdem_lab::calibration::parameter::{self, Parameter, Quantity, Ties};
use rockdem_lab::calibration::target::{Property, Target};
use rockdem_lab::material::Material;
use serde::Serialize;
use std::fmt::Write;
use std::path::Path;

/// The calibrated material file's name in the output folder.
pub const MATERIAL_FILE: &str = "calibrated-material.toml";

/// Everything the outputs are written from.
#[derive(Clone, Copy, Debug)]
pub struct Inputs<'a> {
    /// The calibration file, as the user named it.
    pub calibration_file: &'a Path,
    /// Its text, verbatim: the report shows what was asked for.
    pub calibration_text: &'a str,
    /// The calibration problem it describes.
    pub problem: &'a Problem,
    /// What the driver returned.
    pub calibrated: &'a Calibrated,
    /// The calibrated material file ([`material_file`]).
    pub material_text: &'a str,
    /// Wall-clock seconds of this session (a resumed calibration's earlier sessions are in
    /// the evaluations' `elapsed_s`).
    pub session_s: f64,
}

/// One target at the calibrated values.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TargetRow {
    /// The laboratory property's name in the calibration file.
    pub name: String,
    /// The virtual measurement that stands for it ([`Property::name`]).
    pub property: String,
    /// The laboratory value (SI; radians for an angle).
    pub target: f64,
    /// The model's value: the mean over the seeds (SI).
    pub achieved: f64,
    /// Its standard deviation over the seeds (0 for one seed).
    pub sd: f64,
    /// 100·(achieved − target)/target.
    pub error_percent: f64,
    /// Its weight in the objective.
    pub weight: f64,
    /// The same values in the unit people read them in.
    pub display: TargetDisplay,
}

/// A target's values in its display unit.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TargetDisplay {
    /// "MPa", "GPa", "deg" or "" for a plain number.
    pub unit: &'static str,
    /// The laboratory value.
    pub target: f64,
    /// The model's mean.
    pub achieved: f64,
    /// Its standard deviation over the seeds.
    pub sd: f64,
}

/// How closely the calibrated material meets its targets.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Accuracy {
    /// Per target, in the calibration's order.
    pub targets: Vec<TargetRow>,
    /// Mean over the targets of |error %|, unweighted, as papers report it; targets of weight
    /// 0 (reported beside the objective, not in it) are left out.
    pub mean_abs_error_percent: f64,
    /// Largest |error %| of the targets of weight > 0.
    pub max_abs_error_percent: f64,
}

impl Accuracy {
    /// The errors of `best` (a complete evaluation: a target it did not measure counts as
    /// missing, NaN).
    pub fn of(targets: &[Target], best: &EvaluationRecord) -> Accuracy {
        let rows: Vec<TargetRow> = targets
            .iter()
            .enumerate()
            .map(|(k, t)| {
                let achieved = best.achieved.get(k).copied().flatten().unwrap_or(f64::NAN);
                let sd = best.spread.get(k).copied().flatten().unwrap_or(f64::NAN);
                let (unit, per) = target_unit(&t.property);
                TargetRow {
                    name: t.name.clone(),
                    property: t.property.name(),
                    target: t.value,
                    achieved,
                    sd,
                    error_percent: 100.0 * (achieved - t.value) / t.value,
                    weight: t.weight,
                    display: TargetDisplay {
                        unit,
                        target: t.value / per,
                        achieved: achieved / per,
                        sd: sd / per,
                    },
                }
            })
            .collect();
        let abs: Vec<f64> = rows.iter().filter(|r| r.weight > 0.0).map(|r| r.error_percent.abs()).collect();
        let mean = if abs.is_empty() { 0.0 } else { abs.iter().sum::<f64>() / abs.len() as f64 };
        let max = abs.iter().copied().fold(0.0, f64::max);
        Accuracy { targets: rows, mean_abs_error_percent: mean, max_abs_error_percent: max }
    }
}

/// The calibrated values of the best evaluation, as `(parameter, SI value)` pairs in the
/// order of [`Problem::varied`].
pub fn calibrated_values(problem: &Problem, calibrated: &Calibrated) -> Vec<(Parameter, f64)> {
    problem.varied.iter().zip(&calibrated.best.x).map(|(v, &x)| (v.parameter, x)).collect()
}

/// The calibrated material file of a calibration: the starting material file's `start_text`
/// with the best evaluation's values written in ([`material_writer::calibrated_material`]),
/// under a header naming `calibration_file` and the mean error. What [`Inputs::material_text`]
/// is made from.
pub fn material_file(
    start_text: &str,
    start: &Material,
    ties: &Ties,
    calibration_file: &Path,
    problem: &Problem,
    calibrated: &Calibrated,
) -> anyhow::Result<String> {
    let accuracy = Accuracy::of(&problem.targets, &calibrated.best);
    let origin = Origin {
        calibration_file,
        targets: problem.targets.iter().filter(|t| t.weight > 0.0).count(),
        mean_abs_error_percent: accuracy.mean_abs_error_percent,
    };
    let values = parameter::file_values(start, ties, &calibrated_values(problem, calibrated));
    material_writer::calibrated_material(start_text, &values, ties, &origin)
}

/// Writes the outputs of a calibration into `dir` (created if needed), each atomically:
/// [`MATERIAL_FILE`], `summary.json`, `convergence.png`/`.svg`, `envelope.png`/`.svg` when
/// the targets give at least two peaks (a stale envelope from an earlier calibration in
/// `dir` is removed otherwise), and `report.html`, last, as it embeds the figures. Returns
/// the summary it wrote.
pub fn write(dir: &Path, inputs: &Inputs) -> anyhow::Result<serde_json::Value> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let put = |name: &str, bytes: &[u8]| {
        let path = dir.join(name);
        write_atomic(&path, bytes).with_context(|| format!("writing {}", path.display()))
    };
    put(MATERIAL_FILE, inputs.material_text.as_bytes())?;
    let accuracy = Accuracy::of(&inputs.problem.targets, &inputs.calibrated.best);
    let peaks = Peaks::of(inputs.problem, &inputs.calibrated.best);
    let summary = Summary::of(inputs, &accuracy, &peaks);
    let json = serde_json::to_string_pretty(&summary).context("serialising summary.json")?;
    put("summary.json", format!("{json}\n").as_bytes())?;

    plots::convergence_plot(&inputs.calibrated.history, &dir.join("convergence"))?;
    let envelope_stem = dir.join("envelope");
    if peaks.laboratory.len() >= 2 {
        let lines = figures::criterion_lines(&peaks.model, peaks.model_mc.as_ref(), peaks.model_hb.as_ref());
        plots::envelope_plot(&peaks.model, &peaks.model_sd, &peaks.laboratory, &lines, &envelope_stem)?;
    } else {
        for ext in ["png", "svg"] {
            let path = dir.join(format!("envelope.{ext}"));
            match std::fs::remove_file(&path) {
                Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                    return Err(e).with_context(|| format!("removing the stale {}", path.display()));
                }
                _ => {}
            }
        }
    }
    let html = page(dir, inputs, &accuracy, &peaks)?;
    put("report.html", html.as_bytes())?;
    serde_json::to_value(&summary).context("the calibration summary")
}

// --- Units -----------------------------------------------------------------------------------

/// The size of one degree in radians: the display unit of angles.
const DEGREE: f64 = std::f64::consts::PI / 180.0;

/// A target's display unit and its size in SI (a value shows as SI / size: dividing keeps
/// 3.6e6 Pa at 3.6 MPa, where multiplying by 1e-6 gives 3.5999999999999996).
fn target_unit(p: &Property) -> (&'static str, f64) {
    match p {
        Property::YoungsModulus => ("GPa", 1e9),
        Property::PoissonsRatio | Property::Mi => ("", 1.0),
        Property::FrictionAngle | Property::EquivalentFrictionAngle => ("deg", DEGREE),
        _ => ("MPa", 1e6),
    }
}

/// A parameter's display unit and its size in SI, chosen on `typical` (SI): a pressure in GPa
/// from 1 GPa, else in MPa, as the material file writes it.
fn parameter_unit(q: Quantity, typical: f64) -> (&'static str, f64) {
    match q {
        Quantity::Pressure if typical.abs() >= 1e9 => ("GPa", 1e9),
        Quantity::Pressure => ("MPa", 1e6),
        Quantity::Angle => ("deg", DEGREE),
        Quantity::Length => ("mm", 1e-3),
        Quantity::Number => ("", 1.0),
    }
}

/// A mean and its standard deviation as papers write them: the deviation to 2 significant
/// digits and the mean to the same decimal place ("61.3 ± 1.2"), the mean to no more than 6
/// significant digits.
fn mean_sd(mean: f64, sd: f64) -> String {
    if !(sd > 0.0 && sd.is_finite() && mean.is_finite()) {
        return format!("{} ± {}", sig(mean), sig(sd));
    }
    let decimals = |v: f64, digits: i32| (digits - 1 - v.abs().log10().floor() as i32).max(0) as usize;
    let d = if mean == 0.0 { decimals(sd, 2) } else { decimals(sd, 2).min(decimals(mean, 6)) };
    format!("{mean:.d$} ± {sd:.d$}")
}

/// A number with its unit ("7.831 GPa", "52.3°", "0.46").
fn with_unit(v: f64, unit: &str) -> String {
    match unit {
        "" => sig(v),
        "deg" => format!("{}°", sig(v)),
        u => format!("{} {u}", sig(v)),
    }
}

// --- The envelope ----------------------------------------------------------------------------

/// The peak strengths among the targets, laboratory and model, with the envelopes fitted to
/// each: the confined peaks, and the UCS as the peak at σ3 = 0 unless a peak target is there.
struct Peaks {
    laboratory: Vec<(f64, f64)>,
    model: Vec<(f64, f64)>,
    /// The standard deviation over the seeds of each model peak.
    model_sd: Vec<f64>,
    laboratory_mc: Option<MohrCoulomb>,
    laboratory_hb: Option<HoekBrown>,
    model_mc: Option<MohrCoulomb>,
    model_hb: Option<HoekBrown>,
}

impl Peaks {
    fn of(problem: &Problem, best: &EvaluationRecord) -> Peaks {
        let targets = &problem.targets;
        let has_zero =
            targets.iter().any(|t| matches!(t.property, Property::Peak { sigma3 } if sigma3 == 0.0));
        let mut pairs: Vec<(f64, f64, f64, f64)> = targets
            .iter()
            .enumerate()
            .filter_map(|(k, t)| {
                let sigma3 = match t.property {
                    Property::Peak { sigma3 } => sigma3,
                    Property::Ucs if !has_zero => 0.0,
                    _ => return None,
                };
                let sd = best.spread.get(k).copied().flatten().unwrap_or(f64::NAN);
                Some((sigma3, t.value, best.achieved.get(k).copied().flatten()?, sd))
            })
            .collect();
        pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
        let laboratory: Vec<(f64, f64)> = pairs.iter().map(|p| (p.0, p.1)).collect();
        let model: Vec<(f64, f64)> = pairs.iter().map(|p| (p.0, p.2)).collect();
        let model_sd: Vec<f64> = pairs.iter().map(|p| p.3).collect();
        let fits = |pts: &[(f64, f64)]| {
            let (s3, s1): (Vec<f64>, Vec<f64>) = pts.iter().copied().unzip();
            (envelope::mohr_coulomb(&s3, &s1).ok(), envelope::hoek_brown(&s3, &s1).ok())
        };
        let (laboratory_mc, laboratory_hb) = fits(&laboratory);
        let (model_mc, model_hb) = fits(&model);
        Peaks { laboratory, model, model_sd, laboratory_mc, laboratory_hb, model_mc, model_hb }
    }

    /// The local mi of each peak (with its own Hoek-Brown σci), laboratory and model.
    fn local_mi(&self) -> (Vec<Option<f64>>, Vec<Option<f64>>) {
        let local = |pts: &[(f64, f64)], hb: Option<&HoekBrown>| {
            let (s3, s1): (Vec<f64>, Vec<f64>) = pts.iter().copied().unzip();
            hb.map_or(vec![None; pts.len()], |h| envelope::local_mi(h.sigma_ci, &s3, &s1))
        };
        (local(&self.laboratory, self.laboratory_hb.as_ref()), local(&self.model, self.model_hb.as_ref()))
    }
}

// --- summary.json ----------------------------------------------------------------------------

#[derive(Serialize)]
struct Summary<'a> {
    calibration_file: String,
    parameters: Vec<ParameterRow>,
    targets: &'a [TargetRow],
    mean_abs_error_percent: f64,
    max_abs_error_percent: f64,
    objective: f64,
    envelope: Option<EnvelopeSummary<'a>>,
    evaluations: usize,
    complete_evaluations: usize,
    best_evaluation: usize,
    best_stage: &'a str,
    stop: &'static str,
    stop_reason: String,
    elapsed_s: f64,
    session_s: f64,
    seeds: &'a [u64],
    budget: BudgetSummary,
}

#[derive(Serialize)]
struct ParameterRow {
    key: &'static str,
    start: f64,
    calibrated: f64,
    lower: f64,
    upper: f64,
    display: ParameterDisplay,
}

#[derive(Serialize)]
struct ParameterDisplay {
    unit: &'static str,
    start: f64,
    calibrated: f64,
    lower: f64,
    upper: f64,
    /// As the calibrated material file writes it.
    written: String,
}

#[derive(Serialize)]
struct EnvelopeSummary<'a> {
    sigma3_pa: Vec<f64>,
    laboratory_sigma1_pa: Vec<f64>,
    model_sigma1_pa: Vec<f64>,
    /// Standard deviation over the seeds of each model peak.
    model_sigma1_sd_pa: Vec<f64>,
    laboratory_local_mi: Vec<Option<f64>>,
    model_local_mi: Vec<Option<f64>>,
    laboratory: Fits<'a>,
    model: Fits<'a>,
}

#[derive(Serialize)]
struct Fits<'a> {
    mohr_coulomb: Option<&'a MohrCoulomb>,
    hoek_brown: Option<&'a HoekBrown>,
}

#[derive(Serialize)]
struct BudgetSummary {
    evaluations: usize,
    wall_clock_s: Option<f64>,
}

/// The key and the sentence of a stop reason.
fn stop_reason(stop: Stop, problem: &Problem) -> (&'static str, String) {
    match stop {
        Stop::Converged => (
            "converged",
            "converged: the objective values of the Nelder-Mead simplex agree to within its tolerance".into(),
        ),
        Stop::Evaluations => {
            ("evaluations", format!("the budget of {} evaluations was used up", problem.budget.evaluations))
        }
        Stop::WallClock => (
            "wall_clock",
            format!(
                "the wall-clock budget of {} s was used up",
                problem.budget.wall_clock_s.map_or("?".into(), sig)
            ),
        ),
    }
}

impl<'a> Summary<'a> {
    fn of(inputs: &'a Inputs, accuracy: &'a Accuracy, peaks: &'a Peaks) -> Summary<'a> {
        let (p, c) = (inputs.problem, inputs.calibrated);
        let parameters = p
            .varied
            .iter()
            .zip(&c.best.x)
            .map(|(v, &x)| {
                let q = v.parameter.quantity();
                let (unit, per) = parameter_unit(q, x);
                ParameterRow {
                    key: v.parameter.key(),
                    start: v.start,
                    calibrated: x,
                    lower: v.lower,
                    upper: v.upper,
                    display: ParameterDisplay {
                        unit,
                        start: v.start / per,
                        calibrated: x / per,
                        lower: v.lower / per,
                        upper: v.upper / per,
                        written: quantity_text(x, q),
                    },
                }
            })
            .collect();
        let envelope = (peaks.laboratory.len() >= 2).then(|| EnvelopeSummary {
            sigma3_pa: peaks.laboratory.iter().map(|p| p.0).collect(),
            laboratory_sigma1_pa: peaks.laboratory.iter().map(|p| p.1).collect(),
            model_sigma1_pa: peaks.model.iter().map(|p| p.1).collect(),
            model_sigma1_sd_pa: peaks.model_sd.clone(),
            laboratory_local_mi: peaks.local_mi().0,
            model_local_mi: peaks.local_mi().1,
            laboratory: Fits {
                mohr_coulomb: peaks.laboratory_mc.as_ref(),
                hoek_brown: peaks.laboratory_hb.as_ref(),
            },
            model: Fits { mohr_coulomb: peaks.model_mc.as_ref(), hoek_brown: peaks.model_hb.as_ref() },
        });
        let (stop, reason) = stop_reason(c.stop, p);
        Summary {
            calibration_file: inputs.calibration_file.display().to_string(),
            parameters,
            targets: &accuracy.targets,
            mean_abs_error_percent: accuracy.mean_abs_error_percent,
            max_abs_error_percent: accuracy.max_abs_error_percent,
            objective: c.best.objective,
            envelope,
            evaluations: c.history.len(),
            complete_evaluations: c.history.iter().filter(|r| r.complete).count(),
            best_evaluation: c.best.index,
            best_stage: &c.best.stage,
            stop,
            stop_reason: reason,
            elapsed_s: elapsed(c),
            session_s: inputs.session_s,
            seeds: &p.seeds,
            budget: BudgetSummary { evaluations: p.budget.evaluations, wall_clock_s: p.budget.wall_clock_s },
        }
    }
}

/// Wall-clock seconds of the calibration over all its sessions, at its last evaluation.
fn elapsed(c: &Calibrated) -> f64 {
    c.history.last().map_or(c.best.elapsed_s, |r| r.elapsed_s)
}

// --- report.html -----------------------------------------------------------------------------

/// A target's property in words, with its unit, as a paper's table heads its row.
fn property_label(t: &Target) -> String {
    let words = match t.property {
        Property::Ucs => "UCS".to_string(),
        Property::YoungsModulus => "Young's modulus E".into(),
        Property::PoissonsRatio => "Poisson's ratio ν".into(),
        Property::BrazilianStrength => "Brazilian tensile strength".into(),
        Property::DirectTensionStrength => "direct tensile strength".into(),
        Property::Peak { sigma3 } => format!("σ1 at peak, σ3 = {} MPa", sig(sigma3 * 1e-6)),
        Property::Cohesion => "Mohr-Coulomb cohesion c".into(),
        Property::FrictionAngle => "Mohr-Coulomb friction angle φ".into(),
        Property::SigmaCi => "Hoek-Brown σci".into(),
        Property::Mi => "Hoek-Brown mi".into(),
        Property::EquivalentCohesion => "equivalent Mohr-Coulomb c' (σ3 ≤ σci/4)".into(),
        Property::EquivalentFrictionAngle => "equivalent Mohr-Coulomb φ' (σ3 ≤ σci/4)".into(),
    };
    let unit = match target_unit(&t.property).0 {
        "" => String::new(),
        "deg" => " (°)".into(),
        u => format!(" ({u})"),
    };
    let mut label = escape(&format!("{words}{unit}"));
    // A laboratory value may be matched by another virtual test (a Brazilian strength by
    // direct tension): say so.
    if !matches!(t.property, Property::Peak { .. }) && t.name != t.property.name() {
        let _ = write!(
            label,
            "<br><small>laboratory {}, model: {}</small>",
            escape(&t.name),
            escape(&t.property.name())
        );
    }
    label
}

fn page(dir: &Path, inputs: &Inputs, accuracy: &Accuracy, peaks: &Peaks) -> anyhow::Result<String> {
    let (p, c) = (inputs.problem, inputs.calibrated);
    let file_name = inputs
        .calibration_file
        .file_name()
        .map_or_else(|| inputs.calibration_file.display().to_string(), |f| f.to_string_lossy().into_owned());
    let title = format!("rockdem calibrate — {}", escape(&file_name));
    let mut html = String::new();
    let _ = writeln!(
        html,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{title}</title>\n\
         <style>{STYLE}</style>\n</head>\n<body>\n<h1>{title}</h1>"
    );
    let (_, reason) = stop_reason(c.stop, p);
    let _ = writeln!(
        html,
        "<p>Mean absolute error over the {} targets: <b>{:.2} %</b> (largest {:.2} %), at evaluation {} of {} \
         ({}). Stopped because {}.</p>",
        p.targets.len(),
        accuracy.mean_abs_error_percent,
        accuracy.max_abs_error_percent,
        c.best.index,
        c.history.len(),
        escape(&c.best.stage),
        escape(&reason)
    );

    html.push_str("<h2>Inputs</h2>\n");
    let _ = writeln!(
        html,
        "<details open><summary>{}</summary><pre>{}</pre></details>",
        escape(&inputs.calibration_file.display().to_string()),
        escape(inputs.calibration_text)
    );

    targets_table(&mut html, p, accuracy);
    envelope_table(&mut html, peaks);
    parameters_table(&mut html, p, c);

    html.push_str(
        "<p>The figures: <b>convergence</b>, the weighted RMS relative error of the targets each \
         evaluation measured (√objective, log axis) by stage, hollow where a stage measured only its own \
         targets, with the best complete evaluation so far; <b>envelope</b> (with peak targets), the \
         laboratory peaks and the calibrated material's, with the Mohr-Coulomb and Hoek-Brown fits of the \
         calibrated ones.</p>\n",
    );
    images(&mut html, dir)?;

    html.push_str("<h2>Run</h2>\n<table>\n");
    let row = |html: &mut String, k: &str, v: String| {
        let _ = writeln!(html, "<tr><th>{}</th><td>{}</td></tr>", escape(k), escape(&v));
    };
    row(&mut html, "stop reason", reason.clone());
    row(
        &mut html,
        "evaluations",
        format!(
            "{} ({} complete; budget {})",
            c.history.len(),
            c.history.iter().filter(|r| r.complete).count(),
            p.budget.evaluations
        ),
    );
    row(
        &mut html,
        "best evaluation",
        format!("{} ({}, objective {:.4e})", c.best.index, c.best.stage, c.best.objective),
    );
    let seeds: Vec<String> = p.seeds.iter().map(u64::to_string).collect();
    row(&mut html, "seeds", seeds.join(", "));
    row(&mut html, "wall-clock, all sessions (s)", sig(elapsed(c)));
    row(&mut html, "wall-clock, this session (s)", sig(inputs.session_s));
    row(&mut html, "wall-clock at the best evaluation (s)", sig(c.best.elapsed_s));
    if let Some(limit) = p.budget.wall_clock_s {
        row(&mut html, "wall-clock budget (s)", sig(limit));
    }
    html.push_str("</table>\n");

    html.push_str("<h2>Calibrated material file</h2>\n");
    let _ = writeln!(
        html,
        "<details open><summary>{MATERIAL_FILE}</summary><pre>{}</pre></details>",
        escape(inputs.material_text)
    );
    html.push_str("</body>\n</html>\n");
    Ok(html)
}

/// Target against achieved: property | laboratory | model (mean ± sd over the seeds) |
/// error %, with the mean absolute error under it.
fn targets_table(html: &mut String, p: &Problem, accuracy: &Accuracy) {
    let seeds = p.seeds.len();
    let model =
        if seeds > 1 { format!("model (mean ± sd, {seeds} seeds)") } else { "model (1 seed)".into() };
    let _ = writeln!(
        html,
        "<h2>Targets</h2>\n<table>\n<tr><th>property</th><th>laboratory</th><th>{}</th><th>error (%)</th>\
         <th>weight</th></tr>",
        escape(&model)
    );
    for (t, r) in p.targets.iter().zip(&accuracy.targets) {
        let d = &r.display;
        let achieved = if seeds > 1 { mean_sd(d.achieved, d.sd) } else { sig(d.achieved) };
        let _ = writeln!(
            html,
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{:+.2}</td><td>{}</td></tr>",
            property_label(t),
            sig(d.target),
            escape(&achieved),
            r.error_percent,
            sig(r.weight)
        );
    }
    let _ = writeln!(
        html,
        "<tr><th>mean absolute error</th><td></td><td></td><th>{:.2}</th><td></td></tr>\n\
         <tr><th>largest absolute error</th><td></td><td></td><th>{:.2}</th><td></td></tr>\n</table>",
        accuracy.mean_abs_error_percent, accuracy.max_abs_error_percent
    );
}

/// The envelopes fitted to the laboratory and the model peaks, when there are two or more.
fn envelope_table(html: &mut String, peaks: &Peaks) {
    if peaks.laboratory.len() < 2 {
        return;
    }
    html.push_str(
        "<h3>Strength envelope of the peaks</h3>\n<table>\n<tr><th>fit</th><th>laboratory</th><th>model</th></tr>\n",
    );
    let fmt = |v: Option<f64>| v.map_or("—".to_string(), sig);
    let mut line = |label: &str, lab: Option<f64>, model: Option<f64>| {
        let _ =
            writeln!(html, "<tr><td>{}</td><td>{}</td><td>{}</td></tr>", escape(label), fmt(lab), fmt(model));
    };
    let (lm, mm) = (peaks.laboratory_mc.as_ref(), peaks.model_mc.as_ref());
    line("Mohr-Coulomb c (MPa)", lm.map(|m| m.cohesion * 1e-6), mm.map(|m| m.cohesion * 1e-6));
    line("Mohr-Coulomb φ (°)", lm.map(|m| m.phi.to_degrees()), mm.map(|m| m.phi.to_degrees()));
    let (lh, mh) = (peaks.laboratory_hb.as_ref(), peaks.model_hb.as_ref());
    if lh.is_some() || mh.is_some() {
        line("Hoek-Brown σci (MPa)", lh.map(|h| h.sigma_ci * 1e-6), mh.map(|h| h.sigma_ci * 1e-6));
        line("Hoek-Brown mi", lh.map(|h| h.mi), mh.map(|h| h.mi));
        let equivalent =
            |h: &HoekBrown| envelope::equivalent_mohr_coulomb(h, envelope::default_sigma3_max(h));
        let (le, me) = (lh.map(equivalent), mh.map(equivalent));
        line(
            "equivalent Mohr-Coulomb c' (MPa), σ3 ≤ σci/4",
            le.as_ref().map(|e| e.cohesion * 1e-6),
            me.as_ref().map(|e| e.cohesion * 1e-6),
        );
        line(
            "equivalent Mohr-Coulomb φ' (°)",
            le.as_ref().map(|e| e.phi.to_degrees()),
            me.as_ref().map(|e| e.phi.to_degrees()),
        );
        let (lab_mi, model_mi) = peaks.local_mi();
        for ((s3, _), (l, m)) in peaks.laboratory.iter().zip(lab_mi.into_iter().zip(model_mi)) {
            if *s3 > 0.0 {
                line(&format!("local mi at σ3 = {} MPa", sig(s3 * 1e-6)), l, m);
            }
        }
    }
    html.push_str("</table>\n");
    html.push_str(
        "<p>Local mi = (σci/σ3)·[((σ1 − σ3)/σci)² − 1], each series with its own σci: it falls with σ3 \
         on a concave envelope (a steep start, a flat tail) and rises on a convex one.</p>\n",
    );
}

/// The varied parameters: start → calibrated, within the bounds.
fn parameters_table(html: &mut String, p: &Problem, c: &Calibrated) {
    html.push_str(
        "<h2>Calibrated parameters</h2>\n<table>\n<tr><th>parameter</th><th>start</th><th>calibrated</th>\
         <th>change (%)</th><th>bounds</th></tr>\n",
    );
    for (v, &x) in p.varied.iter().zip(&c.best.x) {
        let (unit, per) = parameter_unit(v.parameter.quantity(), x);
        let _ = writeln!(
            html,
            "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{:+.1}</td><td>{} – {}</td></tr>",
            escape(v.parameter.key()),
            escape(&with_unit(v.start / per, unit)),
            escape(&with_unit(x / per, unit)),
            100.0 * (x - v.start) / v.start,
            escape(&with_unit(v.lower / per, unit)),
            escape(&with_unit(v.upper / per, unit)),
        );
    }
    html.push_str("</table>\n");
}
