//! Sweep files: a base test file, the material and test keys to vary with their values, how
//! the values combine (a grid or a Latin hypercube), the seeds per point and the outputs to
//! plot. `rockdem sweep` reads them; every key is in `docs/sweep.md`.
//!
//! A point is the base material and test files with the point's values written into them,
//! read again by the material and test-file readers: so every value is checked by the same
//! rules as in a hand-written file, and every point's files can be rerun with `rockdem run`.
//! All points are built and checked here, before any test runs.

use crate::calibration_file::{seeds, whole};
use crate::machine::Machine;
use crate::test_file::{self, Loading, SpecimenSource, Test, TestFile, string, unknown_keys};
use crate::toml_errors::{FileError, Source, read_config};
use crate::units::{self, Kind};
use anyhow::{Context, bail};
use rockdem_lab::calibration::design::latin_hypercube;
use rockdem_lab::material::Material;
use rockdem_lab::shape::Shape;
use std::path::{Path, PathBuf};
use toml::Spanned;
use toml::de::{DeTable, DeValue};

type Value<'i> = Spanned<DeValue<'i>>;
/// Values as written, with their spans.
type Written = Vec<(String, std::ops::Range<usize>)>;

/// Which file a varied key is written into.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Target {
    /// The material file.
    Material,
    /// The test file.
    Test,
}

/// What a varied parameter does to the files.
#[derive(Clone, Debug, PartialEq)]
pub enum Knob {
    /// Sets one key (`flat_joint.cohesion`, `loading.normal_stress`) to the value.
    Set(Target, String),
    /// Multiplies the keys present in the material file by the value over a reference: the
    /// value itself is a ratio (reference 1) or a size (reference: `reference` of the base).
    Scale {
        /// The keys scaled together.
        keys: &'static [&'static str],
        /// The base material's value the point's value is divided by; 1 for a plain factor.
        reference: f64,
    },
}

/// The derived parameters a rock-mechanics user thinks in, with their unit kind.
const DERIVED: [(&str, Kind); 5] = [
    ("grain_size", Kind::Length),
    ("porosity", Kind::Dimensionless),
    ("strength", Kind::Dimensionless),
    ("normal_stress", Kind::Pressure),
    ("confinement", Kind::Pressure),
];

/// The tables of a material file whose keys can be varied, and the test file's.
const MATERIAL_TABLES: [&str; 7] =
    ["particles", "packing", "linear", "wall", "damping", "flat_joint", "parallel_bond"];

/// The radius keys that `grain_size` scales: the mean grain diameter D_avg = r_min + r_max.
const GRAIN_KEYS: [&str; 3] = ["particles.radius_min", "particles.radius_max", "particles.radius_sd"];
/// The strength keys that `strength` scales together, so that the ratio of tensile strength
/// to cohesion (and so the failure mode mix) is kept.
const STRENGTH_KEYS: [&str; 8] = [
    "flat_joint.tensile_strength",
    "flat_joint.tensile_strength_sd",
    "flat_joint.cohesion",
    "flat_joint.cohesion_sd",
    "parallel_bond.tensile_strength",
    "parallel_bond.tensile_strength_sd",
    "parallel_bond.cohesion",
    "parallel_bond.cohesion_sd",
];

/// A varied parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct Varied {
    /// Its name in the sweep file.
    pub name: String,
    /// What it does.
    pub knob: Knob,
    /// Its unit kind (`None`: a key whose values were given as plain SI numbers).
    pub kind: Option<Kind>,
    /// Its values (SI) on a grid; for a Latin hypercube, the two ends of its range or its list.
    pub values: Vec<f64>,
    /// Whether `values` is a range `from`…`to` (a Latin hypercube samples inside it).
    pub range: bool,
}

impl Varied {
    /// The column of the parameter in the CSV files: its name and SI unit.
    pub fn column(&self) -> String {
        let unit = match self.kind {
            Some(Kind::Length) => "_m",
            Some(Kind::Pressure) => "_pa",
            Some(Kind::Density) => "_kg_per_m3",
            Some(Kind::Angle) => "_rad",
            Some(Kind::StiffnessPerLength) => "_pa_per_m",
            Some(Kind::Velocity) => "_m_per_s",
            Some(Kind::StrainRate) => "_per_s",
            Some(Kind::Time) => "_s",
            Some(Kind::Dimensionless) | None => "",
        };
        format!("{}{unit}", self.name)
    }
}

