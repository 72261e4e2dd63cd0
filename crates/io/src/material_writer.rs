//! The calibrated material file: the starting material file with each calibrated value
//! replaced in place, so the user gets back their own file (comments, layout, key order) with
//! only the calibrated values changed, each marked with the value it replaces.
//!
//! The file is edited with `toml_edit`, which keeps every comment and the whitespace. A value
//! is written in the natural unit of its quantity (MPa or GPa, degrees, millimetres) with the
//! fewest significant digits, at least 4, that read back within 1e-6 relative: the values are
//! meant to be read and edited by people, and a calibration's precision is far coarser than
//! that (a re-run therefore reproduces the calibrated material to 1e-6, not bit for bit).

use crate::units::{self, Kind};
use anyhow::{Context, anyhow, bail};
use rockdem_lab::calibration::parameter::{Parameter, Quantity, Ties};
use std::path::Path;
use toml_edit::{DocumentMut, Item, Key, Table, TableLike, Value};

/// The first words of the header [`calibrated_material`] writes: a starting file that begins
/// with them is itself a calibrated file, and its old header is replaced, not stacked.
const HEADER_MARK: &str = "# Calibrated material file, written by `rockdem calibrate`";

/// The start of the note appended to a replaced value.
const NOTE: &str = "# calibrated (was ";

/// Where a calibrated material file came from, for the header that says so: a material file
/// travels on its own, away from the report that explains it.
#[derive(Clone, Copy, Debug)]
pub struct Origin<'a> {
    /// The calibration file that produced it.
    pub calibration_file: &'a Path,
    /// The number of targets.
    pub targets: usize,
    /// Mean absolute relative error of the targets at the calibrated values, in %.
    pub mean_abs_error_percent: f64,
}

/// The starting material file's `text` with each calibrated `(parameter, value)` (SI) and
/// the values tied to it (see [`Ties`]) replaced in place, each followed by a comment
/// `# calibrated (was "6.45 GPa")`, under a header comment saying where it came from.
///
/// The platens follow the linear modulus by themselves when the file has no
/// `wall.effective_modulus`; when it has one and the ties say it follows, it is replaced too.
/// The packing vessel's `packing.wall_modulus` also defaults to the linear modulus, but the
/// calibration packed its specimens with the starting one ([`rockdem_lab::calibration::parameter::apply`]
/// leaves it), so when the linear modulus changes and the file does not give it, it is pinned
/// at the starting value: the file then reads back as the material that was calibrated.
///
/// A calibrated key absent from its table is inserted there. Fails when `text` is not TOML,
/// a key's table is missing, or a key holds something other than a value.
pub fn calibrated_material(
    text: &str,
    values: &[(Parameter, f64)],
    ties: &Ties,
    origin: &Origin,
) -> anyhow::Result<String> {
    let mut doc: DocumentMut =
        strip_header(text).parse().context("the starting material file is not valid TOML")?;
    let start_linear_modulus = value_at(&doc, Parameter::LinearModulus.key())?;
    let mut linear_modulus_changed = false;
    for &(p, v) in values {
        for q in std::iter::once(p).chain(ties.followers(p)) {
            let written = written_value(v, q.quantity())?;
            set(&mut doc, q.key(), written.clone())?;
            if q == Parameter::SlitFraction {
                // The bonded joints are the rest: the file's fractions must sum to one.
                let gapped = value_at(&doc, "flat_joint.gapped_fraction")?
                    .and_then(|g| g.as_float().or(g.as_integer().map(|i| i as f64)))
                    .unwrap_or(0.0);
                set(
                    &mut doc,
                    "flat_joint.bonded_fraction",
                    written_value(1.0 - gapped - v, Quantity::Number)?,
                )?;
            }
            if q == Parameter::LinearModulus {
                linear_modulus_changed = true;
                if ties.wall_modulus && value_at(&doc, "wall.effective_modulus")?.is_some() {
                    set(&mut doc, "wall.effective_modulus", written)?;
                }
            }
        }
    }
    if linear_modulus_changed
        && value_at(&doc, "packing.wall_modulus")?.is_none()
        && let Some(start) = start_linear_modulus
    {
        pin_packing_wall(&mut doc, start);
    }
    Ok(format!("{}\n{doc}", header(origin)))
}

