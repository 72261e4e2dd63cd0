//! The farm's tasks: self-contained data (the material, the shape, the seed, the machine
//! settings), so that any process can run any of them with no file of the coordinator's, and
//! the code that runs them, the same in every back end.

use super::Finished;
use anyhow::Context;
use rockdem_io::machine::Machine;
use rockdem_io::outputs;
use rockdem_lab::atomic::write_atomic;
use rockdem_lab::calibration::target::TestId;
use rockdem_lab::calibration::virtual_lab::{TestResult, VirtualLab};
use rockdem_lab::genesis::genesis;
use rockdem_lab::material::Material;
use rockdem_lab::shape::Shape;
use rockdem_lab::specimen::Specimen;
use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, OnceLock};
use std::time::Instant;

/// One test to run.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Task {
    /// A test whose folder is written as `rockdem run` writes it (study, sweep).
    Test(Box<TestTask>),
    /// A test of a calibration evaluation, which gives its strength and elastic constants.
    Calibration(Box<CalibrationTask>),
}

/// A test written into its own output folder.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TestTask {
    /// The material of the specimen.
    pub material: Material,
    /// Its shape.
    pub shape: Shape,
    /// Its seed.
    pub seed: u64,
    /// The machine and its settings.
    pub machine: Machine,
    /// The folder, relative to the command's output folder.
    pub dir: PathBuf,
    /// The files copied into the folder's `inputs/`: (name, bytes).
    pub inputs: Vec<(String, Vec<u8>)>,
}

/// A test of a calibration.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CalibrationTask {
    /// The material at the evaluation's parameters.
    pub material: Material,
    /// The calibration's specimens and machines.
    pub lab: VirtualLab,
    /// Which test.
    pub test: TestId,
    /// The specimen seed.
    pub seed: u64,
}

/// What a task gave.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Reply {
    /// A test's folder was written.
    Test(TestReply),
    /// A calibration test's result.
    Calibration(TestResult),
}

/// A written test: a few numbers for the progress line, and the folder's files when it was
/// written by another process.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TestReply {
    /// Peak strength (Pa).
    pub peak_pa: f64,
    /// Bond breaks.
    pub cracks: usize,
    /// The folder's files (path relative to it with `/`, bytes), for the coordinator to
    /// write; empty when the test wrote its folder in place.
    pub files: Vec<(String, Vec<u8>)>,
}

/// Where a test's folder goes.
#[derive(Clone, Debug)]
pub enum Destination {
    /// Into the output folder itself (the coordinator's process).
    Folder(PathBuf),
    /// Into a temporary folder whose files travel back in the reply (another process).
    Reply,
}

/// Specimens kept per process, so that the tests of one material, shape and seed make it
/// once (genesis takes ~10 s of a test's minutes). About 7 MB each at the examples' sizes.
const SPECIMENS_KEPT_PER_SLOT: usize = 4;

/// A specimen made once, or why it could not be, shared by the tasks that need it.
type Made = Arc<OnceLock<Result<Specimen, String>>>;

/// What runs tasks in one process: its recently made specimens and where test folders go.
pub struct Executor {
    specimens: Mutex<VecDeque<(Vec<u8>, Made)>>,
    capacity: usize,
    destination: Destination,
}

impl Executor {
    /// An executor for `slots` tasks at a time, writing test folders to `destination`.
    pub fn new(slots: usize, destination: Destination) -> Executor {
        Executor {
            specimens: Mutex::new(VecDeque::new()),
            capacity: SPECIMENS_KEPT_PER_SLOT * slots.max(1),
            destination,
        }
    }

