//! Paths shared by the CLI's end-to-end tests. Each test binary uses some of them.

use std::path::{Path, PathBuf};

/// The repository's examples folder.
#[allow(dead_code)]
pub fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples")
}

/// A fresh, empty folder for one test, named for the test binary and `name` under Cargo's
/// scratch folder for integration tests (`target/tmp`). Not under the system's temporary
/// folder: a folder per process there was never removed, and the suite left about a gigabyte
/// behind on every run. Here the next run replaces it, and a failed test's files stay to be
/// read.
#[allow(dead_code)]
pub fn scratch(name: &str) -> PathBuf {
    let binary = module_path!().split("::").next().unwrap_or("tests");
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(binary).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Every file under `dir`, recursively.
#[allow(dead_code)]
pub fn files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() { out.extend(files(&p)) } else { out.push(p) }
    }
    out
}

/// Fails if an atomic write left a temporary file anywhere under `dir`.
#[allow(dead_code)]
pub fn assert_no_temporaries(dir: &Path) {
    let leftovers: Vec<_> = files(dir).into_iter().filter(|p| p.to_string_lossy().contains(".tmp")).collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
}
