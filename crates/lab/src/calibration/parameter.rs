//! The micro-parameters a calibration may vary, as keys of the material file, and how a value
//! is put into a [`Material`].

use crate::material::{Bonding, Material};

/// A calibratable micro-parameter of a flat-joint material (Potyondy 2012), named by its key
/// in the material file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Parameter {
    /// `flat_joint.effective_modulus` E* (Pa): sets the Young's modulus, about linearly.
    FlatJointModulus,
    /// `flat_joint.stiffness_ratio` κ*: sets Poisson's ratio (higher κ*, higher ν).
    FlatJointStiffnessRatio,
    /// `flat_joint.tensile_strength` σc (Pa): sets the tensile strengths.
    TensileStrength,
    /// `flat_joint.cohesion` c (Pa): sets the compressive strength.
    Cohesion,
    /// `flat_joint.friction_angle` φb (rad): the pressure sensitivity of bonded elements.
    FrictionAngle,
    /// `flat_joint.friction` μ of unbonded and broken elements: the residual and confined
    /// strength.
    FlatJointFriction,
    /// `flat_joint.installation_gap` g_i (m): more joints, a higher UCS/σt.
    InstallationGap,
    /// `flat_joint.tensile_fraction` f: σc = f·c/tan φb, the tensile strength as a fraction
    /// of the normal stress at which an element's shear strength c + σ·tan φb would reach
    /// zero. Above f = 1 (σc > c/tan φb) an element under tension fails in shear first, so σc
    /// no longer matters: varying f in (0, 1] in place of σc removes that inert direction. Not
    /// a material-file key: the calibrated file gets `flat_joint.tensile_strength`.
    TensileFraction,
    /// `flat_joint.slit_fraction`: the slit (unbonded, no gap) joints; the bonded fraction
    /// takes the rest beside the gapped joints. More unbonded contacts raise mi (Wu & Xu 2016).
    SlitFraction,
    /// `flat_joint.strength_cap` σ_k (Pa): the compressive stress above which the bonded
    /// shear strength rises no more (an opt-in extension, off in the starting material when
    /// absent): it flattens the envelope's tail.
    StrengthCap,
    /// `linear.effective_modulus` (Pa) of unbonded grain contacts.
    LinearModulus,
    /// `linear.stiffness_ratio` of unbonded grain contacts.
    LinearStiffnessRatio,
    /// `linear.friction` of unbonded grain contacts.
    LinearFriction,
}

/// What kind of quantity a parameter is: how its bounds are read and its value written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    /// A stress or a modulus (Pa).
    Pressure,
    /// An angle (rad; written in degrees).
    Angle,
    /// A length (m).
    Length,
    /// A plain number.
    Number,
}

impl Parameter {
    /// Every parameter, in the order of the practitioners' sequence.
    pub const ALL: [Parameter; 13] = [
        Parameter::TensileStrength,
        Parameter::TensileFraction,
        Parameter::FlatJointModulus,
        Parameter::FlatJointStiffnessRatio,
        Parameter::Cohesion,
        Parameter::FrictionAngle,
        Parameter::FlatJointFriction,
        Parameter::InstallationGap,
        Parameter::SlitFraction,
        Parameter::StrengthCap,
        Parameter::LinearModulus,
        Parameter::LinearStiffnessRatio,
        Parameter::LinearFriction,
    ];

