//! The test machine of a test file: its settings as data, so that a farmed test can be sent
//! to another process whole.

use crate::test_file::Loading;
use rockdem_engine::EngineError;
use rockdem_lab::machines::brazilian::{self, BrazilianSettings};
use rockdem_lab::machines::compression::{self, CompressionSettings};
use rockdem_lab::machines::direct_shear::{self, DirectShearSettings};
use rockdem_lab::machines::direct_tension::{self, DirectTensionSettings};
use rockdem_lab::machines::outcome::{Outcome, Progress};
use rockdem_lab::specimen::Specimen;

/// One machine run with its settings: data, so that a farmed test can be sent to another
/// process.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Machine {
    /// UCS or biaxial compression.
    Compression(CompressionSettings),
    /// Brazilian disc.
    Brazilian(BrazilianSettings),
    /// Direct tension.
    DirectTension(DirectTensionSettings),
    /// Direct shear (CNL or CNS).
    DirectShear(DirectShearSettings),
}

impl Machine {
    /// The machine of `loading` at one condition of a study: σ3 of a biaxial test, σn (the
    /// initial one under CNS) of a direct shear; `None` keeps the file's.
    pub fn at(loading: &Loading, condition: Option<f64>) -> Machine {
        match (loading, condition) {
            (Loading::Ucs(s), _) => Machine::Compression(*s),
            (Loading::Biaxial { settings, sigma3, .. }, c) => {
                Machine::Compression(CompressionSettings { confinement: c.unwrap_or(sigma3[0]), ..*settings })
            }
            (Loading::Brazilian(s), _) => Machine::Brazilian(s.clone()),
            (Loading::DirectTension(s), _) => Machine::DirectTension(s.clone()),
            (Loading::DirectShear(s), c) => Machine::DirectShear(DirectShearSettings {
                normal_stress: c.unwrap_or(s.normal_stress),
                ..s.clone()
            }),
        }
    }

    /// Runs the test on `specimen`.
    pub fn run(
        &self,
        specimen: Specimen,
        progress: &mut dyn FnMut(Progress),
    ) -> Result<Outcome, EngineError> {
        match self {
            Machine::Compression(s) => compression::run(specimen, s, progress),
            Machine::Brazilian(s) => brazilian::run(specimen, s, progress),
            Machine::DirectTension(s) => direct_tension::run(specimen, s, progress),
            Machine::DirectShear(s) => direct_shear::run(specimen, s, progress),
        }
    }
}
