//! The tests a study file stands for: each test of the file at each seed and condition, and
//! the folder it is written to.

use crate::study_file::StudyFile;
use crate::test_file::{Test, sigma3_dir};
use std::path::PathBuf;

/// One test of the study: a test of the study file at one seed and condition.
#[derive(Clone, Debug, PartialEq)]
pub struct Job {
    /// Specimen seed.
    pub seed: u64,
    /// Which test.
    pub test: Test,
    /// σ3 of a biaxial test, σn of a direct shear (Pa).
    pub condition: Option<f64>,
    /// Its folder, relative to the output folder.
    pub dir: PathBuf,
}

/// The folder of a direct shear at σn: `sigman_0.51MPa`.
pub fn sigman_dir(sigma_n: f64) -> String {
    sigma3_dir(sigma_n).replacen("sigma3", "sigman", 1)
}

/// Every test of the study, seed by seed, in the order of the study file's tests.
pub fn jobs(study: &StudyFile) -> Vec<Job> {
    let mut out = Vec::new();
    for &seed in &study.seeds {
        for t in &study.tests {
            for &condition in &t.conditions {
                let mut dir = PathBuf::from(format!("seed_{seed}")).join(t.file.test.name());
                match (t.file.test, condition) {
                    (Test::Biaxial, Some(c)) => dir.push(sigma3_dir(c)),
                    (Test::DirectShear, Some(c)) => dir.push(sigman_dir(c)),
                    _ => {}
                }
                out.push(Job { seed, test: t.file.test, condition, dir });
            }
        }
    }
    out
}
