//! `rockdem sweep` end to end on the tiny sweep shipped in `examples/sweep-tiny/`: its tables
//! follow from its tests' own folders, the points carry exactly the values asked for, the
//! thread count and a kill-and-resume change no byte of them, a test that fails is recorded
//! and the sweep goes on, and bad sweep files fail before any test runs.

#[path = "support/paths.rs"]
mod paths;
use paths::{assert_no_temporaries, examples, scratch};
#[path = "support/many_runs.rs"]
mod many_runs;
use many_runs::{json, same_files};
#[path = "support/interrupt.rs"]
mod interrupt;
use interrupt::{clock_random, done, stop_after};

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn sweep(file: &Path, out: &Path, args: &[&str]) -> Output {
    many_runs::many_runs("sweep", file, out, args)
}

fn same_outputs(a: &Path, b: &Path) {
    same_files(a, b, &STABLE);
}

fn ok(out: &Output) {
    assert!(out.status.success(), "rockdem sweep failed:\n{}", String::from_utf8_lossy(&out.stderr));
}

fn tiny() -> PathBuf {
    examples().join("sweep-tiny/sweep.toml")
}

/// The outputs that must not depend on how the sweep ran: all but timings.csv.
const STABLE: [&str; 4] = ["results.csv", "points.csv", "summary.json", "report.html"];

/// results.csv as header → column maps, one per row.
fn rows(path: &Path) -> Vec<std::collections::HashMap<String, String>> {
    let mut r = csv::Reader::from_path(path).unwrap();
    let header: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    r.records()
        .map(|rec| header.iter().cloned().zip(rec.unwrap().iter().map(String::from)).collect())
        .collect()
}