    /// The material-file key.
    pub fn key(self) -> &'static str {
        match self {
            Parameter::FlatJointModulus => "flat_joint.effective_modulus",
            Parameter::FlatJointStiffnessRatio => "flat_joint.stiffness_ratio",
            Parameter::TensileStrength => "flat_joint.tensile_strength",
            Parameter::Cohesion => "flat_joint.cohesion",
            Parameter::FrictionAngle => "flat_joint.friction_angle",
            Parameter::FlatJointFriction => "flat_joint.friction",
            Parameter::InstallationGap => "flat_joint.installation_gap",
            Parameter::TensileFraction => "flat_joint.tensile_fraction",
            Parameter::SlitFraction => "flat_joint.slit_fraction",
            Parameter::StrengthCap => "flat_joint.strength_cap",
            Parameter::LinearModulus => "linear.effective_modulus",
            Parameter::LinearStiffnessRatio => "linear.stiffness_ratio",
            Parameter::LinearFriction => "linear.friction",
        }
    }

    /// The parameter of a material-file key.
    pub fn from_key(key: &str) -> Option<Parameter> {
        Parameter::ALL.into_iter().find(|p| p.key() == key)
    }

    /// Its kind of quantity.
    pub fn quantity(self) -> Quantity {
        match self {
            Parameter::FlatJointModulus
            | Parameter::TensileStrength
            | Parameter::Cohesion
            | Parameter::StrengthCap
            | Parameter::LinearModulus => Quantity::Pressure,
            Parameter::FrictionAngle => Quantity::Angle,
            Parameter::InstallationGap => Quantity::Length,
            Parameter::FlatJointStiffnessRatio
            | Parameter::TensileFraction
            | Parameter::SlitFraction
            | Parameter::FlatJointFriction
            | Parameter::LinearStiffnessRatio
            | Parameter::LinearFriction => Quantity::Number,
        }
    }

    /// Whether it belongs to the flat-joint law, which the material must then have.
    pub fn is_flat_joint(self) -> bool {
        self.key().starts_with("flat_joint.")
    }

    /// Its value in `m` (SI); `None` for a flat-joint parameter of a parallel-bonded material.
    pub fn get(self, m: &Material) -> Option<f64> {
        let lin = &m.linear;
        match (self, &m.bonding) {
            (Parameter::LinearModulus, _) => Some(lin.emod),
            (Parameter::LinearStiffnessRatio, _) => Some(lin.kratio),
            (Parameter::LinearFriction, _) => Some(lin.friction),
            (_, Bonding::ParallelBond(_)) => None,
            (p, Bonding::FlatJoint(f)) => Some(match p {
                Parameter::FlatJointModulus => f.props.emod,
                Parameter::FlatJointStiffnessRatio => f.props.kratio,
                Parameter::TensileStrength => f.tensile_strength.mean,
                Parameter::Cohesion => f.cohesion.mean,
                Parameter::FrictionAngle => f.props.friction_angle,
                Parameter::FlatJointFriction => f.props.friction,
                Parameter::TensileFraction => {
                    f.tensile_strength.mean * f.props.friction_angle.tan() / f.cohesion.mean
                }
                Parameter::SlitFraction => 1.0 - f.bonded_fraction - f.gapped_fraction,
                Parameter::StrengthCap => f.props.strength_cap,
                _ => f.installation_gap,
            }),
        }
    }

    /// The material-file key that holds its value: itself, or for the tensile fraction the
    /// tensile strength it sets.
    pub fn file_parameter(self) -> Parameter {
        match self {
            Parameter::TensileFraction => Parameter::TensileStrength,
            p => p,
        }
    }
}

/// Which other values follow a flat-joint parameter, decided once from the starting material:
/// a value that equals its flat-joint counterpart there (the published sets give the linear
/// group the flat joints' modulus, stiffness ratio and friction), and the platens' modulus
/// when it equals the linear one (a material file without `[wall]`). Calibrating the one then
/// keeps the pairing the material file expressed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Ties {
    /// `linear.effective_modulus` follows `flat_joint.effective_modulus`.
    pub linear_modulus: bool,
    /// `linear.stiffness_ratio` follows `flat_joint.stiffness_ratio`.
    pub linear_stiffness_ratio: bool,
    /// `linear.friction` follows `flat_joint.friction`.
    pub linear_friction: bool,
    /// The platens' modulus follows `linear.effective_modulus`.
    pub wall_modulus: bool,
}