/// How the values combine.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Design {
    /// Every combination, the first parameter varying slowest.
    Grid,
    /// `samples` points of a maximin Latin hypercube from `seed` (McKay et al. 1979).
    LatinHypercube {
        /// Points.
        samples: usize,
        /// Seed of the design.
        seed: u64,
    },
}

/// One point of the sweep: its values and the files they make.
#[derive(Clone, Debug)]
pub struct Point {
    /// The value of each varied parameter (SI), in [`SweepFile::varied`] order.
    pub values: Vec<f64>,
    /// The point's material file.
    pub material_text: String,
    /// ... as read.
    pub material: Material,
    /// The point's test file.
    pub test_text: String,
    /// Its machine.
    pub machine: Machine,
}

/// A sweep file, read and checked, with all its points.
#[derive(Clone, Debug)]
pub struct SweepFile {
    /// The sweep file, as the user named it.
    pub path: PathBuf,
    /// The base test.
    pub test: Test,
    /// The specimen shape.
    pub shape: Shape,
    /// Seeds per point.
    pub seeds: Vec<u64>,
    /// The design.
    pub design: Design,
    /// The varied parameters, in file order.
    pub varied: Vec<Varied>,
    /// The points.
    pub points: Vec<Point>,
    /// The outputs to plot, in file order.
    pub collect: Vec<String>,
    /// Every file the sweep reads: (name in `inputs/`, path).
    pub inputs: Vec<(String, PathBuf)>,
}

const TOP_KEYS: [&str; 7] = ["test", "seeds", "design", "samples", "design_seed", "collect", "vary"];

/// The seeds of a sweep that names none: three specimens per point.
pub const DEFAULT_SEEDS: [u64; 3] = [1, 2, 3];

/// Reads the sweep file at `path`, the test and material files it names, and builds every
/// point.
pub fn load(path: &Path) -> anyhow::Result<SweepFile> {
    let f = read_config(path, "sweep file")?;
    let src = Source { text: &f.text, file: &f.name };
    let doc = DeTable::parse(&f.text).map_err(|e| src.toml_error(&e, "invalid TOML: "))?;
    let root = doc.get_ref();
    unknown_keys(&src, root, "", &TOP_KEYS)?;
    let Some(t) = root.get("test") else {
        return Err(src
            .error(
                None,
                Some("test"),
                None,
                "missing: the base test file, e.g. test = \"direct-shear.toml\"".into(),
            )
            .into());
    };
    let test_path = crate::test_file::existing_file(&src, t, "test", &f.base, "base test file", "sweep")?;
    let base_test = test_file::load(&test_path)?;
    let (material_path, shape) = match &base_test.specimen {
        SpecimenSource::Genesis { material, shape, .. } => (material.clone(), *shape),
        SpecimenSource::File(_) => {
            return Err(src.at(t.span(), "test", "expected a test file that makes its specimen (material and shape), not one that reads a specimen file: a sweep varies the material".into()).into());
        }
    };
    let test_text = std::fs::read_to_string(&test_path)
        .with_context(|| format!("cannot read {}", test_path.display()))?;
    let material_text = std::fs::read_to_string(&material_path)
        .with_context(|| format!("cannot read {}", material_path.display()))?;
    let seeds = seeds(&src, root, &DEFAULT_SEEDS)?;
    let design = design(&src, root)?;
    let collect = collect(&src, root, base_test.test)?;
    let varied = vary(&src, root, &material_text, &material_path, base_test.test, design)?;
    let files = Files {
        sweep: &f.name,
        test_text: &test_text,
        test_base: test_path.parent().unwrap_or(Path::new(".")),
        material_text: &material_text,
        material_name: &material_path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default(),
    };
    let points = values_of(&varied, design)
        .into_iter()
        .enumerate()
        .map(|(i, values)| files.point(i, &varied, values))
        .collect::<anyhow::Result<Vec<_>>>()?;
    Ok(SweepFile {
        path: path.to_path_buf(),
        test: base_test.test,
        shape,
        seeds,
        design,
        varied,
        points,
        collect,
        inputs: vec![
            ("sweep.toml".into(), path.to_path_buf()),
            ("test.toml".into(), test_path),
            ("material.toml".into(), material_path),
        ],
    })
}

