//! Test files: TOML with units that say which laboratory test to run, on what specimen and
//! how to load it. `rockdem run` reads them. Every key, its unit kind, its default and its
//! meaning are in `docs/test-file.md`.
//!
//! The keys of `[loading]` depend on the test, so the file is read from toml's spanned
//! document tree rather than through serde: each key is looked up, converted with its unit
//! kind and remembered with its span; whatever is left is an unknown key, reported with the
//! list of the keys that test takes. Absent keys keep the machine's `Default`, and the
//! machine's `validate()` has the last word, its complaints mapped back to the keys. Errors
//! have the same form as material-file errors ([`crate::toml_errors`]).

use crate::shape::parse_shape;
use crate::toml_errors::{FileError, Source, quantity, read_config};
use crate::units::Kind;
use rockdem_engine::EngineError;
use rockdem_lab::acoustic::AcousticSettings;
use rockdem_lab::machines::brazilian::{BrazilianSettings, Jaws};
use rockdem_lab::machines::compression::{CompressionSettings, Lateral};
use rockdem_lab::machines::direct_shear::DirectShearSettings;
use rockdem_lab::machines::direct_tension::DirectTensionSettings;
use rockdem_lab::shape::Shape;
use std::ops::Range;
use std::path::{Path, PathBuf};
use toml::Spanned;
use toml::de::{DeTable, DeValue};

/// A test file that could not be read (same form as a material-file error).
pub type TestFileError = FileError;

/// The laboratory tests.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Test {
    /// Unconfined compression between platens.
    Ucs,
    /// Compression with the lateral walls servoed at σ3 (the 2D "triaxial").
    Biaxial,
    /// Diametral compression of a disc.
    Brazilian,
    /// Direct tension of a bar pulled by its grips.
    DirectTension,
    /// Direct shear in a split box.
    DirectShear,
}

impl Test {
    /// Every test, in the order the docs list them.
    pub const ALL: [Test; 5] =
        [Test::Ucs, Test::Biaxial, Test::Brazilian, Test::DirectTension, Test::DirectShear];

    /// The name in test files and summaries.
    pub fn name(self) -> &'static str {
        match self {
            Test::Ucs => "ucs",
            Test::Biaxial => "biaxial",
            Test::Brazilian => "brazilian",
            Test::DirectTension => "direct_tension",
            Test::DirectShear => "direct_shear",
        }
    }

    /// The shape used when the file gives none: the lab's usual specimens (53 × 125 mm
    /// cylinders' 2D section for compression, a 50 mm disc, a 50 × 100 mm bar with 10 mm
    /// grips, a 100 × 50 mm shear block).
    pub fn default_shape(self) -> Shape {
        match self {
            Test::Ucs | Test::Biaxial => Shape::Rectangle { width: 0.053, height: 0.125 },
            Test::Brazilian => Shape::Disc { diameter: 0.05 },
            Test::DirectTension => Shape::TensionBar { width: 0.05, height: 0.1, grip: 0.01 },
            Test::DirectShear => Shape::ShearBlock { width: 0.1, height: 0.05 },
        }
    }

    /// Whether the test can load a specimen of this shape; `Err` says which shape it needs.
    pub fn check_shape(self, shape: &Shape) -> Result<(), &'static str> {
        let ok = matches!(
            (self, shape),
            (Test::Ucs | Test::Biaxial, Shape::Rectangle { .. })
                | (Test::Brazilian, Shape::Disc { .. })
                | (Test::DirectTension, Shape::TensionBar { .. })
                | (Test::DirectShear, Shape::ShearBlock { .. })
        );
        if ok {
            return Ok(());
        }
        Err(match self {
            Test::Ucs | Test::Biaxial => "a rectangle:WxH specimen",
            Test::Brazilian => "a disc:D specimen",
            Test::DirectTension => "a tension:WxH[,grip=G] specimen",
            Test::DirectShear => "a shear-block:WxH specimen",
        })
    }
}

/// Where the specimen comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum SpecimenSource {
    /// Genesis of a material (file resolved against the test file's folder) in a shape.
    Genesis {
        /// The material file.
        material: PathBuf,
        /// The shape.
        shape: Shape,
        /// Seed of the packing and the bond assignment.
        seed: u64,
    },
    /// A saved specimen file (resolved against the test file's folder).
    File(PathBuf),
}

