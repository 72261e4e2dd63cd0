//! `rockdem study` end to end on a tiny two-seed study: its tables follow from its tests'
//! own summaries, the thread count and a kill-and-resume change no byte of them, bad study
//! files fail before any test runs, and a laboratory record with known thresholds is read
//! within two points.

#[path = "support/paths.rs"]
mod paths;
use paths::{assert_no_temporaries, examples, scratch};
#[path = "support/interrupt.rs"]
mod interrupt;
#[path = "support/many_runs.rs"]
mod many_runs;
use many_runs::{json, same_files};
#[path = "support/tiny_study.rs"]
mod tiny_study;
use interrupt::{clock_random, done, stop_after};
use tiny_study::tiny_study;

use std::path::Path;
use std::process::{Command, Output};

/// The study's outputs that must not depend on how it was run: everything but timings.csv
/// and the tests' own folders (whose summaries carry their wall-clock times).
const STABLE: [&str; 6] =
    ["summary.json", "properties.csv", "envelope.csv", "thresholds.csv", "differences.csv", "report.html"];

fn study(file: &Path, out: &Path, args: &[&str]) -> Output {
    many_runs::many_runs("study", file, out, args)
}

fn same_outputs(a: &Path, b: &Path) {
    same_files(a, b, &STABLE);
}

fn ok(out: &Output) {
    assert!(out.status.success(), "rockdem study failed:\n{}", String::from_utf8_lossy(&out.stderr));
}

#[test]
fn a_tiny_study_runs_end_to_end_its_tables_follow_its_tests_and_threads_do_not_matter() {
    let dir = scratch("whole");
    let file = tiny_study(&dir, "");
    let (two, one) = (dir.join("two"), dir.join("one"));
    ok(&study(&file, &two, &["--threads", "2", "--quiet"]));
    ok(&study(&file, &one, &["--threads", "1", "--quiet"]));
    same_outputs(&two, &one);
    assert_no_temporaries(&two);

    let summary = json(&two.join("summary.json"));
    let t = &summary["tables"];
    let test = |dir: &str| json(&two.join(dir).join("summary.json"));
    // Two seeds × (UCS, Brazilian, biaxial at the laboratory's σ3 = 0 and 1 MPa, direct shear).
    let tests: Vec<&str> = summary["tests"].as_array().unwrap().iter().map(|v| v.as_str().unwrap()).collect();
    assert_eq!(tests.len(), 10, "{tests:?}");
    assert!(
        tests.contains(&"seed_2/biaxial/sigma3_1MPa")
            && tests.contains(&"seed_1/direct_shear/sigman_0.51MPa")
    );

    // The UCS row: the mean and sample sd of the two UCS tests, against properties.csv.
    let ucs: Vec<f64> =
        ["seed_1/ucs", "seed_2/ucs"].map(|d| test(d)["peak_strength_pa"].as_f64().unwrap()).into();
    let row = &t["properties"][0];
    assert_eq!(row["property"], "ucs");
    let mean = (ucs[0] + ucs[1]) / 2.0;
    assert!((row["model"]["mean"].as_f64().unwrap() - mean).abs() <= 1e-9 * mean);
    assert!(
        (row["model"]["sd"].as_f64().unwrap() - (ucs[0] - ucs[1]).abs() / 2f64.sqrt()).abs() <= 1e-6 * mean
    );
    assert_eq!(row["laboratory"].as_f64(), Some(12.4e6));
    let err = 100.0 * (mean - 12.4e6) / 12.4e6;
    assert!((row["error_percent"].as_f64().unwrap() - err).abs() < 1e-9);

    // The direct shear's CI less the UCS's, seed by seed, with the Student-t interval for one
    // degree of freedom (t = 12.7062).
    let ci = |d: &str| test(d)["thresholds"]["chosen"]["ci"]["percent_of_peak"].as_f64();
    let diffs: Vec<f64> = [1, 2]
        .iter()
        .filter_map(|s| {
            Some(ci(&format!("seed_{s}/direct_shear/sigman_0.51MPa"))? - ci(&format!("seed_{s}/ucs"))?)
        })
        .collect();
    let d = t["differences"]
        .as_array()
        .unwrap()
        .iter()
        .find(|d| d["source"] == "cracks" && d["threshold"] == "CI")
        .unwrap();
    assert_eq!(d["points"]["n"].as_u64(), Some(diffs.len() as u64));
    if diffs.len() == 2 {
        let m = (diffs[0] + diffs[1]) / 2.0;
        let half = 12.7062 * (diffs[0] - diffs[1]).abs() / 2f64.sqrt() / 2f64.sqrt();
        assert!((d["points"]["mean"].as_f64().unwrap() - m).abs() < 1e-9);
        assert!((d["interval_95"][0].as_f64().unwrap() - (m - half)).abs() < 1e-3 * (1.0 + half));
    }
    // The AE mode of the UCS and the direct shear gives an AE-event source too.
    let sources: Vec<(&str, &str)> = t["thresholds"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| (s["test"].as_str().unwrap(), s["source"].as_str().unwrap()))
        .collect();
    for want in
        [("ucs", "cracks"), ("ucs", "ae_events"), ("direct_shear", "cracks"), ("direct_shear", "ae_events")]
    {
        assert!(sources.contains(&want), "{want:?} missing from {sources:?}");
    }
    let html = std::fs::read_to_string(two.join("report.html")).unwrap();
    assert!(
        html.contains("data:image/png;base64,") && !html.contains("http"),
        "the report is self-contained"
    );
    for f in ["envelope.png", "direct-shear_sigman_0.51MPa.png", "timings.csv", "seed_2/ucs/report.html"] {
        assert!(two.join(f).is_file(), "{f} missing");
    }
}

