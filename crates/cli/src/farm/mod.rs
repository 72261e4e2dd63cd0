//! The task farm of the commands that run many tests (`rockdem calibrate`, `study`, `sweep`):
//! one coordinator hands self-contained tasks ([`task::Task`]) to worker slots as they come
//! free, and alone writes the journal and the outputs of what comes back.
//!
//! Two back ends carry the tasks. [`local::Local`] runs one task per thread of this process
//! (the default, nothing to install). Built with the cargo feature `mpi` and started under
//! `mpirun`, [`mpi::Mpi`] farms them over the ranks: rank 0 coordinates and runs tasks in a
//! thread of its own, every other rank serves tasks on its threads (docs/farm.md). A task
//! carries everything it needs (the material, the machine settings, the shape and the seed)
//! and is deterministic, so the results do not depend on the back end, the rank count, the
//! order tasks finish in, or how often a run was resumed.
//!
//! The scheduling is dynamic list scheduling, longest task first (Graham 1969, "Bounds on
//! multiprocessing timing anomalies"): a slot takes the longest task not yet started the
//! moment it comes free, so the last tasks to finish are short ones. Its makespan is at most
//! 4/3 of the optimum with exact durations; the test with stand-in tasks checks it against
//! the lower bound max(Σ t / N, max t) for thousands of slots.

pub mod local;
#[cfg(feature = "mpi")]
pub mod mpi;
pub mod task;

use anyhow::Context;

/// A task that came back from a slot.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct Finished<R> {
    /// Its index in the task list.
    pub task: usize,
    /// What it gave, or why it failed.
    pub reply: Result<R, String>,
    /// Where it ran: the MPI rank (0 for the local back end) ...
    pub rank: usize,
    /// ... and the host's name.
    pub host: String,
    /// Its wall-clock time where it ran (s).
    pub wall_clock_s: f64,
}

/// What carries tasks to worker slots and their results back.
pub trait Transport {
    /// The tasks it carries.
    type Task;
    /// What a task gives.
    type Reply;
    /// How many tasks can run at once.
    fn slots(&self) -> usize;
    /// Starts task `index` on the free slot `slot`.
    fn start(&mut self, slot: usize, index: usize, task: &Self::Task) -> anyhow::Result<()>;
    /// Waits for a started task to finish; returns its slot and what it gave.
    fn wait(&mut self) -> anyhow::Result<(usize, Finished<Self::Reply>)>;
}

/// Runs the tasks `order` (indices into `tasks`, in the order they are to be started) over
/// the transport's slots, calling `commit` on the coordinator for each as it finishes. If
/// `commit` fails, no other task is started, the running ones are waited for (and committed,
/// so that their work is kept), and the first error is returned.
pub fn drive<T: Transport>(
    transport: &mut T,
    tasks: &[T::Task],
    order: &[usize],
    commit: &mut dyn FnMut(Finished<T::Reply>) -> anyhow::Result<()>,
) -> anyhow::Result<()> {
    let mut free: Vec<usize> = (0..transport.slots()).rev().collect();
    let mut next = 0;
    let mut running = 0;
    let mut failure: Option<anyhow::Error> = None;
    loop {
        while failure.is_none() && next < order.len() {
            let Some(slot) = free.pop() else { break };
            let i = order[next];
            transport.start(slot, i, &tasks[i]).with_context(|| format!("cannot start task {i}"))?;
            next += 1;
            running += 1;
        }
        if running == 0 {
            return failure.map_or(Ok(()), Err);
        }
        let (slot, done) = transport.wait()?;
        running -= 1;
        free.push(slot);
        if let Err(e) = commit(done) {
            failure.get_or_insert(e);
        }
    }
}

/// The back end of this process: MPI when it is rank 0 of several under an MPI launcher (and
/// built with the `mpi` feature), else the threads of this machine.
pub enum Backend {
    /// Threads.
    Local(local::Local),
    /// MPI ranks.
    #[cfg(feature = "mpi")]
    Mpi(mpi::Mpi),
}

impl Backend {
    /// The back end with `threads` per process (default: the cores, shared among the ranks
    /// of a node), test folders written under `out`.
    pub fn new(threads: Option<usize>, out: &std::path::Path) -> anyhow::Result<Backend> {
        #[cfg(feature = "mpi")]
        if let Some(m) = mpi::Mpi::coordinator(threads, out)? {
            return Ok(Backend::Mpi(m));
        }
        Ok(Backend::Local(local::Local::new(crate::pool::thread_count(threads)?, 1, out)?))
    }

    /// What runs the tasks, for the progress line: "2 thread(s)".
    pub fn describe(&self) -> String {
        match self {
            Backend::Local(l) => l.describe(),
            #[cfg(feature = "mpi")]
            Backend::Mpi(m) => m.describe(),
        }
    }
}

impl Transport for Backend {
    type Task = task::Task;
    type Reply = task::Reply;

    fn slots(&self) -> usize {
        match self {
            Backend::Local(l) => l.slots(),
            #[cfg(feature = "mpi")]
            Backend::Mpi(m) => m.slots(),
        }
    }

    fn start(&mut self, slot: usize, index: usize, task: &task::Task) -> anyhow::Result<()> {
        match self {
            Backend::Local(l) => l.start(slot, index, task),
            #[cfg(feature = "mpi")]
            Backend::Mpi(m) => m.start(slot, index, task),
        }
    }

    fn wait(&mut self) -> anyhow::Result<(usize, Finished<task::Reply>)> {
        match self {
            Backend::Local(l) => l.wait(),
            #[cfg(feature = "mpi")]
            Backend::Mpi(m) => m.wait(),
        }
    }
}

/// The indices of tasks of estimated `costs`, longest first (ties in index order).
pub fn longest_first(costs: &[f64]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..costs.len()).collect();
    order.sort_by(|&a, &b| costs[b].total_cmp(&costs[a]));
    order
}

/// This machine's host name, for the record of where a task ran.
pub fn host_name() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|s| s.trim().to_string())
        .ok()
        .filter(|s| !s.is_empty())
        .or_else(|| std::env::var("HOSTNAME").ok())
        .unwrap_or_else(|| "localhost".into())
}

#[cfg(test)]
mod tests;
