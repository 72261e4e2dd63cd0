//! The virtual tests of a calibration evaluation: which specimen each needs and how it is
//! run. The command line farms them over threads or MPI ranks (its `farm` module), one
//! specimen per material, shape and seed.

use super::parameter::{Parameter, Ties, apply};
use super::target::TestId;
use crate::machines::compression::{self, CompressionSettings};
use crate::machines::outcome::Outcome;
use crate::machines::{
    brazilian, brazilian::BrazilianSettings, direct_tension, direct_tension::DirectTensionSettings,
};
use crate::material::Material;
use crate::shape::Shape;
use crate::specimen::Specimen;
use rockdem_engine::EngineError;

/// What one virtual test gave: its strength and, for compression, its elastic constants.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TestResult {
    /// The test's strength (Pa): UCS, σ1 at peak, or the tensile strength.
    pub peak: f64,
    /// Young's modulus (Pa), tangent at 50 % of the peak (compression tests that gave one).
    pub youngs_modulus: Option<f64>,
    /// Poisson's ratio (compression tests that gave one).
    pub poissons_ratio: Option<f64>,
    /// Whether the loading was quasi-static.
    pub quasi_static: bool,
    /// Wall-clock time of the test (s).
    pub wall_clock_s: f64,
}

/// The specimens and machine settings of the virtual tests.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct VirtualLab {
    /// Shape of the compression specimens (UCS and biaxial).
    pub compression_shape: Shape,
    /// Shape of the Brazilian disc.
    pub brazilian_shape: Shape,
    /// Shape of the direct-tension bar.
    pub direct_tension_shape: Shape,
    /// Compression settings; the confinement is set per test.
    pub compression: CompressionSettings,
    /// Brazilian settings.
    pub brazilian: BrazilianSettings,
    /// Direct-tension settings.
    pub direct_tension: DirectTensionSettings,
}

impl VirtualLab {
    /// The specimen shape of `test`.
    pub fn shape(&self, test: TestId) -> Shape {
        match test {
            TestId::Compression { .. } => self.compression_shape,
            TestId::Brazilian => self.brazilian_shape,
            TestId::DirectTension => self.direct_tension_shape,
        }
    }

    /// Runs `test` on `specimen` (of [`VirtualLab::shape`]). Deterministic: the result does
    /// not depend on other tests or on the thread count.
    pub fn test(&self, t: TestId, specimen: Specimen) -> Result<TestResult, EngineError> {
        let mut quiet = |_: crate::machines::outcome::Progress<'_>| {};
        let outcome: Outcome = match t {
            TestId::Compression { sigma3 } => compression::run(
                specimen,
                &CompressionSettings { confinement: sigma3, ..self.compression },
                &mut quiet,
            )?,
            TestId::Brazilian => brazilian::run(specimen, &self.brazilian, &mut quiet)?,
            TestId::DirectTension => direct_tension::run(specimen, &self.direct_tension, &mut quiet)?,
        };
        let s = &outcome.summary;
        let modulus = |k: &str| s.moduli.get(k).copied().filter(|v| v.is_finite());
        Ok(TestResult {
            peak: s.peak_strength_pa,
            youngs_modulus: modulus("youngs_modulus_tangent_pa"),
            poissons_ratio: modulus("poissons_ratio"),
            quasi_static: s.quasi_static.ok,
            wall_clock_s: s.wall_clock_s,
        })
    }
}

/// The virtual laboratory as the driver sees it: parameter values put into the starting
/// material (with its ties), then the tests run on the result.
#[derive(Clone, Debug)]
pub struct MaterialLab {
    /// The starting material.
    pub start: Material,
    /// What follows what in it.
    pub ties: Ties,
    /// The varied parameters, in the order of the driver's values.
    pub parameters: Vec<Parameter>,
    /// The tests.
    pub lab: VirtualLab,
}

impl MaterialLab {
    /// The material at parameter values `x`.
    pub fn material(&self, x: &[f64]) -> Material {
        let values: Vec<(Parameter, f64)> = self.parameters.iter().copied().zip(x.iter().copied()).collect();
        apply(&self.start, &self.ties, &values)
    }
}
