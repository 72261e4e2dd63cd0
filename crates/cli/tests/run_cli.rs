//! `rockdem run` and its test files: every example parses and validates, mistakes are
//! reported with the file, the key and the value, and a tiny direct shear test runs end to
//! end and leaves its four output files (and no temporaries).

#[path = "support/paths.rs"]
mod paths;
use paths::{assert_no_temporaries, examples, scratch};

#[path = "support/tiny_runs.rs"]
mod tiny_runs;

use rockdem_io::test_file::{self, Loading, SpecimenSource, Test, TestFileError};
use rockdem_lab::acoustic::AcousticSettings;
use rockdem_lab::shape::Shape;
use std::process::Command;

/// Parses `text` as a test file in `examples/` (so the material path resolves).
fn parse(text: &str) -> Result<test_file::TestFile, TestFileError> {
    test_file::parse(text, "t.toml", &examples())
}

/// The error for `text`, checked to name the file and to contain every one of `want`.
fn error(text: &str, want: &[&str]) -> TestFileError {
    let e = parse(text).expect_err("should be refused");
    let msg = e.to_string();
    assert!(msg.starts_with("t.toml"), "no file name in: {msg}");
    for w in want {
        assert!(msg.contains(w), "`{w}` missing from:\n{msg}");
    }
    e
}

const SHEAR: &str = "test = \"direct_shear\"\nmaterial = \"materials/synthetic-rock.toml\"\n";

#[test]
fn every_example_parses_and_validates() {
    let mut seen = Vec::new();
    for entry in std::fs::read_dir(examples()).unwrap() {
        let path = entry.unwrap().path();
        // Calibration, study and sweep files are checked in calibrate_cli.rs, study_cli.rs
        // and sweep_cli.rs.
        let other = path.file_name().is_some_and(|n| {
            let n = n.to_string_lossy();
            n.starts_with("calibrate-") || n.starts_with("study-") || n.starts_with("sweep-")
        });
        if path.extension().is_some_and(|e| e == "toml") && !other {
            let tf = test_file::load(&path).unwrap_or_else(|e| panic!("{e}"));
            let name = path.file_stem().unwrap().to_string_lossy().into_owned();
            seen.push(name.clone());
            let SpecimenSource::Genesis { material, shape, .. } = &tf.specimen else { panic!("{name}") };
            // The main job shears the calibrated rock; the others test the published set.
            let want =
                if name == "direct-shear" { "synthetic-rock-calibrated.toml" } else { "synthetic-rock.toml" };
            assert!(material.ends_with(format!("materials/{want}")), "{name}");
            assert!(tf.test.check_shape(shape).is_ok(), "{name}");
            match (name.as_str(), &tf.loading) {
                ("ucs", Loading::Ucs(s)) => assert_eq!((s.confinement, s.acoustic), (0.0, None)),
                ("ucs-ae", Loading::Ucs(s)) => {
                    assert_eq!(s.acoustic, Some(AcousticSettings::default()))
                }
                ("biaxial", Loading::Biaxial { sigma3, list, .. }) => {
                    assert!(*list);
                    assert_eq!(sigma3, &[0.0, 0.5e6, 1e6, 2e6, 4e6]);
                }
                ("brazilian", Loading::Brazilian(_)) => {
                    assert_eq!(*shape, Shape::Disc { diameter: 0.05 })
                }
                ("direct-tension", Loading::DirectTension(_)) => {}
                ("direct-shear", Loading::DirectShear(s)) => {
                    assert_eq!((s.normal_stress, s.normal_stiffness), (0.51e6, None))
                }
                ("direct-shear-cns", Loading::DirectShear(s)) => {
                    assert_eq!((s.normal_stress, s.normal_stiffness), (0.51e6, Some(1e9)))
                }
                (other, l) => panic!("unexpected example {other}: {l:?}"),
            }
        }
    }
    seen.sort();
    assert_eq!(
        seen,
        ["biaxial", "brazilian", "direct-shear", "direct-shear-cns", "direct-tension", "ucs", "ucs-ae"],
        "an example is missing"
    );
}