/// The header block: what wrote the file, from what, and how well it matches.
fn header(o: &Origin) -> String {
    let file = o.calibration_file.display().to_string().replace(['\n', '\r'], " ");
    format!(
        "{HEADER_MARK} from the calibration file\n\
         #   {file}\n\
         # It is the starting material file below with each calibrated value replaced in place and\n\
         # marked \"{NOTE}...)\". Mean absolute error over the {} targets: {:.2} %.\n",
        o.targets, o.mean_abs_error_percent
    )
}

/// `text` without the header of an earlier calibration (its comment lines and the blank line
/// after them), so that re-calibrating a calibrated file does not stack headers.
fn strip_header(text: &str) -> &str {
    if !text.starts_with(HEADER_MARK) {
        return text;
    }
    let mut rest = text;
    while rest.starts_with('#') {
        rest = rest.split_once('\n').map_or("", |(_, r)| r);
    }
    rest.strip_prefix("\r\n").or_else(|| rest.strip_prefix('\n')).unwrap_or(rest)
}

/// The TOML value of `v` (SI) as written for quantity `q`: a string with its unit, or a
/// plain float.
fn written_value(v: f64, q: Quantity) -> anyhow::Result<Value> {
    let text = quantity_text(v, q);
    Ok(match q {
        Quantity::Number => text.parse::<Value>().map_err(|e| anyhow!("writing {v} as TOML: {e}"))?,
        _ => Value::from(text),
    })
}

/// `v` (SI) in the natural unit of `q` ("7.831 GPa", "4.25 MPa", "52.3 deg", "0.04 mm",
/// "0.46"), with the fewest significant digits, at least 4, that read back within 1e-6
/// relative (7 suffice for any value).
pub fn quantity_text(v: f64, q: Quantity) -> String {
    let (scale, unit, kind) = match q {
        Quantity::Pressure if v.abs() >= 1e9 => (1e-9, " GPa", Some(Kind::Pressure)),
        Quantity::Pressure => (1e-6, " MPa", Some(Kind::Pressure)),
        Quantity::Angle => (180.0 / std::f64::consts::PI, " deg", Some(Kind::Angle)),
        Quantity::Length => (1e3, " mm", Some(Kind::Length)),
        Quantity::Number => (1.0, "", None),
    };
    let read_back = |text: &str| match kind {
        Some(kind) => units::parse(text, kind).ok(),
        None => text.parse::<f64>().ok(),
    };
    let candidate = |digits: usize| {
        let number = significant(v * scale, digits);
        // A plain number stays a TOML float; a quantity reads better without a bare ".0".
        let number = match kind {
            Some(_) => number.strip_suffix(".0").map_or(number.clone(), str::to_string),
            None => number,
        };
        format!("{number}{unit}")
    };
    (4..=17)
        .map(candidate)
        .find(|text| read_back(text).is_some_and(|r| (r - v).abs() <= 1e-6 * v.abs()))
        .unwrap_or_else(|| candidate(17))
}

/// `x` in decimal notation with `digits` significant digits, trailing zeros dropped but one
/// digit kept after the point ("4.25", "7.0", "0.0004").
fn significant(x: f64, digits: usize) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{:?}", x + 0.0);
    }
    let decimals = (digits as i32 - 1 - x.abs().log10().floor() as i32).max(1) as usize;
    let s = format!("{x:.decimals$}");
    let s = s.trim_end_matches('0');
    if s.ends_with('.') { format!("{s}0") } else { s.to_string() }
}

/// The table and name of a dotted material-file key.
fn split(key: &str) -> (&str, &str) {
    key.split_once('.').expect("material-file keys are table.name")
}