/// A quantity as the material file writes it, in SI.
fn si(v: &toml::Value) -> f64 {
    match v {
        toml::Value::Float(f) => *f,
        toml::Value::Integer(i) => *i as f64,
        toml::Value::String(s) => {
            let (n, unit) = s.split_once(' ').unwrap();
            n.parse::<f64>().unwrap()
                * if unit == "mm" {
                    1e-3
                } else if unit == "MPa" {
                    1e6
                } else {
                    panic!("{s}")
                }
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn the_tiny_sweep_gives_the_values_asked_for_its_tables_follow_its_tests_and_threads_do_not_matter() {
    let dir = scratch("whole");
    let (two, one) = (dir.join("two"), dir.join("one"));
    ok(&sweep(&tiny(), &two, &["--threads", "2", "--quiet"]));
    ok(&sweep(&tiny(), &one, &["--threads", "1", "--quiet"]));
    same_outputs(&two, &one);
    assert_no_temporaries(&two);

    let base: toml::Table =
        std::fs::read_to_string(examples().join("materials/synthetic-rock.toml")).unwrap().parse().unwrap();
    let base_r = |k: &str| si(&base["particles"][k]);
    let base_s = |k: &str| si(&base["flat_joint"][k]);
    let results = rows(&two.join("results.csv"));
    // 2 grain sizes × 2 strengths, the first parameter slowest, × seeds 1 and 2.
    assert_eq!(results.len(), 8);
    let grid = [(1e-3, 0.8), (1e-3, 1.2), (1.2e-3, 0.8), (1.2e-3, 1.2)];
    for (i, r) in results.iter().enumerate() {
        let (d, f) = grid[i / 2];
        assert_eq!(r["point"], (i / 2).to_string());
        assert_eq!(r["seed"], ((i % 2) + 1).to_string());
        assert_eq!(r["status"], "ok", "{r:?}");
        assert_eq!(r["grain_size_m"].parse::<f64>().unwrap(), d);
        assert_eq!(r["strength"].parse::<f64>().unwrap(), f);
        // The point's material: D_avg = r_min + r_max at the file's ratio, the strengths × f.
        let m: toml::Table = std::fs::read_to_string(two.join(&r["folder"]).join("inputs/material.toml"))
            .unwrap()
            .parse()
            .unwrap();
        let k = d / (base_r("radius_min") + base_r("radius_max"));
        for key in ["radius_min", "radius_max"] {
            assert!((si(&m["particles"][key]) - k * base_r(key)).abs() <= 1e-15, "{key} of point {}", i / 2);
        }
        for key in ["tensile_strength", "cohesion"] {
            assert!((si(&m["flat_joint"][key]) - f * base_s(key)).abs() <= 1e-9 * base_s(key), "{key}");
        }
        // Every number is the test folder's own.
        let s = json(&two.join(&r["folder"]).join("summary.json"));
        let g = json(&two.join(&r["folder"]).join("genesis-report.json"));
        assert_eq!(r["peak_pa"].parse::<f64>().unwrap(), s["peak_strength_pa"].as_f64().unwrap());
        assert_eq!(r["cracks_total"].parse::<u64>().unwrap(), s["cracks"]["total"].as_u64().unwrap());
        assert_eq!(r["porosity"].parse::<f64>().unwrap(), g["porosity"].as_f64().unwrap());
        assert_eq!(s["seed"].as_u64().unwrap().to_string(), r["seed"]);
        if let Some(ci) = s["thresholds"]["chosen"]["ci"]["percent_of_peak"].as_f64() {
            assert_eq!(r["ci_percent"].parse::<f64>().unwrap(), ci);
        }
        if let Some(ae) = s["acoustic"]["count"]["ci"]["percent_of_peak"].as_f64() {
            assert_eq!(r["ci_ae_percent"].parse::<f64>().unwrap(), ae);
        }
    }
    // points.csv: the mean and sample sd of each point's two seeds.
    let points = rows(&two.join("points.csv"));
    assert_eq!(points.len(), 4);
    for (p, pair) in points.iter().zip(results.chunks(2)) {
        let v: Vec<f64> = pair.iter().map(|r| r["peak_pa"].parse().unwrap()).collect();
        let mean = (v[0] + v[1]) / 2.0;
        let sd = (v[0] - v[1]).abs() / 2f64.sqrt();
        assert!((p["peak_pa_mean"].parse::<f64>().unwrap() - mean).abs() <= 1e-12 * mean);
        assert!((p["peak_pa_sd"].parse::<f64>().unwrap() - sd).abs() <= 1e-9 * mean);
        assert_eq!(p["peak_pa_n"], "2");
    }
    let html = std::fs::read_to_string(two.join("report.html")).unwrap();
    assert!(html.contains("data:image/png;base64,") && !html.contains("http"), "self-contained");
    for f in ["peak_vs_grain_size.png", "ci_vs_strength.svg", "timings.csv", "point_3/seed_2/report.html"] {
        assert!(two.join(f).is_file(), "{f} missing");
    }
    let timings = rows(&two.join("timings.csv"));
    assert_eq!(timings.len(), 8);
    assert!(timings.iter().all(|t| t["rank"] == "0" && t["wall_clock_s"].parse::<f64>().unwrap() > 0.0));
}

#[test]
fn a_killed_sweep_resumes_to_the_same_outputs_without_rerunning_a_finished_test() {
    let dir = scratch("resume");
    let whole = dir.join("whole");
    ok(&sweep(&tiny(), &whole, &["--threads", "2", "--quiet"]));
    let cut = dir.join("cut");
    let journal = cut.join("journal.jsonl");
    let mut command = Command::new(env!("CARGO_BIN_EXE_rockdem"));
    command.arg("sweep").arg(tiny()).args(["--out", cut.to_str().unwrap(), "--threads", "1", "--quiet"]);
    let before = stop_after(&mut command, &journal, clock_random(5), false);
    assert!(before < 8, "killed before the end");
    let finished = done(&journal);
    let stamp = |d: &str| std::fs::metadata(cut.join(d).join("summary.json")).and_then(|m| m.modified()).ok();
    let stamps: Vec<_> = finished.iter().map(|d| stamp(d)).collect();

    let out = sweep(&tiny(), &cut, &["--resume", "--threads", "2"]);
    ok(&out);
    let ran = String::from_utf8_lossy(&out.stderr).matches("] point_").count();
    assert_eq!(ran, 8 - before, "the resumed sweep ran only the unfinished tests");
    for (d, s) in finished.iter().zip(stamps) {
        assert_eq!(stamp(d), s, "{d} was run again");
    }
    same_outputs(&whole, &cut);
    assert_no_temporaries(&cut);
    let again = sweep(&tiny(), &cut, &[]);
    assert!(!again.status.success() && String::from_utf8_lossy(&again.stderr).contains("--resume"));
}

/// A sweep file of the tiny sweep's test with `body` after its `test` and `seeds` keys.
fn sweep_file(dir: &Path, name: &str, body: &str) -> PathBuf {
    let test = examples().join("sweep-tiny/shear.toml").display().to_string().replace('\\', "/");
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, format!("test = \"{test}\"\nseeds = [1]\n{body}")).unwrap();
    path
}

#[test]
fn a_test_that_fails_is_recorded_with_its_reason_and_the_sweep_goes_on() {
    let dir = scratch("failed");
    // 8 mm grains are a valid material, but a 20 × 10 mm block has no room to place them:
    // genesis fails at run time, for that point only.
    let file = sweep_file(&dir, "fails", "[vary]\ngrain_size = [\"1 mm\", \"8 mm\"]\n");
    let out = dir.join("out");
    ok(&sweep(&file, &out, &["--quiet"]));
    let r = rows(&out.join("results.csv"));
    assert_eq!((r[0]["status"].as_str(), r[1]["status"].as_str()), ("ok", "failed"), "{r:?}");
    assert!(r[1]["why"].contains("genesis") && r[1]["why"].contains("no free place"), "{}", r[1]["why"]);
    assert!(r[1]["peak_pa"].is_empty());
    let p = rows(&out.join("points.csv"));
    assert_eq!((p[0]["tests_ok"].as_str(), p[1]["tests_ok"].as_str()), ("1", "0"));
    assert!(std::fs::read_to_string(out.join("report.html")).unwrap().contains("Failed tests"));
}

#[test]
fn a_latin_hypercube_puts_one_point_in_each_slice_of_every_range() {
    let dir = scratch("lhs");
    let file = sweep_file(
        &dir,
        "lhs",
        "design = \"latin-hypercube\"\nsamples = 4\ndesign_seed = 3\n[vary]\n\
         grain_size = { from = \"1 mm\", to = \"1.2 mm\" }\n\"flat_joint.friction_angle\" = { from = \"40 deg\", to = \"60 deg\" }\n",
    );
    let out = dir.join("out");
    ok(&sweep(&file, &out, &["--quiet"]));
    let r = rows(&out.join("results.csv"));
    assert_eq!(r.len(), 4);
    let slices = |col: &str, lo: f64, hi: f64| {
        let mut s: Vec<usize> = r
            .iter()
            .map(|row| {
                let u = (row[col].parse::<f64>().unwrap() - lo) / (hi - lo);
                assert!((0.0..1.0).contains(&u), "{col} = {} outside its range", row[col]);
                (u * 4.0) as usize
            })
            .collect();
        s.sort();
        s
    };
    assert_eq!(slices("grain_size_m", 1e-3, 1.2e-3), vec![0, 1, 2, 3]);
    let deg = std::f64::consts::PI / 180.0;
    assert_eq!(slices("flat_joint.friction_angle_rad", 40.0 * deg, 60.0 * deg), vec![0, 1, 2, 3]);
}

#[test]
fn bad_sweep_files_fail_with_the_key_and_value_before_any_test_runs() {
    let dir = scratch("bad");
    let cases: [(&str, &str, &[&str]); 7] = [
        (
            "unknown",
            "[vary]\ngrain_sise = [\"1 mm\"]\n",
            &["vary.grain_sise", "unknown parameter", "grain_size"],
        ),
        (
            "unknown-table",
            "[vary]\n\"rock.friction\" = [0.1]\n",
            &["vary.rock.friction", "unknown parameter"],
        ),
        ("empty-list", "[vary]\nstrength = []\n", &["vary.strength", "empty list"]),
        (
            "empty-range",
            "[vary]\nstrength = { from = 1.0, to = 1.0, count = 3 }\n",
            &["vary.strength", "empty range"],
        ),
        ("invalid", "[vary]\n\"packing.friction\" = [0.1, -0.2]\n", &["packing.friction", "-0.2", ">= 0"]),
        (
            "wrong-test",
            "[vary]\nconfinement = [\"1 MPa\"]\n",
            &["vary.confinement", "biaxial", "direct_shear"],
        ),
        ("unit", "[vary]\ngrain_size = [\"1 MPa\"]\n", &["vary.grain_size", "1 MPa", "length"]),
    ];
    for (name, body, expected) in cases {
        let file = sweep_file(&dir, name, body);
        let out = dir.join(format!("out-{name}"));
        let o = sweep(&file, &out, &["--quiet"]);
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{name}: accepted");
        assert!(e.contains(&format!("{name}.toml")), "{name}: the message names the file: {e}");
        for x in expected {
            assert!(e.contains(x), "{name}: {x:?} missing from {e}");
        }
        assert!(
            !out.exists() || std::fs::read_dir(&out).unwrap().next().is_none(),
            "{name}: wrote {}",
            out.display()
        );
    }
}

#[test]
fn every_sweep_example_reads_to_the_points_it_says() {
    for (file, points, seeds, test) in [
        ("sweep-dst-grain-size.toml", 9, 3, "direct_shear"),
        ("sweep-tiny/sweep.toml", 4, 2, "direct_shear"),
        ("sweep-farm/sweep.toml", 4, 2, "direct_shear"),
    ] {
        let s =
            rockdem_io::sweep_file::load(&examples().join(file)).unwrap_or_else(|e| panic!("{file}: {e:#}"));
        assert_eq!((s.points.len(), s.seeds.len(), s.test.name()), (points, seeds, test), "{file}");
        assert_eq!(rockdem_io::sweep_plan::jobs(&s).len(), points * seeds);
    }
    // The example's packing frictions and grain sizes are those its comments describe.
    let s = rockdem_io::sweep_file::load(&examples().join("sweep-dst-grain-size.toml")).unwrap();
    let frictions: Vec<f64> = s.points.iter().map(|p| p.material.packing.friction).collect();
    assert_eq!(&frictions[..3], &[0.0, 0.15, 0.3]);
    let sizes: Vec<f64> = s.points.iter().step_by(3).map(|p| p.material.grains.mean_diameter()).collect();
    for (d, want) in sizes.iter().zip([1.0e-3, 1.25e-3, 1.5e-3]) {
        assert!((d - want).abs() < 1e-15, "D_avg {d} for {want}");
    }
}
