//! Study files: which material (or calibration), which laboratory data, which tests and which
//! specimen seeds make up one crack-threshold study. `rockdem study` reads them; every key is
//! in `docs/study.md`.
//!
//! The tests are named by their test files, so that a study's UCS is exactly `rockdem run` of
//! that file with the study's material and seed: the shapes, rates and `[ae]` tables are read
//! by the test-file reader. Everything a study could trip over later is read and checked here,
//! before any test runs: the laboratory files and their columns, the test files, the σn list.

use crate::calibration_file::{seeds, sub_table};
use crate::csv_rows::CsvRows;
use crate::table::Table;
use crate::test_file::{self, Test, TestFile, string, unknown_keys};
use crate::thresholds::{self, Request, Thresholds};
use crate::toml_errors::{FileError, Source, quantity, read_config};
use crate::units::{self, Kind};
use anyhow::Context;
use std::path::{Path, PathBuf};
use toml::Spanned;
use toml::de::{DeTable, DeValue};

/// Where the study's material comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum MaterialSource {
    /// A material file.
    Material(PathBuf),
    /// A calibration file, run first (resumably) into `DIR/calibration/`; its calibrated
    /// material is the study's.
    Calibration(PathBuf),
}

/// The laboratory's scalar properties, SI; each `None` when the file does not give it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LabProperties {
    /// Uniaxial compressive strength.
    pub ucs: Option<f64>,
    /// Young's modulus.
    pub youngs_modulus: Option<f64>,
    /// Poisson's ratio.
    pub poissons_ratio: Option<f64>,
    /// Brazilian tensile strength.
    pub brazilian_tensile_strength: Option<f64>,
    /// Direct-tension strength.
    pub tensile_strength: Option<f64>,
}

/// A laboratory record of one test with a cumulative AE-hit count, analysed as the model's
/// records are ([`thresholds::read`]).
#[derive(Clone, Debug)]
pub struct LabRecord {
    /// The test it is compared with ([`Test::Ucs`] or [`Test::DirectShear`]).
    pub test: Test,
    /// The analysis, done when the study file is read (so a bad record fails first).
    pub thresholds: Thresholds,
}

/// The laboratory data of a study.
#[derive(Clone, Debug, Default)]
pub struct Laboratory {
    /// `properties`: UCS, E, ν, tensile strengths.
    pub properties: LabProperties,
    /// `triaxial`: (σ3, σ1 at peak), Pa, in file order.
    pub triaxial: Vec<(f64, f64)>,
    /// `ucs` and `direct_shear` records with AE hits.
    pub records: Vec<LabRecord>,
}

/// One test of the study: its file and what it reads.
#[derive(Clone, Debug)]
pub struct StudyTest {
    /// The test file.
    pub path: PathBuf,
    /// The test file as read; its material and seed are replaced by the study's.
    pub file: TestFile,
    /// The conditions, one test per value: σ3 of a biaxial series, σn of a direct shear; one
    /// `None` for the others.
    pub conditions: Vec<Option<f64>>,
}

/// A study file, read and checked.
#[derive(Clone, Debug)]
pub struct StudyFile {
    /// The study file, as the user named it.
    pub path: PathBuf,
    /// The material, or the calibration that makes it.
    pub material: MaterialSource,
    /// Specimen seeds, in file order.
    pub seeds: Vec<u64>,
    /// The laboratory data.
    pub laboratory: Laboratory,
    /// The tests, in the order of [`TEST_KEYS`].
    pub tests: Vec<StudyTest>,
    /// Every file the study reads, for the journal's fingerprint and `DIR/inputs/`: (name in
    /// `inputs/`, path).
    pub inputs: Vec<(String, PathBuf)>,
}

/// The top-level keys.
const TOP_KEYS: [&str; 6] = ["material", "calibration", "seeds", "laboratory", "tests", "direct_shear"];

/// The tests a study runs, by their key in `[tests]`.
pub const TEST_KEYS: [(&str, Test); 5] = [
    ("ucs", Test::Ucs),
    ("brazilian", Test::Brazilian),
    ("direct_tension", Test::DirectTension),
    ("biaxial", Test::Biaxial),
    ("direct_shear", Test::DirectShear),
];

