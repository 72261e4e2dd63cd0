//! Loading to failure at a constant rate, the stage the Brazilian and direct tension tests
//! share: the machine moves at a fixed velocity, and at each record step the history gets a
//! row, the peak is updated and the test stops once the stress has dropped after the peak
//! (or a safety strain is reached).

use super::damping_frame::{self, End};
use super::outcome::Progress;
use super::peak::{Peak, Row};
use super::quasi_static::{QuasiStatic, inertial_number};
use super::record::{CrackCounts, Cracks, History, kinetic_ratio_before_peak};
use rockdem_engine::{EngineError, World};

/// When a rate-controlled test records and stops.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ToFailure {
    /// Steps between history rows, and between the stop checks.
    pub record_every: u64,
    /// The test stops once the stress has fallen below this fraction of its peak.
    pub post_peak: f64,
    /// Safety stop: the strain at which the test ends even without a post-peak drop.
    pub max_strain: f64,
}

/// One record step, as the machine measures it.
pub(crate) struct Record {
    /// The history row.
    pub row: Vec<f64>,
    /// The controlling stress (Pa), whose peak is the strength.
    pub stress: f64,
    /// The nominal strain, for the safety stop and the progress fraction.
    pub strain: f64,
}

/// How the loading ended.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Failed {
    /// The peak stress and its history row.
    pub peak: Peak<Row>,
    /// Stopped by the post-peak drop, not by the safety strain.
    pub post_peak_reached: bool,
    /// Steps of the loading.
    pub steps: u64,
}

impl ToFailure {
    /// Loads the specimen, which the machine has set in motion. `flow` gives the mean flow
    /// the local damping is measured from ([`damping_frame::axial_flow_at_present`]),
    /// refreshed at every record step; `record` measures a record step, given the steps since
    /// the start of loading and the cracks so far.
    pub fn run(
        &self,
        w: &mut World,
        cracks: &mut Cracks,
        history: &mut History,
        progress: &mut dyn FnMut(Progress),
        flow: (End, End),
        mut record: impl FnMut(&World, u64, &CrackCounts) -> Record,
    ) -> Result<Failed, EngineError> {
        let result = self.load(w, cracks, history, progress, flow, &mut record);
        damping_frame::clear(w);
        result
    }

    fn load(
        &self,
        w: &mut World,
        cracks: &mut Cracks,
        history: &mut History,
        progress: &mut dyn FnMut(Progress),
        (bottom, top): (End, End),
        record: &mut impl FnMut(&World, u64, &CrackCounts) -> Record,
    ) -> Result<Failed, EngineError> {
        let step0 = w.step;
        let mut peak = Peak::above(0.0, Row::default());
        loop {
            damping_frame::axial_flow_at_present(w, bottom, top);
            cracks.run(w, self.record_every)?;
            cracks.take(w);
            let counts = cracks.counts;
            let steps = w.step - step0;
            let Record { row, stress, strain } = record(w, steps, &counts);
            history.push(row);
            peak.update(stress, Row { index: history.rows.len() - 1, cracks: counts.total });
            progress(Progress {
                phase: "loading",
                step: steps,
                stress,
                cracks: &cracks.events,
                fraction: Some((strain / self.max_strain).min(1.0)),
                world: w,
            });
            super::interrupt::check(w)?;
            if peak.dropped(stress, self.post_peak, counts.total) {
                return Ok(Failed { peak, post_peak_reached: true, steps });
            }
            if strain >= self.max_strain {
                return Ok(Failed { peak, post_peak_reached: false, steps });
            }
        }
    }
}

impl Failed {
    /// The quasi-static verdict of the loading (brief §2.6): the inertial number at strain
    /// rate `rate` and the peak stress, for the world's grains of density `grain_density`,
    /// and the largest KE/SE up to the peak, with the stress in column `stress` and the
    /// kinetic and strain energies in the last two columns of `history`.
    pub fn quasi_static(
        &self,
        history: &History,
        stress: usize,
        rate: f64,
        w: &World,
        grain_density: f64,
    ) -> QuasiStatic {
        let d_avg = 2.0 * w.particles.mean_radius();
        let rows = &history.rows[..=self.peak.at.index];
        let n = history.columns.len();
        let ke_ratio =
            kinetic_ratio_before_peak(rows, stress, rows[self.peak.at.index][stress], n - 2, n - 1);
        QuasiStatic::judge(inertial_number(rate, d_avg, grain_density, self.peak.value), ke_ratio)
    }
}
