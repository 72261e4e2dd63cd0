//! Quantities with units in configuration files: `"0.51 MPa"`, `"0.4mm"`, `"49.5 deg"`,
//! `"1147.3 kg/m^3"`, `"120 GPa/m"`, `"0.05 /s"`. Everything inside rockdem is SI, so a
//! quantity is turned into one SI `f64` as soon as it is read, and a bare number is taken as
//! already SI.
//!
//! The project decided against `uom`: it needs a space between number and unit, gives no
//! positions, and makes compound units such as `Pa/m` awkward. This parser instead reduces
//! any unit expression (atoms with an optional SI prefix and power, joined by `*`, `·` and
//! `/`) to a scale and a dimension, and accepts it when the dimension is the one the field
//! asks for. So `kg/m3`, `g/cm^3` and `kg/m^3` all read as densities, and a unit of the wrong
//! kind is rejected with what was expected.

use std::f64::consts::PI;
use std::fmt;

/// Exponents of metre, kilogram, second and radian. The radian is kept as its own dimension
/// (it is formally dimensionless) so that an angle is never accepted for a ratio or the
/// other way round.
type Dim = [i8; 4];

const NONE: Dim = [0, 0, 0, 0];
const LENGTH: Dim = [1, 0, 0, 0];
const MASS: Dim = [0, 1, 0, 0];
const TIME: Dim = [0, 0, 1, 0];
const ANGLE: Dim = [0, 0, 0, 1];
const PRESSURE: Dim = [-1, 1, -2, 0];
const FORCE: Dim = [1, 1, -2, 0];
const DENSITY: Dim = [-3, 1, 0, 0];
const STIFFNESS_PER_LENGTH: Dim = [-2, 1, -2, 0];
const VELOCITY: Dim = [1, 0, -1, 0];
const STRAIN_RATE: Dim = [0, 0, -1, 0];

/// What a configuration field measures, and so which units it accepts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// Metres: m, mm, µm (or um), cm, nm, km.
    Length,
    /// Pascals: Pa, kPa, MPa, GPa.
    Pressure,
    /// kg/m^3 (also kg/m3, g/cm^3).
    Density,
    /// Read as radians: deg, °, rad, mrad.
    Angle,
    /// Stress per displacement, Pa/m (also MPa/m, GPa/m, GPa/mm).
    StiffnessPerLength,
    /// m/s, mm/s, µm/s.
    Velocity,
    /// 1/s (also /s).
    StrainRate,
    /// A plain number: ratios, fractions, friction coefficients.
    Dimensionless,
    /// Seconds: s, ms, µs, min, h.
    Time,
}

impl Kind {
    /// Every kind, for tests and for listing.
    pub const ALL: [Kind; 9] = [
        Kind::Length,
        Kind::Pressure,
        Kind::Density,
        Kind::Angle,
        Kind::StiffnessPerLength,
        Kind::Velocity,
        Kind::StrainRate,
        Kind::Dimensionless,
        Kind::Time,
    ];

    fn dim(self) -> Dim {
        match self {
            Kind::Length => LENGTH,
            Kind::Pressure => PRESSURE,
            Kind::Density => DENSITY,
            Kind::Angle => ANGLE,
            Kind::StiffnessPerLength => STIFFNESS_PER_LENGTH,
            Kind::Velocity => VELOCITY,
            Kind::StrainRate => STRAIN_RATE,
            Kind::Dimensionless => NONE,
            Kind::Time => TIME,
        }
    }

    /// The kind in words with its usual units, as error messages say what was expected.
    pub fn expected(self) -> &'static str {
        match self {
            Kind::Length => "a length (m, mm, µm/um, cm)",
            Kind::Pressure => "a pressure (Pa, kPa, MPa, GPa)",
            Kind::Density => "a density (kg/m^3, kg/m3, g/cm^3)",
            Kind::Angle => "an angle (deg, rad)",
            Kind::StiffnessPerLength => "a stiffness per length (Pa/m, MPa/m, GPa/m)",
            Kind::Velocity => "a velocity (m/s, mm/s)",
            Kind::StrainRate => "a strain rate (1/s, /s)",
            Kind::Dimensionless => "a plain number (no unit)",
            Kind::Time => "a time (s, ms, µs, min, h)",
        }
    }
}

