//! Calibration files: TOML with units that say which starting material to calibrate, which
//! micro-parameters to vary within which bounds, which laboratory values to aim at, and on
//! what virtual specimens and machines. `rockdem calibrate` reads them. Every key, its kind,
//! its default and its meaning are in `docs/calibration.md`.
//!
//! The file is read from toml's spanned document tree, as test files are
//! ([`crate::test_file`]), and its `[loading.*]` tables go through the test files' own
//! `[loading]` reader, so a machine setting reads, defaults and fails the same way in both.
//! Everything the driver would otherwise trip over later is checked here, against the key and
//! value that caused it: bounds that are not positive or not ordered (the driver works in log
//! space), a starting value outside them, a target it cannot take a relative error to, an
//! envelope target without the confinements to fit it.

use crate::material_file;
use crate::shape::parse_shape;
use crate::test_file::{
    Keys, Loading, Reader, Test, key_span, read_loading, sigma3_dir, string, unknown_keys,
};
use crate::toml_errors::{FileError, Source, quantity, read_config};
use crate::units::Kind;
use rockdem_lab::calibration::driver::{Budget, Problem, Search, Varied};
use rockdem_lab::calibration::parameter::{Parameter, Quantity, Ties, apply};
use rockdem_lab::calibration::target::{Property, Target};
use rockdem_lab::calibration::virtual_lab::VirtualLab;
use rockdem_lab::material::Material;
use rockdem_lab::shape::Shape;
use std::ops::Range;
use std::path::{Path, PathBuf};
use toml::Spanned;
use toml::de::{DeTable, DeValue};

/// A calibration file, read and checked: everything `rockdem calibrate` needs to run the
/// driver and to write the calibrated material next to the starting one.
#[derive(Clone, Debug)]
pub struct CalibrationFile {
    /// The calibration file, as named by the user.
    pub path: PathBuf,
    /// The starting material, resolved relative to the calibration file's folder.
    pub material_path: PathBuf,
    /// The starting material's text, verbatim, so that the calibrated material can be written
    /// as an edit of it that keeps its comments and layout.
    pub material_text: String,
    /// The starting material, as [`crate::material_file::load`] reads it.
    pub material: Material,
    /// Which values follow the varied ones in this material ([`Ties::of`]).
    pub ties: Ties,
    /// The varied parameters, targets, seeds, budget and staged-start settings.
    pub problem: Problem,
    /// The specimens and machine settings of the virtual tests.
    pub lab: VirtualLab,
}

/// The top-level keys.
const TOP_KEYS: [&str; 9] =
    ["material", "seeds", "budget", "search", "stages", "parameters", "targets", "specimens", "loading"];

/// The keys of `[targets]`: the laboratory values, then the envelope's confinements.
const TARGET_KEYS: [&str; 13] = [
    "ucs",
    "youngs_modulus",
    "poissons_ratio",
    "brazilian_strength",
    "direct_tension_strength",
    "peaks",
    "cohesion",
    "friction_angle",
    "sigma_ci",
    "mi",
    "equivalent_cohesion",
    "equivalent_friction_angle",
    "envelope_sigma3",
];

/// The tests of `[specimens]` and `[loading]`, by key: compression (UCS and biaxial),
/// Brazilian, direct tension.
const TEST_KEYS: [&str; 3] = ["compression", "brazilian", "direct_tension"];

/// Default budget of evaluations.
const EVALUATIONS: usize = 60;
/// Default evaluations per stage of the staged start.
const STAGE_ITERATIONS: usize = 4;
/// Default relative tolerance that ends a stage.
const STAGE_TOLERANCE: f64 = 0.02;
/// Default fraction of the budget the global search keeps for the polish.
const POLISH: f64 = 0.25;

type Value<'i> = Spanned<DeValue<'i>>;