/// The machine and its settings.
#[derive(Clone, Debug, PartialEq)]
pub enum Loading {
    /// UCS (`confinement` 0).
    Ucs(CompressionSettings),
    /// Biaxial tests, one per σ3; `settings.confinement` is the first.
    Biaxial {
        /// Everything but σ3.
        settings: CompressionSettings,
        /// The confining stresses (Pa), in file order.
        sigma3: Vec<f64>,
        /// Whether the file gave a list (one sub-folder per σ3 and an envelope) or one
        /// value (outputs straight into the output folder).
        list: bool,
    },
    /// Brazilian.
    Brazilian(BrazilianSettings),
    /// Direct tension.
    DirectTension(DirectTensionSettings),
    /// Direct shear (CNL or CNS).
    DirectShear(DirectShearSettings),
}

impl Loading {
    /// The same test with the loading rate (strain rate or shear velocity) halved, for the
    /// rate check of brief §2.6.
    pub fn half_rate(&self) -> Loading {
        let mut l = self.clone();
        match &mut l {
            Loading::Ucs(s) | Loading::Biaxial { settings: s, .. } => s.strain_rate *= 0.5,
            Loading::Brazilian(s) => s.strain_rate *= 0.5,
            Loading::DirectTension(s) => s.strain_rate *= 0.5,
            Loading::DirectShear(s) => {
                s.shear_velocity *= 0.5;
                s.post_peak_velocity = s.post_peak_velocity.map(|v| 0.5 * v);
            }
        }
        l
    }

    /// The loading rate in words, for the header: `strain rate 0.5 /s`.
    pub fn rate(&self) -> String {
        match self {
            Loading::Ucs(s) | Loading::Biaxial { settings: s, .. } => {
                format!("strain rate {} /s", s.strain_rate)
            }
            Loading::Brazilian(s) => format!("strain rate {} /s", s.strain_rate),
            Loading::DirectTension(s) => format!("strain rate {} /s", s.strain_rate),
            Loading::DirectShear(s) => match s.post_peak_velocity {
                Some(v) if v != s.shear_velocity => {
                    format!("shear velocity {} m/s, {v} m/s past the peak", s.shear_velocity)
                }
                _ => format!("shear velocity {} m/s", s.shear_velocity),
            },
        }
    }
}

/// A test file, read and validated.
#[derive(Clone, Debug, PartialEq)]
pub struct TestFile {
    /// The test.
    pub test: Test,
    /// The specimen it runs on.
    pub specimen: SpecimenSource,
    /// The machine settings.
    pub loading: Loading,
    /// Records between VTK snapshots of the loading (`record.vtk_every`); `None` writes only
    /// the final state, since a series costs disk space at every snapshot.
    pub vtk_every: Option<u64>,
}

/// The sub-folder of one confinement of a biaxial series: `sigma3_0.5MPa`.
pub fn sigma3_dir(sigma3: f64) -> String {
    let s = format!("{:.6}", sigma3 * 1e-6);
    let s = s.trim_end_matches('0').trim_end_matches('.');
    format!("sigma3_{s}MPa")
}

/// Reads the test file at `path`; relative paths in it are relative to its folder.
pub fn load(path: &Path) -> Result<TestFile, TestFileError> {
    let f = read_config(path, "test file")?;
    parse(&f.text, &f.name, &f.base)
}

/// The top-level keys.
const TOP_KEYS: [&str; 8] = ["test", "material", "shape", "specimen", "seed", "loading", "record", "ae"];

