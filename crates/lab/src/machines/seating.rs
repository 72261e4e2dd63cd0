//! Seating: before loading, the machines servo their walls to a seating stress until the
//! walls are at target and the specimen is in equilibrium (fistPkg's `ARatLimit` loops), so
//! that loading starts from rest and not from the shock of the walls' first contact.

use super::outcome::Progress;
use super::record::Cracks;
use rockdem_engine::{EngineError, World, measure};

/// How a machine seats its specimen.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Seating {
    /// Steps between the equilibrium checks; each also takes the cracks and reports progress.
    pub check_every: u64,
    /// Step cap: seating ends there, seated or not, and the test goes on from wherever it
    /// got to (a bonded specimen may creep towards the ratio limit for very long).
    pub max_steps: u64,
    /// Whether a cap that is not a multiple of `check_every` gets a last check.
    pub check_at_cap: bool,
    /// Largest mean unbalanced-force ratio that counts as equilibrium.
    pub ratio_limit: f64,
}

/// How seating ended.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Seated {
    /// Steps taken.
    pub steps: u64,
    /// At target and in equilibrium, not stopped by the cap.
    pub converged: bool,
    /// Unbalanced-force ratio at the end.
    pub ratio: f64,
}

impl Seating {
    /// Seats the specimen. `step` advances the world one step with the machine's servos
    /// (each step is then shown to the crack catalogue's AE monitor),
    /// given the steps taken so far, and returns the controlling stress and whether every
    /// servo is at its target.
    pub fn run(
        &self,
        w: &mut World,
        cracks: &mut Cracks,
        progress: &mut dyn FnMut(Progress),
        mut step: impl FnMut(&mut World, u64) -> Result<(f64, bool), EngineError>,
    ) -> Result<Seated, EngineError> {
        let mut steps = 0;
        // The ratio at the last check and its step, reused if seating ends there.
        let mut checked = None;
        while steps < self.max_steps {
            let (stress, at_target) = step(w, steps)?;
            cracks.observe(w);
            steps += 1;
            if steps.is_multiple_of(self.check_every) || (self.check_at_cap && steps == self.max_steps) {
                cracks.take(w);
                let r = measure::unbalanced_ratio(w);
                checked = Some((steps, r));
                progress(Progress {
                    phase: "seating",
                    step: steps,
                    stress,
                    cracks: &cracks.events,
                    fraction: None,
                    world: w,
                });
                super::interrupt::check(w)?;
                if at_target && r <= self.ratio_limit {
                    return Ok(Seated { steps, converged: true, ratio: r });
                }
            }
        }
        let ratio = match checked {
            Some((at, r)) if at == steps => r,
            _ => measure::unbalanced_ratio(w),
        };
        Ok(Seated { steps, converged: false, ratio })
    }
}
