//! The tables of a study, from the `summary.json` of every test it ran: the Table-4-style
//! comparison with the laboratory (the eight properties of the published calibration, mean ±
//! sd over seeds), the envelope, the crack thresholds of the direct shear and of the UCS per
//! seed and as mean ± sd, the direct shear's difference from the UCS with its confidence
//! interval, and the literature's values beside them. They are written to `DIR/summary.json`
//! and as CSVs; [`crate::study_report`] draws the figures and the page.
//!
//! Everything here is read back from the tests' folders, so a resumed study and an
//! uninterrupted one write the same bytes; the wall-clock times, which differ between runs,
//! go to `timings.csv` alone.

use crate::report::read_summary;
use crate::study_file::{LabRecord, StudyFile};
use crate::study_plan::Job;
use crate::test_file::Test;
use anyhow::Context;
use rockdem_analysis::count_thresholds::Threshold;
use rockdem_analysis::envelope;
use rockdem_lab::atomic::write_atomic;
use rockdem_lab::calibration::driver::{envelope_property, mean_sd};
use rockdem_lab::calibration::target::Property;
use serde::Serialize;
use serde_json::Value;
use statrs::distribution::{ContinuousCDF, StudentsT};
use std::path::Path;

/// Mean, sample standard deviation and count of a set of values.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Stat {
    /// Mean.
    pub mean: f64,
    /// Sample standard deviation (0 for one value).
    pub sd: f64,
    /// How many values.
    pub n: usize,
}

impl Stat {
    /// The statistics of the values given (`None` when there are none).
    pub fn of(values: impl IntoIterator<Item = f64>) -> Option<Stat> {
        let v: Vec<f64> = values.into_iter().collect();
        if v.is_empty() {
            return None;
        }
        let (mean, sd) = mean_sd(&v);
        Some(Stat { mean, sd, n: v.len() })
    }

    /// The two-sided 95 % Student-t interval of the mean (`None` below two values).
    pub fn interval_95(&self) -> Option<(f64, f64)> {
        if self.n < 2 {
            return None;
        }
        let t = StudentsT::new(0.0, 1.0, (self.n - 1) as f64).ok()?.inverse_cdf(0.975);
        let half = t * self.sd / (self.n as f64).sqrt();
        Some((self.mean - half, self.mean + half))
    }
}

/// One row of the Table-4-style comparison.
#[derive(Clone, Debug, Serialize)]
pub struct PropertyRow {
    /// Key: `ucs`, `tensile_strength`, `youngs_modulus`, `poissons_ratio`, `sigma_ci`, `mi`,
    /// `equivalent_cohesion`, `equivalent_friction_angle`.
    pub property: &'static str,
    /// SI unit of the values (`Pa`, `rad`, `-`).
    pub unit: &'static str,
    /// Which model test it comes from.
    pub from: &'static str,
    /// The laboratory value, if the data give it.
    pub laboratory: Option<f64>,
    /// The model's per seed, in seed order (`None` where a seed's test gave none).
    pub per_seed: Vec<Option<f64>>,
    /// Mean ± sd over the seeds that gave one.
    pub model: Option<Stat>,
    /// 100·(model mean − laboratory)/laboratory.
    pub error_percent: Option<f64>,
}

/// A threshold as a test reported it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Reading {
    /// Stress (Pa).
    pub stress_pa: f64,
    /// Percent of the peak.
    pub percent_of_peak: f64,
    /// The method behind it (`crack_count`, a named fallback, `ae_events`, `ae_hits`).
    pub method: String,
}

/// CI and CD of one specimen.
#[derive(Clone, Debug, Serialize)]
pub struct SeedThresholds {
    /// Specimen seed.
    pub seed: u64,
    /// Its peak (Pa).
    pub peak_pa: f64,
    /// Crack initiation.
    pub ci: Option<Reading>,
    /// Crack damage.
    pub cd: Option<Reading>,
}

/// The thresholds of one test and source over the seeds.
#[derive(Clone, Debug, Serialize)]
pub struct ThresholdSet {
    /// `direct_shear` or `ucs`.
    pub test: &'static str,
    /// σn of a direct shear (Pa).
    pub condition_pa: Option<f64>,
    /// `cracks` (the crack count, or the fallback each seed names) or `ae_events`.
    pub source: &'static str,
    /// Per seed.
    pub seeds: Vec<SeedThresholds>,
    /// CI, % of the peak, over the seeds that report it.
    pub ci_percent: Option<Stat>,
    /// CD, % of the peak.
    pub cd_percent: Option<Stat>,
    /// CI stress (Pa).
    pub ci_pa: Option<Stat>,
    /// CD stress (Pa).
    pub cd_pa: Option<Stat>,
}