/// The seeds of a study that names none: five specimens.
pub const DEFAULT_SEEDS: [u64; 5] = [1, 2, 3, 4, 5];

/// The rows of a properties file this study reads, with their kind.
const PROPERTIES: [(&str, Kind); 5] = [
    ("ucs", Kind::Pressure),
    ("youngs_modulus", Kind::Pressure),
    ("poissons_ratio", Kind::Dimensionless),
    ("brazilian_tensile_strength", Kind::Pressure),
    ("tensile_strength", Kind::Pressure),
];

type Value<'i> = Spanned<DeValue<'i>>;

/// Reads the study file at `path` and everything it names (relative to its folder).
pub fn load(path: &Path) -> anyhow::Result<StudyFile> {
    let f = read_config(path, "study file")?;
    let base = f.base.as_path();
    let src = Source { text: &f.text, file: &f.name };
    let doc = DeTable::parse(&f.text).map_err(|e| src.toml_error(&e, "invalid TOML: "))?;
    let root = doc.get_ref();
    unknown_keys(&src, root, "", &TOP_KEYS)?;
    let mut inputs = vec![("study.toml".to_string(), path.to_path_buf())];

    let material = match (root.get("material"), root.get("calibration")) {
        (Some(_), Some(c)) => {
            return Err(src
                .at(
                    c.span(),
                    "calibration",
                    "`material` and `calibration` are both given: expected one".into(),
                )
                .into());
        }
        (None, None) => {
            return Err(src
                .error(
                    None,
                    None,
                    None,
                    "no material: expected `material = \"….toml\"` or `calibration = \"….toml\"` (run first)"
                        .into(),
                )
                .into());
        }
        (Some(m), None) => {
            let p = existing(&src, m, "material", base, "material file")?;
            crate::material_file::load(&p)?;
            inputs.push(("material.toml".into(), p.clone()));
            MaterialSource::Material(p)
        }
        (None, Some(c)) => {
            let p = existing(&src, c, "calibration", base, "calibration file")?;
            let cf = crate::calibration_file::load(&p)?;
            inputs.push(("calibration.toml".into(), p.clone()));
            // Its starting material too: an edit of it changes what the calibration gives.
            inputs.push(("calibration-material.toml".into(), cf.material_path));
            MaterialSource::Calibration(p)
        }
    };
    let seeds = seeds(&src, root, &DEFAULT_SEEDS)?;
    let laboratory = laboratory(&src, sub_table(&src, root, "laboratory", "laboratory")?, base, &mut inputs)?;
    let normal_stress = normal_stresses(&src, sub_table(&src, root, "direct_shear", "direct_shear")?)?;
    let tests = tests(&src, sub_table(&src, root, "tests", "tests")?, base, &laboratory, normal_stress)?;
    for t in &tests {
        inputs.push((format!("{}.toml", t.file.test.name()), t.path.clone()));
    }
    Ok(StudyFile { path: path.to_path_buf(), material, seeds, laboratory, tests, inputs })
}

/// The file named at `key`, which must exist (relative to `base`).
fn existing(
    src: &Source<'_>,
    v: &Value<'_>,
    key: &str,
    base: &Path,
    what: &str,
) -> Result<PathBuf, FileError> {
    test_file::existing_file(src, v, key, base, what, "study")
}