/// Reads the calibration file at `path` and the starting material it names (relative to its
/// folder), and checks both against each other: the varied parameters must be in the
/// material, and its values within their bounds.
pub fn load(path: &Path) -> Result<CalibrationFile, FileError> {
    let f = read_config(path, "calibration file")?;
    let (text, file, base) = (&f.text, &f.name, f.base.as_path());
    let src = Source { text, file };
    let doc = DeTable::parse(text).map_err(|e| src.toml_error(&e, "invalid TOML: "))?;
    let root = doc.get_ref();
    unknown_keys(&src, root, "", &TOP_KEYS)?;

    let (material_path, material_text, material) = starting_material(&src, root, base)?;
    let ties = Ties::of(&material);
    let seeds = seeds(&src, root, &[1])?;
    let budget = budget(&src, sub_table(&src, root, "budget", "budget")?)?;
    let (stage_iterations, stage_tolerance) = stages(&src, sub_table(&src, root, "stages", "stages")?)?;
    let search_table = sub_table(&src, root, "search", "search")?;
    let staged = search_table
        .and_then(|t| t.get("strategy"))
        .is_some_and(|v| matches!(v.get_ref(), DeValue::String(s) if s == "staged"));
    let varied = parameters(&src, root, &material, &ties, &material_path, staged)?;
    let search = search(&src, search_table, varied.len())?;
    let (targets, envelope_sigma3) = targets(&src, root)?;
    let lab = virtual_lab(&src, root)?;
    let problem = Problem {
        varied,
        targets,
        envelope_sigma3,
        seeds,
        budget,
        stage_iterations,
        stage_tolerance,
        search,
    };
    Ok(CalibrationFile {
        path: path.to_path_buf(),
        material_path,
        material_text,
        material,
        ties,
        problem,
        lab,
    })
}

/// The sub-table `key` of `parent`, if given; `path` names it in errors.
pub(crate) fn sub_table<'t, 'i>(
    src: &Source<'_>,
    parent: &'t DeTable<'i>,
    key: &str,
    path: &str,
) -> Result<Option<&'t DeTable<'i>>, FileError> {
    match parent.get(key) {
        None => Ok(None),
        Some(v) => match v.get_ref() {
            DeValue::Table(t) => Ok(Some(t)),
            other => {
                Err(src.at(v.span(), path, format!("expected a table [{path}], not {}", other.type_str())))
            }
        },
    }
}

/// The entries of `table` in file order.
fn in_file_order<'t, 'i>(
    table: &'t DeTable<'i>,
) -> Vec<(&'t Spanned<std::borrow::Cow<'i, str>>, &'t Value<'i>)> {
    let mut entries: Vec<_> = table.iter().collect();
    entries.sort_by_key(|(k, _)| k.span().start);
    entries
}

/// A whole number >= `min` at `path`; `expected` says what it is, in errors.
pub(crate) fn whole(
    src: &Source<'_>,
    v: &Value<'_>,
    path: &str,
    min: u64,
    expected: &str,
) -> Result<u64, FileError> {
    let bad = || src.at(v.span(), path, format!("expected {expected}"));
    match v.get_ref() {
        DeValue::Integer(i) => match u64::from_str_radix(i.as_str(), i.radix()) {
            Ok(n) if n >= min => Ok(n),
            _ => Err(bad()),
        },
        _ => Err(bad()),
    }
}

/// `material`: the starting material's path, text and contents.
fn starting_material(
    src: &Source<'_>,
    root: &DeTable<'_>,
    base: &Path,
) -> Result<(PathBuf, String, Material), FileError> {
    let Some(v) = root.get("material") else {
        return Err(src.error(
            None,
            Some("material"),
            None,
            "missing: expected the starting material, e.g. material = \"materials/synthetic-rock.toml\""
                .into(),
        ));
    };
    let path = base.join(string(src, v, "material")?);
    let missing = |why: String| {
        src.at(
            v.span(),
            "material",
            format!(
                "cannot read the material file {}{why}: expected a file, with a path relative to the \
                 calibration file's folder",
                path.display()
            ),
        )
    };
    if !path.is_file() {
        return Err(missing(String::new()));
    }
    let text = std::fs::read_to_string(&path).map_err(|e| missing(format!(" ({e})")))?;
    // As material_file::load reads it: the file stem names a material that gives no name.
    let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let material = material_file::parse(&text, &path.display().to_string(), &stem)?;
    Ok((path, text, material))
}

/// `seeds`: distinct whole numbers, at least one; `default` when absent.
pub(crate) fn seeds(src: &Source<'_>, root: &DeTable<'_>, default: &[u64]) -> Result<Vec<u64>, FileError> {
    let Some(v) = root.get("seeds") else { return Ok(default.to_vec()) };
    let DeValue::Array(items) = v.get_ref() else {
        return Err(src.at(v.span(), "seeds", "expected a list of whole numbers >= 0, e.g. [1, 2]".into()));
    };
    if items.is_empty() {
        return Err(src.at(v.span(), "seeds", "expected at least one seed, e.g. [1]".into()));
    }
    let mut seeds = Vec::new();
    for item in items.iter() {
        let seed = whole(src, item, "seeds", 0, "a seed: a whole number >= 0")?;
        if seeds.contains(&seed) {
            return Err(src.at(
                item.span(),
                "seeds",
                format!("expected distinct seeds: {seed} is already in the list (the same specimen twice)"),
            ));
        }
        seeds.push(seed);
    }
    Ok(seeds)
}