#[test]
fn the_biaxial_example_has_the_confinements_of_the_lab_series() {
    let csv = std::fs::read_to_string(examples().join("data/synthetic-rock/triaxial.csv")).unwrap();
    let lab: Vec<f64> =
        csv.lines().skip(1).map(|l| l.split(',').nth(1).unwrap().parse::<f64>().unwrap() * 1e6).collect();
    let tf = test_file::load(&examples().join("biaxial.toml")).unwrap();
    let Loading::Biaxial { sigma3, .. } = tf.loading else { panic!() };
    assert_eq!(sigma3, lab);
}

#[test]
fn absent_keys_take_the_machines_defaults() {
    let tf = parse("test = \"ucs\"\nmaterial = \"materials/synthetic-rock.toml\"\n").unwrap();
    let SpecimenSource::Genesis { shape, seed, .. } = tf.specimen else { panic!() };
    assert_eq!((shape, seed), (Test::Ucs.default_shape(), 1));
    assert_eq!(tf.loading, Loading::Ucs(Default::default()));
    let tf =
        parse(&format!("{SHEAR}[loading]\nshear_velocity = \"50 mm/s\"\n[record]\nevery = 7\n")).unwrap();
    let Loading::DirectShear(s) = &tf.loading else { panic!() };
    assert_eq!((s.shear_velocity, s.record_every, s.normal_stress), (0.05, 7, 1e6));
    let Loading::DirectShear(half) = tf.loading.half_rate() else { panic!() };
    assert_eq!(half.shear_velocity, 0.025);
    // The post-peak speed-up is halved with it (the machine's default 0.25 m/s).
    assert_eq!((s.post_peak_velocity, half.post_peak_velocity), (Some(0.25), Some(0.125)));
}

#[test]
fn an_unknown_test_lists_the_tests() {
    let e = error(
        "test = \"triaxial\"\nmaterial = \"materials/synthetic-rock.toml\"\n",
        &["t.toml:1:8", "test = \"triaxial\"", "unknown test", "\"biaxial\"", "\"direct_shear\""],
    );
    assert!(e.details().snippet.as_ref().unwrap().contains("^^^^^^^^^^"));
}

#[test]
fn an_unknown_key_names_it_and_lists_the_valid_ones() {
    let e = error(
        &format!("{SHEAR}[loading]\nnormal_stress = \"1 MPa\"\nstrain_rate = \"1 /s\"\n"),
        &[
            "t.toml:5:1",
            "loading.strain_rate",
            "unknown key in [loading]",
            "`shear_velocity`",
            "`normal_stiffness`",
        ],
    );
    assert_eq!(e.details().key.as_deref(), Some("loading.strain_rate"));
    error(&format!("{SHEAR}sed = 1\n"), &["t.toml:3:1", "sed", "unknown key at the top level", "`seed`"]);
    error(&format!("{SHEAR}[record]\nevry = 1\n"), &["record.evry", "`every`"]);
    error(
        "test = \"ucs\"\nmaterial = \"materials/synthetic-rock.toml\"\n[loading]\nconfinement = \"1 MPa\"\n",
        &["loading.confinement", "biaxial"],
    );
}

#[test]
fn a_wrong_unit_names_the_key_the_value_and_the_kind() {
    error(
        &format!("{SHEAR}[loading]\nnormal_stress = \"0.51 mm\"\n"),
        &["t.toml:4:17", "loading.normal_stress = \"0.51 mm\"", "expected a pressure", "`mm` is a length"],
    );
    error(
        &format!("{SHEAR}[loading]\nnormal_stiffness = \"1 GPa\"\n"),
        &["loading.normal_stiffness = \"1 GPa\"", "stiffness per length"],
    );
    error(
        "test = \"biaxial\"\nmaterial = \"materials/synthetic-rock.toml\"\n[loading]\nconfinement = [\"1 MPa\", \"2 m\"]\n",
        &["t.toml:4:25", "loading.confinement = \"2 m\"", "expected a pressure"],
    );
    error(&format!("{SHEAR}[record]\nevery = 2.5\n"), &["record.every = 2.5", "whole number"]);
}