fn design(src: &Source<'_>, root: &DeTable<'_>) -> Result<Design, FileError> {
    let kind = match root.get("design") {
        None => "grid",
        Some(v) => string(src, v, "design")?,
    };
    match kind {
        "grid" => {
            for k in ["samples", "design_seed"] {
                if let Some(v) = root.get(k) {
                    return Err(src.at(v.span(), k, "only for design = \"latin-hypercube\"".into()));
                }
            }
            Ok(Design::Grid)
        }
        "latin-hypercube" => {
            let Some(n) = root.get("samples") else {
                return Err(src.error(
                    None,
                    Some("samples"),
                    None,
                    "missing: a Latin hypercube needs its number of points, e.g. samples = 20".into(),
                ));
            };
            let samples = whole(src, n, "samples", 1, "a number of points >= 1")? as usize;
            let seed = root
                .get("design_seed")
                .map(|v| whole(src, v, "design_seed", 0, "a seed >= 0"))
                .transpose()?
                .unwrap_or(1);
            Ok(Design::LatinHypercube { samples, seed })
        }
        _ => Err(src.at(
            root.get("design").expect("read above").span(),
            "design",
            "expected \"grid\" or \"latin-hypercube\"".into(),
        )),
    }
}

fn collect(src: &Source<'_>, root: &DeTable<'_>, test: Test) -> Result<Vec<String>, FileError> {
    let Some(v) = root.get("collect") else {
        let mut all = vec!["peak", "ci", "cd", "cracks"];
        if test == Test::DirectShear {
            all.extend(["residual", "dilation"]);
        }
        return Ok(all.into_iter().map(String::from).collect());
    };
    let names: Vec<&str> = crate::sweep_tables::OUTPUTS.iter().map(|o| o.name).collect();
    let DeValue::Array(items) = v.get_ref() else {
        return Err(src.at(
            v.span(),
            "collect",
            format!("expected a list of outputs out of {}", names.join(", ")),
        ));
    };
    let mut out = Vec::new();
    for item in items.iter() {
        let name = string(src, item, "collect")?;
        if !names.contains(&name) {
            return Err(src.at(
                item.span(),
                "collect",
                format!("unknown output: expected one of {}", names.join(", ")),
            ));
        }
        if !out.iter().any(|o| o == name) {
            out.push(name.to_string());
        }
    }
    if out.is_empty() {
        return Err(src.at(v.span(), "collect", "expected at least one output".into()));
    }
    Ok(out)
}

/// The `[vary]` table: each parameter in file order.
fn vary(
    src: &Source<'_>,
    root: &DeTable<'_>,
    material_text: &str,
    material_path: &Path,
    test: Test,
    design: Design,
) -> Result<Vec<Varied>, FileError> {
    let Some(v) = root.get("vary") else {
        return Err(src.error(
            None,
            Some("vary"),
            None,
            "missing: the [vary] table of the parameters to sweep".into(),
        ));
    };
    let DeValue::Table(t) = v.get_ref() else {
        return Err(src.at(v.span(), "vary", "expected a table [vary]".into()));
    };
    let mut specs = Vec::new();
    flatten(t, "", &mut specs);
    if specs.is_empty() {
        return Err(src.at(v.span(), "vary", "expected at least one parameter to vary".into()));
    }
    let base = material_text
        .parse::<toml_edit::DocumentMut>()
        .map_err(|e| src.at(v.span(), "vary", format!("{}: not valid TOML: {e}", material_path.display())))?;
    let mut out: Vec<Varied> = Vec::new();
    for (name, name_span, spec) in specs {
        let path = format!("vary.{name}");
        let key_span = spec.span();
        let knob = knob(src, &name, name_span, &base, test)?;
        let derived = DERIVED.iter().find(|(n, _)| *n == name).map(|(_, k)| *k);
        let (raw, range) = raw_values(src, &spec, &path, design)?;
        let kind = derived.or_else(|| inferred_kind(&raw));
        let mut values = Vec::new();
        for (text, span) in &raw {
            values.push(si(src, text, span.clone(), &path, kind)?);
        }
        if range {
            let (from, to, count) = (values[0], values[1], values[2]);
            if from == to {
                return Err(src.at(key_span, &path, format!("an empty range: from = to = {from}")));
            }
            values = match design {
                Design::Grid => {
                    let n = count as usize;
                    (0..n)
                        .map(|i| if n == 1 { from } else { from + (to - from) * i as f64 / (n - 1) as f64 })
                        .collect()
                }
                Design::LatinHypercube { .. } => vec![from, to],
            };
        }
        if out.iter().any(|o| o.name == name) {
            return Err(src.at(key_span, &path, "given twice".into()));
        }
        out.push(Varied { name, knob, kind, values, range });
    }
    Ok(out)
}

