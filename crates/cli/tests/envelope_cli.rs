//! `rockdem envelope` from the outside: the example triaxial series gives JSON whose fits
//! reproduce the data, and malformed files are refused with the file, row and column named,
//! never with a panic.

#[path = "support/paths.rs"]
mod paths;
use paths::scratch;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const TRIAXIAL: &str =
    concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/data/synthetic-rock/triaxial.csv");

fn envelope(file: &Path, extra: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rockdem"))
        .arg("envelope")
        .arg(file)
        .args(extra)
        .output()
        .expect("rockdem runs")
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

const EXAMPLE_ARGS: [&str; 6] = ["--sigma3", "sigma3_mpa", "--sigma1", "sigma1_peak_mpa", "--units", "MPa"];

#[test]
fn the_example_series_gives_json_whose_fits_reproduce_the_data() {
    let mut args = EXAMPLE_ARGS.to_vec();
    args.push("--json");
    let out = envelope(Path::new(TRIAXIAL), &args);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(!stderr(&out).contains("warning"), "{}", stderr(&out));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("the output is JSON");
    assert_eq!(v["points"], 5);
    assert_eq!(v["sigma3_column"]["unit"], "MPa");
    let mc = &v["mohr_coulomb"];
    let hb = &v["hoek_brown"];
    let eq = &v["equivalent_mohr_coulomb"];
    let f = |x: &serde_json::Value| x.as_f64().unwrap_or_else(|| panic!("not a number: {x}"));
    assert!(f(&mc["r_squared"]) > 0.9, "{mc}");
    assert!(f(&hb["r_squared"]) > 0.9, "{hb}");
    // Sensible magnitudes for a weak rock of UCS ≈ 12 MPa.
    assert!((20.0..50.0).contains(&f(&mc["phi_deg"])), "{mc}");
    assert!((5.0..30.0).contains(&f(&hb["sigma_ci_mpa"])), "{hb}");
    assert!(f(&hb["mi"]) > 1.0, "{hb}");
    assert!((f(&eq["sigma3_max_mpa"]) - f(&hb["sigma_ci_mpa"]) / 4.0).abs() < 1e-9);
    assert_eq!(eq["sigma3_max_default"], true);
    // The fitted σ1 in `data` is the data to within a few MPa, and in the file's order.
    let data = v["data"].as_array().unwrap();
    let sigma3 = [0.0, 0.5, 1.0, 2.0, 4.0];
    let sigma1 = [12.40, 18.00, 20.85, 24.90, 30.31];
    for (i, d) in data.iter().enumerate() {
        assert_eq!(d["row"], i as u64 + 2, "the header is row 1");
        assert!((f(&d["sigma3_mpa"]) - sigma3[i]).abs() < 1e-12);
        assert!((f(&d["sigma1_mpa"]) - sigma1[i]).abs() < 1e-12);
        for key in ["mohr_coulomb_sigma1_mpa", "hoek_brown_sigma1_mpa"] {
            assert!((f(&d[key]) - sigma1[i]).abs() < 3.0, "{key} at row {}: {d}", i + 2);
        }
    }
    // The table says the same.
    let out = envelope(Path::new(TRIAXIAL), &EXAMPLE_ARGS);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8_lossy(&out.stdout);
    for needle in ["Mohr-Coulomb", "Hoek-Brown", "equivalent Mohr-Coulomb", "(σci/4)", "MPa", "°"] {
        assert!(text.contains(needle), "{needle} missing:\n{text}");
    }
}

#[test]
fn bracket_units_need_no_option_and_agree_with_units_mpa() {
    let dir = scratch("brackets");
    let file = dir.join("kpa.csv");
    std::fs::write(
        &file,
        "sigma3 [kPa],sigma1 [kPa]\n0,12400\n500,18000\n1000,20850\n2000,24900\n4000,30310\n",
    )
    .unwrap();
    let out = envelope(
        &file,
        &["--sigma3", "sigma3", "--sigma1", "sigma1 [kPa]", "--json", "--sigma3-max", "2MPa"],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let mut args = EXAMPLE_ARGS.to_vec();
    args.extend(["--json", "--sigma3-max", "2"]);
    let reference: serde_json::Value =
        serde_json::from_slice(&envelope(Path::new(TRIAXIAL), &args).stdout).unwrap();
    for (part, key) in
        [("mohr_coulomb", "cohesion_mpa"), ("hoek_brown", "mi"), ("equivalent_mohr_coulomb", "phi_deg")]
    {
        let (a, b) = (v[part][key].as_f64().unwrap(), reference[part][key].as_f64().unwrap());
        assert!((a - b).abs() <= 1e-9 * b.abs(), "{part}.{key}: {a} vs {b}");
    }
    assert_eq!(v["equivalent_mohr_coulomb"]["sigma3_max_mpa"], 2.0);
    assert_eq!(v["equivalent_mohr_coulomb"]["sigma3_max_default"], false);
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn mpa_columns_read_without_units_get_a_warning() {
    let out = envelope(Path::new(TRIAXIAL), &EXAMPLE_ARGS[..4]);
    assert!(out.status.success(), "{}", stderr(&out));
    let err = stderr(&out);
    assert!(err.contains("warning:") && err.contains("--units MPa") && err.contains("sigma3_mpa"), "{err}");
}

/// Runs on a file with `text`, expects a failure without a panic, returns stderr.
fn refused(dir: &Path, name: &str, text: &str, args: &[&str]) -> (PathBuf, String) {
    let file = dir.join(name);
    std::fs::write(&file, text).unwrap();
    let out = envelope(&file, args);
    let err = stderr(&out);
    assert!(!out.status.success(), "{name} was accepted");
    assert!(!err.contains("panicked"), "{name}: {err}");
    assert!(err.contains(&file.display().to_string()), "{name}: the file is not named: {err}");
    (file, err)
}

#[test]
fn malformed_files_are_refused_with_file_row_and_column() {
    let dir = scratch("malformed");
    let args = ["--sigma3", "s3", "--sigma1", "s1", "--units", "MPa"];

    let (_, err) = refused(&dir, "missing.csv", "test,s3,peak\n1,0,10\n2,1,15\n3,2,19\n", &args);
    assert!(err.contains("no column `s1`") && err.contains("test, s3, peak"), "{err}");

    let (_, err) = refused(&dir, "text.csv", "s3,s1\n0,10\n1,15\n2,abc\n3,22\n", &args);
    assert!(err.contains("row 4, column `s1`: `abc` is not a number"), "{err}");

    let (_, err) = refused(&dir, "empty.csv", "", &args);
    assert!(err.contains("empty"), "{err}");

    let (_, err) = refused(&dir, "header-only.csv", "s3,s1\n", &args);
    assert!(err.contains("no data rows"), "{err}");

    let (_, err) = refused(&dir, "ragged.csv", "s3,s1\n0,10\n1\n", &args);
    assert!(err.contains("row 3") && err.contains("1 cell, but the header has 2"), "{err}");

    let (_, err) = refused(
        &dir,
        "unit.csv",
        "s3 [furlong],s1 [MPa]\n0,10\n1,15\n2,19\n",
        &["--sigma3", "s3", "--sigma1", "s1"],
    );
    assert!(err.contains("column `s3 [furlong]`") && err.contains("unknown unit `furlong`"), "{err}");

    let (_, err) = refused(&dir, "below.csv", "s3,s1\n0,10\n5,4\n2,19\n", &args);
    assert!(err.contains("row 3") && err.contains("is below σ3"), "{err}");

    let (_, err) = refused(&dir, "negative.csv", "s3,s1\n0,10\n-1,8\n2,19\n", &args);
    assert!(err.contains("row 3, column `s3`") && err.contains("negative"), "{err}");

    let (_, err) = refused(&dir, "one.csv", "s3,s1\n2,10\n", &args);
    assert!(err.contains("at least 2 points"), "{err}");

    let file = dir.join("missing-file.csv");
    let out = envelope(&file, &args);
    assert!(
        !out.status.success()
            && stderr(&out).contains("missing-file.csv")
            && !stderr(&out).contains("panicked")
    );

    let file = dir.join("ok.csv");
    std::fs::write(&file, "s3,s1\n0,10\n1,15\n2,19\n").unwrap();
    let out = envelope(&file, &["--sigma3", "s3", "--sigma1", "s1", "--units", "mm"]);
    assert!(!out.status.success() && stderr(&out).contains("--units mm"), "{}", stderr(&out));
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn two_tests_give_mohr_coulomb_and_say_why_there_is_no_hoek_brown() {
    let dir = scratch("two");
    let file = dir.join("two.csv");
    std::fs::write(&file, "s3,s1\n0,10\n2,18\n").unwrap();
    let out = envelope(&file, &["--sigma3", "s3", "--sigma1", "s1", "--units", "MPa", "--json"]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stderr(&out).contains("Hoek-Brown needs at least 3 points"), "{}", stderr(&out));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(v["hoek_brown"].is_null() && v["equivalent_mohr_coulomb"].is_null());
    assert!(v["hoek_brown_error"].as_str().unwrap().contains("at least 3 points"));
    assert!((v["mohr_coulomb"]["slope"].as_f64().unwrap() - 4.0).abs() < 1e-12);
    std::fs::remove_dir_all(dir).unwrap();
}
