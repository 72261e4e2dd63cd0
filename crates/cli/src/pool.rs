//! The worker threads of a command: `--threads N`, all cores when not given. Results never
//! depend on the count (every sum over threads is ordered), only the speed does. Also the
//! options shared by the commands that run many tests into a journal.

use anyhow::{Context, bail};
use rockdem_lab::json_lines::JsonLines;
use serde::Serialize;
use serde::de::DeserializeOwned;

/// The pool of `threads` workers (default: all cores) and its size.
pub fn pool(threads: Option<usize>) -> anyhow::Result<(usize, rayon::ThreadPool)> {
    let n = threads.unwrap_or_else(rayon::current_num_threads);
    if n == 0 {
        bail!("--threads 0: expected at least 1 thread");
    }
    let pool = rayon::ThreadPoolBuilder::new().num_threads(n).build().context("starting the thread pool")?;
    Ok((n, pool))
}

/// The options of a command that runs many tests and journals each in its output folder
/// (`rockdem calibrate`, `rockdem study`).
#[derive(clap::Args, Debug, Clone)]
pub struct ManyRuns {
    /// Output folder: the journal, the results, summary.json and report.html.
    #[arg(long)]
    pub out: std::path::PathBuf,
    /// Continue from the journal in the output folder: finished tests are not run again, and
    /// the results are those an uninterrupted run would have given.
    #[arg(long)]
    pub resume: bool,
    /// Worker threads (default: all cores). The results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// No line per evaluation or finished test.
    #[arg(long)]
    pub quiet: bool,
}

/// The journal's file name in the output folder of a [`ManyRuns`] command.
pub const JOURNAL: &str = "journal.jsonl";

impl ManyRuns {
    /// The journal in the output folder: read back with `--resume`, new without it. A
    /// resume without a journal and a new run over one are refused; `what` names the
    /// command's journal in the message ("calibration").
    pub fn journal<E: Serialize + DeserializeOwned>(&self, what: &str) -> anyhow::Result<JsonLines<E>> {
        let path = self.out.join(JOURNAL);
        match (self.resume, path.is_file()) {
            (true, true) => Ok(JsonLines::open(&path)?),
            (true, false) => {
                bail!("{}: no journal to resume (run without --resume to start)", path.display())
            }
            (false, true) => bail!(
                "{}: a {what} journal is already there; pass --resume to continue it, or choose another --out",
                path.display()
            ),
            (false, false) => Ok(JsonLines::create(&path)),
        }
    }
}