/// The parameter specs under `t`: a list, or a table with `values` or `from`/`to`; any other
/// table is a dotted key's prefix (`packing.friction = [...]`).
fn flatten<'i>(t: &DeTable<'i>, prefix: &str, out: &mut Vec<(String, std::ops::Range<usize>, Value<'i>)>) {
    let mut keys: Vec<_> = t.iter().collect();
    keys.sort_by_key(|(k, _)| k.span().start);
    for (k, v) in keys {
        let name =
            if prefix.is_empty() { k.get_ref().to_string() } else { format!("{prefix}.{}", k.get_ref()) };
        match v.get_ref() {
            DeValue::Table(inner)
                if !inner.contains_key("values")
                    && !inner.contains_key("from")
                    && !inner.contains_key("to") =>
            {
                flatten(inner, &name, out)
            }
            _ => out.push((name, k.span(), v.clone())),
        }
    }
}

/// What a parameter name does: a derived knob, a material key of the base file's tables, or
/// a test-file `loading` key.
fn knob(
    src: &Source<'_>,
    name: &str,
    span: std::ops::Range<usize>,
    base: &toml_edit::DocumentMut,
    test: Test,
) -> Result<Knob, FileError> {
    let path = format!("vary.{name}");
    let unknown = |why: String| src.at_key(span.clone(), &path, why);
    let material_value = |key: &str| quantity_at(base, key).and_then(Result::ok);
    match name {
        "grain_size" => {
            let (lo, hi) = (material_value("particles.radius_min"), material_value("particles.radius_max"));
            match (lo, hi) {
                (Some(lo), Some(hi)) => Ok(Knob::Scale { keys: &GRAIN_KEYS, reference: lo + hi }),
                _ => Err(unknown(
                    "grain_size needs particles.radius_min and radius_max in the material file".into(),
                )),
            }
        }
        "strength" => Ok(Knob::Scale { keys: &STRENGTH_KEYS, reference: 1.0 }),
        "porosity" => Ok(Knob::Set(Target::Material, "packing.cloud_porosity".into())),
        "normal_stress" if test == Test::DirectShear => {
            Ok(Knob::Set(Target::Test, "loading.normal_stress".into()))
        }
        "confinement" if test == Test::Biaxial => Ok(Knob::Set(Target::Test, "loading.confinement".into())),
        "normal_stress" | "confinement" => Err(unknown(format!(
            "{name} is a {} key, and the base test is {}",
            if name == "normal_stress" { "direct-shear" } else { "biaxial" },
            test.name()
        ))),
        _ => match name.split_once('.') {
            Some(("loading", k)) if !k.is_empty() && !k.contains('.') => {
                Ok(Knob::Set(Target::Test, name.into()))
            }
            Some((table, k)) if MATERIAL_TABLES.contains(&table) && !k.is_empty() && !k.contains('.') => {
                Ok(Knob::Set(Target::Material, name.into()))
            }
            _ => Err(unknown(format!(
                "unknown parameter: expected one of {}, a material key <table>.<key> of [{}], or a test key loading.<key>",
                DERIVED.iter().map(|(n, _)| *n).collect::<Vec<_>>().join(", "),
                MATERIAL_TABLES.join("], [")
            ))),
        },
    }
}

