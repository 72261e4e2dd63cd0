//! `rockdem thresholds` from the outside: a synthetic count with known rate changes gives CI
//! and CD near the truth (against stress, and against displacement in a `rockdem run`-like
//! history), and malformed files are refused with the file, row and column named, never with
//! a panic.

#[path = "support/paths.rs"]
mod paths;
use paths::scratch;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn thresholds(file: &Path, extra: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rockdem"))
        .arg("thresholds")
        .arg(file)
        .args(extra)
        .output()
        .expect("rockdem runs")
}

fn write(name: &str, text: &str) -> PathBuf {
    let path = scratch(name).join("data.csv");
    std::fs::write(&path, text).unwrap();
    path
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn f(x: &serde_json::Value) -> f64 {
    x.as_f64().unwrap_or_else(|| panic!("not a number: {x}"))
}

/// A small deterministic jitter in [0, 1).
fn jitter(i: u64) -> f64 {
    let h = (i.wrapping_add(1)).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 11;
    h as f64 / (1u64 << 53) as f64
}

/// Cumulative count with rate 0.02/MPa below 40 MPa, 2/MPa to 80 MPa, 12/MPa to the peak at
/// 100 MPa, then a post-peak drop of the stress; rounded down to whole cracks with jitter.
fn synthetic_stress_csv() -> String {
    let mut s = String::from("# synthetic compression test\nstep,axial stress [MPa],cracks [-]\n");
    let rate = |sigma: f64| {
        0.02 * sigma.min(40.0) + 2.0 * (sigma.clamp(40.0, 80.0) - 40.0) + 12.0 * (sigma.max(80.0) - 80.0)
    };
    let n = 500;
    let mut last = 0.0f64;
    for i in 0..=n {
        let sigma = 100.0 * i as f64 / n as f64;
        let c = (rate(sigma) + jitter(i)).floor().max(last);
        last = c;
        let _ = writeln!(s, "{i},{sigma},{c}");
    }
    for j in 1..=20 {
        let sigma = 100.0 - 2.0 * j as f64;
        last += 5.0;
        let _ = writeln!(s, "{},{sigma},{last}", n + j);
    }
    s
}

#[test]
fn a_synthetic_count_against_stress_gives_ci_and_cd_near_the_truth() {
    let path = write("stress", &synthetic_stress_csv());
    let args = ["--count", "cracks", "--stress", "axial stress", "--json"];
    let out = thresholds(&path, &args);
    assert!(out.status.success(), "{}", stderr(&out));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("the output is JSON");
    let (ci, cd) = (&v["ci"], &v["cd"]);
    assert!((f(&ci["stress"]) / 1e6 - 40.0).abs() < 3.0, "{ci}");
    assert!((f(&cd["stress"]) / 1e6 - 80.0).abs() < 3.0, "{cd}");
    assert!((f(&ci["percent_of_peak"]) - 40.0).abs() < 3.0, "{ci}");
    assert!((f(&v["peak_stress"]) - 100e6).abs() < 1.0);
    assert_eq!(v["peak_index"], 500);
    // The header is on line 2 (after a comment), so data index 500 is line 503.
    assert_eq!(v["peak_row"], 503);
    assert_eq!(v["stress_column"]["unit"], "MPa");
    assert_eq!(v["x_kind"], "pressure");
    let lo = f(&ci["stress_interval"][0]);
    let hi = f(&ci["stress_interval"][1]);
    assert!(lo <= f(&ci["stress"]) + 1.0 && f(&ci["stress"]) <= hi + 1.0, "{ci}");
    assert!(v["fit"]["breakpoints"].as_array().unwrap().len() >= 2, "{}", v["fit"]);
    assert!(v["why_not"].as_array().unwrap().is_empty(), "{}", v["why_not"]);

    // The same seed gives the same intervals.
    let again = thresholds(&path, &args);
    assert_eq!(out.stdout, again.stdout);

    // The table names both thresholds in MPa.
    let out = thresholds(&path, &args[..4]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("crack initiation CI"), "{text}");
    assert!(text.contains("crack damage CD"), "{text}");
    assert!(text.contains("MPa"), "{text}");
    assert!(text.contains("segment(s) chosen by BIC"), "{text}");
}

/// A direct-shear `history.csv` (columns of `rockdem run`): τ rises concavely to a peak at
/// 1 mm of shear displacement, then softens; cracks start at 0.3 mm and accelerate at 0.7 mm.
fn shear_history_csv() -> String {
    let mut s = String::from(
        "step,time_s,shear_displacement_m,normal_displacement_m,shear_stress_pa,normal_stress_pa,\
         cracks_total,cracks_tension,cracks_shear\n",
    );
    let peak = 8e6;
    let n = 400;
    for i in 0..=n + 100 {
        let d = 1e-3 * i as f64 / n as f64; // to 1.25 mm
        let u = d / 1e-3;
        let tau =
            if u <= 1.0 { peak * (1.0 - (1.0 - u) * (1.0 - u)) } else { peak * (1.0 - 0.8 * (u - 1.0)) };
        let mm = d * 1e3;
        let c = 400.0 * (mm.clamp(0.3, 0.7) - 0.3) + 2400.0 * (mm.max(0.7) - 0.7);
        let c = (c + jitter(i)).floor();
        let _ = writeln!(s, "{},{},{d},0,{tau},2e6,{c},{},{}", i * 100, i as f64 * 1e-4, c, 0);
    }
    s
}

#[test]
fn a_run_history_against_shear_displacement() {
    let path = write("shear", &shear_history_csv());
    let args =
        ["--count", "cracks_total", "--stress", "shear_stress_pa", "--x", "shear_displacement_m", "--json"];
    let out = thresholds(&path, &args);
    assert!(out.status.success(), "{}", stderr(&out));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("the output is JSON");
    let (ci, cd) = (&v["ci"], &v["cd"]);
    assert!((f(&ci["abscissa"]) - 0.3e-3).abs() < 0.03e-3, "{ci}");
    assert!((f(&cd["abscissa"]) - 0.7e-3).abs() < 0.03e-3, "{cd}");
    // τ at 0.3 mm is 1 − 0.7² = 51% of the peak; at 0.7 mm 91%.
    assert!((f(&ci["percent_of_peak"]) - 51.0).abs() < 4.0, "{ci}");
    assert!((f(&cd["percent_of_peak"]) - 91.0).abs() < 3.0, "{cd}");
    assert_eq!(v["x_column"]["unit"], "m");
    assert_eq!(v["x_kind"], "length");
    assert_eq!(v["stress_column"]["unit"], "Pa");
    assert_eq!(v["peak_row"], 402);

    let out = thresholds(&path, &args[..6]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("abscissa"), "{text}");
    assert!(text.contains("0.3 mm"), "{text}");
}

#[test]
fn malformed_files_are_refused_with_file_row_and_column() {
    let base = "x [mm],stress [MPa],n\n";
    let good: String = (0..40).map(|i| format!("{i},{},{}\n", i as f64 * 2.0, i / 2)).collect();

    // Missing column: the columns there are are listed.
    let path = write("missing", &format!("{base}{good}"));
    let out = thresholds(&path, &["--count", "cracks", "--stress", "stress"]);
    assert!(!out.status.success());
    let e = stderr(&out);
    assert!(e.contains("data.csv") && e.contains("no column `cracks`"), "{e}");
    assert!(e.contains("x [mm], stress [MPa], n"), "{e}");
    assert!(!e.contains("panicked"), "{e}");

    // A non-numeric cell on line 5.
    let mut bad = good.clone().lines().map(String::from).collect::<Vec<_>>();
    bad[3] = "3,6,lots".into();
    let path = write("cell", &format!("{base}{}\n", bad.join("\n")));
    let out = thresholds(&path, &["--count", "n", "--stress", "stress"]);
    assert!(!out.status.success());
    let e = stderr(&out);
    assert!(e.contains("data.csv: row 5, column `n`: `lots` is not a number"), "{e}");

    // A decreasing abscissa before the peak, on line 11.
    let mut bad = good.clone().lines().map(String::from).collect::<Vec<_>>();
    bad[9] = "7.5,18,4".into();
    let path = write("decreasing", &format!("{base}{}\n", bad.join("\n")));
    let out = thresholds(&path, &["--count", "n", "--stress", "stress", "--x", "x"]);
    assert!(!out.status.success());
    let e = stderr(&out);
    assert!(e.contains("data.csv: row 11, column `x [mm]`"), "{e}");
    assert!(e.contains("must not decrease"), "{e}");
    assert!(!e.contains("panicked"), "{e}");

    // A decreasing stress used as the abscissa: named, with the hint to pass --x.
    let mut bad = good.clone().lines().map(String::from).collect::<Vec<_>>();
    bad[20] = "20,30,10".into();
    let path = write("stress-dip", &format!("{base}{}\n", bad.join("\n")));
    let out = thresholds(&path, &["--count", "n", "--stress", "stress"]);
    assert!(!out.status.success());
    let e = stderr(&out);
    assert!(e.contains("data.csv: row 22, column `stress [MPa]`"), "{e}");
    assert!(e.contains("--x"), "{e}");

    // A decreasing count.
    let mut bad = good.clone().lines().map(String::from).collect::<Vec<_>>();
    bad[15] = "15,30,1".into();
    let path = write("count", &format!("{base}{}\n", bad.join("\n")));
    let out = thresholds(&path, &["--count", "n", "--stress", "stress"]);
    assert!(!out.status.success());
    let e = stderr(&out);
    assert!(e.contains("data.csv: row 17, column `n`") && e.contains("count must not decrease"), "{e}");

    // Too few rows, and an abscissa of the wrong kind.
    let path = write("short", &format!("{base}0,0,0\n1,1,1\n"));
    let out = thresholds(&path, &["--count", "n", "--stress", "stress"]);
    assert!(!out.status.success());
    let e = stderr(&out);
    assert!(e.contains("data.csv") && e.contains("rows up to the peak"), "{e}");
    let path = write("kind", &format!("x [kg],stress [MPa],n\n{good}"));
    let out = thresholds(&path, &["--count", "n", "--stress", "stress", "--x", "x"]);
    assert!(!out.status.success());
    let e = stderr(&out);
    assert!(e.contains("column `x [kg]`: unit [kg]"), "{e}");
    assert!(!e.contains("panicked"), "{e}");
}
