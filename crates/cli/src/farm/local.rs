//! The local back end: one task per worker thread of this process. The tasks run on one
//! rayon pool, so a test's own parallel loops use the threads of slots that have come free
//! (the last, long test of a run is not left on one core).

use super::task::{Destination, Executor, Reply, Task};
use super::{Finished, Transport};
use std::path::Path;
use std::sync::Arc;
use std::sync::mpsc::{Receiver, Sender, channel};

/// A finished task and its slot.
type Done = (usize, Finished<Reply>);

/// Tasks on the threads of a pool, test folders written straight into the output folder.
pub struct Local {
    pool: Arc<rayon::ThreadPool>,
    slots: usize,
    executor: Arc<Executor>,
    host: String,
    done: (Sender<Done>, Receiver<Done>),
}

impl Local {
    /// `slots` tasks at a time on `pool`, writing test folders under `out`.
    pub fn new(pool: Arc<rayon::ThreadPool>, slots: usize, out: &Path) -> Local {
        Local {
            pool,
            slots,
            executor: Arc::new(Executor::new(slots, Destination::Folder(out.to_path_buf()))),
            host: super::host_name(),
            done: channel(),
        }
    }
}

impl Transport for Local {
    type Task = Task;
    type Reply = Reply;

    fn slots(&self) -> usize {
        self.slots
    }

    fn start(&mut self, slot: usize, index: usize, task: &Task) -> anyhow::Result<()> {
        let (task, executor, host, tx) =
            (task.clone(), self.executor.clone(), self.host.clone(), self.done.0.clone());
        self.pool.spawn(move || {
            let finished = executor.finish(index, &task, 0, &host);
            // The receiver lives as long as the farm that waits for this task.
            let _ = tx.send((slot, finished));
        });
        Ok(())
    }

    fn wait(&mut self) -> anyhow::Result<(usize, Finished<Reply>)> {
        self.done.1.recv().map_err(|_| anyhow::anyhow!("a task thread stopped without a result"))
    }
}

impl Local {
    /// A finished task if one is waiting, without blocking (the MPI coordinator's own slot).
    pub fn try_wait(&mut self) -> anyhow::Result<Option<(usize, Finished<Reply>)>> {
        match self.done.1.try_recv() {
            Ok(done) => Ok(Some(done)),
            Err(std::sync::mpsc::TryRecvError::Empty) => Ok(None),
            Err(std::sync::mpsc::TryRecvError::Disconnected) => {
                anyhow::bail!("a task thread stopped without a result")
            }
        }
    }

    /// The threads, for the progress line.
    pub fn describe(&self) -> String {
        format!("{} thread(s)", self.slots)
    }
}
