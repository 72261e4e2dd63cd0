//! Material files: TOML with units, read into [`rockdem_lab::material::Material`] (SI).
//!
//! Every key, its unit kind, its default and its meaning are in `docs/material-file.md`. A
//! user's mistake in a material file should cost them one look at one line, so every error
//! names the file, the line and column, the key path, the value as written and what was
//! expected, and quotes the line.
//!
//! Reading goes in two passes. serde (with `deny_unknown_fields`) reads the file into raw
//! tables whose values keep their text spans; then each value is converted with the unit
//! kind of its key, defaults are filled in, the cross-field rules are checked, and
//! [`Material::validate`] has the last word, its parameter names mapped back to TOML keys.

pub use crate::toml_errors::ErrorDetails;
use crate::toml_errors::{FileError, Source, read_config};
use crate::units::{self, Kind, UnitError};
use rockdem_engine::contact::flat_joint::ShearBreak;
use rockdem_engine::{EngineError, FlatJointProps, LinearProps, ParallelBondProps};
use rockdem_lab::bonding::{FlatJointSpec, ParallelBondSpec, Spread, Varying};
use rockdem_lab::material::{Bonding, DensityKind, Grains, Material, Packing, SizeDistribution};
use serde::Deserialize;
use std::fmt;
use std::ops::Range;
use std::path::Path;
use toml::Spanned;

/// A material file that could not be read, with everything needed to fix it (see
/// [`crate::toml_errors`], which the test files share).
pub type MaterialFileError = FileError;

/// Reads the material file at `path`.
pub fn load(path: &Path) -> Result<Material, MaterialFileError> {
    load_with_text(path).map(|(material, _)| material)
}

/// Reads the material file at `path`, and returns its text too, for a copy of the file
/// without a second read.
pub fn load_with_text(path: &Path) -> Result<(Material, String), MaterialFileError> {
    let f = read_config(path, "material file")?;
    let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    Ok((parse(&f.text, &f.name, &stem)?, f.text))
}

/// Reads a material from TOML `text`; `file` names it in errors and `default_name` is the
/// material's name when the file gives none (the file stem, for [`load`]).
pub fn parse(text: &str, file: &str, default_name: &str) -> Result<Material, MaterialFileError> {
    let cx = Source { text, file };
    // Syntax first, so that a malformed file is reported as such and not as a schema error.
    toml::de::DeTable::parse(text).map_err(|e| cx.toml_error(&e, "invalid TOML: "))?;
    let raw: RawFile = toml::from_str(text).map_err(|e| cx.toml_error(&e, ""))?;
    let mut conv = Converter { cx, seen: Vec::new() };
    let material = conv.material(&raw, default_name)?;
    if let Err(e) = material.validate() {
        return Err(conv.engine_error(&e));
    }
    Ok(material)
}

// --- Raw tables, as written ------------------------------------------------------------------

/// A value as written: a TOML number (SI) or a string with a unit.
#[derive(Clone, Debug, PartialEq)]
enum Raw {
    Number(f64),
    Text(String),
}

impl<'de> Deserialize<'de> for Raw {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl serde::de::Visitor<'_> for V {
            type Value = Raw;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a number (SI) or a string with a unit such as \"0.4 mm\"")
            }
            fn visit_i64<E>(self, v: i64) -> Result<Raw, E> {
                Ok(Raw::Number(v as f64))
            }
            fn visit_u64<E>(self, v: u64) -> Result<Raw, E> {
                Ok(Raw::Number(v as f64))
            }
            fn visit_f64<E>(self, v: f64) -> Result<Raw, E> {
                Ok(Raw::Number(v))
            }
            fn visit_str<E>(self, v: &str) -> Result<Raw, E> {
                Ok(Raw::Text(v.to_string()))
            }
        }
        d.deserialize_any(V)
    }
}

type Q = Option<Spanned<Raw>>;
type Int = Option<Spanned<i64>>;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    name: Option<Spanned<String>>,
    particles: Option<Spanned<RawParticles>>,
    packing: Option<RawPacking>,
    linear: Option<Spanned<RawLinear>>,
    wall: Option<RawLinear>,
    damping: Option<RawDamping>,
    flat_joint: Option<Spanned<RawFlatJoint>>,
    parallel_bond: Option<Spanned<RawParallelBond>>,
}

