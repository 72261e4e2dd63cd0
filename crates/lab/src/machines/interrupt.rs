//! A request to stop every running test at its next record, for front ends that cannot kill
//! the process: Python, where Ctrl-C must end a long run and leave the interpreter usable.
//! Like the signal it stands for, it is process-wide. A stopped machine returns
//! [`EngineError::Interrupted`]; its outputs are not written.

use rockdem_engine::{EngineError, World};
use std::sync::atomic::{AtomicBool, Ordering};

static REQUESTED: AtomicBool = AtomicBool::new(false);

/// Asks every running test to stop at its next record.
pub fn request() {
    REQUESTED.store(true, Ordering::Relaxed);
}

/// Withdraws the request, before a new run starts.
pub fn clear() {
    REQUESTED.store(false, Ordering::Relaxed);
}

/// Whether a stop was asked for.
pub fn requested() -> bool {
    REQUESTED.load(Ordering::Relaxed)
}

/// The error that ends a run on request, checked where the machines report progress and
/// between genesis's cycles.
pub(crate) fn check(w: &World) -> Result<(), EngineError> {
    if requested() { Err(EngineError::Interrupted { step: w.step }) } else { Ok(()) }
}