/// Reads a test file from `text`; `file` names it in errors and `base` is the folder the
/// material and specimen paths are relative to. The material or specimen file must exist.
pub fn parse(text: &str, file: &str, base: &Path) -> Result<TestFile, TestFileError> {
    let src = Source { text, file };
    let doc = DeTable::parse(text).map_err(|e| src.toml_error(&e, "invalid TOML: "))?;
    let root = doc.get_ref();
    unknown_keys(&src, root, "", &TOP_KEYS)?;

    let test_value = root.get("test").ok_or_else(|| {
        src.error(None, Some("test"), None, format!("missing: expected one of {}", test_names()))
    })?;
    let test_name = string(&src, test_value, "test")?;
    let test = Test::ALL.into_iter().find(|t| t.name() == test_name).ok_or_else(|| {
        src.at(test_value.span(), "test", format!("unknown test: expected one of {}", test_names()))
    })?;

    let specimen = specimen_source(&src, root, test, base)?;

    let mut reader = Reader { src, seen: Vec::new() };
    let loading_table = table(&src, root, "loading")?;
    let record_table = table(&src, root, "record")?;
    let ae_table = table(&src, root, "ae")?;
    let mut loading = {
        let mut keys =
            Keys { reader: &mut reader, prefix: "loading", table: loading_table, known: Vec::new() };
        read_loading(&mut keys, test)?
    };
    let mut every = record_every(&loading);
    let vtk_every = {
        let mut keys = Keys { reader: &mut reader, prefix: "record", table: record_table, known: Vec::new() };
        keys.steps("every", "record_every", &mut every)?;
        let vtk_every = keys.records("vtk_every")?;
        keys.finish()?;
        vtk_every
    };
    set_record_every(&mut loading, every);
    if let Some(t) = ae_table {
        let mut keys = Keys { reader: &mut reader, prefix: "ae", table: Some(t), known: Vec::new() };
        set_acoustic(&mut loading, read_acoustic(&mut keys)?);
    }

    let checked = match &loading {
        Loading::Ucs(s) | Loading::Biaxial { settings: s, .. } => s.validate(),
        Loading::Brazilian(s) => s.validate(),
        Loading::DirectTension(s) => s.validate(),
        Loading::DirectShear(s) => s.validate(),
    };
    if let Err(e) = checked {
        return Err(reader.engine_error(&e));
    }
    Ok(TestFile { test, specimen, loading, vtk_every })
}

fn test_names() -> String {
    let names: Vec<String> = Test::ALL.iter().map(|t| format!("\"{}\"", t.name())).collect();
    names.join(", ")
}

/// Refuses any key of `table` not in `known`, naming it and listing the known ones. Keys
/// are checked in file order, so the first unknown one in the file is reported.
pub(crate) fn unknown_keys(
    src: &Source<'_>,
    table: &DeTable<'_>,
    prefix: &str,
    known: &[&str],
) -> Result<(), FileError> {
    let mut keys: Vec<_> = table.keys().collect();
    keys.sort_by_key(|k| k.span().start);
    for k in keys {
        let name: &str = k.get_ref();
        if !known.contains(&name) {
            let path = if prefix.is_empty() { name.to_string() } else { format!("{prefix}.{name}") };
            let list: Vec<String> = known.iter().map(|k| format!("`{k}`")).collect();
            let place =
                if prefix.is_empty() { "at the top level".to_string() } else { format!("in [{prefix}]") };
            return Err(src.at_key(
                k.span(),
                &path,
                format!("unknown key {place}: expected one of {}", list.join(", ")),
            ));
        }
    }
    Ok(())
}

pub(crate) fn string<'t>(
    src: &Source<'_>,
    v: &'t Spanned<DeValue<'_>>,
    key: &str,
) -> Result<&'t str, FileError> {
    match v.get_ref() {
        DeValue::String(s) => Ok(s),
        other => Err(src.at(v.span(), key, format!("expected a string, not {}", other.type_str()))),
    }
}

/// The sub-table `name` of the root, if given.
fn table<'t, 'i>(
    src: &Source<'_>,
    root: &'t DeTable<'i>,
    name: &str,
) -> Result<Option<&'t DeTable<'i>>, FileError> {
    match root.get(name) {
        None => Ok(None),
        Some(v) => match v.get_ref() {
            DeValue::Table(t) => Ok(Some(t)),
            other => {
                Err(src.at(v.span(), name, format!("expected a table [{name}], not {}", other.type_str())))
            }
        },
    }
}

/// The file named at `key`, relative to `base`, the folder of the `owner` file ("test",
/// "study"), which must exist; `what` names it in the error.
pub(crate) fn existing_file(
    src: &Source<'_>,
    v: &Spanned<DeValue<'_>>,
    key: &str,
    base: &Path,
    what: &str,
    owner: &str,
) -> Result<PathBuf, FileError> {
    let path = base.join(string(src, v, key)?);
    if path.is_file() {
        return Ok(path);
    }
    let message = format!(
        "cannot find the {what} {}: expected a file, with a path relative to the {owner} file's folder",
        path.display()
    );
    Err(src.at(v.span(), key, message))
}

