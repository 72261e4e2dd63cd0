//! Long work off the interpreter's thread: the work runs on a worker thread with the GIL
//! released, while the calling thread relays its progress to a Python callback and watches
//! for Ctrl-C, which only the main thread sees. Ctrl-C (or an exception in the callback)
//! asks the machines to stop at their next record ([`interrupt`]); the work then ends with
//! an error and the exception is raised.

use crate::errors::to_py;
use pyo3::prelude::*;
use rockdem_lab::machines::interrupt;
use serde_json::Value;
use std::sync::mpsc::{Receiver, RecvTimeoutError, SyncSender, TryRecvError, sync_channel};
use std::time::Duration;

/// How often the calling thread looks for Ctrl-C.
const WATCH: Duration = Duration::from_millis(50);

/// Where the work sends its progress: a JSON object per update, dropped when the callback
/// falls behind, so that the work never waits on Python.
#[derive(Clone)]
pub struct Updates(SyncSender<Value>);

impl Updates {
    /// Sends `v` unless the queue is full.
    pub fn send(&self, v: Value) {
        let _ = self.0.try_send(v);
    }
}

/// Runs `work` on a worker thread and returns its result; `progress` (a callable or
/// `None`) receives each update as a dict.
pub fn supervise<T: Send>(
    py: Python<'_>,
    progress: Option<&Bound<'_, PyAny>>,
    work: impl FnOnce(Updates) -> anyhow::Result<T> + Send,
) -> PyResult<T> {
    interrupt::clear();
    let (tx, rx) = sync_channel::<Value>(256);
    let (done_tx, done_rx) = sync_channel::<anyhow::Result<T>>(1);
    // Borrowed into the GIL-free wait, which needs it shareable.
    let done_rx = std::sync::Mutex::new(done_rx);
    std::thread::scope(|scope| {
        scope.spawn(move || {
            // A panic is a bug; it should reach Python as an error, not take the interpreter.
            let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| work(Updates(tx))))
                .unwrap_or_else(|_| {
                    Err(anyhow::anyhow!("rockdem panicked (a bug: please report it with its inputs)"))
                });
            let _ = done_tx.send(result);
        });
        let mut raised: Option<PyErr> = None;
        loop {
            let finished = py.detach(|| match done_rx.lock().expect("one waiter").recv_timeout(WATCH) {
                Ok(r) => Some(r),
                Err(RecvTimeoutError::Timeout) => None,
                Err(RecvTimeoutError::Disconnected) => {
                    Some(Err(anyhow::anyhow!("the worker thread ended without a result")))
                }
            });
            if raised.is_none() {
                raised = relay(py, &rx, progress).err().or_else(|| py.check_signals().err());
                if raised.is_some() {
                    interrupt::request();
                }
            }
            if let Some(result) = finished {
                interrupt::clear();
                return match (result, raised) {
                    (_, Some(e)) => Err(e),
                    (r, None) => r.map_err(to_py),
                };
            }
        }
    })
}

/// Calls `progress` with every update waiting.
fn relay(py: Python<'_>, rx: &Receiver<Value>, progress: Option<&Bound<'_, PyAny>>) -> PyResult<()> {
    loop {
        match rx.try_recv() {
            Ok(v) => {
                if let Some(f) = progress {
                    f.call1((pythonize::pythonize(py, &v)?,))?;
                }
            }
            Err(TryRecvError::Empty | TryRecvError::Disconnected) => return Ok(()),
        }
    }
}