/// `[budget]`: evaluations and wall-clock time.
fn budget(src: &Source<'_>, table: Option<&DeTable<'_>>) -> Result<Budget, FileError> {
    let mut budget = Budget { evaluations: EVALUATIONS, wall_clock_s: None };
    let Some(t) = table else { return Ok(budget) };
    unknown_keys(src, t, "budget", &["evaluations", "wall_clock"])?;
    if let Some(v) = t.get("evaluations") {
        let n = whole(src, v, "budget.evaluations", 1, "a whole number of evaluations >= 1")?;
        budget.evaluations = usize::try_from(n)
            .map_err(|_| src.at(v.span(), "budget.evaluations", "expected fewer evaluations".into()))?;
    }
    if let Some(v) = t.get("wall_clock") {
        let s = quantity(src, v, "budget.wall_clock", Kind::Time)?;
        if !(s > 0.0 && s.is_finite()) {
            return Err(src.at(v.span(), "budget.wall_clock", "expected a time > 0, e.g. \"55 min\"".into()));
        }
        budget.wall_clock_s = Some(s);
    }
    Ok(budget)
}

/// `[stages]`: evaluations per stage and the tolerance that ends one.
fn stages(src: &Source<'_>, table: Option<&DeTable<'_>>) -> Result<(usize, f64), FileError> {
    let (mut iterations, mut tolerance) = (STAGE_ITERATIONS, STAGE_TOLERANCE);
    let Some(t) = table else { return Ok((iterations, tolerance)) };
    unknown_keys(src, t, "stages", &["iterations", "tolerance"])?;
    if let Some(v) = t.get("iterations") {
        let n = whole(src, v, "stages.iterations", 1, "a whole number of evaluations per stage >= 1")?;
        iterations = usize::try_from(n)
            .map_err(|_| src.at(v.span(), "stages.iterations", "expected fewer evaluations".into()))?;
    }
    if let Some(v) = t.get("tolerance") {
        tolerance = quantity(src, v, "stages.tolerance", Kind::Dimensionless)?;
        if !(tolerance > 0.0 && tolerance < 1.0) {
            return Err(src.at(
                v.span(),
                "stages.tolerance",
                "expected a relative error in (0, 1), e.g. 0.02".into(),
            ));
        }
    }
    Ok((iterations, tolerance))
}

/// `[search]`: the global search (the default: a design of 2d + 1 evaluations for d varied
/// parameters, a quarter of the budget for the polish, seed 1) or the staged start.
fn search(src: &Source<'_>, table: Option<&DeTable<'_>>, d: usize) -> Result<Search, FileError> {
    let (mut global, mut design, mut polish, mut seed) = (true, 2 * d + 1, POLISH, 1);
    if let Some(t) = table {
        unknown_keys(src, t, "search", &["strategy", "design", "polish", "seed"])?;
        if let Some(v) = t.get("strategy") {
            global = match string(src, v, "search.strategy")? {
                "global" => true,
                "staged" => false,
                _ => {
                    return Err(src.at(
                        v.span(),
                        "search.strategy",
                        "expected \"global\" or \"staged\"".into(),
                    ));
                }
            };
        }
        for key in ["design", "polish", "seed"] {
            if !global && t.get(key).is_some() {
                let path = format!("search.{key}");
                let v = t.get(key).expect("just seen");
                return Err(src.at(
                    v.span(),
                    &path,
                    "only the global search takes it: expected strategy = \"global\"".into(),
                ));
            }
        }
        if let Some(v) = t.get("design") {
            let n = whole(src, v, "search.design", 1, "a whole number of design evaluations >= 1")?;
            design = usize::try_from(n)
                .map_err(|_| src.at(v.span(), "search.design", "expected fewer evaluations".into()))?;
        }
        if let Some(v) = t.get("polish") {
            polish = quantity(src, v, "search.polish", Kind::Dimensionless)?;
            if !(0.0..1.0).contains(&polish) {
                return Err(src.at(
                    v.span(),
                    "search.polish",
                    "expected a fraction of the budget in [0, 1), e.g. 0.25".into(),
                ));
            }
        }
        if let Some(v) = t.get("seed") {
            seed = whole(src, v, "search.seed", 0, "a seed: a whole number >= 0")?;
        }
    }
    Ok(if global { Search::Global { design, polish, seed } } else { Search::Staged })
}