/// `[laboratory]`: `properties`, `triaxial = { file, sigma3, sigma1, units }`, and the
/// records `ucs` / `direct_shear = { file, stress, count, x, units }`.
fn laboratory(
    src: &Source<'_>,
    table: Option<&DeTable<'_>>,
    base: &Path,
    inputs: &mut Vec<(String, PathBuf)>,
) -> anyhow::Result<Laboratory> {
    let mut lab = Laboratory::default();
    let Some(t) = table else { return Ok(lab) };
    unknown_keys(src, t, "laboratory", &["properties", "triaxial", "ucs", "direct_shear"])?;
    if let Some(v) = t.get("properties") {
        let p = existing(src, v, "laboratory.properties", base, "properties file")?;
        lab.properties = properties(&p)?;
        inputs.push(("laboratory-properties.csv".into(), p));
    }
    if let Some(v) = t.get("triaxial") {
        let key = "laboratory.triaxial";
        let spec =
            columns(src, v, key, &["file", "sigma3", "sigma1", "units"], &["file", "sigma3", "sigma1"])?;
        let p = existing(
            src,
            spec.get("file").expect("required"),
            &format!("{key}.file"),
            base,
            "triaxial file",
        )?;
        let table = Table::read(&p)?;
        let units = spec.get("units").map(|u| string(src, u, &format!("{key}.units"))).transpose()?;
        let col = |name: &str| -> anyhow::Result<Vec<f64>> {
            let column = string(src, spec.get(name).expect("required"), &format!("{key}.{name}"))?;
            Ok(table.column(column, Kind::Pressure, units)?.values)
        };
        lab.triaxial = col("sigma3")?.into_iter().zip(col("sigma1")?).collect();
        inputs.push(("laboratory-triaxial.csv".into(), p));
    }
    for (name, test) in [("ucs", Test::Ucs), ("direct_shear", Test::DirectShear)] {
        let Some(v) = t.get(name) else { continue };
        let key = format!("laboratory.{name}");
        let spec =
            columns(src, v, &key, &["file", "stress", "count", "x", "units"], &["file", "stress", "count"])?;
        let text = |k: &str| -> Result<Option<String>, FileError> {
            spec.get(k).map(|v| string(src, v, &format!("{key}.{k}")).map(str::to_string)).transpose()
        };
        let file =
            existing(src, spec.get("file").expect("required"), &format!("{key}.file"), base, "record")?;
        let request = Request {
            file: file.clone(),
            count: text("count")?.expect("required"),
            stress: text("stress")?.expect("required"),
            x: text("x")?,
            units: text("units")?,
            max_segments: 6,
            seed: None,
        };
        let thresholds = thresholds::read(&request).with_context(|| format!("{}: {key}", src.file))?;
        lab.records.push(LabRecord { test, thresholds });
        inputs.push((format!("laboratory-{name}.csv"), file));
    }
    Ok(lab)
}

/// An inline table `{ … }` at `key` with only `known` keys and every `required` one.
fn columns<'t, 'i>(
    src: &Source<'_>,
    v: &'t Value<'i>,
    key: &str,
    known: &[&str],
    required: &[&str],
) -> Result<&'t DeTable<'i>, FileError> {
    let DeValue::Table(t) = v.get_ref() else {
        return Err(src.at(
            v.span(),
            key,
            format!("expected a table {{ {} }}, not {}", required.join(", "), v.get_ref().type_str()),
        ));
    };
    unknown_keys(src, t, key, known)?;
    if let Some(missing) = required.iter().find(|k| t.get(**k).is_none()) {
        return Err(src.at(v.span(), key, format!("missing `{missing}`: expected {}", required.join(", "))));
    }
    Ok(t)
}

/// A `property,value,unit` file: the rows of [`PROPERTIES`]; other rows (density, say) are not
/// used by a study and are skipped.
fn properties(path: &Path) -> anyhow::Result<LabProperties> {
    let rows = CsvRows::read(path)?;
    let (p, v, u) = (rows.column("property")?, rows.column("value")?, rows.column("unit")?);
    let mut out = LabProperties::default();
    for row in rows.rows() {
        let Some(&(name, kind)) = PROPERTIES.iter().find(|(n, _)| *n == row.text(p)) else { continue };
        let unit = match row.text(u) {
            "-" | "" | "1" => String::new(),
            other => other.to_string(),
        };
        let text = format!("{} {unit}", row.text(v));
        let value =
            units::parse(&text, kind).map_err(|e| row.bad(v, &format!("with unit: {}", e.expectation())))?;
        let slot = match name {
            "ucs" => &mut out.ucs,
            "youngs_modulus" => &mut out.youngs_modulus,
            "poissons_ratio" => &mut out.poissons_ratio,
            "brazilian_tensile_strength" => &mut out.brazilian_tensile_strength,
            _ => &mut out.tensile_strength,
        };
        if !(value > 0.0 && value.is_finite()) {
            return Err(row.bad(v, "is not a positive number"));
        }
        *slot = Some(value);
    }
    Ok(out)
}

