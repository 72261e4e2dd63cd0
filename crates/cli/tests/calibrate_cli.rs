//! `rockdem calibrate` end to end: the example's targets are the laboratory data, a tiny
//! calibration writes its outputs and resumes to the same result from its journal, and a
//! journal is neither overwritten nor invented.

#[path = "support/paths.rs"]
mod paths;
#[path = "support/tiny_calibration.rs"]
mod tiny_calibration;
use paths::{examples, scratch};
use tiny_calibration::tiny;

use rockdem_io::calibration_file;
use rockdem_lab::calibration::driver::envelope_property;
use rockdem_lab::calibration::target::Property;
use std::process::{Command, Output};

fn rockdem(args: &[&std::ffi::OsStr]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rockdem")).args(args).output().expect("rockdem runs")
}

/// The laboratory data in SI: (name, value) of properties.csv, (σ3, σ1) of triaxial.csv.
struct LabData {
    properties: Vec<(String, f64)>,
    peaks: Vec<(f64, f64)>,
}

fn lab_data() -> LabData {
    let dir = examples().join("data/synthetic-rock");
    let props = std::fs::read_to_string(dir.join("properties.csv")).unwrap();
    let scale = |unit: &str| match unit {
        "MPa" => 1e6,
        "GPa" => 1e9,
        _ => 1.0,
    };
    let properties = props
        .lines()
        .skip(1)
        .map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            (c[0].to_string(), c[1].parse::<f64>().unwrap() * scale(c[2]))
        })
        .collect();
    let tri = std::fs::read_to_string(dir.join("triaxial.csv")).unwrap();
    let peaks = tri
        .lines()
        .skip(1)
        .map(|l| {
            let c: Vec<f64> = l.split(',').map(|v| v.parse().unwrap()).collect();
            (c[1] * 1e6, c[2] * 1e6)
        })
        .collect();
    LabData { properties, peaks }
}

#[test]
fn the_example_calibrates_against_the_laboratory_data() {
    let cf = calibration_file::load(&examples().join("calibrate-synthetic-rock.toml")).unwrap();
    let LabData { properties, peaks } = lab_data();
    let lab = |name: &str| properties.iter().find(|(n, _)| n == name).unwrap().1;
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs();
    // The envelope targets are the laboratory series read as `rockdem envelope` reads it,
    // written to 5 significant digits in the example.
    let (s3, s1): (Vec<f64>, Vec<f64>) = peaks.iter().copied().unzip();
    let envelope = |p: Property| envelope_property(&p, &s3, &s1).unwrap();
    let mut seen_peaks = Vec::new();
    let mut table4 = 0;
    for t in &cf.problem.targets {
        match t.property {
            Property::Ucs => assert!(close(t.value, lab("ucs"))),
            Property::YoungsModulus => assert!(close(t.value, lab("youngs_modulus"))),
            Property::PoissonsRatio => assert!(close(t.value, lab("poissons_ratio"))),
            // Direct tension stands for the laboratory's Brazilian strength, as in the
            // published calibration.
            Property::DirectTensionStrength => {
                assert_eq!(t.name, "brazilian_strength");
                assert!(close(t.value, lab("brazilian_tensile_strength")));
            }
            Property::Peak { sigma3 } => {
                assert_eq!(t.weight, 0.0, "the peaks are reported beside the eight, not fitted");
                seen_peaks.push((sigma3, t.value));
            }
            p @ (Property::SigmaCi
            | Property::Mi
            | Property::EquivalentCohesion
            | Property::EquivalentFrictionAngle) => {
                let want = envelope(p);
                assert!((t.value - want).abs() <= 1e-4 * want, "{p:?}: {} against {want}", t.value);
                table4 += 1;
            }
            p => panic!("unexpected target {p:?}"),
        }
    }
    assert_eq!(table4, 4);
    assert_eq!(cf.problem.envelope_sigma3, s3);
    // The UCS is the σ3 = 0 test; the confined peaks are the rest.
    assert_eq!(seen_peaks.len(), peaks.len() - 1);
    for ((s3, s1), (l3, l1)) in seen_peaks.iter().zip(&peaks[1..]) {
        assert!(close(*s3 + 1.0, *l3 + 1.0) && close(*s1, *l1), "{s3} {s1} vs {l3} {l1}");
    }
    assert!(cf.material_path.ends_with("materials/synthetic-rock.toml"));
}

#[test]
fn a_tiny_calibration_writes_its_outputs_and_resumes_to_the_same_result() {
    let dir = scratch("tiny");
    let file = tiny(&dir);
    let out = dir.join("out");
    let run = |resume: bool| {
        let mut args = vec!["calibrate".as_ref(), file.as_os_str(), "--out".as_ref(), out.as_os_str()];
        if resume {
            args.push("--resume".as_ref());
        }
        rockdem(&args)
    };
    let first = run(false);
    assert!(first.status.success(), "{}", String::from_utf8_lossy(&first.stderr));
    let stdout = String::from_utf8_lossy(&first.stdout);
    assert!(stdout.contains("mean |error|") && stdout.contains("Evaluations"), "{stdout}");
    for f in ["journal.jsonl", "calibrated-material.toml", "summary.json", "report.html", "convergence.png"] {
        assert!(out.join(f).is_file(), "no {f}");
    }
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    let material = out.join("calibrated-material.toml");
    rockdem_io::material_file::load(&material).unwrap_or_else(|e| panic!("{e}"));

    // Starting again over the journal is refused; --resume replays it and ends the same.
    let again = run(false);
    assert!(!again.status.success());
    assert!(String::from_utf8_lossy(&again.stderr).contains("--resume"));
    let journal = std::fs::read_to_string(out.join("journal.jsonl")).unwrap();
    let resumed = run(true);
    assert!(resumed.status.success(), "{}", String::from_utf8_lossy(&resumed.stderr));
    assert_eq!(std::fs::read_to_string(out.join("journal.jsonl")).unwrap(), journal, "tests were rerun");
    let key = |s: &str| -> serde_json::Value {
        let mut v: serde_json::Value = serde_json::from_str(s).unwrap();
        for k in ["elapsed_s", "session_s", "wall_clock_s"] {
            v.as_object_mut().unwrap().remove(k);
        }
        v
    };
    assert_eq!(key(&std::fs::read_to_string(out.join("summary.json")).unwrap()), key(&summary));
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn resume_without_a_journal_is_refused() {
    let dir = scratch("nojournal");
    let file = tiny(&dir);
    let out = rockdem(&[
        "calibrate".as_ref(),
        file.as_os_str(),
        "--out".as_ref(),
        dir.join("o").as_os_str(),
        "--resume".as_ref(),
    ]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("no journal to resume") && !err.contains("panicked"), "{err}");
    std::fs::remove_dir_all(dir).unwrap();
}