/// The unit kind a parameter's bounds are read in.
fn kind(q: Quantity) -> Kind {
    match q {
        Quantity::Pressure => Kind::Pressure,
        Quantity::Angle => Kind::Angle,
        Quantity::Length => Kind::Length,
        Quantity::Number => Kind::Dimensionless,
    }
}

/// A value of quantity `q` in the units a user would write it in, for messages.
fn show(q: Quantity, v: f64) -> String {
    let (scale, unit) = match q {
        Quantity::Pressure if v.abs() >= 1e9 => (1e9, " GPa"),
        Quantity::Pressure if v.abs() >= 1e6 => (1e6, " MPa"),
        Quantity::Pressure if v.abs() >= 1e3 => (1e3, " kPa"),
        Quantity::Pressure => (1.0, " Pa"),
        Quantity::Angle => (std::f64::consts::PI / 180.0, " deg"),
        Quantity::Length => (1e-3, " mm"),
        Quantity::Number => (1.0, ""),
    };
    // Six significant digits, without the trailing zeros.
    let x: f64 = format!("{:.5e}", v / scale).parse().unwrap_or(v / scale);
    format!("{x}{unit}")
}

/// The parameter keys in the order of [`Parameter::ALL`], quoted, for messages.
fn parameter_keys(only: impl Fn(Parameter) -> bool) -> String {
    let keys: Vec<String> =
        Parameter::ALL.into_iter().filter(|&p| only(p)).map(|p| format!("`{}`", p.key())).collect();
    keys.join(", ")
}

/// The entries of `[parameters]` as (material-file key, span of the key, value): a quoted
/// key `"flat_joint.cohesion"` is one entry, and a dotted key or a `[parameters.flat_joint]`
/// table is flattened into the same form.
fn parameter_entries<'t, 'i>(
    table: &'t DeTable<'i>,
    prefix: &str,
    out: &mut Vec<(String, Range<usize>, &'t Value<'i>)>,
) {
    for (k, v) in in_file_order(table) {
        let key = format!("{prefix}{}", k.get_ref());
        match v.get_ref() {
            DeValue::Table(t) if Parameter::from_key(&key).is_none() => {
                parameter_entries(t, &format!("{key}."), out)
            }
            _ => out.push((key, k.span(), v)),
        }
    }
}