#[test]
fn a_killed_study_resumes_to_the_same_outputs_without_rerunning_a_finished_test() {
    let dir = scratch("resume");
    let file = tiny_study(&dir, "");
    let whole = dir.join("whole");
    ok(&study(&file, &whole, &["--threads", "2", "--quiet"]));

    let cut = dir.join("cut");
    let journal = cut.join("journal.jsonl");
    let mut command = Command::new(env!("CARGO_BIN_EXE_rockdem"));
    command.arg("study").arg(&file).args(["--out", cut.to_str().unwrap(), "--threads", "1", "--quiet"]);
    let before = stop_after(&mut command, &journal, clock_random(4), false);
    assert!(before < 10, "killed before the end");
    let stamp = |d: &str| std::fs::metadata(cut.join(d).join("summary.json")).and_then(|m| m.modified()).ok();
    let finished = done(&journal);
    let stamps: Vec<_> = finished.iter().map(|d| stamp(d)).collect();

    let out = study(&file, &cut, &["--resume", "--threads", "2"]);
    ok(&out);
    let ran = String::from_utf8_lossy(&out.stderr).matches("] seed_").count();
    assert_eq!(ran, 10 - before, "the resumed study ran only the unfinished tests");
    for (d, s) in finished.iter().zip(stamps) {
        assert_eq!(stamp(d), s, "{d} was run again");
    }
    same_outputs(&whole, &cut);
    // Starting over into a folder with a journal is refused; so is resuming changed files.
    let again = study(&file, &cut, &[]);
    assert!(!again.status.success() && String::from_utf8_lossy(&again.stderr).contains("--resume"));
    std::fs::write(
        dir.join("ucs.toml"),
        std::fs::read_to_string(dir.join("ucs.toml")).unwrap() + "\n# edited\n",
    )
    .unwrap();
    let changed = study(&file, &cut, &["--resume"]);
    let e = String::from_utf8_lossy(&changed.stderr);
    assert!(!changed.status.success() && e.contains("have changed"), "{e}");
}