/// CI or CD of the direct shear less that of the UCS of the same seeds, in points of the peak.
#[derive(Clone, Debug, Serialize)]
pub struct Difference {
    /// σn of the direct shear (Pa).
    pub normal_stress_pa: f64,
    /// `cracks` or `ae_events`.
    pub source: &'static str,
    /// `CI` or `CD`.
    pub threshold: &'static str,
    /// Over the seeds where both tests report it.
    pub points: Option<Stat>,
    /// Two-sided 95 % Student-t interval of the mean difference.
    pub interval_95: Option<(f64, f64)>,
}

/// A laboratory record's thresholds, read by the same analysis as the model's.
#[derive(Clone, Debug, Serialize)]
pub struct LabThresholds {
    /// `direct_shear` or `ucs`.
    pub test: &'static str,
    /// The record's file.
    pub file: String,
    /// Its peak stress (Pa).
    pub peak_pa: f64,
    /// Crack initiation from the AE hits.
    pub ci: Option<Reading>,
    /// Crack damage from the AE hits.
    pub cd: Option<Reading>,
    /// Why a threshold is missing.
    pub why_not: Vec<String>,
}

/// A published value to compare with.
#[derive(Clone, Debug, Serialize)]
pub struct Literature {
    /// `direct_shear` or `compression`.
    pub test: &'static str,
    /// The source.
    pub reference: &'static str,
    /// The rock and whether the value is physical or numerical.
    pub material: &'static str,
    /// CI, % of the peak.
    pub ci_percent: f64,
    /// CD, % of the peak (a range's ends when one is given).
    pub cd_percent: (f64, f64),
}

/// The published CI and CD the study's thresholds are compared with (issue 17).
pub const LITERATURE: [Literature; 3] = [
    Literature {
        test: "direct_shear",
        reference: "Shang et al. 2021",
        material: "granite, laboratory",
        ci_percent: 80.0,
        cd_percent: (88.0, 88.0),
    },
    Literature {
        test: "direct_shear",
        reference: "Alidaryan et al. 2023",
        material: "Sulfaset, numerical",
        ci_percent: 91.0,
        cd_percent: (95.0, 95.0),
    },
    Literature {
        test: "compression",
        reference: "Martin & Chandler 1994",
        material: "Lac du Bonnet granite, laboratory",
        ci_percent: 40.0,
        cd_percent: (75.0, 80.0),
    },
];

/// A model peak at one σ3 beside the laboratory's.
#[derive(Clone, Debug, Serialize)]
pub struct PeakRow {
    /// σ3 (Pa).
    pub sigma3_pa: f64,
    /// Mean of the laboratory's tests at this σ3.
    pub laboratory_pa: Option<f64>,
    /// The model's over the seeds.
    pub model_pa: Option<Stat>,
    /// 100·(model − laboratory)/laboratory.
    pub error_percent: Option<f64>,
    /// Local mi of the laboratory (with its σci) and of the model's mean (with its σci).
    pub local_mi: (Option<f64>, Option<f64>),
}

/// Every table of a study.
#[derive(Clone, Debug, Serialize)]
pub struct StudyTables {
    /// The seeds, in order.
    pub seeds: Vec<u64>,
    /// The eight properties.
    pub properties: Vec<PropertyRow>,
    /// Mean absolute error (%) over the properties with a laboratory value.
    pub mean_absolute_error_percent: Option<f64>,
    /// Brazilian discs that did not split from the centre (ISRM), left out of the tensile
    /// strength: their seeds.
    pub invalid_brazilian_seeds: Vec<u64>,
    /// The envelope peak by peak.
    pub peaks: Vec<PeakRow>,
    /// The model's (seed, σ3, σ1) points.
    pub envelope_points: Vec<(u64, f64, f64)>,
    /// The laboratory's (σ3, σ1) points.
    pub laboratory_points: Vec<(f64, f64)>,
    /// Hoek-Brown of the laboratory series and of all the model's points.
    pub hoek_brown: (Option<envelope::HoekBrown>, Option<envelope::HoekBrown>),
    /// CI and CD of the direct shear at each σn and of the UCS, by source.
    pub thresholds: Vec<ThresholdSet>,
    /// Direct shear less UCS.
    pub differences: Vec<Difference>,
    /// The laboratory records' thresholds.
    pub laboratory_thresholds: Vec<LabThresholds>,
    /// Published values.
    pub literature: Vec<Literature>,
}