/// `[parameters]`: the varied parameters, their bounds and their values in the material.
fn parameters(
    src: &Source<'_>,
    root: &DeTable<'_>,
    material: &Material,
    ties: &Ties,
    material_path: &Path,
    start_inside: bool,
) -> Result<Vec<Varied>, FileError> {
    let example = "e.g. \"flat_joint.effective_modulus\" = [\"3 GPa\", \"15 GPa\"]";
    let Some(table) = sub_table(src, root, "parameters", "parameters")? else {
        return Err(src.error(
            None,
            Some("parameters"),
            None,
            format!("missing: expected a [parameters] table with the micro-parameters to vary, {example}"),
        ));
    };
    let mut entries = Vec::new();
    parameter_entries(table, "", &mut entries);
    if entries.is_empty() {
        let v = root.get("parameters").expect("read above");
        return Err(src.at_key(
            key_span(root, "parameters", v),
            "parameters",
            format!("no parameter to vary: expected at least one, {example}"),
        ));
    }
    let mut varied: Vec<(Varied, Range<usize>)> = Vec::new();
    for (key, key_at, v) in entries {
        let path = format!("parameters.{key}");
        let Some(p) = Parameter::from_key(&key) else {
            return Err(src.at_key(
                key_at,
                &path,
                format!("unknown parameter: expected one of {}", parameter_keys(|_| true)),
            ));
        };
        if varied.iter().any(|(w, _)| w.parameter == p) {
            return Err(src.at_key(key_at, &path, "given twice: expected each parameter once".into()));
        }
        let both = [Parameter::TensileStrength, Parameter::TensileFraction];
        if both.contains(&p) && varied.iter().any(|(w, _)| both.contains(&w.parameter) && w.parameter != p) {
            return Err(src.at_key(
                key_at,
                &path,
                "flat_joint.tensile_fraction sets flat_joint.tensile_strength: expected one of the two"
                    .into(),
            ));
        }
        let Some(start) = p.get(material) else {
            return Err(src.at_key(
                key_at,
                &path,
                format!(
                    "a flat-joint parameter, but the material {} is parallel-bonded: expected one of {}",
                    material_path.display(),
                    parameter_keys(|q| !q.is_flat_joint())
                ),
            ));
        };
        let q = p.quantity();
        let unit = match q {
            Quantity::Pressure => "pressures",
            Quantity::Angle => "angles",
            Quantity::Length => "lengths",
            Quantity::Number => "plain numbers",
        };
        let items = match v.get_ref() {
            DeValue::Array(items) if items.len() == 2 => items,
            _ => {
                return Err(src.at(
                    v.span(),
                    &path,
                    format!("expected the bounds [lower, upper], two {unit}, {example}"),
                ));
            }
        };
        let lower = quantity(src, &items[0], &path, kind(q))?;
        let upper = quantity(src, &items[1], &path, kind(q))?;
        for (bound, item, which) in [(lower, &items[0], "lower"), (upper, &items[1], "upper")] {
            if !(bound > 0.0 && bound.is_finite()) {
                return Err(src.at(
                    item.span(),
                    &path,
                    format!(
                        "expected a {which} bound > 0 and finite: the calibration varies parameters in log \
                         space"
                    ),
                ));
            }
        }
        if lower >= upper {
            let how = if lower == upper { "equal" } else { "reversed" };
            return Err(src.at(
                v.span(),
                &path,
                format!(
                    "the bounds are {how}: expected [lower, upper] with lower < upper, here {} and {}",
                    show(q, lower),
                    show(q, upper)
                ),
            ));
        }
        if start_inside && !(lower..=upper).contains(&start) {
            return Err(src.at(
                v.span(),
                &path,
                format!(
                    "the material's value {} (in {}) is outside the bounds [{}, {}]: expected bounds that \
                     hold the starting value (the staged start starts there)",
                    show(q, start),
                    material_path.display(),
                    show(q, lower),
                    show(q, upper)
                ),
            ));
        }
        // A bound the material cannot take (a friction angle of 90°) would fail a test later.
        for (bound, item) in [(lower, &items[0]), (upper, &items[1])] {
            if let Err(e) = apply(material, ties, &[(p, bound)]).validate() {
                return Err(src.at(
                    item.span(),
                    &path,
                    format!("the material would be invalid at this bound ({e}): expected a narrower range"),
                ));
            }
        }
        varied.push((Varied { parameter: p, lower, upper, start }, key_at));
    }
    // A value tied to another varied one would be set twice per evaluation.
    for (v, key_at) in &varied {
        if let Some((leader, _)) =
            varied.iter().find(|(w, _)| ties.followers(w.parameter).contains(&v.parameter))
        {
            let (key, lead) = (v.parameter.key(), leader.parameter.key());
            return Err(src.at_key(
                key_at.clone(),
                &format!("parameters.{key}"),
                format!(
                    "{key} follows {lead} in this material (their values are equal there, so calibrating \
                     {lead} sets both): expected only {lead}, or a {key} of its own in the material file"
                ),
            ));
        }
    }
    Ok(varied.into_iter().map(|(v, _)| v).collect())
}

/// The property a scalar target key names, the unit kind of its value, and whether it is a
/// tensile strength (which may name the test that measures it).
fn scalar_target(key: &str) -> Option<(Property, Kind, bool)> {
    Some(match key {
        "ucs" => (Property::Ucs, Kind::Pressure, false),
        "youngs_modulus" => (Property::YoungsModulus, Kind::Pressure, false),
        "poissons_ratio" => (Property::PoissonsRatio, Kind::Dimensionless, false),
        "brazilian_strength" => (Property::BrazilianStrength, Kind::Pressure, true),
        "direct_tension_strength" => (Property::DirectTensionStrength, Kind::Pressure, true),
        "cohesion" => (Property::Cohesion, Kind::Pressure, false),
        "friction_angle" => (Property::FrictionAngle, Kind::Angle, false),
        "sigma_ci" => (Property::SigmaCi, Kind::Pressure, false),
        "mi" => (Property::Mi, Kind::Dimensionless, false),
        "equivalent_cohesion" => (Property::EquivalentCohesion, Kind::Pressure, false),
        "equivalent_friction_angle" => (Property::EquivalentFrictionAngle, Kind::Angle, false),
        _ => return None,
    })
}

/// The fewest confinements the fit of an envelope property needs: two for Mohr-Coulomb, three
/// for Hoek-Brown; `None` for the other properties.
fn envelope_points(p: &Property) -> Option<(usize, &'static str)> {
    match p {
        Property::Cohesion | Property::FrictionAngle => Some((2, "the Mohr-Coulomb fit")),
        Property::SigmaCi | Property::Mi => Some((3, "the Hoek-Brown fit")),
        Property::EquivalentCohesion | Property::EquivalentFrictionAngle => {
            Some((3, "the Hoek-Brown fit behind the equivalent Mohr-Coulomb"))
        }
        _ => None,
    }
}