#[test]
fn bad_study_files_fail_with_the_key_and_value_before_any_test_runs() {
    let dir = scratch("bad");
    let cases: [(&str, &str, &[&str]); 4] = [
        (
            "unknown-test",
            "[tests]\nucs = \"ucs.toml\"\ntriaxial = \"biaxial.toml\"\n",
            &["tests.triaxial", "unknown key", "biaxial"],
        ),
        (
            "sigma-n",
            "[tests]\ndirect_shear = \"shear.toml\"\n[direct_shear]\nnormal_stress = [\"0.5 MPa\", \"-1 MPa\"]\n",
            &["direct_shear.normal_stress", "\"-1 MPa\"", "> 0"],
        ),
        ("no-seeds", "seeds = []\n[tests]\nucs = \"ucs.toml\"\n", &["seeds", "at least one seed"]),
        (
            "column",
            "[laboratory]\ntriaxial = { file = \"triaxial.csv\", sigma3 = \"s3\", sigma1 = \"sigma1\" }\n[tests]\nucs = \"ucs.toml\"\n",
            &["triaxial.csv", "no column `s3`", "sigma3"],
        ),
    ];
    tiny_study(&dir, "");
    let material = examples().join("materials/synthetic-rock.toml").display().to_string().replace('\\', "/");
    for (name, body, wants) in cases {
        let file = dir.join(format!("{name}.toml"));
        std::fs::write(&file, format!("material = \"{material}\"\n{body}")).unwrap();
        let out_dir = dir.join(format!("out-{name}"));
        let out = study(&file, &out_dir, &[]);
        let e = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{name}: accepted");
        assert!(!e.contains("panicked"), "{name}: {e}");
        for w in wants {
            assert!(e.contains(w), "{name}: `{w}` not in: {e}");
        }
        assert!(
            e.contains(&format!("{name}.toml")) || e.contains("triaxial.csv"),
            "{name}: the file is named: {e}"
        );
        assert!(!out_dir.exists(), "{name}: nothing is written before the file is read");
    }
}

/// A laboratory record: the stress rises linearly to its peak over 600 rows, and the
/// cumulative AE hits are flat to `ci`, grow at 1 hit per row to `cd` and at 6 per row to the
/// peak (fractions of the peak stress), then the stress falls.
fn record(path: &Path, ci: f64, cd: f64) {
    let mut s = String::from("stress [MPa],hits\n");
    let (n, peak) = (600, 20.0);
    let mut hits = 0.0;
    for i in 0..=n + 50 {
        let f = i as f64 / n as f64;
        let stress = if i <= n { peak * f } else { peak * (1.0 - (f - 1.0) * 4.0) };
        if i <= n {
            hits += if f > cd {
                6.0
            } else if f > ci {
                1.0
            } else {
                0.0
            };
        }
        s.push_str(&format!("{stress},{hits}\n"));
    }
    std::fs::write(path, s).unwrap();
}

#[test]
fn laboratory_records_are_read_by_the_same_analysis_within_two_points() {
    let dir = scratch("lab");
    record(&dir.join("lab-ucs.csv"), 0.42, 0.78);
    record(&dir.join("lab-shear.csv"), 0.81, 0.93);
    let file = tiny_study(&dir, "");
    // Only the UCS test, so that this is quick; the records ride along.
    let text = std::fs::read_to_string(&file).unwrap();
    let text = text.replace(
        "brazilian = \"brazilian.toml\"\nbiaxial = \"biaxial.toml\"\ndirect_shear = \"shear.toml\"\n",
        "",
    );
    let text = text.replace(
        "[tests]",
        "ucs = { file = \"lab-ucs.csv\", stress = \"stress [MPa]\", count = \"hits\" }\n\
         direct_shear = { file = \"lab-shear.csv\", stress = \"stress [MPa]\", count = \"hits\" }\n[tests]",
    );
    std::fs::write(&file, text).unwrap();
    let out = dir.join("out");
    ok(&study(&file, &out, &["--quiet"]));
    let t = json(&out.join("summary.json"));
    let lab = t["tables"]["laboratory_thresholds"].as_array().unwrap();
    for (test, ci, cd) in [("ucs", 42.0, 78.0), ("direct_shear", 81.0, 93.0)] {
        let l = lab.iter().find(|l| l["test"] == test).unwrap();
        let got = |k: &str| l[k]["percent_of_peak"].as_f64().unwrap();
        assert!((got("ci") - ci).abs() <= 2.0 && (got("cd") - cd).abs() <= 2.0, "{test}: {l}");
        assert_eq!(l["ci"]["method"], "ae_hits");
    }
}

