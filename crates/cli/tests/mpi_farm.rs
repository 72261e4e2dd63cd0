//! The MPI back end of the task farm (cargo feature `mpi`): the tiny sweep, the tiny study and
//! the tiny calibration give the same bytes under `mpirun -n 3 --oversubscribe` as on the
//! local threads, and a sweep stopped under MPI as a scheduler stops a job resumes, under
//! another rank count, to the same outputs without rerunning a finished test. Needs `mpirun`
//! on the PATH (Open MPI or MPICH; `.ci/run` installs Open MPI).
#![cfg(feature = "mpi")]

#[path = "support/paths.rs"]
mod paths;
use paths::{assert_no_temporaries, examples, scratch};
#[path = "support/interrupt.rs"]
mod interrupt;
use interrupt::{clock_random, done, stop_after};
#[path = "support/many_runs.rs"]
mod many_runs;
use many_runs::same_files as same;
#[path = "support/tiny_study.rs"]
mod tiny_study;
use tiny_study::tiny_study;
#[path = "support/tiny_calibration.rs"]
mod tiny_calibration;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// `rockdem <args>` on the local threads.
fn local(args: &[&str], out: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rockdem")).args(args).arg("--out").arg(out).output().unwrap()
}

/// `mpirun -n <ranks> --oversubscribe rockdem <args>`, one thread per rank; as root, Open MPI
/// must be told that it may run.
fn mpirun(ranks: usize, args: &[&str], out: &Path) -> Command {
    let mut c = Command::new("mpirun");
    c.env("OMPI_ALLOW_RUN_AS_ROOT", "1")
        .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
        .args(["-n", &ranks.to_string(), "--oversubscribe", env!("CARGO_BIN_EXE_rockdem")])
        .args(args)
        .arg("--out")
        .arg(out)
        .args(["--threads", "1"]);
    c
}

fn ok(what: &str, out: &Output) {
    assert!(out.status.success(), "{what} failed:\n{}", String::from_utf8_lossy(&out.stderr));
}

/// The ranks `timings.csv` says the tests ran on.
fn ranks(dir: &Path) -> Vec<usize> {
    let mut r = csv::Reader::from_path(dir.join("timings.csv")).unwrap();
    let col = r.headers().unwrap().iter().position(|h| h == "rank").unwrap();
    let mut ranks: Vec<usize> = r.records().map(|x| x.unwrap()[col].parse().unwrap()).collect();
    ranks.sort();
    ranks.dedup();
    ranks
}

const SWEEP_STABLE: [&str; 4] = ["results.csv", "points.csv", "summary.json", "report.html"];

#[test]
fn the_tiny_sweep_gives_the_same_bytes_over_three_ranks_as_on_local_threads() {
    let dir = scratch("sweep");
    let file = examples().join("sweep-tiny/sweep.toml");
    let f = file.to_str().unwrap();
    ok("local sweep", &local(&["sweep", f, "--quiet", "--threads", "2"], &dir.join("local")));
    ok("mpirun sweep", &mpirun(3, &["sweep", f, "--quiet"], &dir.join("mpi")).output().unwrap());
    same(&dir.join("local"), &dir.join("mpi"), &SWEEP_STABLE);
    // Every test's folder too, but for the wall-clock times in its summary and report.
    for point in 0..4 {
        for seed in 1..=2 {
            let d = format!("point_{point}/seed_{seed}");
            same(
                &dir.join("local").join(&d),
                &dir.join("mpi").join(&d),
                &["history.csv", "cracks.csv", "final.rds"],
            );
        }
    }
    assert_eq!(ranks(&dir.join("mpi")), vec![0, 1, 2], "every rank ran tests");
    assert_no_temporaries(&dir.join("mpi"));
}

/// The tiny sweep on a block of twice the size sheared at a third of the speed, so that each
/// test takes a second or two. mpirun takes about a second to end its ranks on a SIGTERM:
/// on a fast machine the tiny sweep's tests take less, and the whole sweep had finished
/// before the stop took effect.
fn slow_tiny_sweep(dir: &Path) -> PathBuf {
    let tiny = examples().join("sweep-tiny");
    let material = tiny.join("../materials/synthetic-rock.toml").display().to_string().replace('\\', "/");
    let mut slow = std::fs::read_to_string(tiny.join("shear.toml")).unwrap();
    let edits = [
        ("\"../materials/synthetic-rock.toml\"", format!("{material:?}")),
        ("\"shear-block:20mmx10mm\"", "\"shear-block:40mmx20mm\"".to_string()),
        ("[loading]\n", "[loading]\nshear_velocity = \"0.02 m/s\"\n".to_string()),
    ];
    for (from, to) in &edits {
        assert!(slow.contains(from), "the tiny test has no {from}");
        slow = slow.replacen(from, to, 1);
    }
    std::fs::write(dir.join("shear.toml"), slow).unwrap();
    std::fs::copy(tiny.join("sweep.toml"), dir.join("sweep.toml")).unwrap();
    dir.join("sweep.toml")
}