/// Why a quantity was refused.
#[derive(Clone, Debug, PartialEq)]
pub enum Problem {
    /// The text does not start with a number.
    NoNumber,
    /// The unit is not one the parser knows.
    UnknownUnit(String),
    /// The unit is known but measures something else; the words name what it measures.
    WrongKind {
        /// The unit as written.
        unit: String,
        /// What it measures, in words ("a mass").
        measures: &'static str,
    },
    /// The number is not a number (NaN).
    NotANumber,
}

/// A quantity that could not be read. The caller adds where it was (file, key).
#[derive(Clone, Debug, PartialEq)]
pub struct UnitError {
    /// The text as written.
    pub text: String,
    /// The kind the field asks for.
    pub kind: Kind,
    /// What was wrong with it.
    pub problem: Problem,
}

impl UnitError {
    /// The part of the message after the value: what was expected and what was found.
    pub fn expectation(&self) -> String {
        let expected = self.kind.expected();
        match &self.problem {
            Problem::NoNumber => format!("expected {expected}: it does not start with a number"),
            Problem::UnknownUnit(u) => format!("expected {expected}: unknown unit `{u}`"),
            Problem::WrongKind { unit, measures } => {
                format!("expected {expected}: `{unit}` is {measures}")
            }
            Problem::NotANumber => format!("expected {expected}: NaN is not a value"),
        }
    }
}

impl fmt::Display for UnitError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "\"{}\": {}", self.text, self.expectation())
    }
}

impl std::error::Error for UnitError {}

/// Words for what a dimension measures, for "`kg` is a mass".
fn measures(dim: Dim) -> &'static str {
    match dim {
        LENGTH => "a length",
        MASS => "a mass",
        TIME => "a time",
        ANGLE => "an angle",
        PRESSURE => "a pressure",
        FORCE => "a force",
        DENSITY => "a density",
        STIFFNESS_PER_LENGTH => "a stiffness per length",
        VELOCITY => "a velocity",
        STRAIN_RATE => "a rate (1/s)",
        NONE => "dimensionless",
        _ => "another kind of quantity",
    }
}

/// A unit symbol: its size in SI units, its dimension, and whether it takes SI prefixes.
struct Atom {
    symbol: &'static str,
    scale: f64,
    dim: Dim,
    prefixable: bool,
}

const ATOMS: &[Atom] = &[
    Atom { symbol: "m", scale: 1.0, dim: LENGTH, prefixable: true },
    Atom { symbol: "g", scale: 1e-3, dim: MASS, prefixable: true },
    Atom { symbol: "s", scale: 1.0, dim: TIME, prefixable: true },
    Atom { symbol: "min", scale: 60.0, dim: TIME, prefixable: false },
    Atom { symbol: "h", scale: 3600.0, dim: TIME, prefixable: false },
    Atom { symbol: "Pa", scale: 1.0, dim: PRESSURE, prefixable: true },
    Atom { symbol: "N", scale: 1.0, dim: FORCE, prefixable: true },
    Atom { symbol: "rad", scale: 1.0, dim: ANGLE, prefixable: true },
    Atom { symbol: "deg", scale: PI / 180.0, dim: ANGLE, prefixable: false },
    Atom { symbol: "°", scale: PI / 180.0, dim: ANGLE, prefixable: false },
];

/// SI prefixes. Micro has three spellings: the micro sign, the Greek mu and an ASCII `u`.
pub const PREFIXES: &[(&str, f64)] = &[
    ("n", 1e-9),
    ("µ", 1e-6),
    ("μ", 1e-6),
    ("u", 1e-6),
    ("m", 1e-3),
    ("c", 1e-2),
    ("k", 1e3),
    ("M", 1e6),
    ("G", 1e9),
    ("T", 1e12),
];