/// `material` + `shape` + `seed`, or `specimen`.
fn specimen_source(
    src: &Source<'_>,
    root: &DeTable<'_>,
    test: Test,
    base: &Path,
) -> Result<SpecimenSource, FileError> {
    let existing =
        |key: &str, v: &Spanned<DeValue<'_>>, what: &str| existing_file(src, v, key, base, what, "test");
    match (root.get("material"), root.get("specimen")) {
        (Some(_), Some(s)) => Err(src.at_key(
            key_span(root, "specimen", s),
            "specimen",
            "`material` and `specimen` are both given: expected one (genesis of a material, or a saved specimen)"
                .into(),
        )),
        (None, None) => Err(src.error(
            None,
            None,
            None,
            "no specimen: expected `material = \"….toml\"` (with an optional `shape`) or `specimen = \"….rds\"`"
                .into(),
        )),
        (None, Some(s)) => {
            for key in ["shape", "seed"] {
                if let Some(v) = root.get(key) {
                    return Err(src.at_key(
                        key_span(root, key, v),
                        key,
                        format!("only with `material`: the specimen file already has its {key}"),
                    ));
                }
            }
            Ok(SpecimenSource::File(existing("specimen", s, "specimen file")?))
        }
        (Some(m), None) => {
            let material = existing("material", m, "material file")?;
            let shape = match root.get("shape") {
                None => test.default_shape(),
                Some(v) => {
                    let text = string(src, v, "shape")?;
                    let shape = parse_shape(text).map_err(|e| src.at(v.span(), "shape", e))?;
                    test.check_shape(&shape).map_err(|need| {
                        src.at(v.span(), "shape", format!("the {} test needs {need}", test.name()))
                    })?;
                    shape
                }
            };
            let seed = match root.get("seed") {
                None => 1,
                Some(v) => match v.get_ref() {
                    DeValue::Integer(i) => u64::from_str_radix(i.as_str(), i.radix())
                        .map_err(|_| src.at(v.span(), "seed", "expected a whole number >= 0".into()))?,
                    _ => return Err(src.at(v.span(), "seed", "expected a whole number >= 0".into())),
                },
            };
            Ok(SpecimenSource::Genesis { material, shape, seed })
        }
    }
}

/// The span of the key `name` of `root` (falling back to its value's).
pub(crate) fn key_span(root: &DeTable<'_>, name: &str, v: &Spanned<DeValue<'_>>) -> Range<usize> {
    root.keys()
        .find(|k| {
            let s: &str = k.get_ref();
            s == name
        })
        .map_or_else(|| v.span(), Spanned::span)
}

/// Remembers where each setting was written, so that `validate()`'s complaints can point
/// at it.
pub(crate) struct Reader<'a> {
    pub(crate) src: Source<'a>,
    /// `(settings field, key path, SI value, span of the written value)`.
    pub(crate) seen: Vec<(&'static str, String, f64, Option<Range<usize>>)>,
}

impl Reader<'_> {
    /// Maps a complaint of a machine's `validate()` back to its key.
    pub(crate) fn engine_error(&self, e: &EngineError) -> FileError {
        let EngineError::InvalidParameter { name, value, expected } = e else {
            return self.src.error(None, None, None, e.to_string());
        };
        match self.seen.iter().find(|(n, ..)| n == name) {
            Some((_, key, _, Some(span))) => self.src.at(span.clone(), key, format!("expected {expected}")),
            Some((_, key, v, None)) => self.src.error(
                None,
                Some(key),
                Some(format!("{v} (default)")),
                format!("expected {expected}"),
            ),
            None => self.src.error(None, Some(name), Some(value.to_string()), format!("expected {expected}")),
        }
    }
}

/// The keys of one table: each read marks the key as known; [`Keys::finish`] refuses the
/// rest.
pub(crate) struct Keys<'r, 'a, 't, 'i> {
    pub(crate) reader: &'r mut Reader<'a>,
    pub(crate) prefix: &'static str,
    pub(crate) table: Option<&'t DeTable<'i>>,
    pub(crate) known: Vec<&'static str>,
}

impl<'t, 'i> Keys<'_, '_, 't, 'i> {
    fn get(&mut self, key: &'static str) -> Option<&'t Spanned<DeValue<'i>>> {
        self.known.push(key);
        self.table?.get(key)
    }

    fn path(&self, key: &str) -> String {
        format!("{}.{key}", self.prefix)
    }

    fn remember(&mut self, field: &'static str, key: &str, value: f64, span: Option<Range<usize>>) {
        let path = self.path(key);
        self.reader.seen.push((field, path, value, span));
    }