#[test]
fn validation_errors_point_at_the_key() {
    error(
        &format!("{SHEAR}[loading]\nshear_velocity = \"-1 m/s\"\n"),
        &["t.toml:4:18", "loading.shear_velocity = \"-1 m/s\"", "a velocity > 0"],
    );
    error(&format!("{SHEAR}[record]\nevery = 0\n"), &["record.every = 0", "at least 1"]);
    error(
        "test = \"ucs\"\nmaterial = \"materials/synthetic-rock.toml\"\n[loading]\npost_peak = 1.5\n",
        &["loading.post_peak = 1.5", "(0, 1)"],
    );
    error(
        "test = \"brazilian\"\nmaterial = \"materials/synthetic-rock.toml\"\n[loading]\njaws = \"round\"\n",
        &["t.toml:4:8", "loading.jaws = \"round\"", "expected \"curved\" or \"flat\""],
    );
    error(
        "test = \"biaxial\"\nmaterial = \"materials/synthetic-rock.toml\"\n[loading]\nconfinement = \"1 MPa\"\nlateral = \"rubber\"\n",
        &["t.toml:5:11", "loading.lateral = \"rubber\"", "expected \"membrane\" or \"walls\""],
    );
}

#[test]
fn an_ae_table_turns_the_acoustic_emission_mode_on() {
    let tf = parse(&format!("{SHEAR}[loading]\nnormal_stress = \"1 MPa\"\n")).unwrap();
    let Loading::DirectShear(s) = &tf.loading else { panic!() };
    assert_eq!(s.acoustic, None, "off without [ae]");
    let ucs = "test = \"ucs\"\nmaterial = \"materials/synthetic-rock.toml\"\n";
    let tf = parse(&format!("{ucs}[ae]\n")).unwrap();
    let Loading::Ucs(s) = &tf.loading else { panic!() };
    assert_eq!(s.acoustic, Some(AcousticSettings::default()), "an empty [ae] takes the defaults");
    let tf = parse(&format!(
        "{ucs}[ae]\nspatial_window = 2\ntemporal_factor = 1.5\nshear_wave_speed = \"1.2 km/s\"\n\
         tensile_threshold = 40\nimplosive_threshold = -40\nlocal_damping = 0.1\nthickness = \"1 mm\"\n\
         completeness = -6.2\nmagnitude_bin = 0.05\n"
    ))
    .unwrap();
    let Loading::Ucs(s) = &tf.loading else { panic!() };
    let a = s.acoustic.unwrap();
    assert_eq!((a.spatial_window, a.temporal_factor, a.local_damping), (2.0, 1.5, 0.1));
    assert!((a.shear_wave_speed.unwrap() - 1200.0).abs() < 1e-9);
    assert_eq!((a.tensile_threshold, a.implosive_threshold), (40.0, -40.0));
    assert_eq!((a.thickness, a.completeness, a.magnitude_bin), (Some(1e-3), Some(-6.2), 0.05));
    // Each test takes it, and the half-rate rerun keeps it.
    let tf = parse(&format!("{SHEAR}[ae]\nlocal_damping = 0.3\n")).unwrap();
    let Loading::DirectShear(half) = tf.loading.half_rate() else { panic!() };
    assert_eq!(half.acoustic.map(|a| a.local_damping), Some(0.3));
}

