//! Errors of the engine: bad parameters and numerical blow-ups.

use glam::DVec2;

/// What can go wrong while building or stepping a model.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum EngineError {
    /// A step parameter or property is outside its valid range.
    #[error("invalid parameter `{name}` = {value}: expected {expected}")]
    InvalidParameter {
        /// Parameter name as in the docs.
        name: &'static str,
        /// The offending value.
        value: f64,
        /// The valid range in words.
        expected: &'static str,
    },
    /// A disc's position or velocity stopped being a finite number.
    #[error(
        "step {step}: particle {particle} became non-finite (position {pos:?}, velocity {vel:?}); \
         the run was stopped. Check the properties and the time step"
    )]
    NonFinite {
        /// Step at which it was detected.
        step: u64,
        /// Index of the lowest-numbered offending disc.
        particle: usize,
        /// Its position.
        pos: DVec2,
        /// Its velocity.
        vel: DVec2,
    },
    /// A fixed time step is above the stability limit of some disc.
    #[error(
        "time step {dt:.3e} s is unstable: particle {particle} needs less than {limit:.3e} s \
         (2·sqrt(m/k) from its mass and contact stiffness); use the automatic step or a smaller one"
    )]
    TimestepTooLarge {
        /// The step asked for (s).
        dt: f64,
        /// The certain-instability limit (s).
        limit: f64,
        /// The disc that sets the limit.
        particle: usize,
    },
    /// A disc travelled more than half its radius in one step: kinetic energy is running away.
    #[error(
        "step {step}: particle {particle} moved {travel:.3e} m in one step, more than half its \
         radius ({radius:.3e} m): the integration is unstable (time step {dt:.3e} s too large \
         for the contact stiffness, or kinetic energy runaway); the run was stopped"
    )]
    Unstable {
        /// Step at which it was detected.
        step: u64,
        /// Index of the lowest-numbered offending disc.
        particle: usize,
        /// Distance moved in the step (m).
        travel: f64,
        /// Its radius (m).
        radius: f64,
        /// The time step in use (s).
        dt: f64,
    },
    /// The run was asked to stop (Ctrl-C in Python, see `rockdem_lab::machines::interrupt`).
    #[error("step {step}: the run was interrupted")]
    Interrupted {
        /// Step at which it stopped.
        step: u64,
    },
}

/// `Ok` when `ok` holds for a non-NaN `value`, else [`EngineError::InvalidParameter`] naming
/// the parameter, the value and the expected range.
pub(crate) fn check(
    name: &'static str,
    value: f64,
    ok: bool,
    expected: &'static str,
) -> Result<(), EngineError> {
    if ok && !value.is_nan() { Ok(()) } else { Err(EngineError::InvalidParameter { name, value, expected }) }
}