#[test]
fn the_tables_of_known_results_are_exact() {
    // Fake test folders with known results, tabulated without running a test: a Hoek-Brown
    // series (σci 14 MPa, mi 10) on both seeds and in the laboratory gives zero envelope
    // errors; the UCS row is the two UCS values' mean and sd; an off-centre Brazilian split is
    // left out of the tensile strength.
    use rockdem_analysis::envelope::HoekBrown;
    let dir = scratch("known");
    let file = tiny_study(&dir, "");
    let text = std::fs::read_to_string(&file).unwrap().replace("direct_shear = \"shear.toml\"\n", "");
    std::fs::write(&file, text).unwrap();
    let hb = HoekBrown::new(14e6, 10.0);
    let lab: String = [0.0, 0.5e6, 1e6, 2e6]
        .iter()
        .map(|&s3| format!("{},{}\n", s3 * 1e-6, hb.sigma1(s3) * 1e-6))
        .collect();
    std::fs::write(dir.join("triaxial.csv"), format!("sigma3 [MPa],sigma1 [MPa]\n{lab}")).unwrap();
    let st = rockdem_io::study_file::load(&file).unwrap();
    let jobs = rockdem_io::study_plan::jobs(&st);
    assert_eq!(jobs.len(), 2 * (1 + 1 + 4));
    let out = dir.join("out");
    for j in &jobs {
        let seed = j.seed as f64;
        let summary = match j.test.name() {
            "ucs" => serde_json::json!({
                "peak_strength_pa": 12e6 + seed * 1e6,
                "moduli": {"youngs_modulus_tangent_pa": 6e9, "poissons_ratio": 0.15},
                "conditions": {},
                "thresholds": {"chosen": {"ci": {"stress": 5e6, "percent_of_peak": 40.0 + seed, "method": "crack_count"}}},
            }),
            "brazilian" => serde_json::json!({
                "peak_strength_pa": 1.5e6 * seed, "moduli": {}, "conditions": {"central_split": if j.seed == 1 { 1.0 } else { 0.0 }},
            }),
            _ => {
                serde_json::json!({"peak_strength_pa": hb.sigma1(j.condition.unwrap()), "moduli": {}, "conditions": {}})
            }
        };
        let d = out.join(&j.dir);
        std::fs::create_dir_all(&d).unwrap();
        std::fs::write(d.join("summary.json"), serde_json::to_vec(&summary).unwrap()).unwrap();
    }
    rockdem_io::study_tables::write(&out, &st, &jobs, &[]).unwrap();
    let t = json(&out.join("summary.json"))["tables"].clone();
    let row =
        |p: &str| t["properties"].as_array().unwrap().iter().find(|r| r["property"] == p).unwrap().clone();
    for p in ["sigma_ci", "mi", "equivalent_cohesion", "equivalent_friction_angle"] {
        let e = row(p)["error_percent"].as_f64().unwrap();
        assert!(e.abs() < 1e-4, "{p}: {e} %");
    }
    assert!((row("sigma_ci")["model"]["mean"].as_f64().unwrap() - 14e6).abs() < 1e-3);
    let ucs = row("ucs");
    assert_eq!(ucs["model"]["mean"].as_f64(), Some(13.5e6));
    assert!((ucs["model"]["sd"].as_f64().unwrap() - 1e6 / 2f64.sqrt()).abs() < 1e-6);
    assert!((ucs["error_percent"].as_f64().unwrap() - 100.0 * (13.5 - 12.4) / 12.4).abs() < 1e-9);
    let tensile = row("tensile_strength");
    assert_eq!((tensile["model"]["mean"].as_f64(), tensile["model"]["n"].as_u64()), (Some(1.5e6), Some(1)));
    assert_eq!(t["invalid_brazilian_seeds"], serde_json::json!([2]));
    let ci = &t["thresholds"][0];
    assert_eq!((ci["test"].as_str(), ci["source"].as_str()), (Some("ucs"), Some("cracks")));
    assert_eq!(ci["ci_percent"]["mean"].as_f64(), Some(41.5));
    // Eight properties, each with its error: the mean absolute error is their mean.
    let errs: Vec<f64> =
        t["properties"].as_array().unwrap().iter().filter_map(|r| r["error_percent"].as_f64()).collect();
    assert_eq!(errs.len(), 8);
    let mae = errs.iter().map(|e| e.abs()).sum::<f64>() / 8.0;
    assert!((t["mean_absolute_error_percent"].as_f64().unwrap() - mae).abs() < 1e-9);
}

