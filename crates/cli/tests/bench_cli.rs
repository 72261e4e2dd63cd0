//! `rockdem bench` from the outside: JSON output with the figure, clear errors for bad flags.

#[path = "support/paths.rs"]
mod paths;
use paths::{examples, scratch};
use std::process::Command;

fn rockdem(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_rockdem")).args(args).output().expect("rockdem runs")
}

/// `rockdem bench ARGS --json`, which must succeed, parsed.
fn bench_json(args: &str) -> serde_json::Value {
    let mut all: Vec<&str> = std::iter::once("bench").chain(args.split_whitespace()).collect();
    all.push("--json");
    let out = rockdem(&all);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

/// `rockdem ARGS`, which must fail with a message and no panic: its standard error.
fn error_of(args: &[&str]) -> String {
    let out = rockdem(args);
    assert!(!out.status.success(), "{args:?} succeeded");
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!err.contains("panicked"), "{err}");
    err
}

/// A JSON array of numbers.
fn figures(x: &serde_json::Value) -> Vec<f64> {
    x.as_array().unwrap().iter().map(|f| f.as_f64().unwrap()).collect()
}

#[test]
fn bench_json_reports_particle_steps_per_second() {
    let v = bench_json("--particles 600 --steps 200 --threads 2");
    assert_eq!(v["particles"], 600);
    assert_eq!(v["steps"], 200);
    assert_eq!(v["threads"], 2);
    assert!(v["particle_steps_per_second"].as_f64().unwrap() > 0.0);
    assert!(v["contacts"].as_u64().unwrap() > 600);
}

#[test]
fn rounds_are_timed_apart_and_the_figure_is_their_median() {
    let v = bench_json("--particles 400 --steps 50 --rounds 4 --threads 1");
    assert_eq!(v["rounds"], 4);
    assert_eq!(v["steps"], 50);
    let mut r = figures(&v["round_particle_steps_per_second"]);
    assert_eq!(r.len(), 4);
    // Each round is particles × steps over its own time, and the rounds' times add up to
    // the stepping time.
    let work = 400.0 * 50.0;
    let total: f64 = r.iter().map(|x| work / x).sum();
    let stepping = v["stepping_s"].as_f64().unwrap();
    assert!((total - stepping).abs() <= 1e-9 * stepping, "{total} against {stepping}");
    r.sort_by(f64::total_cmp);
    let median = 0.5 * (r[1] + r[2]);
    let figure = v["particle_steps_per_second"].as_f64().unwrap();
    assert!((figure - median).abs() <= 1e-12 * median, "{figure} against the median {median}");
}

#[test]
fn bad_flags_give_a_clear_error_not_a_panic() {
    for (args, needle) in [
        (&["bench", "--threads", "0"][..], "--threads 0"),
        (&["bench", "--particles", "1"][..], "--particles 1"),
        (&["bench", "--steps", "0"][..], "--steps 0"),
        (&["bench", "--rounds", "0"][..], "--rounds 0"),
        (&["bench", "--against", "1"][..], "--against 1"),
        (&["bench", "--particles", "lots"][..], "invalid value 'lots'"),
    ] {
        let err = error_of(args);
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

#[test]
fn the_resident_memory_grows_by_what_a_grain_and_its_contacts_hold() {
    let resident = |n: &str| -> (f64, f64) {
        let v = bench_json(&format!("--particles {n} --steps 20 --threads 1"));
        let bytes = v["resident_bytes"].as_f64().expect("the platform reports the resident memory");
        assert!(
            (v["resident_bytes_per_grain"].as_f64().unwrap() * v["particles"].as_f64().unwrap() - bytes)
                .abs()
                < 1.0
        );
        (v["particles"].as_f64().unwrap(), bytes)
    };
    let (n1, b1) = resident("500");
    let (n2, b2) = resident("8000");
    // Each grain holds at least its position, velocity, spin, rotation, radius, masses and
    // force (over 100 bytes), and with its few flat joints well under 5 kB.
    let per_grain = (b2 - b1) / (n2 - n1);
    assert!((100.0..5000.0).contains(&per_grain), "{per_grain} bytes per grain");
}

#[test]
fn a_saved_specimen_steps_as_it_lies_with_its_own_bonds() {
    let dir = scratch("specimen");
    let file = dir.join("block.rds");
    let genesis = Command::new(env!("CARGO_BIN_EXE_rockdem"))
        .arg("genesis")
        .arg(examples().join("materials/synthetic-rock.toml"))
        .args(["--shape", "rectangle:16mmx16mm", "--quiet", "--out"])
        .arg(&file)
        .output()
        .unwrap();
    assert!(genesis.status.success(), "{}", String::from_utf8_lossy(&genesis.stderr));
    let specimen = rockdem_lab::specimen::Specimen::read(&file).unwrap();
    let bonded = specimen.world.contacts().iter().filter(|c| c.law.is_bonded()).count();
    assert!(bonded > specimen.world.particles.len(), "a flat-jointed specimen");

    let path = file.to_str().unwrap();
    let out = rockdem(&["bench", "--specimen", path, "--steps", "100", "--threads", "2", "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["particles"].as_u64().unwrap() as usize, specimen.world.particles.len());
    assert_eq!(v["specimen"], path);
    assert!(v["law"].is_null());
    // Genesis leaves the specimen in equilibrium: at rest, not a bond breaks.
    assert_eq!(v["bonded_contacts"].as_u64().unwrap() as usize, bonded);
    assert_eq!(v["bond_breaks"], 0);
    assert!(v["particle_steps_per_second"].as_f64().unwrap() > 0.0);

    // The scene's own options do not mix with a specimen, and a missing file is named.
    let err = error_of(&["bench", "--specimen", path, "--particles", "500"]);
    assert!(err.contains("--particles") && err.contains("cannot be used with"), "{err}");
    let err = error_of(&["bench", "--specimen", path, "--against", "500"]);
    assert!(err.contains("--against") && err.contains("cannot be used with"), "{err}");
    let missing = dir.join("none.rds");
    let err = error_of(&["bench", "--specimen", missing.to_str().unwrap()]);
    assert!(err.contains("none.rds"), "{err}");
}

#[test]
fn a_reference_scene_is_timed_round_by_round_beside_the_main_one() {
    let v = bench_json("--particles 600 --against 300 --steps 40 --rounds 3 --threads 1");
    let r = &v["reference"];
    assert_eq!(r["particles"], 300);
    // As many grain-steps a round as the main scene: 600 × 40 = 2 runs of 300 × 40.
    assert_eq!(r["repeats"], 2);
    let (main, reference) =
        (figures(&v["round_particle_steps_per_second"]), figures(&r["round_particle_steps_per_second"]));
    assert_eq!((main.len(), reference.len()), (3, 3));
    let mut ratios: Vec<f64> = main.iter().zip(&reference).map(|(a, b)| a / b).collect();
    ratios.sort_by(f64::total_cmp);
    let ratio = r["ratio"].as_f64().unwrap();
    assert!((ratio - ratios[1]).abs() <= 1e-12 * ratios[1], "{ratio} against the median {}", ratios[1]);
    // Without --against there is no reference.
    assert!(bench_json("--particles 300 --steps 10")["reference"].is_null());
}