/// A job and its summary.
pub struct Ran<'a> {
    /// The job.
    pub job: &'a Job,
    /// Its `summary.json`.
    pub summary: Value,
}

/// Reads every job's summary and writes the study's tables, figures and report into `dir`.
/// `places` gives where each job ran (host, MPI rank), in job order, for `timings.csv`; it
/// may be shorter (unknown places are left empty).
pub fn write(dir: &Path, study: &StudyFile, jobs: &[Job], places: &[(String, usize)]) -> anyhow::Result<()> {
    let ran: Vec<Ran> = jobs
        .iter()
        .map(|job| Ok(Ran { job, summary: read_summary(&dir.join(&job.dir))? }))
        .collect::<anyhow::Result<_>>()?;
    let tables = tables(study, &ran);
    let file = |name: &str, bytes: &[u8]| {
        let p = dir.join(name);
        write_atomic(&p, bytes).with_context(|| format!("cannot write {}", p.display()))
    };
    let summary = serde_json::json!({
        "study": study.path.display().to_string(),
        "tests": jobs.iter().map(|j| j.dir.display().to_string()).collect::<Vec<_>>(),
        "tables": tables,
    });
    file("summary.json", &serde_json::to_vec_pretty(&summary)?)?;
    file("properties.csv", properties_csv(&tables)?.as_bytes())?;
    file("envelope.csv", envelope_csv(&tables)?.as_bytes())?;
    file("thresholds.csv", thresholds_csv(&tables)?.as_bytes())?;
    file("differences.csv", differences_csv(&tables)?.as_bytes())?;
    file("timings.csv", timings_csv(&ran, places)?.as_bytes())?;
    crate::study_report::write(dir, study, &ran, &tables)
}

