//! Tiny tests of the example material, run through the binary by the end-to-end tests of
//! `rockdem run` and `rockdem plot`. Each test binary uses some of them.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Writes the test file `<name>.toml` (the example material and `body`) into `dir`, runs it on
/// 2 threads into `dir/<name>`, and returns the output folder and what `rockdem run` printed.
#[allow(dead_code)]
pub fn run_tiny(dir: &Path, name: &str, body: &str) -> (PathBuf, Output) {
    run_tiny_with(dir, name, body, &[])
}

/// [`run_tiny`] with more arguments to `rockdem run`.
#[allow(dead_code)]
pub fn run_tiny_with(dir: &Path, name: &str, body: &str, args: &[&str]) -> (PathBuf, Output) {
    let material = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/materials/synthetic-rock.toml");
    let test = format!("material = \"{}\"\n{body}", material.display().to_string().replace('\\', "/"));
    let file = dir.join(format!("{name}.toml"));
    std::fs::write(&file, test).unwrap();
    let out_dir = dir.join(name);
    let out = Command::new(env!("CARGO_BIN_EXE_rockdem"))
        .arg("run")
        .arg(&file)
        .arg("--out")
        .arg(&out_dir)
        .args(["--quiet", "--threads", "2"])
        .args(args)
        .output()
        .expect("rockdem runs");
    (out_dir, out)
}

/// A 20 × 10 mm block sheared 0.1 mm at 0.51 MPa, into `dir/out`.
#[allow(dead_code)]
pub fn run_tiny_shear(dir: &Path) -> (PathBuf, Output) {
    run_tiny(
        dir,
        "out",
        "test = \"direct_shear\"\nshape = \"shear-block:20mmx10mm\"\nseed = 3\n\
         [loading]\nnormal_stress = \"0.51 MPa\"\nmax_shear_displacement = \"0.1 mm\"\nramp_steps = 200\n\
         seating_ratio = 1e-3\nseating_max_steps = 3000\n[record]\nevery = 20\n",
    )
}

/// The tiny UCS: a 10 × 20 mm specimen loaded to 80 % of its peak after it.
const TINY_UCS: &str = "test = \"ucs\"\nshape = \"rectangle:10mmx20mm\"\nseed = 3\n[loading]\nstrain_rate = \"2 /s\"\n\
     [record]\nevery = 20\n";

/// The tiny UCS test file's body.
#[allow(dead_code)]
pub const TINY_UCS_BODY: &str = TINY_UCS;

/// The tiny UCS into `dir/ucs`.
#[allow(dead_code)]
pub fn run_tiny_ucs(dir: &Path) -> (PathBuf, Output) {
    run_tiny(dir, "ucs", TINY_UCS)
}

/// The tiny UCS in the acoustic-emission mode (default `[ae]`), into `dir/ucs-ae`.
#[allow(dead_code)]
pub fn run_tiny_ucs_ae(dir: &Path) -> (PathBuf, Output) {
    run_tiny(dir, "ucs-ae", &format!("{TINY_UCS}[ae]\n"))
}
