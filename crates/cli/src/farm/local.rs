//! The local back end: one task per slot of this process, each slot with its own rayon pool.
//! Own pools, because tests sharing one pool wait on each other: a test's parallel loop joins
//! work that the other slot's thread may have stolen in the middle of its own test (measured
//! on the farm benchmark, BENCHMARKS.md: two tests on one shared 2-thread pool took 46–62 s,
//! on two 1-thread pools as long as on two MPI ranks).

use super::task::{Destination, Executor, Reply, Task};
use super::{Finished, Transport};
use std::path::Path;
use std::sync::Arc;
use std::sync::mpsc::{Receiver, Sender, channel};

/// A finished task and its slot.
type Done = (usize, Finished<Reply>);

/// Tasks on the threads of a pool, test folders written straight into the output folder.
pub struct Local {
    pools: Vec<rayon::ThreadPool>,
    executor: Arc<Executor>,
    host: String,
    done: (Sender<Done>, Receiver<Done>),
}

impl Local {
    /// `slots` tasks at a time, each on `threads` threads of its own, writing test folders
    /// under `out`.
    pub fn new(slots: usize, threads: usize, out: &Path) -> anyhow::Result<Local> {
        let pools = (0..slots)
            .map(|_| crate::pool::pool(Some(threads)).map(|(_, p)| p))
            .collect::<anyhow::Result<Vec<_>>>()?;
        Ok(Local {
            pools,
            executor: Arc::new(Executor::new(slots, Destination::Folder(out.to_path_buf()))),
            host: super::host_name(),
            done: channel(),
        })
    }
}

impl Transport for Local {
    type Task = Task;
    type Reply = Reply;

    fn slots(&self) -> usize {
        self.pools.len()
    }

    fn start(&mut self, slot: usize, index: usize, task: &Task) -> anyhow::Result<()> {
        let (task, executor, host, tx) =
            (task.clone(), self.executor.clone(), self.host.clone(), self.done.0.clone());
        self.pools[slot].spawn(move || {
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
        format!("{} thread(s)", self.pools.len())
    }
}