#[test]
fn a_study_of_a_calibration_runs_it_first_and_tests_its_calibrated_material() {
    let dir = scratch("calibration");
    tiny_study(&dir, "");
    std::fs::copy(examples().join("materials/synthetic-rock.toml"), dir.join("rock.toml")).unwrap();
    std::fs::write(
        dir.join("calibrate.toml"),
        "material = \"rock.toml\"\nseeds = [1]\n[budget]\nevaluations = 2\n[stages]\niterations = 1\n\
         [parameters]\n\"flat_joint.cohesion\" = [\"2 MPa\", \"30 MPa\"]\n[targets]\nucs = \"6 MPa\"\n\
         [specimens]\ncompression = \"rectangle:8mmx16mm\"\n\
         [loading.compression]\nstrain_rate = \"2 /s\"\npost_peak = 0.9\nseating_max_steps = 2000\n",
    )
    .unwrap();
    let file = dir.join("study-of-calibration.toml");
    std::fs::write(&file, "calibration = \"calibrate.toml\"\nseeds = [1]\n[tests]\nucs = \"ucs.toml\"\n")
        .unwrap();
    let out = dir.join("out");
    ok(&study(&file, &out, &["--quiet"]));
    let calibrated = std::fs::read(out.join("calibration/calibrated-material.toml")).unwrap();
    assert_eq!(std::fs::read(out.join("seed_1/ucs/inputs/material.toml")).unwrap(), calibrated);
    // Resumed, the calibration continues from its own journal and changes nothing.
    ok(&study(&file, &out, &["--quiet", "--resume"]));
    assert_eq!(std::fs::read(out.join("calibration/calibrated-material.toml")).unwrap(), calibrated);
}

#[test]
fn the_example_study_is_the_calibrated_rock_at_the_laboratory_conditions() {
    let st = rockdem_io::study_file::load(&examples().join("study-synthetic-rock.toml")).unwrap();
    assert_eq!(st.seeds, [1, 2, 3, 4, 5]);
    let rockdem_io::study_file::MaterialSource::Material(m) = &st.material else { panic!("a material file") };
    assert!(m.ends_with("materials/synthetic-rock-calibrated.toml"));
    let conditions = |name: &str| {
        st.tests.iter().find(|t| t.file.test.name() == name).map(|t| t.conditions.clone()).unwrap()
    };
    // The biaxial series at the laboratory's σ3 (triaxial.csv), the direct shear at its σn.
    let sigma3: Vec<f64> = st.laboratory.triaxial.iter().map(|p| p.0).collect();
    assert_eq!(conditions("biaxial"), sigma3.iter().map(|&s| Some(s)).collect::<Vec<_>>());
    assert_eq!(sigma3, [0.0, 0.5e6, 1e6, 2e6, 4e6]);
    assert_eq!(conditions("direct_shear"), [Some(0.51e6)]);
    assert_eq!(conditions("ucs"), [None]);
    assert_eq!(st.laboratory.properties.ucs, Some(12.4e6));
    assert_eq!(rockdem_io::study_plan::jobs(&st).len(), 40);
}