    /// Runs `task` number `index` and times it.
    pub fn finish(&self, index: usize, task: &Task, rank: usize, host: &str) -> Finished<Reply> {
        let started = Instant::now();
        // A panic is a bug, but it should cost one task, not the other tasks' work.
        let reply = match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| self.run(task))) {
            Ok(r) => r.map_err(|e| format!("{e:#}")),
            Err(_) => Err("the task panicked (a bug: please report it with its inputs)".to_string()),
        };
        Finished {
            task: index,
            reply,
            rank,
            host: host.to_string(),
            wall_clock_s: started.elapsed().as_secs_f64(),
        }
    }

    fn run(&self, task: &Task) -> anyhow::Result<Reply> {
        match task {
            Task::Test(t) => self.test(t).map(Reply::Test),
            Task::Calibration(c) => {
                let specimen = self.specimen(&c.material, c.lab.shape(c.test), c.seed)?;
                Ok(Reply::Calibration(c.lab.test(c.test, specimen)?))
            }
        }
    }

    fn test(&self, t: &TestTask) -> anyhow::Result<TestReply> {
        let specimen = self.specimen(&t.material, t.shape, t.seed)?;
        let report = specimen.report.clone();
        let outcome = t.machine.run(specimen, &mut |_| {})?;
        let (dir, staged) = match &self.destination {
            Destination::Folder(out) => (out.join(&t.dir), false),
            Destination::Reply => (staging_dir(), true),
        };
        let written = (|| {
            std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
            let path = dir.join("genesis-report.json");
            write_atomic(&path, &serde_json::to_vec_pretty(&report)?)
                .with_context(|| format!("cannot write {}", path.display()))?;
            outputs::write(&dir, &outcome)?;
            outputs::write_input_bytes(&dir, &t.inputs)?;
            if staged { bundle(&dir) } else { Ok(Vec::new()) }
        })();
        if staged {
            // A temporary folder: nothing more to do if it cannot be removed.
            let _ = std::fs::remove_dir_all(&dir);
        }
        Ok(TestReply {
            peak_pa: outcome.summary.peak_strength_pa,
            cracks: outcome.summary.cracks.total,
            files: written?,
        })
    }

    /// The specimen of `material` in `shape` at `seed`, made once while it is kept.
    fn specimen(&self, material: &Material, shape: Shape, seed: u64) -> anyhow::Result<Specimen> {
        let key = postcard::to_stdvec(&(material, shape, seed))?;
        let cell = {
            let mut kept = self.specimens.lock().map_err(|_| anyhow::anyhow!("a task thread panicked"))?;
            let cell = match kept.iter().position(|(k, _)| *k == key) {
                Some(i) => kept.remove(i).expect("found above").1,
                None => Arc::new(OnceLock::new()),
            };
            kept.push_back((key, cell.clone()));
            while kept.len() > self.capacity {
                kept.pop_front();
            }
            cell
        };
        let made = cell.get_or_init(|| {
            genesis(material, shape, seed)
                .map_err(|e| format!("genesis of {} for seed {seed} failed: {e}", material.name))
        });
        made.clone().map_err(|e| anyhow::anyhow!(e))
    }
}

/// A new temporary folder for a test written by another process than the coordinator.
fn staging_dir() -> PathBuf {
    static N: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let n = N.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    std::env::temp_dir().join(format!("rockdem-task-{}-{n}", std::process::id()))
}

/// Every file under `dir` (path relative to it with `/`, bytes), in path order.
fn bundle(dir: &Path) -> anyhow::Result<Vec<(String, Vec<u8>)>> {
    let mut files = Vec::new();
    let mut folders = vec![dir.to_path_buf()];
    while let Some(folder) = folders.pop() {
        for entry in
            std::fs::read_dir(&folder).with_context(|| format!("cannot list {}", folder.display()))?
        {
            let path = entry?.path();
            if path.is_dir() {
                folders.push(path);
            } else {
                let rel = path.strip_prefix(dir)?.components();
                let name = rel.map(|c| c.as_os_str().to_string_lossy()).collect::<Vec<_>>().join("/");
                files.push((
                    name,
                    std::fs::read(&path).with_context(|| format!("cannot read {}", path.display()))?,
                ));
            }
        }
    }
    files.sort_by(|a, b| a.0.cmp(&b.0));
    Ok(files)
}

/// Writes the files of a reply into `dir`, each atomically.
pub fn unbundle(dir: &Path, files: &[(String, Vec<u8>)]) -> anyhow::Result<()> {
    for (name, bytes) in files {
        let path = dir.join(name);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).with_context(|| format!("cannot create {}", parent.display()))?;
        }
        write_atomic(&path, bytes).with_context(|| format!("cannot write {}", path.display()))?;
    }
    Ok(())
}