/// The tables from the tests' summaries.
pub fn tables(study: &StudyFile, ran: &[Ran]) -> StudyTables {
    let seeds = study.seeds.clone();
    let of = |test: Test, seed: u64| ran.iter().filter(move |r| r.job.test == test && r.job.seed == seed);
    let one = |test: Test, seed: u64| of(test, seed).next().map(|r| &r.summary);
    let peak = |s: &Value| s["peak_strength_pa"].as_f64();
    let modulus = |s: &Value, k: &str| s["moduli"][k].as_f64().filter(|v| v.is_finite());
    let lab = &study.laboratory;

    // The tensile strength: the Brazilian discs that split centrally (ISRM), else direct tension.
    let brazilian_run = study.tests.iter().any(|t| t.file.test == Test::Brazilian);
    let central = |s: &Value| s["conditions"]["central_split"].as_f64() != Some(0.0);
    let invalid_brazilian_seeds: Vec<u64> =
        seeds.iter().copied().filter(|&sd| one(Test::Brazilian, sd).is_some_and(|s| !central(s))).collect();
    let tensile = |sd: u64| match brazilian_run {
        true => one(Test::Brazilian, sd).filter(|s| central(s)).and_then(peak),
        false => one(Test::DirectTension, sd).and_then(peak),
    };
    let tensile_lab = match brazilian_run {
        true => lab.properties.brazilian_tensile_strength,
        false => lab.properties.tensile_strength.or(lab.properties.brazilian_tensile_strength),
    };

    // Each seed's biaxial series, σ3 ascending.
    let series = |sd: u64| -> (Vec<f64>, Vec<f64>) {
        let mut pts: Vec<(f64, f64)> =
            of(Test::Biaxial, sd).filter_map(|r| Some((r.job.condition?, peak(&r.summary)?))).collect();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        pts.into_iter().unzip()
    };
    let env = |p: Property| {
        move |sd: u64| {
            let (s3, s1) = series(sd);
            envelope_property(&p, &s3, &s1)
        }
    };
    let (lab_s3, lab_s1): (Vec<f64>, Vec<f64>) = lab.triaxial.iter().copied().unzip();
    let lab_env = |p: Property| envelope_property(&p, &lab_s3, &lab_s1);

    let row = |property, unit, from, laboratory: Option<f64>, value: &dyn Fn(u64) -> Option<f64>| {
        let per_seed: Vec<Option<f64>> = seeds.iter().map(|&sd| value(sd)).collect();
        let model = Stat::of(per_seed.iter().flatten().copied());
        let error_percent = laboratory.zip(model).map(|(l, m)| 100.0 * (m.mean - l) / l);
        PropertyRow { property, unit, from, laboratory, per_seed, model, error_percent }
    };
    let tensile_from = if brazilian_run { "brazilian" } else { "direct_tension" };
    let mut properties = vec![
        row("ucs", "Pa", "ucs", lab.properties.ucs, &|sd| one(Test::Ucs, sd).and_then(peak)),
        row("tensile_strength", "Pa", tensile_from, tensile_lab, &tensile),
        row("youngs_modulus", "Pa", "ucs", lab.properties.youngs_modulus, &|sd| {
            one(Test::Ucs, sd).and_then(|s| modulus(s, "youngs_modulus_tangent_pa"))
        }),
        row("poissons_ratio", "-", "ucs", lab.properties.poissons_ratio, &|sd| {
            one(Test::Ucs, sd).and_then(|s| modulus(s, "poissons_ratio"))
        }),
    ];
    let envelope_rows = [
        ("sigma_ci", "Pa", Property::SigmaCi),
        ("mi", "-", Property::Mi),
        ("equivalent_cohesion", "Pa", Property::EquivalentCohesion),
        ("equivalent_friction_angle", "rad", Property::EquivalentFrictionAngle),
    ];
    for (name, unit, p) in envelope_rows {
        properties.push(row(name, unit, "biaxial", lab_env(p), &env(p)));
    }
    let errors: Vec<f64> = properties.iter().filter_map(|r| r.error_percent.map(f64::abs)).collect();
    let mean_absolute_error_percent =
        (!errors.is_empty()).then(|| errors.iter().sum::<f64>() / errors.len() as f64);

    let envelope_points: Vec<(u64, f64, f64)> = seeds
        .iter()
        .flat_map(|&sd| {
            let (s3, s1) = series(sd);
            s3.into_iter().zip(s1).map(move |(a, b)| (sd, a, b))
        })
        .collect();
    let (all_s3, all_s1): (Vec<f64>, Vec<f64>) = envelope_points.iter().map(|p| (p.1, p.2)).unzip();
    let hoek_brown =
        (envelope::hoek_brown(&lab_s3, &lab_s1).ok(), envelope::hoek_brown(&all_s3, &all_s1).ok());
    let peaks = peak_rows(&lab.triaxial, &envelope_points, &hoek_brown);

    let mut thresholds = Vec::new();
    for t in &study.tests {
        if !matches!(t.file.test, Test::DirectShear | Test::Ucs) {
            continue;
        }
        for &condition in &t.conditions {
            for source in ["cracks", "ae_events"] {
                let runs: Vec<&Ran> = seeds
                    .iter()
                    .filter_map(|&sd| of(t.file.test, sd).find(|r| r.job.condition == condition))
                    .collect();
                if let Some(set) = threshold_set(t.file.test, condition, source, &runs) {
                    thresholds.push(set);
                }
            }
        }
    }
    let differences = differences(&thresholds);
    let laboratory_thresholds = lab.records.iter().map(lab_thresholds).collect();
    StudyTables {
        seeds,
        properties,
        mean_absolute_error_percent,
        invalid_brazilian_seeds,
        peaks,
        envelope_points,
        laboratory_points: lab.triaxial.clone(),
        hoek_brown,
        thresholds,
        differences,
        laboratory_thresholds,
        literature: LITERATURE.to_vec(),
    }
}

/// The laboratory's and the model's peak at each σ3 of either, with their local mi.
fn peak_rows(
    lab: &[(f64, f64)],
    model: &[(u64, f64, f64)],
    hb: &(Option<envelope::HoekBrown>, Option<envelope::HoekBrown>),
) -> Vec<PeakRow> {
    let mut sigma3: Vec<f64> = lab.iter().map(|p| p.0).chain(model.iter().map(|p| p.1)).collect();
    sigma3.sort_by(f64::total_cmp);
    sigma3.dedup();
    sigma3
        .into_iter()
        .map(|s3| {
            let laboratory_pa = Stat::of(lab.iter().filter(|p| p.0 == s3).map(|p| p.1)).map(|s| s.mean);
            let model_pa = Stat::of(model.iter().filter(|p| p.1 == s3).map(|p| p.2));
            let error_percent = laboratory_pa.zip(model_pa).map(|(l, m)| 100.0 * (m.mean - l) / l);
            let local = |fit: &Option<envelope::HoekBrown>, s1: Option<f64>| {
                fit.as_ref().zip(s1).and_then(|(h, s1)| envelope::local_mi(h.sigma_ci, &[s3], &[s1])[0])
            };
            let local_mi = (local(&hb.0, laboratory_pa), local(&hb.1, model_pa.map(|m| m.mean)));
            PeakRow { sigma3_pa: s3, laboratory_pa, model_pa, error_percent, local_mi }
        })
        .collect()
}