#[derive(Deserialize, Clone, Copy, PartialEq)]
#[serde(rename_all = "lowercase")]
enum RawDistribution {
    Uniform,
    Normal,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "lowercase")]
enum RawDensityKind {
    Bulk,
    Grain,
}

#[derive(Deserialize, Clone, Copy, PartialEq)]
#[serde(rename_all = "lowercase")]
enum RawShearBreak {
    Drop,
    Residual,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawParticles {
    radius_min: Q,
    radius_max: Q,
    distribution: Option<Spanned<RawDistribution>>,
    radius_sd: Q,
    density: Q,
    density_kind: Option<RawDensityKind>,
    thickness: Q,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPacking {
    cloud_porosity: Q,
    pressure: Q,
    pressure_tolerance: Q,
    ratio_limit: Q,
    max_steps: Int,
    calm_overlap: Q,
    wall_modulus: Q,
    friction: Q,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLinear {
    effective_modulus: Q,
    stiffness_ratio: Q,
    friction: Q,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawDamping {
    local: Q,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFlatJoint {
    elements: Int,
    radius_multiplier: Q,
    effective_modulus: Q,
    stiffness_ratio: Q,
    tensile_strength: Q,
    tensile_strength_sd: Q,
    cohesion: Q,
    cohesion_sd: Q,
    friction_angle: Q,
    friction: Q,
    installation_gap: Q,
    bonded_fraction: Q,
    gapped_fraction: Q,
    slit_fraction: Q,
    gap: Q,
    gap_sd: Q,
    shear_break: Option<Spanned<RawShearBreak>>,
    residual_cohesion: Q,
    strength_cap: Q,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawParallelBond {
    radius_multiplier: Q,
    effective_modulus: Q,
    stiffness_ratio: Q,
    tensile_strength: Q,
    tensile_strength_sd: Q,
    cohesion: Q,
    cohesion_sd: Q,
    friction_angle: Q,
    moment_factor: Q,
    installation_gap: Q,
}

/// The raw keys both bond tables share.
struct RawCement<'a> {
    radius_multiplier: &'a Q,
    effective_modulus: &'a Q,
    stiffness_ratio: &'a Q,
    tensile_strength: &'a Q,
    tensile_strength_sd: &'a Q,
    cohesion: &'a Q,
    cohesion_sd: &'a Q,
    friction_angle: &'a Q,
    installation_gap: &'a Q,
}

/// Those keys converted (SI, radians).
struct Cement {
    radius_multiplier: f64,
    emod: f64,
    kratio: f64,
    tensile_strength: Varying,
    cohesion: Varying,
    friction_angle: f64,
    installation_gap: f64,
}

// --- Conversion ----------------------------------------------------------------------------------

/// Converts raw values, remembering where each key's value was written so that
/// [`Material::validate`]'s complaints can point at it.
struct Converter<'a> {
    cx: Source<'a>,
    /// `(engine parameter name, TOML key, SI value, span of the written value)`.
    seen: Vec<(&'static str, String, f64, Option<Range<usize>>)>,
}

/// Default of an optional quantity.
enum Fallback {
    /// None: the key must be given.
    Required,
    /// This SI value.
    Value(f64),
}

impl Converter<'_> {
    /// Converts `q` at `key` with unit `kind`; records it under the engine's `name`.
    fn q(
        &mut self,
        q: &Q,
        key: &str,
        kind: Kind,
        name: &'static str,
        default: Fallback,
    ) -> Result<f64, MaterialFileError> {
        let value = match q {
            Some(s) => self.convert(s, key, kind)?,
            None => match default {
                Fallback::Value(v) => v,
                Fallback::Required => {
                    return Err(self.cx.error(
                        None,
                        Some(key),
                        None,
                        format!("missing: expected {}", kind.expected()),
                    ));
                }
            },
        };
        self.seen.push((name, key.to_string(), value, q.as_ref().map(Spanned::span)));
        Ok(value)
    }

    /// Converts an optional quantity without a default.
    fn opt(
        &mut self,
        q: &Q,
        key: &str,
        kind: Kind,
        name: &'static str,
    ) -> Result<Option<f64>, MaterialFileError> {
        match q {
            Some(_) => self.q(q, key, kind, name, Fallback::Required).map(Some),
            None => Ok(None),
        }
    }

    fn convert(&self, s: &Spanned<Raw>, key: &str, kind: Kind) -> Result<f64, MaterialFileError> {
        let result = match s.get_ref() {
            Raw::Number(v) => units::si(*v, kind),
            Raw::Text(t) => units::parse(t, kind),
        };
        result.map_err(|e: UnitError| self.at(s.span(), key, e.expectation()))
    }

    /// An error about the value written at `span` for `key`.
    fn at(&self, span: Range<usize>, key: &str, message: String) -> MaterialFileError {
        self.cx.at(span, key, message)
    }

    fn int(
        &mut self,
        i: &Int,
        key: &str,
        name: &'static str,
        default: i64,
        min: i64,
    ) -> Result<i64, MaterialFileError> {
        let v = match i {
            Some(s) if *s.get_ref() < min => {
                return Err(self.at(s.span(), key, format!("expected a whole number >= {min}")));
            }
            Some(s) => *s.get_ref(),
            None => default,
        };
        self.seen.push((name, key.to_string(), v as f64, i.as_ref().map(Spanned::span)));
        Ok(v)
    }

    /// Maps a complaint of [`Material::validate`] back to the TOML key it is about. Some
    /// engine names cover several keys (`linear` is its modulus, ratio and friction;
    /// `tensile_strength` its mean and spread), so the key whose value matches wins.
    fn engine_error(&self, e: &EngineError) -> MaterialFileError {
        let EngineError::InvalidParameter { name, value, expected } = e else {
            return self.cx.error(None, None, None, e.to_string());
        };
        let same = |v: f64| v == *value || (v.is_nan() && value.is_nan());
        let found = self
            .seen
            .iter()
            .find(|(n, _, v, _)| n == name && same(*v))
            .or_else(|| self.seen.iter().find(|(n, ..)| n == name));
        match found {
            Some((_, key, _, Some(span))) => self.at(span.clone(), key, format!("expected {expected}")),
            Some((_, key, v, None)) => {
                self.cx.error(None, Some(key), Some(format!("{v} (default)")), format!("expected {expected}"))
            }
            None => self.cx.error(None, Some(name), Some(value.to_string()), format!("expected {expected}")),
        }
    }

    fn material(&mut self, raw: &RawFile, default_name: &str) -> Result<Material, MaterialFileError> {
        let name = raw.name.as_ref().map_or_else(|| default_name.to_string(), |n| n.get_ref().clone());
        let missing = |table: &str, what: &str| {
            self.cx.error(None, Some(table), None, format!("missing table [{table}]: expected {what}"))
        };
        let particles =
            raw.particles.as_ref().ok_or_else(|| missing("particles", "the grain sizes and density"))?;
        let linear =
            raw.linear.as_ref().ok_or_else(|| missing("linear", "the law of unbonded grain pairs"))?;
        let grains = self.grains(particles)?;
        let thickness = self.q(
            &particles.get_ref().thickness,
            "particles.thickness",
            Kind::Length,
            "thickness",
            Fallback::Value(1.0),
        )?;
        let linear_props = self.linear(linear.get_ref(), "linear", None)?;
        let wall = match &raw.wall {
            Some(w) => self.linear(w, "wall", Some(linear_props.emod))?,
            None => LinearProps { emod: linear_props.emod, kratio: 1.0, friction: 0.0 },
        };
        let packing = self.packing(raw.packing.as_ref(), linear_props.emod)?;
        let local_damping = match &raw.damping {
            Some(d) => {
                self.q(&d.local, "damping.local", Kind::Dimensionless, "local_damping", Fallback::Value(0.7))?
            }
            None => 0.7,
        };
        let bonding = match (&raw.flat_joint, &raw.parallel_bond) {
            (Some(fj), None) => Bonding::FlatJoint(self.flat_joint(fj.get_ref())?),
            (None, Some(pb)) => Bonding::ParallelBond(self.parallel_bond(pb.get_ref())?),
            (Some(_), Some(pb)) => {
                return Err(self.cx.error(
                    Some(pb.span()),
                    Some("parallel_bond"),
                    None,
                    "[flat_joint] and [parallel_bond] are both given: expected exactly one bond law".into(),
                ));
            }
            (None, None) => {
                return Err(self.cx.error(
                    None,
                    None,
                    None,
                    "no bond law: expected exactly one of the tables [flat_joint] or [parallel_bond]".into(),
                ));
            }
        };
        Ok(Material { name, grains, packing, bonding, linear: linear_props, wall, local_damping, thickness })
    }

    fn grains(&mut self, p: &Spanned<RawParticles>) -> Result<Grains, MaterialFileError> {
        let r = p.get_ref();
        let radius_min =
            self.q(&r.radius_min, "particles.radius_min", Kind::Length, "radius_min", Fallback::Required)?;
        let radius_max =
            self.q(&r.radius_max, "particles.radius_max", Kind::Length, "radius_max", Fallback::Required)?;
        if let Some(max) = &r.radius_max
            && radius_max < radius_min
        {
            let min_text = r.radius_min.as_ref().map(|s| self.cx.source(&s.span())).unwrap_or_default();
            return Err(self.at(
                max.span(),
                "particles.radius_max",
                format!("expected a radius >= particles.radius_min = {min_text}"),
            ));
        }
        let distribution = r.distribution.as_ref().map_or(RawDistribution::Uniform, |d| *d.get_ref());
        let distribution = match distribution {
            RawDistribution::Uniform => {
                self.refuse(
                    &r.radius_sd,
                    "particles.radius_sd",
                    "only for distribution = \"normal\": expected no radius_sd with a uniform distribution",
                )?;
                SizeDistribution::Uniform
            }
            RawDistribution::Normal => {
                let default = Fallback::Value(0.25 * (radius_max - radius_min));
                let sd = self.q(&r.radius_sd, "particles.radius_sd", Kind::Length, "radius_sd", default)?;
                SizeDistribution::Normal { sd }
            }
        };
        let density =
            self.q(&r.density, "particles.density", Kind::Density, "density", Fallback::Required)?;
        let density_kind = match r.density_kind {
            Some(RawDensityKind::Bulk) => DensityKind::Bulk,
            Some(RawDensityKind::Grain) | None => DensityKind::Grain,
        };
        Ok(Grains { radius_min, radius_max, distribution, density, density_kind })
    }

    fn packing(&mut self, p: Option<&RawPacking>, linear_emod: f64) -> Result<Packing, MaterialFileError> {
        let empty = RawPacking {
            cloud_porosity: None,
            pressure: None,
            pressure_tolerance: None,
            ratio_limit: None,
            max_steps: None,
            calm_overlap: None,
            wall_modulus: None,
            friction: None,
        };
        let p = p.unwrap_or(&empty);
        let d = Kind::Dimensionless;
        Ok(Packing {
            cloud_porosity: self.q(
                &p.cloud_porosity,
                "packing.cloud_porosity",
                d,
                "cloud_porosity",
                Fallback::Value(0.08),
            )?,
            pressure: self.q(
                &p.pressure,
                "packing.pressure",
                Kind::Pressure,
                "pressure",
                Fallback::Value(1e6),
            )?,
            pressure_tolerance: self.q(
                &p.pressure_tolerance,
                "packing.pressure_tolerance",
                d,
                "pressure_tolerance",
                Fallback::Value(1e-2),
            )?,
            ratio_limit: self.q(
                &p.ratio_limit,
                "packing.ratio_limit",
                d,
                "ratio_limit",
                Fallback::Value(8e-3),
            )?,
            max_steps: self.int(&p.max_steps, "packing.max_steps", "max_steps", 2_000_000, 1)? as u64,
            calm_overlap: self.q(
                &p.calm_overlap,
                "packing.calm_overlap",
                d,
                "calm_overlap",
                Fallback::Value(0.25),
            )?,
            wall_emod: self.q(
                &p.wall_modulus,
                "packing.wall_modulus",
                Kind::Pressure,
                "wall_emod",
                Fallback::Value(linear_emod),
            )?,
            friction: self.q(&p.friction, "packing.friction", d, "packing_friction", Fallback::Value(0.0))?,
        })
    }

    /// `[linear]` (everything required) or `[wall]` (defaults from the linear law).
    fn linear(
        &mut self,
        l: &RawLinear,
        table: &'static str,
        wall_default: Option<f64>,
    ) -> Result<LinearProps, MaterialFileError> {
        let (emod_default, kratio_default, friction_default) = match wall_default {
            Some(e) => (Fallback::Value(e), Fallback::Value(1.0), Fallback::Value(0.0)),
            None => (Fallback::Required, Fallback::Required, Fallback::Required),
        };
        let d = Kind::Dimensionless;
        Ok(LinearProps {
            emod: self.q(
                &l.effective_modulus,
                &format!("{table}.effective_modulus"),
                Kind::Pressure,
                table,
                emod_default,
            )?,
            kratio: self.q(
                &l.stiffness_ratio,
                &format!("{table}.stiffness_ratio"),
                d,
                table,
                kratio_default,
            )?,
            friction: self.q(&l.friction, &format!("{table}.friction"), d, table, friction_default)?,
        })
    }

    /// A mean and its optional normal spread (`sd` 0 or absent: no spread).
    fn varying(
        &mut self,
        mean: &Q,
        sd: &Q,
        key: &str,
        kind: Kind,
        name: &'static str,
        default: Fallback,
    ) -> Result<Varying, MaterialFileError> {
        let mean = self.q(mean, key, kind, name, default)?;
        let sd = self.q(sd, &format!("{key}_sd"), kind, name, Fallback::Value(0.0))?;
        let spread = if sd == 0.0 { Spread::None } else { Spread::Normal { sd } };
        Ok(Varying { mean, spread })
    }

    /// Refuses a key that only applies to another choice of a mode.
    fn refuse(&self, given: &Q, key: &str, why: &str) -> Result<(), MaterialFileError> {
        match given {
            Some(v) => Err(self.at(v.span(), key, why.into())),
            None => Ok(()),
        }
    }

    /// The keys both bonded laws share, read from table `table`: the bond's deformability,
    /// its strengths with their spreads, its friction angle and the installation gap.
    fn cement(&mut self, table: &str, c: RawCement<'_>) -> Result<Cement, MaterialFileError> {
        let (d, req) = (Kind::Dimensionless, || Fallback::Required);
        let key = |name: &str| format!("{table}.{name}");
        let radius_multiplier = self.q(
            c.radius_multiplier,
            &key("radius_multiplier"),
            d,
            "radius_multiplier",
            Fallback::Value(1.0),
        )?;
        let emod = self.q(c.effective_modulus, &key("effective_modulus"), Kind::Pressure, "emod", req())?;
        let kratio = self.q(c.stiffness_ratio, &key("stiffness_ratio"), d, "kratio", req())?;
        let tensile_strength = self.varying(
            c.tensile_strength,
            c.tensile_strength_sd,
            &key("tensile_strength"),
            Kind::Pressure,
            "tensile_strength",
            req(),
        )?;
        let cohesion =
            self.varying(c.cohesion, c.cohesion_sd, &key("cohesion"), Kind::Pressure, "cohesion", req())?;
        let friction_angle =
            self.q(c.friction_angle, &key("friction_angle"), Kind::Angle, "friction_angle", req())?;
        let installation_gap =
            self.q(c.installation_gap, &key("installation_gap"), Kind::Length, "installation_gap", req())?;
        Ok(Cement {
            radius_multiplier,
            emod,
            kratio,
            tensile_strength,
            cohesion,
            friction_angle,
            installation_gap,
        })
    }

    fn flat_joint(&mut self, f: &RawFlatJoint) -> Result<FlatJointSpec, MaterialFileError> {
        let (d, req) = (Kind::Dimensionless, || Fallback::Required);
        let elements = self.int(&f.elements, "flat_joint.elements", "elements", 2, 1)? as usize;
        let raw = RawCement {
            radius_multiplier: &f.radius_multiplier,
            effective_modulus: &f.effective_modulus,
            stiffness_ratio: &f.stiffness_ratio,
            tensile_strength: &f.tensile_strength,
            tensile_strength_sd: &f.tensile_strength_sd,
            cohesion: &f.cohesion,
            cohesion_sd: &f.cohesion_sd,
            friction_angle: &f.friction_angle,
            installation_gap: &f.installation_gap,
        };
        let Cement {
            radius_multiplier,
            emod,
            kratio,
            tensile_strength,
            cohesion,
            friction_angle,
            installation_gap,
        } = self.cement("flat_joint", raw)?;
        let friction = self.q(&f.friction, "flat_joint.friction", d, "friction", req())?;
        let gap =
            self.varying(&f.gap, &f.gap_sd, "flat_joint.gap", Kind::Length, "gap", Fallback::Value(0.0))?;

        let bonded = self.q(&f.bonded_fraction, "flat_joint.bonded_fraction", d, "bonded_fraction", req())?;
        let gapped = self.q(
            &f.gapped_fraction,
            "flat_joint.gapped_fraction",
            d,
            "gapped_fraction",
            Fallback::Value(0.0),
        )?;
        let slit = self.opt(&f.slit_fraction, "flat_joint.slit_fraction", d, "slit_fraction")?;
        let unit_range = |v: f64| (0.0..=1.0).contains(&v);
        // A fraction outside [0, 1] on its own is left to Material::validate, which names it.
        let sums_matter = unit_range(bonded) && unit_range(gapped);
        if let Some(slit) = slit {
            let span = f.slit_fraction.as_ref().map(Spanned::span).expect("given");
            let sum = bonded + gapped + slit;
            if !unit_range(slit) {
                return Err(self.at(
                    span,
                    "flat_joint.slit_fraction",
                    "expected a fraction in [0, 1]".into(),
                ));
            }
            if sums_matter && (sum - 1.0).abs() > 1e-9 {
                return Err(self.at(
                    span,
                    "flat_joint.slit_fraction",
                    format!(
                        "expected bonded_fraction + gapped_fraction + slit_fraction = 1, but they sum to {sum} \
                         ({bonded} + {gapped} + {slit})"
                    ),
                ));
            }
        } else if sums_matter && bonded + gapped > 1.0 + 1e-9 {
            let (key, q) = match &f.gapped_fraction {
                Some(_) => ("flat_joint.gapped_fraction", &f.gapped_fraction),
                None => ("flat_joint.bonded_fraction", &f.bonded_fraction),
            };
            let span = q.as_ref().map(Spanned::span).expect("given");
            return Err(self.at(
                span,
                key,
                format!(
                    "expected bonded_fraction + gapped_fraction <= 1 (the rest are slits), but they sum to {}",
                    bonded + gapped
                ),
            ));
        }

        let mode = f.shear_break.as_ref().map_or(RawShearBreak::Drop, |s| *s.get_ref());
        let shear_break = match mode {
            RawShearBreak::Drop => {
                self.refuse(
                    &f.residual_cohesion,
                    "flat_joint.residual_cohesion",
                    "only for shear_break = \"residual\": expected no residual_cohesion with shear_break = \"drop\"",
                )?;
                ShearBreak::DropToZero
            }
            RawShearBreak::Residual => {
                let key = "flat_joint.residual_cohesion";
                let cohesion =
                    self.q(&f.residual_cohesion, key, Kind::Pressure, "shear_break.cohesion", req())?;
                ShearBreak::Residual { cohesion }
            }
        };
        let strength_cap = self.q(
            &f.strength_cap,
            "flat_joint.strength_cap",
            Kind::Pressure,
            "strength_cap",
            Fallback::Value(f64::INFINITY),
        )?;
        let props = FlatJointProps {
            elements,
            radius_multiplier,
            emod,
            kratio,
            tensile_strength: tensile_strength.mean,
            cohesion: cohesion.mean,
            friction_angle,
            friction,
            shear_break,
            strength_cap,
        };
        Ok(FlatJointSpec {
            props,
            tensile_strength,
            cohesion,
            installation_gap,
            bonded_fraction: bonded,
            gapped_fraction: gapped,
            gap,
        })
    }

    fn parallel_bond(&mut self, p: &RawParallelBond) -> Result<ParallelBondSpec, MaterialFileError> {
        let raw = RawCement {
            radius_multiplier: &p.radius_multiplier,
            effective_modulus: &p.effective_modulus,
            stiffness_ratio: &p.stiffness_ratio,
            tensile_strength: &p.tensile_strength,
            tensile_strength_sd: &p.tensile_strength_sd,
            cohesion: &p.cohesion,
            cohesion_sd: &p.cohesion_sd,
            friction_angle: &p.friction_angle,
            installation_gap: &p.installation_gap,
        };
        let Cement {
            radius_multiplier,
            emod,
            kratio,
            tensile_strength,
            cohesion,
            friction_angle,
            installation_gap,
        } = self.cement("parallel_bond", raw)?;
        let moment_factor = self.q(
            &p.moment_factor,
            "parallel_bond.moment_factor",
            Kind::Dimensionless,
            "moment_factor",
            Fallback::Value(1.0),
        )?;
        let props = ParallelBondProps {
            radius_multiplier,
            emod,
            kratio,
            tensile_strength: tensile_strength.mean,
            cohesion: cohesion.mean,
            friction_angle,
            moment_factor,
        };
        Ok(ParallelBondSpec { props, tensile_strength, cohesion, installation_gap })
    }
}
