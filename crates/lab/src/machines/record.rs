//! Histories and the crack catalogue of a test.

use super::outcome::{Outcome, Summary};
use crate::acoustic::monitor::Monitor;
use crate::acoustic::{AcousticSettings, catalogue};
use crate::material::Material;
use crate::specimen::{GenesisReport, Specimen};
use rockdem_engine::contact::flat_joint::BreakMode;
use rockdem_engine::{BondBreakEvent, EngineError, World};

/// A table of recorded quantities: one row per record step, columns named with their unit
/// (`axial_stress_pa`).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct History {
    /// Column names, units in the name.
    pub columns: Vec<String>,
    /// Rows, aligned with `columns`.
    pub rows: Vec<Vec<f64>>,
}

impl History {
    /// An empty history with these columns.
    pub fn new(columns: &[&str]) -> Self {
        History { columns: columns.iter().map(|c| c.to_string()).collect(), rows: Vec::new() }
    }

    /// Appends a row; its length must match the columns.
    pub fn push(&mut self, row: Vec<f64>) {
        debug_assert_eq!(row.len(), self.columns.len());
        self.rows.push(row);
    }

    /// The values of one column, or `None` if there is no such column.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let k = self.columns.iter().position(|c| c == name)?;
        Some(self.rows.iter().map(|r| r[k]).collect())
    }
}

/// Cumulative crack counts by mode.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct CrackCounts {
    /// All bond breaks.
    pub total: usize,
    /// Tensile breaks.
    pub tension: usize,
    /// Shear breaks.
    pub shear: usize,
}

impl CrackCounts {
    /// Adds the events.
    pub fn add(&mut self, events: &[BondBreakEvent]) {
        for e in events {
            self.total += 1;
            match e.mode {
                BreakMode::Tension => self.tension += 1,
                BreakMode::Shear => self.shear += 1,
            }
        }
    }
}

/// The crack catalogue of a test: every bond break, and the counts by mode; in the
/// acoustic-emission mode also the AE monitor. The machines step the model through
/// [`Cracks::cycle`], so that the monitor sees every step, and take the world's events at
/// each record, so that the counts in a history row are the cracks up to that row.
#[derive(Clone, Debug, Default)]
pub(crate) struct Cracks {
    /// Counts by mode.
    pub counts: CrackCounts,
    /// Every break, in order (`cracks.csv`).
    pub events: Vec<BondBreakEvent>,
    acoustic: Option<Acoustic>,
}

/// The AE monitor and the events begun by each take, for the history's event count.
#[derive(Clone, Debug)]
struct Acoustic {
    monitor: Monitor,
    at_takes: Vec<usize>,
}

impl Cracks {
    /// The catalogue of a test on the model `w` of a specimen of `material` (with its genesis
    /// `report`), in the acoustic-emission mode when `acoustic` is given: that also sets the
    /// model's local damping to the mode's.
    pub fn new(
        w: &mut World,
        acoustic: Option<&AcousticSettings>,
        material: &Material,
        report: &GenesisReport,
    ) -> Self {
        let acoustic = acoustic.map(|a| Acoustic {
            monitor: Monitor::new(*a, w, a.wave_speed(material, report)),
            at_takes: Vec::new(),
        });
        Cracks { acoustic, ..Cracks::default() }
    }

    /// Shows the step just taken to the AE monitor; for stages that step the model
    /// themselves (seating).
    pub fn observe(&mut self, w: &World) {
        if let Some(a) = &mut self.acoustic {
            a.monitor.observe(w);
        }
    }

    /// Advances the model one step and shows it to the AE monitor.
    pub fn cycle(&mut self, w: &mut World) -> Result<(), EngineError> {
        w.cycle()?;
        self.observe(w);
        Ok(())
    }

    /// [`Cracks::cycle`] `n` times, stopping at the first error.
    pub fn run(&mut self, w: &mut World, n: u64) -> Result<(), EngineError> {
        for _ in 0..n {
            self.cycle(w)?;
        }
        Ok(())
    }

    /// Moves the world's new break events into the catalogue.
    pub fn take(&mut self, w: &mut World) {
        let ev = w.take_events();
        self.counts.add(&ev);
        self.events.extend(ev);
        if let Some(a) = &mut self.acoustic {
            a.at_takes.push(a.monitor.started());
        }
    }

    /// The outcome of the test: in the AE mode, the events are closed and analysed, and the
    /// history gets the event count. Every history row follows a take (that is what keeps
    /// its crack counts current), and the seating's takes come first, so the last takes are
    /// the rows. The summary's conditions get the grains that left the machine
    /// (`escaped_grains`, see `extent`).
    pub fn into_outcome(self, mut summary: Summary, mut history: History, specimen: Specimen) -> Outcome {
        let escaped = specimen.world.escapes().len() as f64;
        summary.conditions.insert("escaped_grains".to_string(), escaped);
        let acoustic = self.acoustic.map(|a| {
            let rows = history.rows.len();
            let mut counts = vec![0; rows.saturating_sub(a.at_takes.len())];
            counts.extend(&a.at_takes[a.at_takes.len().saturating_sub(rows)..]);
            let columns = super::analysis::columns(&summary.test);
            catalogue::finish(a.monitor, &specimen.world, &mut history, &counts, columns, summary.seed)
        });
        Outcome { summary, history, cracks: self.events, specimen, acoustic }
    }

    /// Cracks formed up to and including `step`: those before a peak found between records.
    pub fn up_to(&self, step: u64) -> usize {
        self.events.iter().filter(|e| e.step <= step).count()
    }
}

/// Median kinetic/strain energy ratio between half the peak stress and the peak (brief
/// §2.6): over `rows`, the history up to the peak, those whose stress (column `stress`) is
/// at least half of `peak` and whose strain energy is positive.
///
/// That stage decides the peak and the crack damage threshold. Earlier the strain energy is
/// small, and the ratio mostly measures the kinetic energy of the loading's own velocity
/// field (a shear band, moving grips), not inertia. The median, not the maximum: a burst of
/// bond breaks turns released strain energy into kinetic energy for a few records whatever
/// the loading rate (it is what acoustic emission records), while the loading's own
/// dynamics raise the ratio all along. Measured on the example direct shear: median 0.19 %,
/// maximum 2.0 % in one burst. The half-rate rerun (`rockdem run --check-rate`) is the
/// direct test.
pub(crate) fn kinetic_ratio_before_peak(
    rows: &[Vec<f64>],
    stress: usize,
    peak: f64,
    kinetic: usize,
    strain: usize,
) -> f64 {
    let mut ratios: Vec<f64> = rows
        .iter()
        .filter(|r| r[stress] >= 0.5 * peak && r[strain] > 0.0)
        .map(|r| r[kinetic] / r[strain])
        .collect();
    if ratios.is_empty() {
        return 0.0;
    }
    ratios.sort_by(f64::total_cmp);
    let n = ratios.len();
    if n % 2 == 1 { ratios[n / 2] } else { 0.5 * (ratios[n / 2 - 1] + ratios[n / 2]) }
}
