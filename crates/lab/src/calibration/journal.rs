//! The journal of a calibration: every virtual test run and every evaluation, one JSON object
//! per line of a [`JsonLines`] file, so a killed calibration loses no completed test and
//! `--resume` replays it from the file.

use super::target::TestId;
use super::virtual_lab::TestResult;
use crate::json_lines::JsonLines;

/// One line of the journal.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Entry {
    /// A virtual test that ran.
    Test(TestRecord),
    /// An evaluation of the objective.
    Evaluation(EvaluationRecord),
}

/// A virtual test at a parameter set and seed, and what it gave.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TestRecord {
    /// The calibrated parameters' values (SI), in the calibration's order.
    pub x: Vec<f64>,
    /// The test.
    pub test: TestId,
    /// The specimen seed.
    pub seed: u64,
    /// Its result.
    pub result: TestResult,
}

/// One evaluation: a parameter set, the targets it measured and the objective.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EvaluationRecord {
    /// Its number, from 0.
    pub index: usize,
    /// The stage it belongs to ("tension", "elasticity", "compression", "friction",
    /// "refinement").
    pub stage: String,
    /// The parameters' values (SI).
    pub x: Vec<f64>,
    /// Per target: the mean over the seeds, or `None` when this evaluation did not measure it.
    pub achieved: Vec<Option<f64>>,
    /// Per target: the standard deviation over the seeds (0 for one seed), or `None`.
    pub spread: Vec<Option<f64>>,
    /// The weighted mean squared relative error of the targets measured; infinite when a
    /// test failed (JSON has no infinity: it is written as null and read back as infinite).
    #[serde(deserialize_with = "infinite_if_null")]
    pub objective: f64,
    /// Whether every target was measured (only these can be the result).
    pub complete: bool,
    /// Wall-clock seconds since the calibration started, summed over resumed sessions.
    pub elapsed_s: f64,
    /// Why a virtual test could not be run at these values (a packing that does not
    /// converge, say): nothing was measured. The driver treats the point as infinitely bad
    /// and goes on, as a practitioner would discard a parameter set that cannot be built.
    #[serde(default)]
    pub failed: Option<String>,
}

fn infinite_if_null<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(<Option<f64> as serde::Deserialize>::deserialize(d)?.unwrap_or(f64::INFINITY))
}

pub use crate::json_lines::JournalError;

/// The journal of a calibration.
pub type Journal = JsonLines<Entry>;

impl JsonLines<Entry> {
    /// The evaluations, in order.
    pub fn evaluations(&self) -> impl Iterator<Item = &EvaluationRecord> {
        self.entries().iter().filter_map(|e| match e {
            Entry::Evaluation(r) => Some(r),
            Entry::Test(_) => None,
        })
    }

    /// A test already run at exactly `x` (bit for bit) on `seed`.
    pub fn find_test(&self, x: &[f64], test: TestId, seed: u64) -> Option<TestResult> {
        self.entries().iter().find_map(|e| match e {
            Entry::Test(r) if r.test == test && r.seed == seed && same(&r.x, x) => Some(r.result),
            _ => None,
        })
    }
}

/// Bitwise equality of two parameter vectors: a cache hit must be the same evaluation.
pub fn same(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(p, q)| p.to_bits() == q.to_bits())
}