#[test]
fn ae_mistakes_name_the_key_and_what_it_takes() {
    let ucs = "test = \"ucs\"\nmaterial = \"materials/synthetic-rock.toml\"\n";
    error(
        &format!("{ucs}[ae]\nwindow = 3\n"),
        &["t.toml:4:1", "ae.window", "unknown key in [ae]", "`spatial_window`"],
    );
    error(&format!("{ucs}[ae]\nlocal_damping = 1.5\n"), &["t.toml:4:17", "ae.local_damping = 1.5", "[0, 1)"]);
    error(&format!("{ucs}[ae]\nthickness = \"1 MPa\"\n"), &["ae.thickness = \"1 MPa\"", "expected a length"]);
    error(
        &format!("{ucs}[ae]\nimplosive_threshold = 50\n"),
        &["ae.implosive_threshold = 50", "tensile_threshold"],
    );
    error(&format!("{ucs}ae = 3\n"), &["ae", "expected a table [ae]"]);
}

#[test]
fn specimen_and_material_exclude_each_other() {
    error(&format!("{SHEAR}specimen = \"x.rds\"\n"), &["t.toml:3:1", "specimen", "both given"]);
    error("test = \"ucs\"\n", &["no specimen", "material"]);
    error(
        "test = \"ucs\"\nspecimen = \"materials/synthetic-rock.toml\"\nseed = 2\n",
        &["seed", "only with `material`"],
    );
}

#[test]
fn a_missing_material_file_is_named_with_the_key() {
    let e = error(
        "test = \"ucs\"\nmaterial = \"materials/no-such-rock.toml\"\n",
        &[
            "t.toml:2:12",
            "material = \"materials/no-such-rock.toml\"",
            "cannot find the material file",
            "no-such-rock.toml",
        ],
    );
    assert_eq!(e.details().key.as_deref(), Some("material"));
}

#[test]
fn a_shape_must_suit_the_test() {
    error(&format!("{SHEAR}shape = \"disc:50mm\"\n"), &["shape = \"disc:50mm\"", "shear-block:WxH"]);
    error(&format!("{SHEAR}shape = \"shear-block:50kgx10mm\"\n"), &["shape", "`kg` is a mass"]);
}

#[test]
fn invalid_toml_is_reported_as_such() {
    error("test = \"ucs\n", &["t.toml:1", "invalid TOML"]);
}

#[test]
fn a_tiny_direct_shear_test_runs_end_to_end() {
    let dir = scratch("shear");
    let (out_dir, out) = tiny_runs::run_tiny_shear(&dir);
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stdout}\n{stderr}");
    assert!(stdout.contains("direct_shear") && stdout.contains("peak shear stress"), "{stdout}");

    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out_dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["test"], "direct_shear");
    assert_eq!(summary["seed"], 3);
    assert!(summary["peak_strength_pa"].as_f64().unwrap() > 0.0, "{summary}");

    let mut history = csv::Reader::from_path(out_dir.join("history.csv")).unwrap();
    let header: Vec<String> = history.headers().unwrap().iter().map(str::to_string).collect();
    assert!(
        header.iter().any(|h| h == "shear_stress_pa") && header.iter().any(|h| h.ends_with("_m")),
        "{header:?}"
    );
    let rows: Vec<csv::StringRecord> = history.records().map(Result::unwrap).collect();
    assert!(!rows.is_empty());
    for r in &rows {
        assert_eq!(r.len(), header.len());
        for v in r {
            v.parse::<f64>().unwrap_or_else(|_| panic!("`{v}` is not a number"));
        }
    }

    let mut cracks = csv::Reader::from_path(out_dir.join("cracks.csv")).unwrap();
    let header: Vec<&str> = cracks.headers().unwrap().iter().collect();
    assert_eq!(header, rockdem_io::outputs::CRACK_COLUMNS);

    let specimen = rockdem_lab::specimen::Specimen::read(&out_dir.join("final.rds")).unwrap();
    assert_eq!(specimen.report.seed, 3);
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out_dir.join("genesis-report.json")).unwrap()).unwrap();
    assert_eq!(report["particles"].as_u64().unwrap() as usize, specimen.report.particles);
    // The summary carries its threshold analysis; the plot and the ParaView files are there.
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out_dir.join("summary.json")).unwrap()).unwrap();
    assert!(summary["thresholds"]["columns"].is_array(), "{}", summary["thresholds"]);
    // Each reported threshold names its method; a missing one says why for every method.
    let chosen = &summary["thresholds"]["chosen"];
    let methods = ["crack_count", "shear_stress_linearity", "normal_displacement_reversal"]
        .map(serde_json::Value::from);
    for key in ["ci", "cd"] {
        let p = &chosen[key];
        assert!(p.is_null() || methods.contains(&p["method"]), "{chosen}");
        assert!(!p.is_null() || chosen["why_not"].as_array().is_some_and(|w| !w.is_empty()), "{chosen}");
    }
    for f in ["stress.png", "stress.svg", "final_particles.vtu", "final_bonds.vtp", "final_cracks.vtp"] {
        assert!(out_dir.join(f).is_file(), "{f} missing");
    }
    let vtu = std::fs::read_to_string(out_dir.join("final_particles.vtu")).unwrap();
    assert!(
        vtu.contains(&format!("NumberOfPoints=\"{}\"", specimen.world.particles.len())),
        "{}",
        &vtu[..300]
    );

    assert_no_temporaries(&out_dir);
    std::fs::remove_dir_all(dir).unwrap();
}