/// Reads a quantity of `kind` and returns it in SI units (angles in radians).
///
/// The text is a number (`1`, `-0.4`, `6.45e9`, `inf`) then, with or without a space, a
/// unit. Without a unit the number is taken as SI already, as a bare TOML number is.
pub fn parse(text: &str, kind: Kind) -> Result<f64, UnitError> {
    let err = |problem| UnitError { text: text.to_string(), kind, problem };
    let trimmed = text.trim();
    let (number, unit) = split_number(trimmed).ok_or_else(|| err(Problem::NoNumber))?;
    let value: f64 = number.parse().map_err(|_| err(Problem::NoNumber))?;
    if value.is_nan() {
        return Err(err(Problem::NotANumber));
    }
    let unit = unit.trim();
    if unit.is_empty() {
        return Ok(value);
    }
    let (scale, dim) = parse_unit(unit).ok_or_else(|| err(Problem::UnknownUnit(unit.to_string())))?;
    if dim != kind.dim() {
        return Err(err(Problem::WrongKind { unit: unit.to_string(), measures: measures(dim) }));
    }
    Ok(value * scale)
}

/// Reads a bare SI number given in the file as a number: only NaN is refused.
pub fn si(value: f64, kind: Kind) -> Result<f64, UnitError> {
    if value.is_nan() {
        return Err(UnitError { text: "nan".into(), kind, problem: Problem::NotANumber });
    }
    Ok(value)
}

/// Splits `text` into the leading number and the rest.
fn split_number(text: &str) -> Option<(&str, &str)> {
    let bytes = text.as_bytes();
    let mut i = 0;
    if matches!(bytes.first(), Some(b'+' | b'-')) {
        i += 1;
    }
    for word in ["infinity", "inf", "nan"] {
        if text[i..].get(..word.len()).is_some_and(|w| w.eq_ignore_ascii_case(word)) {
            let end = i + word.len();
            return Some((&text[..end], &text[end..]));
        }
    }
    let digits = |mut j: usize| {
        while j < bytes.len() && bytes[j].is_ascii_digit() {
            j += 1;
        }
        j
    };
    let int_end = digits(i);
    let mut end = int_end;
    let mut frac_digits = 0;
    if bytes.get(end) == Some(&b'.') {
        let frac_end = digits(end + 1);
        frac_digits = frac_end - end - 1;
        end = frac_end;
    }
    if int_end == i && frac_digits == 0 {
        return None;
    }
    // An exponent only counts when digits follow it: "1e" is one and a unit "e".
    if matches!(bytes.get(end), Some(b'e' | b'E')) {
        let mut j = end + 1;
        if matches!(bytes.get(j), Some(b'+' | b'-')) {
            j += 1;
        }
        let exp_end = digits(j);
        if exp_end > j {
            end = exp_end;
        }
    }
    Some((&text[..end], &text[end..]))
}

/// Scale to SI and dimension of a unit expression such as `kg/m^3`, `GPa/m`, `1/s` or `/s`.
fn parse_unit(unit: &str) -> Option<(f64, Dim)> {
    let mut parts = unit.split('/');
    let numerator = parts.next()?.trim();
    let (mut scale, mut dim) =
        if numerator.is_empty() || numerator == "1" { (1.0, NONE) } else { parse_product(numerator)? };
    for denominator in parts {
        let (s, d) = parse_product(denominator.trim())?;
        scale /= s;
        for (a, b) in dim.iter_mut().zip(d) {
            *a -= b;
        }
    }
    Some((scale, dim))
}

/// A product of powers of atoms: `kg`, `m^3`, `m3`, `N*m`, `N·m`.
fn parse_product(text: &str) -> Option<(f64, Dim)> {
    if text.is_empty() {
        return None;
    }
    let mut scale = 1.0;
    let mut dim = NONE;
    for factor in text.split(['*', '·']) {
        let (s, d) = parse_power(factor.trim())?;
        scale *= s;
        for (a, b) in dim.iter_mut().zip(d) {
            *a += b;
        }
    }
    Some((scale, dim))
}

