//! The worker threads of a command: `--threads N`, all cores when not given. Results never
//! depend on the count (every sum over threads is ordered), only the speed does. Also the
//! options shared by the commands that run many tests into a journal.

use anyhow::{Context, bail};
use rockdem_lab::json_lines::JsonLines;
use serde::Serialize;
use serde::de::DeserializeOwned;
use std::path::PathBuf;

/// The number of workers `--threads` asks for (default: all cores).
pub fn thread_count(threads: Option<usize>) -> anyhow::Result<usize> {
    match threads.unwrap_or_else(rayon::current_num_threads) {
        0 => bail!("--threads 0: expected at least 1 thread"),
        n => Ok(n),
    }
}

/// The pool of `threads` workers (default: all cores) and its size.
pub fn pool(threads: Option<usize>) -> anyhow::Result<(usize, rayon::ThreadPool)> {
    let n = thread_count(threads)?;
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

/// A journal entry type whose first line is a fingerprint of the command's input files, so
/// that a run whose files changed is not resumed into the old files' results.
pub trait Stamped: Serialize + DeserializeOwned {
    /// The first line, holding `fingerprint`.
    fn stamp(fingerprint: String) -> Self;
    /// The fingerprint, if this is the first line.
    fn fingerprint(&self) -> Option<&str>;
}

impl ManyRuns {
    /// [`ManyRuns::journal`], started with `fingerprint` or, resumed, checked against it.
    pub fn stamped_journal<E: Stamped>(&self, what: &str, fingerprint: &str) -> anyhow::Result<JsonLines<E>> {
        let mut journal: JsonLines<E> = self.journal(what)?;
        let path = self.out.join(JOURNAL);
        match journal.entries().first().map(E::fingerprint) {
            None if !self.resume => journal.append(E::stamp(fingerprint.into()))?,
            Some(Some(f)) if f != fingerprint => bail!(
                "{}: the {what}'s files have changed since this journal was started (fingerprint {f}, now \
                 {fingerprint}): its results are not those of the files now; choose another --out",
                path.display()
            ),
            Some(Some(_)) => {}
            _ => bail!("{}: the journal does not start with the {what}'s fingerprint", path.display()),
        }
        Ok(journal)
    }
}

/// A CRC-32 over the names and bytes of every input file, in hex.
pub fn fingerprint(files: &[(String, PathBuf)]) -> anyhow::Result<String> {
    let mut h = crc32fast::Hasher::new();
    for (name, path) in files {
        let bytes = std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
        h.update(name.as_bytes());
        h.update(&(bytes.len() as u64).to_le_bytes());
        h.update(&bytes);
    }
    Ok(format!("{:08x}", h.finalize()))
}