/// A laboratory value of `kind`, > 0 and finite since the errors are relative to it.
fn target_value(src: &Source<'_>, v: &Value<'_>, path: &str, kind: Kind) -> Result<f64, FileError> {
    let x = quantity(src, v, path, kind)?;
    if x > 0.0 && x.is_finite() {
        Ok(x)
    } else {
        Err(src.at(
            v.span(),
            path,
            "expected a value > 0 and finite: the calibration aims at relative errors".into(),
        ))
    }
}

/// A weight >= 0 (1 when absent).
fn weight(src: &Source<'_>, v: Option<&Value<'_>>, path: &str) -> Result<f64, FileError> {
    let Some(v) = v else { return Ok(1.0) };
    let w = quantity(src, v, path, Kind::Dimensionless)?;
    if w >= 0.0 && w.is_finite() {
        Ok(w)
    } else {
        Err(src.at(v.span(), path, "expected a weight >= 0".into()))
    }
}

/// A scalar target: a value, or `{ value, weight, test }`.
fn target(src: &Source<'_>, name: &str, v: &Value<'_>) -> Result<Target, FileError> {
    let (mut property, kind, tensile) = scalar_target(name).expect("a scalar target key");
    let path = format!("targets.{name}");
    let DeValue::Table(t) = v.get_ref() else {
        return Ok(Target {
            name: name.into(),
            property,
            value: target_value(src, v, &path, kind)?,
            weight: 1.0,
        });
    };
    if !tensile && let Some(k) = t.keys().find(|k| k.get_ref() == "test") {
        return Err(src.at_key(
            k.span(),
            &format!("{path}.test"),
            format!(
                "only the tensile strengths (brazilian_strength, direct_tension_strength) name their test: \
                 expected no `test` for {name}"
            ),
        ));
    }
    let known: &[&str] = if tensile { &["value", "weight", "test"] } else { &["value", "weight"] };
    unknown_keys(src, t, &path, known)?;
    let Some(value) = t.get("value") else {
        return Err(src.at(
            v.span(),
            &path,
            "missing `value`: expected { value = ..., weight = ... }".into(),
        ));
    };
    let value = target_value(src, value, &format!("{path}.value"), kind)?;
    let weight = weight(src, t.get("weight"), &format!("{path}.weight"))?;
    if let Some(test) = t.get("test") {
        let test_path = format!("{path}.test");
        property = match string(src, test, &test_path)? {
            "brazilian" => Property::BrazilianStrength,
            "direct_tension" => Property::DirectTensionStrength,
            _ => {
                return Err(src.at(
                    test.span(),
                    &test_path,
                    "unknown test: expected \"brazilian\" or \"direct_tension\"".into(),
                ));
            }
        };
    }
    Ok(Target { name: name.into(), property, value, weight })
}

/// `peaks`: σ1 at the peak of a biaxial test at σ3, each σ3 once.
fn peaks(src: &Source<'_>, v: &Value<'_>, out: &mut Vec<Target>) -> Result<(), FileError> {
    let form = "{ sigma3 = \"0.5 MPa\", sigma1 = \"18 MPa\" }";
    let items = match v.get_ref() {
        DeValue::Array(items) if !items.is_empty() => items,
        _ => {
            return Err(src.at(
                v.span(),
                "targets.peaks",
                format!("expected a list of peaks, e.g. [{form}]"),
            ));
        }
    };
    let mut seen: Vec<String> = Vec::new();
    for (i, item) in items.iter().enumerate() {
        let path = format!("targets.peaks[{i}]");
        let DeValue::Table(t) = item.get_ref() else {
            return Err(src.at(item.span(), &path, format!("expected a peak {form}")));
        };
        unknown_keys(src, t, &path, &["sigma3", "sigma1", "weight"])?;
        let required = |key: &str| {
            t.get(key).ok_or_else(|| src.at(item.span(), &path, format!("missing `{key}`: expected {form}")))
        };
        let (s3, s1) = (required("sigma3")?, required("sigma1")?);
        let sigma3 = quantity(src, s3, &format!("{path}.sigma3"), Kind::Pressure)?;
        if !(sigma3 >= 0.0 && sigma3.is_finite()) {
            return Err(src.at(s3.span(), &format!("{path}.sigma3"), "expected a stress >= 0".into()));
        }
        let sigma3 = if sigma3 == 0.0 { 0.0 } else { sigma3 }; // not -0
        let dir = sigma3_dir(sigma3);
        if seen.contains(&dir) {
            return Err(src.at(
                s3.span(),
                &format!("{path}.sigma3"),
                format!(
                    "expected each sigma3 once: a peak at {} is already given",
                    show(Quantity::Pressure, sigma3)
                ),
            ));
        }
        seen.push(dir);
        let sigma1 = target_value(src, s1, &format!("{path}.sigma1"), Kind::Pressure)?;
        if sigma1 <= sigma3 {
            return Err(src.at(
                s1.span(),
                &format!("{path}.sigma1"),
                format!(
                    "expected sigma1 > sigma3 = {}: compression is positive and σ1 is the major stress",
                    show(Quantity::Pressure, sigma3)
                ),
            ));
        }
        let weight = weight(src, t.get("weight"), &format!("{path}.weight"))?;
        out.push(Target { name: "peak".into(), property: Property::Peak { sigma3 }, value: sigma1, weight });
    }
    Ok(())
}

