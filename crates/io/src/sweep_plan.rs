//! The tests a sweep file stands for (each point at each seed, and its folder) and the lines
//! of the sweep's journal, which its tables read back.

use crate::sweep_file::SweepFile;

/// Where and how long a test ran, for `timings.csv`.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Ran {
    /// The host.
    pub host: String,
    /// The MPI rank (0 locally).
    pub rank: usize,
    /// Wall-clock time (s).
    pub wall_clock_s: f64,
}

/// One line of the journal.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Entry {
    /// The first line: the fingerprint of the input files.
    Sweep {
        /// CRC-32 of the inputs.
        fingerprint: String,
    },
    /// A test whose folder is complete.
    Done {
        /// Its folder.
        job: String,
        /// Where it ran.
        ran: Ran,
    },
    /// A test that could not be run, and why.
    Failed {
        /// Its folder.
        job: String,
        /// What stopped it.
        why: String,
        /// Where it ran.
        ran: Ran,
    },
}

/// One test of the sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct Job {
    /// The point's index.
    pub point: usize,
    /// The seed.
    pub seed: u64,
    /// Its folder relative to the output folder, `point_<i>/seed_<s>`, which is also its key.
    pub dir: String,
}

/// Every test of the sweep, point by point.
pub fn jobs(sweep: &SweepFile) -> Vec<Job> {
    let width = (sweep.points.len().max(1) - 1).to_string().len();
    let mut out = Vec::new();
    for point in 0..sweep.points.len() {
        for &seed in &sweep.seeds {
            out.push(Job { point, seed, dir: format!("point_{point:0width$}/seed_{seed}") });
        }
    }
    out
}
