//! The MPI back end (cargo feature `mpi`, rsmpi): `mpirun -n N rockdem <command> …` farms the
//! command's tests over N ranks. Every rank runs the same command line; rank 0 runs the
//! command itself (reading the inputs, owning the journal and every output) and one task at a
//! time in a thread of its own, while ranks 1…N−1 only serve tasks: receive one, run it on
//! their threads, send back what it gave, including the files of a test's folder, so that no
//! file system needs to be shared. Only rank 0's main thread and the serving ranks' main
//! threads call MPI (`MPI_THREAD_FUNNELED`).

use super::local::Local;
use super::task::{Destination, Executor, Reply, Task, unbundle};
use super::{Finished, Transport};
use anyhow::Context;
use mpi::point_to_point::Destination as _;
use mpi::topology::{Rank, SimpleCommunicator};
use mpi::traits::*;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// A task for a serving rank: postcard of `(index, Task)`.
const TASK: i32 = 1;
/// A finished task from a serving rank: postcard of `Finished<Reply>`.
const REPLY: i32 = 2;
/// No more tasks: the serving rank returns.
const STOP: i32 = 3;
/// How long the coordinator sleeps between looks for a finished task: nothing next to a
/// test's seconds, and no busy core.
const POLL: Duration = Duration::from_millis(2);

/// Whether this process was started by an MPI launcher: the variables Open MPI's mpirun,
/// MPICH's Hydra and PMIx-based launchers (SLURM's srun among them) set in every rank. Outside
/// one, MPI is not initialised and the local back end is used.
pub fn launched() -> bool {
    ["OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMI_RANK", "PMIX_RANK"]
        .iter()
        .any(|v| std::env::var_os(v).is_some())
}

/// Initialises MPI (once, before any thread is started); the universe finalises it when
/// dropped.
pub fn initialize() -> anyhow::Result<mpi::environment::Universe> {
    let (universe, _) = mpi::initialize_with_threading(mpi::Threading::Funneled)
        .context("MPI could not be initialised (was it already?)")?;
    Ok(universe)
}

/// This rank's number.
pub fn rank() -> usize {
    SimpleCommunicator::world().rank() as usize
}

/// The threads of a rank without `--threads`: the node's cores shared among its ranks.
fn default_threads(world: &SimpleCommunicator) -> usize {
    let on_node = world.split_shared(0).size().max(1) as usize;
    (rayon::current_num_threads() / on_node).max(1)
}

fn pool(threads: Option<usize>, world: &SimpleCommunicator) -> anyhow::Result<(usize, rayon::ThreadPool)> {
    crate::pool::pool(Some(threads.unwrap_or_else(|| default_threads(world))))
}

fn host() -> String {
    mpi::environment::processor_name().unwrap_or_else(|_| super::host_name())
}

/// The serving loop of ranks 1…N−1, until rank 0 says stop.
pub fn serve(threads: Option<usize>) -> anyhow::Result<()> {
    let world = SimpleCommunicator::world();
    let rank = world.rank() as usize;
    let (_, pool) = pool(threads, &world)?;
    let executor = Executor::new(1, Destination::Reply);
    let host = host();
    let root = world.process_at_rank(0);
    loop {
        let (message, status) = root.matched_probe();
        let (bytes, _) = (message, status).matched_receive_vec::<u8>();
        if status.tag() != TASK {
            return Ok(());
        }
        let (index, task): (usize, Task) = postcard::from_bytes(&bytes)
            .with_context(|| format!("rank {rank}: a task that cannot be read"))?;
        let finished = pool.install(|| executor.finish(index, &task, rank, &host));
        root.send_with_tag(&postcard::to_stdvec(&finished)?[..], REPLY);
    }
}

/// Ends the whole job after an error on this rank, which is printed first: other ranks may be
/// waiting on this one (a serving rank for its next task, rank 0 for a reply), so a plain
/// exit could leave the job hanging until the scheduler's time limit.
pub fn abort(error: &anyhow::Error) -> ! {
    let world = SimpleCommunicator::world();
    eprintln!("Error (rank {}): {error:?}", world.rank());
    world.abort(1)
}

/// Tells every serving rank to return (rank 0, once its command has ended well).
pub fn stop_serving() {
    let world = SimpleCommunicator::world();
    if world.rank() != 0 {
        return;
    }
    for r in 1..world.size() {
        world.process_at_rank(r).send_with_tag(&[0u8][..], STOP);
    }
}

/// Rank 0's transport: slot 0 is its own task thread, slot r the serving rank r.
pub struct Mpi {
    world: SimpleCommunicator,
    local: Local,
    threads: usize,
    out: PathBuf,
    /// The folders of the test tasks running on serving ranks.
    folders: HashMap<usize, PathBuf>,
}

impl Mpi {
    /// The coordinator's transport when this process is rank 0 of more than one; `None`
    /// outside MPI or on one rank (then the local back end does the same work).
    pub fn coordinator(threads: Option<usize>, out: &Path) -> anyhow::Result<Option<Mpi>> {
        if !launched() {
            return Ok(None);
        }
        let world = SimpleCommunicator::world();
        if world.size() < 2 {
            return Ok(None);
        }
        let threads = threads.unwrap_or_else(|| default_threads(&world));
        let local = Local::new(1, threads, out)?;
        Ok(Some(Mpi { world, local, threads, out: out.to_path_buf(), folders: HashMap::new() }))
    }

    /// The ranks and the threads of each, for the progress line.
    pub fn describe(&self) -> String {
        format!("{} MPI ranks × {} thread(s) on rank 0", self.world.size(), self.threads)
    }
}

impl Transport for Mpi {
    type Task = Task;
    type Reply = Reply;

    fn slots(&self) -> usize {
        self.world.size() as usize
    }

    fn start(&mut self, slot: usize, index: usize, task: &Task) -> anyhow::Result<()> {
        if slot == 0 {
            return self.local.start(0, index, task);
        }
        if let Task::Test(t) = task {
            self.folders.insert(index, t.dir.clone());
        }
        let bytes = postcard::to_stdvec(&(index, task))?;
        self.world.process_at_rank(slot as Rank).send_with_tag(&bytes[..], TASK);
        Ok(())
    }

    fn wait(&mut self) -> anyhow::Result<(usize, Finished<Reply>)> {
        loop {
            if let Some(done) = self.local.try_wait()? {
                return Ok(done);
            }
            if let Some(probed) = self.world.any_process().immediate_matched_probe_with_tag(REPLY) {
                let (bytes, status) = probed.matched_receive_vec::<u8>();
                let slot = status.source_rank() as usize;
                let mut finished: Finished<Reply> = postcard::from_bytes(&bytes)
                    .with_context(|| format!("a reply from rank {slot} that cannot be read"))?;
                if let (Some(dir), Ok(Reply::Test(t))) =
                    (self.folders.remove(&finished.task), &mut finished.reply)
                {
                    unbundle(&self.out.join(dir), &t.files)?;
                    t.files.clear();
                }
                return Ok((slot, finished));
            }
            std::thread::sleep(POLL);
        }
    }
}
