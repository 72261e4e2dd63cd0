//! `rockdem genesis` from the outside: the example material becomes a specimen file that
//! reads back, with its JSON report; the same seed gives the same bytes for 1 and 2 threads.

#[path = "support/paths.rs"]
mod paths;
use paths::scratch;

use rockdem_lab::specimen::Specimen;
use std::path::Path;
use std::process::Command;

fn genesis(out: &Path, threads: &str) -> std::process::Output {
    let material = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/materials/synthetic-rock.toml");
    Command::new(env!("CARGO_BIN_EXE_rockdem"))
        .args(["genesis", material, "--shape", "rectangle:16mmx16mm", "--seed", "4", "--threads", threads])
        .arg("--out")
        .arg(out)
        .output()
        .expect("rockdem runs")
}

#[test]
fn the_example_material_becomes_a_specimen_file_with_a_report() {
    let dir = scratch("files");
    let (one, two) = (dir.join("one.rds"), dir.join("two.rds"));
    let out = genesis(&one, "1");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let err = String::from_utf8_lossy(&out.stderr);
    // 16 mm across 1 mm grains is coarser than the advised 25.
    assert!(err.contains("warning:") && err.contains("grains across"), "{err}");
    let specimen = Specimen::read(&one).unwrap();
    assert_eq!(specimen.report.seed, 4);
    assert_eq!(specimen.world.particles.len(), specimen.report.particles);
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("one.rds.report.json")).unwrap()).unwrap();
    assert_eq!(report["particles"].as_u64().unwrap() as usize, specimen.report.particles);
    assert!(genesis(&two, "2").status.success());
    assert!(std::fs::read(&one).unwrap() == std::fs::read(&two).unwrap(), "bytes differ for 1 and 2 threads");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_missing_material_file_is_named() {
    let dir = scratch("missing");
    let out = Command::new(env!("CARGO_BIN_EXE_rockdem"))
        .args(["genesis", "no-such.toml", "--shape", "disc:20mm", "--out"])
        .arg(dir.join("x.rds"))
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("no-such.toml") && !err.contains("panicked"), "{err}");
    std::fs::remove_dir_all(dir).unwrap();
}
