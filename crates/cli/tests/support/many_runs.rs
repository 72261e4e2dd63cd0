//! Running the many-test commands (`rockdem study`, `rockdem sweep`) from the end-to-end
//! tests, and comparing their outputs. Each test binary uses some of them.

use std::path::Path;
use std::process::{Command, Output};

/// `rockdem <command> <file> --out <out> <args>`.
#[allow(dead_code)]
pub fn many_runs(command: &str, file: &Path, out: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rockdem"))
        .arg(command)
        .arg(file)
        .arg("--out")
        .arg(out)
        .args(args)
        .output()
        .expect("rockdem runs")
}

/// Fails unless the files `names` are byte-identical in `a` and `b`.
#[allow(dead_code)]
pub fn same_files(a: &Path, b: &Path, names: &[&str]) {
    for name in names {
        let (x, y) = (std::fs::read(a.join(name)).unwrap(), std::fs::read(b.join(name)).unwrap());
        assert!(x == y, "{name} differs between {} and {}", a.display(), b.display());
    }
}

/// A JSON file.
#[allow(dead_code)]
pub fn json(path: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap()
}