/// `--check-rate` reruns the test at half the rate into `half-rate/` and writes into the
/// summary what it compared: the two peaks and CI and CD of the two summaries, exactly.
#[test]
fn the_rate_check_compares_the_two_runs_it_wrote() {
    let dir = scratch("rate-check");
    let (out_dir, out) = tiny_runs::run_tiny_with(&dir, "ucs", tiny_runs::TINY_UCS_BODY, &["--check-rate"]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{stdout}\n{}", String::from_utf8_lossy(&out.stderr));
    assert!(stdout.contains("at half the rate"), "{stdout}");
    let read = |p: &std::path::Path| -> serde_json::Value {
        serde_json::from_slice(&std::fs::read(p.join("summary.json")).unwrap()).unwrap()
    };
    let (full, half) = (read(&out_dir), read(&out_dir.join("half-rate")));
    let rc = &full["rate_check"];
    let peak = |s: &serde_json::Value| s["peak_strength_pa"].as_f64().unwrap();
    assert_eq!(rc["peak_full_pa"].as_f64(), Some(peak(&full)));
    assert_eq!(rc["peak_half_pa"].as_f64(), Some(peak(&half)));
    let change = (peak(&half) - peak(&full)) / peak(&full);
    assert!((rc["relative_change"].as_f64().unwrap() - change).abs() < 1e-12, "{rc}");
    // The half-rate run is the same test at half the strain rate.
    let rate = |s: &serde_json::Value| s["conditions"]["strain_rate_per_s"].as_f64().unwrap();
    assert_eq!(rate(&half), 0.5 * rate(&full));
    for key in ["ci", "cd"] {
        let pct = |s: &serde_json::Value| s["thresholds"]["chosen"][key]["percent_of_peak"].as_f64();
        match (pct(&full), pct(&half)) {
            (Some(a), Some(b)) => {
                assert_eq!(rc[key]["full_percent"].as_f64(), Some(a), "{rc}");
                assert_eq!(rc[key]["half_percent"].as_f64(), Some(b), "{rc}");
                assert!((rc[key]["moved_points"].as_f64().unwrap() - (b - a)).abs() < 1e-12, "{rc}");
            }
            _ => assert!(rc[key].is_null(), "{key} compared without both runs: {rc}"),
        }
    }
    assert_no_temporaries(&out_dir);
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_bad_test_file_fails_before_any_work() {
    let dir = scratch("bad");
    std::fs::write(dir.join("bad.toml"), "test = \"ucs\"\nmaterial = \"nope.toml\"\n").unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_rockdem"))
        .arg("run")
        .arg(dir.join("bad.toml"))
        .arg("--out")
        .arg(dir.join("out"))
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("bad.toml:2:12") && err.contains("nope.toml") && !err.contains("panicked"), "{err}");
    assert!(!dir.join("out").exists(), "the output folder was made for a bad file");
    std::fs::remove_dir_all(dir).unwrap();
}