/// One atom with an optional power: `mm`, `m^3`, `m3`, `m³`, `s^-1`.
fn parse_power(text: &str) -> Option<(f64, Dim)> {
    let (symbol, power) = if let Some(rest) = text.strip_suffix('²') {
        (rest, 2)
    } else if let Some(rest) = text.strip_suffix('³') {
        (rest, 3)
    } else if let Some((symbol, p)) = text.split_once('^') {
        (symbol, p.trim().parse::<i8>().ok()?)
    } else {
        let digits_at = text.trim_end_matches(|c: char| c.is_ascii_digit()).len();
        match &text[digits_at..] {
            "" => (text, 1),
            p => (&text[..digits_at], p.parse::<i8>().ok()?),
        }
    };
    if power == 0 {
        return None;
    }
    let (scale, dim) = parse_atom(symbol.trim())?;
    let mut d = dim;
    for a in &mut d {
        *a = a.checked_mul(power)?;
    }
    Some((scale.powi(power.into()), d))
}

/// A unit symbol with an optional SI prefix. Exact symbols win, so `min` is minutes and
/// `mm` is a milli-metre.
fn parse_atom(symbol: &str) -> Option<(f64, Dim)> {
    if let Some(a) = ATOMS.iter().find(|a| a.symbol == symbol) {
        return Some((a.scale, a.dim));
    }
    PREFIXES.iter().find_map(|&(p, factor)| {
        let rest = symbol.strip_prefix(p)?;
        let a = ATOMS.iter().find(|a| a.prefixable && a.symbol == rest)?;
        Some((factor * a.scale, a.dim))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn close(a: f64, b: f64) -> bool {
        a == b || (a - b).abs() <= 1e-12 * a.abs().max(b.abs())
    }

    #[test]
    fn the_examples_of_the_brief_read_as_si() {
        let cases = [
            ("0.51 MPa", Kind::Pressure, 0.51e6),
            ("0.4mm", Kind::Length, 0.4e-3),
            ("49.5 deg", Kind::Angle, 49.5 * PI / 180.0),
            ("49.5°", Kind::Angle, 49.5 * PI / 180.0),
            ("1147.3 kg/m^3", Kind::Density, 1147.3),
            ("1147.3 kg/m3", Kind::Density, 1147.3),
            ("1.1473 g/cm^3", Kind::Density, 1147.3),
            ("6.45 GPa", Kind::Pressure, 6.45e9),
            ("120 GPa/m", Kind::StiffnessPerLength, 120e9),
            ("0.05 1/s", Kind::StrainRate, 0.05),
            ("0.05 /s", Kind::StrainRate, 0.05),
            ("0.05/s", Kind::StrainRate, 0.05),
            ("2 mm/s", Kind::Velocity, 2e-3),
            ("0.1 m/s", Kind::Velocity, 0.1),
            ("5 µm", Kind::Length, 5e-6),
            ("5 μm", Kind::Length, 5e-6),
            ("5 um", Kind::Length, 5e-6),
            ("3 ms", Kind::Time, 3e-3),
            ("2 min", Kind::Time, 120.0),
            ("1e-3 m", Kind::Length, 1e-3),
            ("-2.5e+2 kPa", Kind::Pressure, -2.5e5),
            (".5 mm", Kind::Length, 0.5e-3),
            ("0.46", Kind::Dimensionless, 0.46),
            ("0.4", Kind::Length, 0.4),
            ("inf MPa", Kind::Pressure, f64::INFINITY),
        ];
        for (text, kind, want) in cases {
            let got = parse(text, kind).unwrap_or_else(|e| panic!("{text}: {e}"));
            assert!(close(got, want), "{text}: {got} != {want}");
        }
    }

    #[test]
    fn errors_say_what_was_expected_and_what_was_found() {
        let e = parse("0.4 kg", Kind::Length).unwrap_err();
        assert_eq!(e.to_string(), "\"0.4 kg\": expected a length (m, mm, µm/um, cm): `kg` is a mass");
        let e = parse("0.4 furlong", Kind::Length).unwrap_err();
        assert_eq!(e.problem, Problem::UnknownUnit("furlong".into()));
        assert_eq!(parse("mm", Kind::Length).unwrap_err().problem, Problem::NoNumber);
        assert_eq!(parse("", Kind::Length).unwrap_err().problem, Problem::NoNumber);
        assert_eq!(parse("nan", Kind::Length).unwrap_err().problem, Problem::NotANumber);
        // SI prefixes are case sensitive: mPa is a milli-pascal, mpa nothing.
        assert!(matches!(parse("1 mpa", Kind::Pressure).unwrap_err().problem, Problem::UnknownUnit(_)));
        assert!(close(parse("1 mPa", Kind::Pressure).unwrap(), 1e-3));
        // An angle is not a ratio, nor a ratio an angle.
        assert!(parse("3 rad", Kind::Dimensionless).is_err());
        assert!(parse("1 m/m", Kind::Angle).is_err());
        assert!(parse("1 m^0", Kind::Length).is_err());
    }

    /// A prefixable unit of each kind and its size in SI, for the round-trip property.
    fn base(kind: Kind) -> (&'static str, f64) {
        match kind {
            Kind::Length => ("m", 1.0),
            Kind::Pressure => ("Pa", 1.0),
            Kind::Density => ("g/m^3", 1e-3),
            Kind::Angle => ("rad", 1.0),
            Kind::StiffnessPerLength => ("Pa/m", 1.0),
            Kind::Velocity => ("m/s", 1.0),
            Kind::StrainRate => ("/s", 1.0),
            Kind::Dimensionless => ("", 1.0),
            Kind::Time => ("s", 1.0),
        }
    }

    /// Units of every kind, to check each is refused for every other kind.
    const UNITS: &[(&str, Kind)] = &[
        ("m", Kind::Length),
        ("mm", Kind::Length),
        ("um", Kind::Length),
        ("cm", Kind::Length),
        ("Pa", Kind::Pressure),
        ("MPa", Kind::Pressure),
        ("GPa", Kind::Pressure),
        ("kg/m^3", Kind::Density),
        ("kg/m3", Kind::Density),
        ("g/cm^3", Kind::Density),
        ("deg", Kind::Angle),
        ("rad", Kind::Angle),
        ("°", Kind::Angle),
        ("Pa/m", Kind::StiffnessPerLength),
        ("GPa/m", Kind::StiffnessPerLength),
        ("GPa/mm", Kind::StiffnessPerLength),
        ("m/s", Kind::Velocity),
        ("mm/s", Kind::Velocity),
        ("1/s", Kind::StrainRate),
        ("/s", Kind::StrainRate),
        ("s", Kind::Time),
        ("ms", Kind::Time),
        ("kg", Kind::Dimensionless), // a mass: right for none of the kinds
        ("N", Kind::Dimensionless),  // a force: likewise
    ];

    proptest! {
        #[test]
        fn value_times_prefix_round_trips(
            mantissa in -9.999f64..9.999,
            exponent in -6i32..7,
            kind_ix in 0usize..Kind::ALL.len(),
            prefix_ix in 0usize..PREFIXES.len(),
            space in any::<bool>(),
        ) {
            let kind = Kind::ALL[kind_ix];
            let value = mantissa * 10f64.powi(exponent);
            let (unit, size) = base(kind);
            let (prefix, prefix_factor) = if unit.is_empty() || kind == Kind::StrainRate {
                ("", 1.0)
            } else {
                PREFIXES[prefix_ix]
            };
            let factor = prefix_factor * size;
            let sep = if space { " " } else { "" };
            let text = format!("{value}{sep}{prefix}{unit}");
            let got = parse(&text, kind).map_err(|e| TestCaseError::fail(e.to_string()))?;
            prop_assert!(close(got, value * factor), "{text}: {got} != {}", value * factor);
            // A bare number is SI.
            let bare = value.to_string();
            prop_assert!(close(parse(&bare, kind).unwrap(), value), "{}", bare);
        }

        #[test]
        fn a_unit_of_the_wrong_kind_is_rejected(
            value in -1e6f64..1e6,
            unit_ix in 0usize..UNITS.len(),
            kind_ix in 0usize..Kind::ALL.len(),
        ) {
            let (unit, its_kind) = UNITS[unit_ix];
            let kind = Kind::ALL[kind_ix];
            let is_mass_or_force = matches!(unit, "kg" | "N");
            prop_assume!(kind != its_kind || is_mass_or_force);
            let text = format!("{value} {unit}");
            let err = parse(&text, kind).expect_err(&text);
            prop_assert!(matches!(err.problem, Problem::WrongKind { .. }), "{text}: {err}");
            prop_assert!(err.to_string().contains(kind.expected()));
        }
    }
}