/// `envelope_sigma3`: distinct confinements >= 0.
fn envelope_sigma3(src: &Source<'_>, v: &Value<'_>) -> Result<Vec<f64>, FileError> {
    let path = "targets.envelope_sigma3";
    let DeValue::Array(items) = v.get_ref() else {
        return Err(src.at(
            v.span(),
            path,
            "expected a list of confining stresses, e.g. [\"0 MPa\", \"1 MPa\"]".into(),
        ));
    };
    let mut values: Vec<f64> = Vec::new();
    for item in items.iter() {
        let x = quantity(src, item, path, Kind::Pressure)?;
        if !(x >= 0.0 && x.is_finite()) {
            return Err(src.at(item.span(), path, "expected a stress >= 0".into()));
        }
        let x = if x == 0.0 { 0.0 } else { x }; // not -0
        if values.iter().any(|&y| sigma3_dir(y) == sigma3_dir(x)) {
            return Err(src.at(
                item.span(),
                path,
                format!("expected each sigma3 once: {} is already in the list", show(Quantity::Pressure, x)),
            ));
        }
        values.push(x);
    }
    Ok(values)
}

/// `[targets]`: the targets in file order, and the envelope's confinements.
fn targets(src: &Source<'_>, root: &DeTable<'_>) -> Result<(Vec<Target>, Vec<f64>), FileError> {
    let Some(table) = sub_table(src, root, "targets", "targets")? else {
        return Err(src.error(
            None,
            Some("targets"),
            None,
            "missing: expected a [targets] table with the laboratory values, e.g. ucs = \"12.4 MPa\"".into(),
        ));
    };
    unknown_keys(src, table, "targets", &TARGET_KEYS)?;
    let mut targets = Vec::new();
    // The key of the first target of each envelope fit, to point at when envelope_sigma3 is
    // missing or short.
    let mut envelope_key: Option<(Range<usize>, String, usize, &'static str)> = None;
    let mut sigma3 = None;
    for (k, v) in in_file_order(table) {
        let name: &str = k.get_ref();
        match name {
            "envelope_sigma3" => sigma3 = Some((k.span(), v, envelope_sigma3(src, v)?)),
            "peaks" => peaks(src, v, &mut targets)?,
            _ => {
                let t = target(src, name, v)?;
                if let Some((needed, fit)) = envelope_points(&t.property)
                    && envelope_key.as_ref().is_none_or(|(.., n, _)| *n < needed)
                {
                    envelope_key = Some((k.span(), name.to_string(), needed, fit));
                }
                targets.push(t);
            }
        }
    }
    if targets.is_empty() {
        let v = root.get("targets").expect("read above");
        return Err(src.at_key(
            key_span(root, "targets", v),
            "targets",
            "no target: expected at least one laboratory value, e.g. ucs = \"12.4 MPa\"".into(),
        ));
    }
    if targets.iter().all(|t| t.weight == 0.0) {
        return Err(src.at_key(
            key_span(root, "targets", root.get("targets").expect("read above")),
            "targets",
            "every weight is 0: expected at least one target with a weight > 0".into(),
        ));
    }
    let sigma3 = match (envelope_key, sigma3) {
        (None, None) => Vec::new(),
        (Some((key_at, name, needed, fit)), None) => {
            return Err(src.at_key(
                key_at,
                &format!("targets.{name}"),
                format!(
                    "an envelope target, fitted to a series of biaxial tests: expected their confinements, \
                     envelope_sigma3 = [...] in [targets], with at least {needed} values for {fit}"
                ),
            ));
        }
        (None, Some((key_at, ..))) => {
            return Err(src.at_key(
                key_at,
                "targets.envelope_sigma3",
                "no envelope target uses it: expected it only with cohesion, friction_angle, sigma_ci or mi"
                    .into(),
            ));
        }
        (Some((_, name, needed, fit)), Some((_, v, values))) => {
            if values.len() < needed {
                return Err(src.at(
                    v.span(),
                    "targets.envelope_sigma3",
                    format!(
                        "{name} needs at least {needed} confinements for {fit}: expected {needed} or more"
                    ),
                ));
            }
            values
        }
    };
    Ok((targets, sigma3))
}

/// `[specimens]` and `[loading.*]`: the virtual lab.
fn virtual_lab(src: &Source<'_>, root: &DeTable<'_>) -> Result<VirtualLab, FileError> {
    let specimens = sub_table(src, root, "specimens", "specimens")?;
    if let Some(t) = specimens {
        unknown_keys(src, t, "specimens", &TEST_KEYS)?;
    }
    let shape = |key: &str, test: Test| -> Result<Shape, FileError> {
        let Some(v) = specimens.and_then(|t| t.get(key)) else { return Ok(test.default_shape()) };
        let path = format!("specimens.{key}");
        let shape = parse_shape(string(src, v, &path)?).map_err(|e| src.at(v.span(), &path, e))?;
        test.check_shape(&shape)
            .map_err(|need| src.at(v.span(), &path, format!("the {key} test needs {need}")))?;
        Ok(shape)
    };
    let compression_shape = shape("compression", Test::Ucs)?;
    let brazilian_shape = shape("brazilian", Test::Brazilian)?;
    let direct_tension_shape = shape("direct_tension", Test::DirectTension)?;

    let loading = sub_table(src, root, "loading", "loading")?;
    if let Some(t) = loading {
        unknown_keys(src, t, "loading", &TEST_KEYS)?;
    }
    let compression = settings(src, loading, "compression", "loading.compression", Test::Ucs)?;
    let brazilian = settings(src, loading, "brazilian", "loading.brazilian", Test::Brazilian)?;
    let direct_tension =
        settings(src, loading, "direct_tension", "loading.direct_tension", Test::DirectTension)?;
    let (Loading::Ucs(compression), Loading::Brazilian(brazilian), Loading::DirectTension(direct_tension)) =
        (compression, brazilian, direct_tension)
    else {
        unreachable!("read_loading gives the loading of the test it is asked for")
    };
    Ok(VirtualLab {
        compression_shape,
        brazilian_shape,
        direct_tension_shape,
        compression,
        brazilian,
        direct_tension,
    })
}

/// One `[loading.*]` table, read by the test files' `[loading]` reader for `test` and checked
/// by the machine's `validate()`.
fn settings(
    src: &Source<'_>,
    loading: Option<&DeTable<'_>>,
    key: &str,
    prefix: &'static str,
    test: Test,
) -> Result<Loading, FileError> {
    let table = match loading {
        Some(t) => sub_table(src, t, key, prefix)?,
        None => None,
    };
    if test == Test::Ucs
        && let Some(k) = table.and_then(|t| t.keys().find(|k| k.get_ref() == "confinement"))
    {
        return Err(src.at_key(
            k.span(),
            &format!("{prefix}.confinement"),
            "the confining stresses come from the targets (peaks, envelope_sigma3): expected no \
             confinement here"
                .into(),
        ));
    }
    let mut reader = Reader { src: *src, seen: Vec::new() };
    let loading = {
        let mut keys = Keys { reader: &mut reader, prefix, table, known: Vec::new() };
        read_loading(&mut keys, test)?
    };
    let checked = match &loading {
        Loading::Ucs(s) => s.validate(),
        Loading::Brazilian(s) => s.validate(),
        Loading::DirectTension(s) => s.validate(),
        Loading::Biaxial { .. } | Loading::DirectShear(_) => Ok(()),
    };
    checked.map_err(|e| reader.engine_error(&e))?;
    Ok(loading)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_are_shown_in_the_units_a_user_writes() {
        assert_eq!(show(Quantity::Pressure, 6.45e9), "6.45 GPa");
        assert_eq!(show(Quantity::Pressure, 7.15e6), "7.15 MPa");
        assert_eq!(show(Quantity::Angle, 49.5f64.to_radians()), "49.5 deg");
        assert_eq!(show(Quantity::Length, 4e-5), "0.04 mm");
        assert_eq!(show(Quantity::Number, 2.1), "2.1");
    }
}
