//! A journal of a command that runs many tests: one JSON object per line, rewritten
//! atomically after each entry, so a killed run loses no completed entry and a resumed one
//! replays the file. The calibration's journal and the study's are both this file, each with
//! its own entry type.

use crate::atomic::write_atomic;
use serde::Serialize;
use serde::de::DeserializeOwned;
use std::path::{Path, PathBuf};

/// Errors of a journal file.
#[derive(Debug, thiserror::Error)]
pub enum JournalError {
    /// The file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The journal.
        path: PathBuf,
        /// What went wrong.
        source: std::io::Error,
    },
    /// A line is not a journal entry.
    #[error("{path}: line {line}: not a journal entry ({why})")]
    Malformed {
        /// The journal.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// The parser's message.
        why: String,
    },
}

/// The journal on disk and in memory.
#[derive(Debug)]
pub struct JsonLines<E> {
    path: PathBuf,
    entries: Vec<E>,
    text: String,
}

impl<E: Serialize + DeserializeOwned> JsonLines<E> {
    /// A new, empty journal at `path` (the file is written with the first entry).
    pub fn create(path: &Path) -> Self {
        JsonLines { path: path.to_path_buf(), entries: Vec::new(), text: String::new() }
    }

    /// Reads the journal at `path`. A last line cut short by a kill (no newline) is dropped:
    /// atomic writes make that impossible for our own files, but a copied file may have one.
    pub fn open(path: &Path) -> Result<Self, JournalError> {
        let io = |source| JournalError::Io { path: path.to_path_buf(), source };
        let raw = std::fs::read_to_string(path).map_err(io)?;
        let mut journal = JsonLines::create(path);
        for (k, line) in raw.split_inclusive('\n').enumerate() {
            if !line.ends_with('\n') {
                break;
            }
            if line.trim().is_empty() {
                continue;
            }
            let entry: E = serde_json::from_str(line).map_err(|e| JournalError::Malformed {
                path: path.to_path_buf(),
                line: k + 1,
                why: e.to_string(),
            })?;
            journal.entries.push(entry);
            journal.text.push_str(line);
        }
        Ok(journal)
    }

    /// Its entries, in order.
    pub fn entries(&self) -> &[E] {
        &self.entries
    }

    /// Appends `entry` and rewrites the file atomically.
    pub fn append(&mut self, entry: E) -> Result<(), JournalError> {
        let line = serde_json::to_string(&entry).expect("journal entries serialise");
        self.text.push_str(&line);
        self.text.push('\n');
        self.entries.push(entry);
        write_atomic(&self.path, self.text.as_bytes())
            .map_err(|source| JournalError::Io { path: self.path.clone(), source })
    }
}