/// `[direct_shear] normal_stress = ["0.51 MPa", …]`: the σn list, each > 0 and given once.
fn normal_stresses(src: &Source<'_>, table: Option<&DeTable<'_>>) -> Result<Option<Vec<f64>>, FileError> {
    let Some(t) = table else { return Ok(None) };
    unknown_keys(src, t, "direct_shear", &["normal_stress"])?;
    let Some(v) = t.get("normal_stress") else { return Ok(None) };
    let key = "direct_shear.normal_stress";
    let items: Vec<&Value<'_>> = match v.get_ref() {
        DeValue::Array(a) => a.iter().collect(),
        _ => vec![v],
    };
    if items.is_empty() {
        return Err(src.at(v.span(), key, "expected at least one normal stress, e.g. [\"0.51 MPa\"]".into()));
    }
    let mut out: Vec<f64> = Vec::new();
    for item in items {
        let s = quantity(src, item, key, Kind::Pressure)?;
        if !(s > 0.0 && s.is_finite()) {
            return Err(src.at(item.span(), key, "expected a normal stress > 0".into()));
        }
        if out.contains(&s) {
            return Err(src.at(item.span(), key, "expected each normal stress once".into()));
        }
        out.push(s);
    }
    Ok(Some(out))
}

/// `[tests]`: a test file per key of [`TEST_KEYS`], each of the test its key names.
fn tests(
    src: &Source<'_>,
    table: Option<&DeTable<'_>>,
    base: &Path,
    lab: &Laboratory,
    normal_stress: Option<Vec<f64>>,
) -> anyhow::Result<Vec<StudyTest>> {
    let keys: Vec<&str> = TEST_KEYS.iter().map(|(k, _)| *k).collect();
    let Some(t) = table.filter(|t| !t.is_empty()) else {
        return Err(src
            .error(
                None,
                Some("tests"),
                None,
                format!("no tests: expected [tests] with one or more of {}", keys.join(", ")),
            )
            .into());
    };
    unknown_keys(src, t, "tests", &keys)?;
    let mut out = Vec::new();
    for (key, test) in TEST_KEYS {
        let Some(v) = t.get(key) else { continue };
        let path_key = format!("tests.{key}");
        let path = existing(src, v, &path_key, base, "test file")?;
        let file = test_file::load(&path)?;
        if file.test != test {
            return Err(src
                .at(
                    v.span(),
                    &path_key,
                    format!("{} is a {} test: expected a {key} test file", path.display(), file.test.name()),
                )
                .into());
        }
        let conditions = match (test, &file.loading) {
            (Test::Biaxial, test_file::Loading::Biaxial { sigma3, .. }) => {
                // The laboratory's confinements, each once (a series may repeat one).
                let mut list: Vec<f64> = Vec::new();
                let given = if lab.triaxial.is_empty() {
                    sigma3.clone()
                } else {
                    lab.triaxial.iter().map(|p| p.0).collect()
                };
                for s3 in given {
                    if !list.contains(&s3) {
                        list.push(s3);
                    }
                }
                list.into_iter().map(Some).collect()
            }
            (Test::DirectShear, test_file::Loading::DirectShear(s)) => match &normal_stress {
                Some(list) => list.iter().map(|&x| Some(x)).collect(),
                None => vec![Some(s.normal_stress)],
            },
            _ => vec![None],
        };
        out.push(StudyTest { path, file, conditions });
    }
    if normal_stress.is_some() && !out.iter().any(|t| t.file.test == Test::DirectShear) {
        return Err(src
            .error(
                None,
                Some("direct_shear"),
                None,
                "[direct_shear] is given but [tests] has no direct_shear test file".into(),
            )
            .into());
    }
    Ok(out)
}