/// The value at `key` in the file, `None` when the key (or its table) is absent.
fn value_at(doc: &DocumentMut, key: &str) -> anyhow::Result<Option<Value>> {
    let (table, name) = split(key);
    match doc.get(table).and_then(Item::as_table_like).and_then(|t| t.get(name)) {
        None => Ok(None),
        Some(item) => match item.as_value() {
            Some(v) => Ok(Some(v.clone())),
            None => bail!("{key}: expected a value, found a {}", item.type_name()),
        },
    }
}

/// A value's text as written, without its surrounding whitespace and comment.
fn bare(v: &Value) -> String {
    let mut v = v.clone();
    v.decor_mut().clear();
    v.to_string()
}

/// Replaces (or inserts) `key` with `value`, noting the value replaced in a comment after it,
/// at the column the line's comment had and ahead of that comment. The note of an earlier
/// calibration is replaced.
fn set(doc: &mut DocumentMut, key: &str, mut value: Value) -> anyhow::Result<()> {
    let (table_name, name) = split(key);
    let item = doc
        .get_mut(table_name)
        .ok_or_else(|| anyhow!("{key}: the starting material file has no [{table_name}] table"))?;
    // A comment cannot go inside an inline table (it is one line), so there the value goes
    // bare.
    let inline = item.is_inline_table();
    let table = item
        .as_table_like_mut()
        .ok_or_else(|| anyhow!("{key}: {table_name} is not a table in the starting material file"))?;
    let Some(old_item) = table.get_mut(name) else {
        if !inline {
            value.decor_mut().set_suffix(" # calibrated (not in the starting file)");
        }
        insert_first(table, name, value);
        return Ok(());
    };
    let old = old_item
        .as_value()
        .ok_or_else(|| anyhow!("{key}: expected a value, found a {}", old_item.type_name()))?
        .clone();
    let prefix = old.decor().prefix().and_then(|p| p.as_str()).unwrap_or(" ").to_string();
    let suffix = old.decor().suffix().and_then(|s| s.as_str()).unwrap_or("");
    let (was, new) = (bare(&old), bare(&value));
    let content = suffix.trim_start();
    let comment = match content.strip_prefix(NOTE).and_then(|rest| rest.split_once(')')) {
        Some((_, rest)) => rest.trim(),
        None => content.trim_end(),
    };
    let note = if inline {
        String::new()
    } else {
        // Keep the comments' column: the padding shrinks (or grows) by the change in length.
        let pad = if content.is_empty() {
            1
        } else {
            (was.chars().count() + suffix.len() - content.len()).saturating_sub(new.chars().count()).max(1)
        };
        let comment = if comment.is_empty() { String::new() } else { format!(" {comment}") };
        format!("{}{NOTE}{was}){comment}", " ".repeat(pad))
    };
    value.decor_mut().set_prefix(prefix);
    value.decor_mut().set_suffix(note);
    *old_item = Item::Value(value);
    Ok(())
}

/// Inserts `name = value` as the first key of `table`: appended last, it would land between
/// the last key and the comment lines that continue that key's comment.
fn insert_first(table: &mut dyn TableLike, name: &str, value: Value) {
    let keys: Vec<Key> = table.iter().filter_map(|(k, _)| table.key(k).cloned()).collect();
    let items: Vec<Item> = keys.iter().filter_map(|k| table.remove(k.get())).collect();
    table.insert(name, Item::Value(value));
    for (k, item) in keys.iter().zip(items) {
        table.entry_format(k).or_insert(item);
    }
}

/// Writes `packing.wall_modulus` as the starting linear modulus was written, so the re-read
/// file packs as the calibration did. A file without `[packing]` gets one at its end.
fn pin_packing_wall(doc: &mut DocumentMut, start: Value) {
    let packing = doc.entry("packing").or_insert_with(|| Item::Table(Table::new()));
    let inline = packing.is_inline_table();
    let Some(table) = packing.as_table_like_mut() else { return };
    let mut v = start;
    v.decor_mut().clear();
    v.decor_mut().set_prefix(" ");
    if !inline {
        v.decor_mut()
            .set_suffix(" # not calibrated: the starting linear modulus, which the calibration packed with");
    }
    insert_first(table, "wall_modulus", v);
}