/// The values as written, (text, span): a list's items, or a range's `from`, `to`, `count`.
fn raw_values(
    src: &Source<'_>,
    spec: &Value<'_>,
    path: &str,
    design: Design,
) -> Result<(Written, bool), FileError> {
    let text = |v: &Value<'_>| match v.get_ref() {
        DeValue::String(s) => Ok((s.to_string(), v.span())),
        DeValue::Integer(i) => Ok((i.as_str().to_string(), v.span())),
        DeValue::Float(f) => Ok((f.as_str().to_string(), v.span())),
        other => Err(src.at(
            v.span(),
            path,
            format!("expected a number or a string with a unit, not {}", other.type_str()),
        )),
    };
    let list = |items: &[Value<'_>], span| {
        if items.is_empty() {
            return Err(src.at(span, path, "an empty list of values".into()));
        }
        items.iter().map(text).collect::<Result<Vec<_>, _>>()
    };
    match spec.get_ref() {
        DeValue::Array(items) => Ok((list(items, spec.span())?, false)),
        DeValue::Table(t) => {
            unknown_keys(src, t, path, &["values", "from", "to", "count"])?;
            if let Some(v) = t.get("values") {
                if let Some(other) = t.get("from").or(t.get("to")).or(t.get("count")) {
                    return Err(src.at(
                        other.span(),
                        path,
                        "give either values or from/to/count, not both".into(),
                    ));
                }
                let DeValue::Array(items) = v.get_ref() else {
                    return Err(src.at(v.span(), &format!("{path}.values"), "expected a list".into()));
                };
                return Ok((list(items, v.span())?, false));
            }
            let need = |k: &str| {
                t.get(k).ok_or_else(|| {
                    src.at(spec.span(), path, format!("a range needs from, to and count: {k} is missing"))
                })
            };
            let (from, to) = (text(need("from")?)?, text(need("to")?)?);
            let count = match (t.get("count"), design) {
                (Some(c), _) => whole(src, c, &format!("{path}.count"), 1, "a number of values >= 1")?,
                (None, Design::LatinHypercube { .. }) => 2,
                (None, Design::Grid) => need("count").map(|_| 0)?,
            };
            Ok((vec![from, to, (count.to_string(), spec.span())], true))
        }
        other => Err(src.at(
            spec.span(),
            path,
            format!("expected a list of values or a range {{ from, to, count }}, not {}", other.type_str()),
        )),
    }
}

/// The unit kind of a key's values from their units (`None` when all are plain numbers).
fn inferred_kind(raw: &[(String, std::ops::Range<usize>)]) -> Option<Kind> {
    let with_unit: Vec<&str> = raw
        .iter()
        .map(|(t, _)| t.as_str())
        .filter(|t| t.chars().any(|c| c.is_alphabetic() || c == '/' || c == '°'))
        .collect();
    let first = with_unit.first()?;
    Kind::ALL.into_iter().filter(|&k| k != Kind::Dimensionless).find(|&k| units::parse(first, k).is_ok())
}

/// A value in SI: a plain number as it is, a string with a unit of `kind`.
fn si(
    src: &Source<'_>,
    text: &str,
    span: std::ops::Range<usize>,
    path: &str,
    kind: Option<Kind>,
) -> Result<f64, FileError> {
    if let Ok(v) = text.parse::<f64>() {
        return Ok(v);
    }
    let kind = kind.unwrap_or(Kind::Dimensionless);
    units::parse(text, kind).map_err(|e| src.unit_error(span, path, &e))
}

/// Every point's values: the grid's combinations or the hypercube's samples.
fn values_of(varied: &[Varied], design: Design) -> Vec<Vec<f64>> {
    match design {
        Design::Grid => varied.iter().fold(vec![Vec::new()], |points, v| {
            points.iter().flat_map(|p| v.values.iter().map(move |&x| [p.clone(), vec![x]].concat())).collect()
        }),
        Design::LatinHypercube { samples, seed } => latin_hypercube(samples, varied.len(), seed)
            .into_iter()
            .map(|u| {
                u.iter()
                    .zip(varied)
                    .map(|(&u, v)| {
                        if v.range {
                            v.values[0] + u * (v.values[1] - v.values[0])
                        } else {
                            v.values[((u * v.values.len() as f64) as usize).min(v.values.len() - 1)]
                        }
                    })
                    .collect()
            })
            .collect(),
    }
}

