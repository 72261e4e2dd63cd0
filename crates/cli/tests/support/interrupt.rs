//! Killing a many-test command part way, as a batch scheduler would, for the resume tests of
//! `rockdem study` and `rockdem sweep`. Each test binary uses some of them.

use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::Duration;

/// A pseudo-random whole number in 1..=n from the clock, so that runs kill at varied points.
#[allow(dead_code)]
pub fn clock_random(n: usize) -> usize {
    1 + (std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).unwrap().subsec_nanos() as usize
        % n)
}

/// The tests journalled as done in `journal`, in order (their `job` keys).
#[allow(dead_code)]
pub fn done(journal: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(journal).unwrap_or_default();
    text.lines()
        .filter_map(|l| {
            let v: serde_json::Value = serde_json::from_str(l).ok()?;
            v["Done"]["job"].as_str().map(str::to_string)
        })
        .collect()
}

/// Starts `command` quietly and stops it once `journal` holds `wanted` finished tests: with
/// SIGKILL, or with `term` SIGTERM (as a scheduler ends a job; mpirun passes it to its
/// ranks). Returns how many tests were journalled when it had stopped.
#[allow(dead_code)]
pub fn stop_after(command: &mut Command, journal: &Path, wanted: usize, term: bool) -> usize {
    let mut child: Child = command.stdout(Stdio::null()).stderr(Stdio::null()).spawn().unwrap();
    while done(journal).len() < wanted {
        assert!(child.try_wait().unwrap().is_none(), "the run ended before it could be stopped");
        std::thread::sleep(Duration::from_millis(20));
    }
    if term {
        Command::new("kill").args(["-TERM", &child.id().to_string()]).status().unwrap();
    } else {
        child.kill().unwrap();
    }
    child.wait().unwrap();
    done(journal).len()
}