impl Ties {
    /// The ties of a starting material.
    pub fn of(m: &Material) -> Ties {
        let Bonding::FlatJoint(f) = &m.bonding else {
            return Ties { wall_modulus: m.wall.emod == m.linear.emod, ..Ties::default() };
        };
        Ties {
            linear_modulus: m.linear.emod == f.props.emod,
            linear_stiffness_ratio: m.linear.kratio == f.props.kratio,
            linear_friction: m.linear.friction == f.props.friction,
            wall_modulus: m.wall.emod == m.linear.emod,
        }
    }

    /// The parameters set along with `p` (not `p` itself).
    pub fn followers(&self, p: Parameter) -> Vec<Parameter> {
        match p {
            Parameter::FlatJointModulus if self.linear_modulus => vec![Parameter::LinearModulus],
            Parameter::FlatJointStiffnessRatio if self.linear_stiffness_ratio => {
                vec![Parameter::LinearStiffnessRatio]
            }
            Parameter::FlatJointFriction if self.linear_friction => vec![Parameter::LinearFriction],
            _ => Vec::new(),
        }
    }
}

/// `start` with each `(parameter, value)` set, and the values tied to them (see [`Ties`]).
/// Flat-joint parameters of a parallel-bonded material are ignored; the calibration file
/// reader refuses them.
pub fn apply(start: &Material, ties: &Ties, values: &[(Parameter, f64)]) -> Material {
    let mut m = start.clone();
    // The tensile fraction is relative to c and φb, so it is set once they are.
    let (relative, absolute): (Vec<_>, Vec<_>) =
        values.iter().partition(|(p, _)| *p == Parameter::TensileFraction);
    for &(p, v) in absolute.iter().chain(&relative) {
        for q in std::iter::once(p).chain(ties.followers(p)) {
            set(&mut m, q, v);
            if q == Parameter::LinearModulus && ties.wall_modulus {
                m.wall.emod = v;
            }
        }
    }
    m
}

fn set(m: &mut Material, p: Parameter, v: f64) {
    match p {
        Parameter::LinearModulus => m.linear.emod = v,
        Parameter::LinearStiffnessRatio => m.linear.kratio = v,
        Parameter::LinearFriction => m.linear.friction = v,
        _ => {
            let Bonding::FlatJoint(f) = &mut m.bonding else { return };
            match p {
                Parameter::FlatJointModulus => f.props.emod = v,
                Parameter::FlatJointStiffnessRatio => f.props.kratio = v,
                Parameter::TensileStrength => {
                    f.tensile_strength.mean = v;
                    f.props.tensile_strength = v;
                }
                Parameter::Cohesion => {
                    f.cohesion.mean = v;
                    f.props.cohesion = v;
                }
                Parameter::FrictionAngle => f.props.friction_angle = v,
                Parameter::FlatJointFriction => f.props.friction = v,
                Parameter::TensileFraction => {
                    let sigma_c = v * f.cohesion.mean / f.props.friction_angle.tan();
                    f.tensile_strength.mean = sigma_c;
                    f.props.tensile_strength = sigma_c;
                }
                Parameter::SlitFraction => f.bonded_fraction = 1.0 - f.gapped_fraction - v,
                Parameter::StrengthCap => f.props.strength_cap = v,
                _ => f.installation_gap = v,
            }
        }
    }
}

/// The calibrated values as material-file values: each `(parameter, value)` of `values` at the
/// key that holds it ([`Parameter::file_parameter`]), read back from the material they make,
/// so a tensile fraction is written as the tensile strength it gave.
pub fn file_values(start: &Material, ties: &Ties, values: &[(Parameter, f64)]) -> Vec<(Parameter, f64)> {
    let m = apply(start, ties, values);
    values
        .iter()
        .map(|&(p, v)| {
            let q = p.file_parameter();
            (q, if q == p { v } else { q.get(&m).unwrap_or(v) })
        })
        .collect()
}
