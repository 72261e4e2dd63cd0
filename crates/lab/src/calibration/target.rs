//! The laboratory values a calibration aims at, and which virtual test measures each.

/// A macro-property of the rock that a virtual test (or a series of them) measures.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Property {
    /// Uniaxial compressive strength (Pa), from the UCS test.
    Ucs,
    /// Young's modulus (Pa), from the UCS test: the tangent at 50 % of the peak (ISRM).
    YoungsModulus,
    /// Poisson's ratio, from the UCS test (10–50 % of the peak).
    PoissonsRatio,
    /// Tensile strength measured by the Brazilian test (Pa).
    BrazilianStrength,
    /// Tensile strength measured by direct tension (Pa).
    DirectTensionStrength,
    /// σ1 at the peak of a biaxial test at `sigma3` (Pa); σ3 = 0 is the UCS test.
    Peak {
        /// Confining stress (Pa).
        sigma3: f64,
    },
    /// Mohr-Coulomb cohesion (Pa) of the biaxial series.
    Cohesion,
    /// Mohr-Coulomb friction angle (rad) of the biaxial series.
    FrictionAngle,
    /// Hoek-Brown σci (Pa) of the biaxial series.
    SigmaCi,
    /// Hoek-Brown mi of the biaxial series.
    Mi,
    /// Cohesion c' (Pa) of the equivalent Mohr-Coulomb of the series' Hoek-Brown fit over
    /// σ3 ≤ σci/4 (Hoek, Carranza-Torres & Corkum 2002), as `rockdem envelope` reads it.
    EquivalentCohesion,
    /// Friction angle φ' (rad) of the same equivalent Mohr-Coulomb.
    EquivalentFrictionAngle,
}

/// A virtual test of an evaluation.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum TestId {
    /// A compression test at σ3 (Pa; 0 is the UCS test).
    Compression {
        /// Confining stress (Pa).
        sigma3: f64,
    },
    /// The Brazilian test.
    Brazilian,
    /// Direct tension.
    DirectTension,
}

impl Property {
    /// The name used in calibration files, reports and `summary.json`.
    pub fn name(&self) -> String {
        match self {
            Property::Ucs => "ucs".into(),
            Property::YoungsModulus => "youngs_modulus".into(),
            Property::PoissonsRatio => "poissons_ratio".into(),
            Property::BrazilianStrength => "brazilian_strength".into(),
            Property::DirectTensionStrength => "direct_tension_strength".into(),
            Property::Peak { sigma3 } => format!("peak at sigma3 = {} MPa", sigma3 * 1e-6),
            Property::Cohesion => "cohesion".into(),
            Property::FrictionAngle => "friction_angle".into(),
            Property::SigmaCi => "sigma_ci".into(),
            Property::Mi => "mi".into(),
            Property::EquivalentCohesion => "equivalent_cohesion".into(),
            Property::EquivalentFrictionAngle => "equivalent_friction_angle".into(),
        }
    }

    /// The tests it needs; the envelope properties need every confinement of `sigma3`.
    pub fn tests(&self, sigma3: &[f64]) -> Vec<TestId> {
        match *self {
            Property::Ucs | Property::YoungsModulus | Property::PoissonsRatio => {
                vec![TestId::Compression { sigma3: 0.0 }]
            }
            Property::BrazilianStrength => vec![TestId::Brazilian],
            Property::DirectTensionStrength => vec![TestId::DirectTension],
            Property::Peak { sigma3 } => vec![TestId::Compression { sigma3 }],
            _ => sigma3.iter().map(|&s| TestId::Compression { sigma3: s }).collect(),
        }
    }

    /// Whether it is read from the envelope of the biaxial series (c, φ, σci, mi, c', φ').
    pub fn is_envelope(&self) -> bool {
        matches!(
            self,
            Property::Cohesion
                | Property::FrictionAngle
                | Property::SigmaCi
                | Property::Mi
                | Property::EquivalentCohesion
                | Property::EquivalentFrictionAngle
        )
    }
}

/// A target: a laboratory value, the virtual measurement that stands for it, and the weight
/// of its error in the objective.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Target {
    /// The laboratory property's name in the calibration file (`brazilian_strength`,
    /// `peak`), for reports: a laboratory Brazilian strength may be matched by the virtual
    /// direct-tension test.
    pub name: String,
    /// What the virtual tests measure for it.
    pub property: Property,
    /// The laboratory value (SI; radians for an angle).
    pub value: f64,
    /// Weight ≥ 0 of its squared relative error.
    pub weight: f64,
}