/// The base files a point is written into.
struct Files<'a> {
    sweep: &'a str,
    test_text: &'a str,
    test_base: &'a Path,
    material_text: &'a str,
    material_name: &'a str,
}

impl Files<'_> {
    /// Point `i`: the base files with its values written in, read again.
    fn point(&self, i: usize, varied: &[Varied], values: Vec<f64>) -> anyhow::Result<Point> {
        let mut material = self.material_text.parse::<toml_edit::DocumentMut>()?;
        let mut test = self.test_text.parse::<toml_edit::DocumentMut>()?;
        let what = || {
            varied
                .iter()
                .zip(&values)
                .map(|(v, x)| format!("{} = {x}", v.name))
                .collect::<Vec<_>>()
                .join(", ")
        };
        for (v, &x) in varied.iter().zip(&values) {
            match &v.knob {
                Knob::Set(target, key) => {
                    let doc = if *target == Target::Material { &mut material } else { &mut test };
                    set(doc, key, x);
                }
                Knob::Scale { keys, reference } => {
                    for key in keys.iter() {
                        scale(&mut material, key, x / reference)
                            .with_context(|| format!("{}: point {i} ({}): {key}", self.sweep, what()))?;
                    }
                }
            }
        }
        let material_text = material.to_string();
        let test_text = test.to_string();
        let name = format!("{} (point {i} of {}: {})", self.material_name, self.sweep, what());
        let m = crate::material_file::parse(&material_text, &name, self.material_name)
            .with_context(|| format!("{}: point {i} ({}) makes an invalid material", self.sweep, what()))?;
        let tf: TestFile = test_file::parse(
            &test_text,
            &format!("test file of point {i} of {}", self.sweep),
            self.test_base,
        )
        .with_context(|| format!("{}: point {i} ({}) makes an invalid test", self.sweep, what()))?;
        if let Loading::Biaxial { sigma3, .. } = &tf.loading
            && sigma3.len() > 1
        {
            bail!(
                "{}: the base test is a biaxial series of {} confinements: a sweep runs one test per point and seed; give one confinement, or vary `confinement`",
                self.sweep,
                sigma3.len()
            );
        }
        Ok(Point { values, material_text, material: m, test_text, machine: Machine::at(&tf.loading, None) })
    }
}

/// Sets `table.key` to the SI number `x`.
fn set(doc: &mut toml_edit::DocumentMut, key: &str, x: f64) {
    let (table, k) = key.split_once('.').expect("keys are table.key");
    if !doc.contains_key(table) {
        doc[table] = toml_edit::table();
    }
    doc[table][k] = toml_edit::value(x);
}

/// The value of `table.key` in SI (`None` when the file has no such key): a number as it is,
/// a string read with the unit kind its unit names.
fn quantity_at(doc: &toml_edit::DocumentMut, key: &str) -> Option<anyhow::Result<f64>> {
    let (table, k) = key.split_once('.').expect("keys are table.key");
    let item = doc.get(table)?.get(k)?;
    Some(match item.as_value() {
        Some(toml_edit::Value::Float(f)) => Ok(*f.value()),
        Some(toml_edit::Value::Integer(i)) => Ok(*i.value() as f64),
        Some(toml_edit::Value::String(s)) => Kind::ALL
            .into_iter()
            .find_map(|kind| units::parse(s.value(), kind).ok())
            .with_context(|| format!("cannot read {:?} as a quantity", s.value())),
        _ => Err(anyhow::anyhow!("expected a number or a quantity")),
    })
}

/// Multiplies `table.key` by `factor` when the file has it (in SI).
fn scale(doc: &mut toml_edit::DocumentMut, key: &str, factor: f64) -> anyhow::Result<()> {
    let Some(x) = quantity_at(doc, key) else { return Ok(()) };
    let x = x?;
    let (table, k) = key.split_once('.').expect("keys are table.key");
    doc[table][k] = toml_edit::value(x * factor);
    Ok(())
}