#[test]
fn a_sweep_stopped_under_mpi_resumes_under_another_rank_count_without_rerunning_a_finished_test() {
    let dir = scratch("resume");
    let file = slow_tiny_sweep(&dir);
    let f = file.to_str().unwrap();
    let whole = dir.join("whole");
    ok("local sweep", &local(&["sweep", f, "--quiet", "--threads", "2"], &whole));
    let cut = dir.join("cut");
    let journal = cut.join("journal.jsonl");
    let before = stop_after(&mut mpirun(2, &["sweep", f, "--quiet"], &cut), &journal, clock_random(4), true);
    assert!(before < 8, "stopped before the end");
    let finished = done(&journal);
    let stamp = |d: &str| std::fs::metadata(cut.join(d).join("summary.json")).and_then(|m| m.modified()).ok();
    let stamps: Vec<_> = finished.iter().map(|d| stamp(d)).collect();
    let resumed = mpirun(3, &["sweep", f, "--resume"], &cut).output().unwrap();
    ok("resumed sweep", &resumed);
    let ran = String::from_utf8_lossy(&resumed.stderr).matches("] point_").count();
    assert_eq!(ran, 8 - before, "the resumed sweep ran only the unfinished tests");
    for (d, s) in finished.iter().zip(stamps) {
        assert_eq!(stamp(d), s, "{d} was run again");
    }
    same(&whole, &cut, &SWEEP_STABLE);
}

#[test]
fn the_tiny_study_and_calibration_give_the_same_outputs_over_three_ranks() {
    let dir = scratch("study");
    let file = tiny_study(&dir, "");
    let f = file.to_str().unwrap();
    ok("local study", &local(&["study", f, "--quiet", "--threads", "2"], &dir.join("local")));
    ok("mpirun study", &mpirun(3, &["study", f, "--quiet"], &dir.join("mpi")).output().unwrap());
    same(
        &dir.join("local"),
        &dir.join("mpi"),
        &[
            "summary.json",
            "properties.csv",
            "envelope.csv",
            "thresholds.csv",
            "differences.csv",
            "report.html",
        ],
    );

    let cal = tiny_calibration::tiny(&dir);
    let c = cal.to_str().unwrap();
    ok("local calibration", &local(&["calibrate", c, "--threads", "2"], &dir.join("cal-local")));
    ok("mpirun calibration", &mpirun(3, &["calibrate", c], &dir.join("cal-mpi")).output().unwrap());
    same(&dir.join("cal-local"), &dir.join("cal-mpi"), &["calibrated-material.toml"]);
    // The same evaluations, point by point, with the same results.
    let evaluations = |d: &str| -> Vec<String> {
        std::fs::read_to_string(dir.join(d).join("journal.jsonl"))
            .unwrap()
            .lines()
            .map(|l| {
                let mut v: serde_json::Value = serde_json::from_str(l).unwrap();
                strip_clock(&mut v);
                v.to_string()
            })
            .collect()
    };
    assert_eq!(evaluations("cal-local"), evaluations("cal-mpi"));
}

/// Removes the wall-clock fields of a journal line (the only ones that differ between runs).
fn strip_clock(v: &mut serde_json::Value) {
    match v {
        serde_json::Value::Object(m) => {
            m.remove("elapsed_s");
            m.remove("wall_clock_s");
            m.values_mut().for_each(strip_clock);
        }
        serde_json::Value::Array(a) => a.iter_mut().for_each(strip_clock),
        _ => {}
    }
}

#[test]
fn a_bad_sweep_file_under_mpi_ends_the_whole_job_with_its_message() {
    let dir = scratch("bad");
    let test = examples().join("sweep-tiny/shear.toml");
    let file = dir.join("bad.toml");
    std::fs::write(&file, format!("test = {:?}\n[vary]\ngrain_sise = [\"1 mm\"]\n", test.to_str().unwrap()))
        .unwrap();
    let out = dir.join("out");
    let mut child = mpirun(3, &["sweep", file.to_str().unwrap()], &out)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Rank 0 fails before any task; the serving ranks must not be left waiting for one.
    let started = std::time::Instant::now();
    while child.try_wait().unwrap().is_none() {
        if started.elapsed() > std::time::Duration::from_secs(60) {
            child.kill().unwrap();
            panic!("the job hung after rank 0 failed");
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    let o = child.wait_with_output().unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "accepted: {e}");
    assert!(e.contains("vary.grain_sise") && e.contains("unknown parameter"), "{e}");
    assert!(!out.exists() || std::fs::read_dir(&out).unwrap().next().is_none(), "wrote {}", out.display());
}