/// A threshold of a summary: `thresholds.chosen.<k>` (cracks) or `acoustic.count.<k>` (AE).
pub(crate) fn reading(summary: &Value, source: &str, k: &str) -> Option<Reading> {
    let (v, method) = match source {
        "cracks" => {
            let v = &summary["thresholds"]["chosen"][k];
            (v, v["method"].as_str()?.to_string())
        }
        _ => (&summary["acoustic"]["count"][k], "ae_events".to_string()),
    };
    Some(Reading {
        stress_pa: v["stress"].as_f64()?,
        percent_of_peak: v["percent_of_peak"].as_f64()?,
        method,
    })
}

/// The thresholds of one test and source over its runs; `None` for AE when no run has it.
fn threshold_set(
    test: Test,
    condition: Option<f64>,
    source: &'static str,
    runs: &[&Ran],
) -> Option<ThresholdSet> {
    if source == "ae_events" && !runs.iter().any(|r| r.summary.get("acoustic").is_some()) {
        return None;
    }
    let seeds: Vec<SeedThresholds> = runs
        .iter()
        .map(|r| SeedThresholds {
            seed: r.job.seed,
            peak_pa: r.summary["peak_strength_pa"].as_f64().unwrap_or(f64::NAN),
            ci: reading(&r.summary, source, "ci"),
            cd: reading(&r.summary, source, "cd"),
        })
        .collect();
    let stat = |f: &dyn Fn(&SeedThresholds) -> Option<f64>| Stat::of(seeds.iter().filter_map(f));
    Some(ThresholdSet {
        test: if test == Test::Ucs { "ucs" } else { "direct_shear" },
        condition_pa: condition,
        source,
        ci_percent: stat(&|s| s.ci.as_ref().map(|r| r.percent_of_peak)),
        cd_percent: stat(&|s| s.cd.as_ref().map(|r| r.percent_of_peak)),
        ci_pa: stat(&|s| s.ci.as_ref().map(|r| r.stress_pa)),
        cd_pa: stat(&|s| s.cd.as_ref().map(|r| r.stress_pa)),
        seeds,
    })
}

/// Direct shear less UCS, seed by seed (the same specimens' seeds), for each σn and source.
fn differences(sets: &[ThresholdSet]) -> Vec<Difference> {
    let mut out = Vec::new();
    for dst in sets.iter().filter(|s| s.test == "direct_shear") {
        let Some(ucs) = sets.iter().find(|s| s.test == "ucs" && s.source == dst.source) else { continue };
        for threshold in ["CI", "CD"] {
            let pick = |s: &SeedThresholds| if threshold == "CI" { s.ci.clone() } else { s.cd.clone() };
            let points = Stat::of(dst.seeds.iter().filter_map(|d| {
                let u = ucs.seeds.iter().find(|u| u.seed == d.seed)?;
                Some(pick(d)?.percent_of_peak - pick(u)?.percent_of_peak)
            }));
            out.push(Difference {
                normal_stress_pa: dst.condition_pa.unwrap_or(f64::NAN),
                source: dst.source,
                threshold,
                interval_95: points.and_then(|p| p.interval_95()),
                points,
            });
        }
    }
    out
}

fn lab_thresholds(r: &LabRecord) -> LabThresholds {
    let t = &r.thresholds.result;
    let read = |th: &Option<Threshold>| {
        th.as_ref().map(|th| Reading {
            stress_pa: th.stress,
            percent_of_peak: th.percent_of_peak,
            method: "ae_hits".into(),
        })
    };
    LabThresholds {
        test: if r.test == Test::Ucs { "ucs" } else { "direct_shear" },
        file: r.thresholds.stress.file.display().to_string(),
        peak_pa: t.peak_stress,
        ci: read(&t.ci),
        cd: read(&t.cd),
        why_not: t.why_not.clone(),
    }
}

/// A number for a CSV cell: shortest round-trip form, empty when absent.
pub(crate) fn cell(v: Option<f64>) -> String {
    v.map(|v| format!("{v}")).unwrap_or_default()
}