    /// A quantity of `kind` at `key` into `target` (left at its default when absent).
    fn quantity(&mut self, key: &'static str, kind: Kind, target: &mut f64) -> Result<(), FileError> {
        let v = self.get(key);
        if let Some(v) = v {
            *target = quantity(&self.reader.src, v, &self.path(key), kind)?;
        }
        self.remember(key, key, *target, v.map(Spanned::span));
        Ok(())
    }

    /// An optional quantity: given means `Some`.
    fn optional(&mut self, key: &'static str, kind: Kind, target: &mut Option<f64>) -> Result<(), FileError> {
        let v = self.get(key);
        if let Some(v) = v {
            *target = Some(quantity(&self.reader.src, v, &self.path(key), kind)?);
        }
        if let Some(x) = *target {
            self.remember(key, key, x, v.map(Spanned::span));
        }
        Ok(())
    }

    /// One of the named `options` at `key` into `target` (left at its default when absent).
    fn choice<T: Copy>(
        &mut self,
        key: &'static str,
        options: &[(&'static str, T)],
        target: &mut T,
    ) -> Result<(), FileError> {
        let Some(v) = self.get(key) else { return Ok(()) };
        let text = string(&self.reader.src, v, &self.path(key))?;
        match options.iter().find(|(name, _)| *name == text) {
            Some(&(_, value)) => {
                *target = value;
                Ok(())
            }
            None => {
                let names: Vec<String> = options.iter().map(|(name, _)| format!("\"{name}\"")).collect();
                let expected = names.join(" or ");
                Err(self.reader.src.at(v.span(), &self.path(key), format!("expected {expected}")))
            }
        }
    }

    /// A whole number >= 0 at `key` and where it is written, if given; `expected` says
    /// what it counts in errors.
    fn whole(&mut self, key: &'static str, expected: &str) -> Result<Option<(u64, Range<usize>)>, FileError> {
        let Some(v) = self.get(key) else { return Ok(None) };
        let bad = || self.reader.src.at(v.span(), &self.path(key), format!("expected {expected}"));
        match v.get_ref() {
            DeValue::Integer(i) => match u64::from_str_radix(i.as_str(), i.radix()) {
                Ok(n) => Ok(Some((n, v.span()))),
                Err(_) => Err(bad()),
            },
            _ => Err(bad()),
        }
    }

    /// A whole number of steps (>= 1 is left to `validate()`).
    fn steps(&mut self, key: &'static str, field: &'static str, target: &mut u64) -> Result<(), FileError> {
        let given = self.whole(key, "a whole number of steps")?;
        if let Some((n, _)) = given {
            *target = n;
        }
        self.remember(field, key, *target as f64, given.map(|(_, span)| span));
        Ok(())
    }

    /// An optional whole number of records >= 1, checked here as no machine takes it.
    fn records(&mut self, key: &'static str) -> Result<Option<u64>, FileError> {
        let expected = "a whole number of records >= 1";
        match self.whole(key, expected)? {
            Some((0, span)) => Err(self.reader.src.at(span, &self.path(key), format!("expected {expected}"))),
            given => Ok(given.map(|(n, _)| n)),
        }
    }

    /// A pair of fractions `[lo, hi]`, remembered as `<key>.lo` and `<key>.hi`.
    fn pair(
        &mut self,
        key: &'static str,
        fields: [&'static str; 2],
        target: &mut (f64, f64),
    ) -> Result<(), FileError> {
        let v = self.get(key);
        if let Some(v) = v {
            let path = self.path(key);
            let src = self.reader.src;
            let items = match v.get_ref() {
                DeValue::Array(a) if a.len() == 2 => a,
                _ => {
                    return Err(src.at(
                        v.span(),
                        &path,
                        "expected two fractions [lo, hi], e.g. [0.1, 0.5]".into(),
                    ));
                }
            };
            let lo = quantity(&src, &items[0], &path, Kind::Dimensionless)?;
            let hi = quantity(&src, &items[1], &path, Kind::Dimensionless)?;
            *target = (lo, hi);
        }
        let span = v.map(Spanned::span);
        self.remember(fields[0], key, target.0, span.clone());
        self.remember(fields[1], key, target.1, span);
        Ok(())
    }

    /// σ3 of a biaxial test: one pressure or a list of them. Returns the values and whether
    /// a list was given.
    fn confinements(&mut self) -> Result<(Vec<f64>, bool), FileError> {
        let key = "confinement";
        let path = self.path(key);
        let src = self.reader.src;
        let Some(v) = self.get(key) else {
            return Err(src.error(
                None,
                Some(&path),
                None,
                "missing: a biaxial test needs σ3, e.g. confinement = \"1 MPa\" or [\"0.5 MPa\", \"1 MPa\"]"
                    .into(),
            ));
        };
        let (values, list) = match v.get_ref() {
            DeValue::Array(items) => {
                if items.is_empty() {
                    return Err(src.at(v.span(), &path, "expected at least one confining stress".into()));
                }
                let mut values = Vec::new();
                let mut dirs: Vec<String> = Vec::new();
                for item in items.iter() {
                    let x = quantity(&src, item, &path, Kind::Pressure)?;
                    let dir = sigma3_dir(x);
                    if dirs.contains(&dir) {
                        return Err(src.at(
                            item.span(),
                            &path,
                            format!("expected each σ3 once: {dir} is already in the list"),
                        ));
                    }
                    dirs.push(dir);
                    values.push(x);
                }
                (values, true)
            }
            _ => (vec![quantity(&src, v, &path, Kind::Pressure)?], false),
        };
        // validate() sees one σ3 at a time: check them all here.
        for (i, &x) in values.iter().enumerate() {
            if !(x >= 0.0 && x.is_finite()) {
                let span = match v.get_ref() {
                    DeValue::Array(items) => items[i].span(),
                    _ => v.span(),
                };
                return Err(src.at(span, &path, "expected a stress >= 0".into()));
            }
        }
        self.remember("confinement", key, values[0], Some(v.span()));
        Ok((values, list))
    }

    /// Refuses the keys that were not read.
    fn finish(&self) -> Result<(), FileError> {
        match self.table {
            Some(t) => unknown_keys(&self.reader.src, t, self.prefix, &self.known),
            None => Ok(()),
        }
    }
}

pub(crate) fn read_loading(k: &mut Keys<'_, '_, '_, '_>, test: Test) -> Result<Loading, FileError> {
    let loading = match test {
        Test::Ucs | Test::Biaxial => {
            let mut s = CompressionSettings::default();
            let confinements = match test {
                Test::Biaxial => Some(k.confinements()?),
                _ => None,
            };
            k.choice(
                "lateral",
                &[("membrane", Lateral::Membrane), ("walls", Lateral::Walls)],
                &mut s.lateral,
            )?;
            k.quantity("strain_rate", Kind::StrainRate, &mut s.strain_rate)?;
            k.quantity("post_peak", Kind::Dimensionless, &mut s.post_peak)?;
            k.quantity("seating_stress", Kind::Pressure, &mut s.seating_stress)?;
            k.quantity("seating_ratio", Kind::Dimensionless, &mut s.seating_ratio)?;
            k.steps("seating_max_steps", "seating_max_steps", &mut s.seating_max_steps)?;
            k.quantity("max_strain", Kind::Dimensionless, &mut s.max_strain)?;
            k.quantity("servo_alpha", Kind::Dimensionless, &mut s.servo_alpha)?;
            k.pair("modulus_range", ["modulus_range.lo", "modulus_range.hi"], &mut s.modulus_range)?;
            if test == Test::Ucs
                && let Some(t) = k.table
                && let Some(key) = t.keys().find(|key| {
                    let name: &str = key.get_ref();
                    name == "confinement"
                })
            {
                return Err(k.reader.src.at_key(
                    key.span(),
                    "loading.confinement",
                    "a UCS test is unconfined: expected test = \"biaxial\" for a confining stress".into(),
                ));
            }
            match confinements {
                Some((sigma3, list)) => {
                    s.confinement = sigma3[0];
                    Loading::Biaxial { settings: s, sigma3, list }
                }
                None => Loading::Ucs(s),
            }
        }
        Test::Brazilian => {
            let mut s = BrazilianSettings::default();
            k.quantity("strain_rate", Kind::StrainRate, &mut s.strain_rate)?;
            k.quantity("post_peak", Kind::Dimensionless, &mut s.post_peak)?;
            k.choice("jaws", &[("curved", Jaws::Curved), ("flat", Jaws::Flat)], &mut s.jaws)?;
            k.optional("platen_width", Kind::Length, &mut s.platen_width)?;
            k.quantity("platen_friction", Kind::Dimensionless, &mut s.platen_friction)?;
            k.quantity("seating_stress", Kind::Pressure, &mut s.seating_stress)?;
            k.quantity("seating_ratio", Kind::Dimensionless, &mut s.seating_ratio)?;
            k.steps("seating_max_steps", "seating_max_steps", &mut s.seating_max_steps)?;
            k.quantity("max_strain", Kind::Dimensionless, &mut s.max_strain)?;
            Loading::Brazilian(s)
        }
        Test::DirectTension => {
            let mut s = DirectTensionSettings::default();
            k.quantity("strain_rate", Kind::StrainRate, &mut s.strain_rate)?;
            k.quantity("post_peak", Kind::Dimensionless, &mut s.post_peak)?;
            k.quantity("max_strain", Kind::Dimensionless, &mut s.max_strain)?;
            Loading::DirectTension(s)
        }
        Test::DirectShear => {
            let mut s = DirectShearSettings::default();
            k.quantity("normal_stress", Kind::Pressure, &mut s.normal_stress)?;
            k.optional("normal_stiffness", Kind::StiffnessPerLength, &mut s.normal_stiffness)?;
            k.quantity("shear_velocity", Kind::Velocity, &mut s.shear_velocity)?;
            k.optional("post_peak_velocity", Kind::Velocity, &mut s.post_peak_velocity)?;
            k.optional("box_gap", Kind::Length, &mut s.box_gap)?;
            k.optional("max_shear_displacement", Kind::Length, &mut s.max_shear_displacement)?;
            k.optional("post_peak", Kind::Dimensionless, &mut s.post_peak)?;
            k.quantity("servo_alpha", Kind::Dimensionless, &mut s.servo_alpha)?;
            k.steps("servo_every", "servo_every", &mut s.servo_every)?;
            k.steps("ramp_steps", "ramp_steps", &mut s.ramp_steps)?;
            k.quantity("seating_ratio", Kind::Dimensionless, &mut s.seating_ratio)?;
            k.steps("seating_max_steps", "seating_max_steps", &mut s.seating_max_steps)?;
            Loading::DirectShear(s)
        }
    };
    k.finish()?;
    Ok(loading)
}

/// The `[ae]` table: the acoustic-emission mode, each key named as its settings field.
fn read_acoustic(k: &mut Keys<'_, '_, '_, '_>) -> Result<AcousticSettings, FileError> {
    let mut a = AcousticSettings::default();
    k.quantity("spatial_window", Kind::Dimensionless, &mut a.spatial_window)?;
    k.quantity("temporal_factor", Kind::Dimensionless, &mut a.temporal_factor)?;
    k.optional("shear_wave_speed", Kind::Velocity, &mut a.shear_wave_speed)?;
    k.quantity("tensile_threshold", Kind::Dimensionless, &mut a.tensile_threshold)?;
    k.quantity("implosive_threshold", Kind::Dimensionless, &mut a.implosive_threshold)?;
    k.quantity("local_damping", Kind::Dimensionless, &mut a.local_damping)?;
    k.optional("thickness", Kind::Length, &mut a.thickness)?;
    k.optional("completeness", Kind::Dimensionless, &mut a.completeness)?;
    k.quantity("magnitude_bin", Kind::Dimensionless, &mut a.magnitude_bin)?;
    k.finish()?;
    Ok(a)
}

fn set_acoustic(l: &mut Loading, a: AcousticSettings) {
    let a = Some(a);
    match l {
        Loading::Ucs(s) | Loading::Biaxial { settings: s, .. } => s.acoustic = a,
        Loading::Brazilian(s) => s.acoustic = a,
        Loading::DirectTension(s) => s.acoustic = a,
        Loading::DirectShear(s) => s.acoustic = a,
    }
}

fn record_every(l: &Loading) -> u64 {
    match l {
        Loading::Ucs(s) | Loading::Biaxial { settings: s, .. } => s.record_every,
        Loading::Brazilian(s) => s.record_every,
        Loading::DirectTension(s) => s.record_every,
        Loading::DirectShear(s) => s.record_every,
    }
}

fn set_record_every(l: &mut Loading, every: u64) {
    match l {
        Loading::Ucs(s) | Loading::Biaxial { settings: s, .. } => s.record_every = every,
        Loading::Brazilian(s) => s.record_every = every,
        Loading::DirectTension(s) => s.record_every = every,
        Loading::DirectShear(s) => s.record_every = every,
    }
}