/// CSV text of a header and rows.
pub(crate) fn csv_text(
    header: &[&str],
    rows: impl IntoIterator<Item = Vec<String>>,
) -> anyhow::Result<String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(header)?;
    for r in rows {
        w.write_record(&r)?;
    }
    Ok(String::from_utf8(w.into_inner().map_err(|e| anyhow::anyhow!("{e}"))?)?)
}

/// Mean, sd and count as three cells.
pub(crate) fn stat_cells(s: Option<Stat>) -> [String; 3] {
    [cell(s.map(|m| m.mean)), cell(s.map(|m| m.sd)), s.map_or(0, |m| m.n).to_string()]
}

fn properties_csv(t: &StudyTables) -> anyhow::Result<String> {
    let header =
        ["property", "unit", "from", "laboratory", "model_mean", "model_sd", "seeds", "error_percent"];
    csv_text(
        &header,
        t.properties.iter().map(|r| {
            let mut row =
                vec![r.property.to_string(), r.unit.to_string(), r.from.to_string(), cell(r.laboratory)];
            row.extend(stat_cells(r.model));
            row.push(cell(r.error_percent));
            row
        }),
    )
}

fn envelope_csv(t: &StudyTables) -> anyhow::Result<String> {
    let rows = t
        .envelope_points
        .iter()
        .map(|(seed, s3, s1)| vec![seed.to_string(), cell(Some(*s3)), cell(Some(*s1))]);
    csv_text(&["seed", "sigma3_pa", "sigma1_peak_pa"], rows)
}

fn thresholds_csv(t: &StudyTables) -> anyhow::Result<String> {
    let header = [
        "test",
        "normal_stress_pa",
        "source",
        "seed",
        "peak_pa",
        "ci_pa",
        "ci_percent",
        "ci_method",
        "cd_pa",
        "cd_percent",
        "cd_method",
    ];
    let mut rows = Vec::new();
    for set in &t.thresholds {
        let head = [set.test.to_string(), cell(set.condition_pa), set.source.to_string()];
        let reading = |x: &Option<Reading>| match x {
            Some(r) => [cell(Some(r.stress_pa)), cell(Some(r.percent_of_peak)), r.method.clone()],
            None => Default::default(),
        };
        for sd in &set.seeds {
            let mut row = head.to_vec();
            row.extend([sd.seed.to_string(), cell(Some(sd.peak_pa))]);
            row.extend(reading(&sd.ci));
            row.extend(reading(&sd.cd));
            rows.push(row);
        }
        let peak = Stat::of(set.seeds.iter().map(|s| s.peak_pa));
        for (label, f) in [("mean", (|st: Stat| st.mean) as fn(Stat) -> f64), ("sd", |st: Stat| st.sd)] {
            let v = |x: Option<Stat>| cell(x.map(f));
            let mut row = head.to_vec();
            row.extend([label.to_string(), v(peak), v(set.ci_pa), v(set.ci_percent), String::new()]);
            row.extend([v(set.cd_pa), v(set.cd_percent), String::new()]);
            rows.push(row);
        }
    }
    csv_text(&header, rows)
}

fn differences_csv(t: &StudyTables) -> anyhow::Result<String> {
    let header =
        ["normal_stress_pa", "source", "threshold", "mean_points", "sd_points", "seeds", "low_95", "high_95"];
    csv_text(
        &header,
        t.differences.iter().map(|d| {
            let mut row = vec![cell(Some(d.normal_stress_pa)), d.source.to_string(), d.threshold.to_string()];
            row.extend(stat_cells(d.points));
            row.extend([cell(d.interval_95.map(|i| i.0)), cell(d.interval_95.map(|i| i.1))]);
            row
        }),
    )
}

/// Each test's wall-clock time and where it ran: the one output that differs between
/// identical studies.
fn timings_csv(ran: &[Ran], places: &[(String, usize)]) -> anyhow::Result<String> {
    let rows = ran.iter().enumerate().map(|(i, r)| {
        let name = r.job.test.name().to_string();
        let (host, rank) =
            places.get(i).map_or((String::new(), String::new()), |(h, r)| (h.clone(), r.to_string()));
        vec![
            name,
            r.job.seed.to_string(),
            r.job.dir.display().to_string(),
            rank,
            host,
            cell(r.summary["wall_clock_s"].as_f64()),
        ]
    });
    csv_text(&["test", "seed", "folder", "rank", "host", "wall_clock_s"], rows)
}
