//! The outputs of `rockdem calibrate`, from a synthetic calibration (no simulation): the
//! calibrated material file reads back as the calibrated material with every comment kept,
//! and the report folder holds the summary with the right errors, the figures and a
//! self-contained page.

#[path = "support/paths.rs"]
mod paths;
use paths::scratch;

use rockdem_io::calibration_report::{self, Inputs, MATERIAL_FILE};
use rockdem_io::material_file;
use rockdem_io::material_writer::{Origin, calibrated_material, quantity_text};
use rockdem_lab::calibration::driver::{Budget, Calibrated, Problem, Search, Stop, Varied};
use rockdem_lab::calibration::journal::EvaluationRecord;
use rockdem_lab::calibration::parameter::{self, Parameter, Quantity, Ties, apply};
use rockdem_lab::calibration::target::{Property, Target};
use rockdem_lab::material::Material;
use serde_json::Value;
use std::collections::HashSet;
use std::path::{Path, PathBuf};

const EXAMPLE: &str = include_str!("../../../examples/materials/synthetic-rock.toml");

fn parse(text: &str) -> Material {
    material_file::parse(text, "rock.toml", "rock").unwrap_or_else(|e| panic!("{e}\n{text}"))
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs())
}

fn origin() -> Origin<'static> {
    Origin {
        calibration_file: Path::new("calibrations/rock.toml"),
        targets: 4,
        mean_abs_error_percent: 1.234,
    }
}

/// The comment of each line (from its `#`), for the lines that have one.
fn comments(text: &str) -> Vec<&str> {
    text.lines().filter_map(|l| l.find('#').map(|i| &l[i..])).collect()
}

/// Values no one would type, so the written digits matter.
fn odd_values() -> Vec<(Parameter, f64)> {
    vec![
        (Parameter::FlatJointModulus, 7.831_428_571e9),
        (Parameter::FlatJointStiffnessRatio, 2.345_678_9),
        (Parameter::TensileStrength, 4.251_234_5e6),
        (Parameter::Cohesion, 8.123_456_7e6),
        (Parameter::FrictionAngle, 52.345_678_f64.to_radians()),
        (Parameter::FlatJointFriction, 0.512_345_67),
        (Parameter::InstallationGap, 4.321_098_7e-5),
        // Absent from the example file: the key is inserted.
        (Parameter::StrengthCap, 23.456_789e6),
    ]
}

#[test]
fn quantities_are_written_in_their_natural_units() {
    assert_eq!(quantity_text(7.831e9, Quantity::Pressure), "7.831 GPa");
    assert_eq!(quantity_text(4.25e6, Quantity::Pressure), "4.25 MPa");
    assert_eq!(quantity_text(52.3_f64.to_radians(), Quantity::Angle), "52.3 deg");
    assert_eq!(quantity_text(4e-5, Quantity::Length), "0.04 mm");
    assert_eq!(quantity_text(0.46, Quantity::Number), "0.46");
    assert_eq!(quantity_text(2.0, Quantity::Number), "2.0");
    assert_eq!(quantity_text(7e9, Quantity::Pressure), "7 GPa");
    // A value off any round number takes the digits it needs to read back within 1e-6.
    assert_eq!(quantity_text(7.831_428_571e9, Quantity::Pressure), "7.83143 GPa");
    assert_eq!(quantity_text(1.000_001_49e9, Quantity::Pressure), "1.000001 GPa");
}

/// A tensile fraction is written as the tensile strength it makes (the file has no fraction
/// key), and a slit fraction with the bonded fraction that keeps the fractions summing to one:
/// the file reads back as the material the calibration tested.
#[test]
fn derived_parameters_are_written_as_the_material_file_values_they_make() {
    let start = parse(EXAMPLE);
    let ties = Ties::of(&start);
    let values = [
        (Parameter::Cohesion, 11.0e6),
        (Parameter::TensileFraction, 0.12),
        (Parameter::FrictionAngle, 22f64.to_radians()),
        (Parameter::SlitFraction, 0.15),
    ];
    let written = parameter::file_values(&start, &ties, &values);
    let text = calibrated_material(EXAMPLE, &written, &ties, &origin()).unwrap();
    assert!(!text.contains("tensile_fraction"), "{text}");
    let back = parse(&text);
    let want = apply(&start, &ties, &values);
    let sigma_c = 0.12 * 11.0e6 / 22f64.to_radians().tan();
    for (p, expected) in [
        (Parameter::TensileStrength, sigma_c),
        (Parameter::TensileFraction, 0.12),
        (Parameter::SlitFraction, 0.15),
        (Parameter::Cohesion, 11.0e6),
    ] {
        let (got, applied) = (p.get(&back).unwrap(), p.get(&want).unwrap());
        assert!(
            close(got, expected, 1e-6) && close(applied, expected, 1e-12),
            "{}: {got}, {applied}",
            p.key()
        );
    }
}

#[test]
fn calibrated_material_reads_back_as_the_calibrated_one_with_its_comments() {
    let start = parse(EXAMPLE);
    let ties = Ties::of(&start);
    assert!(ties.linear_modulus && ties.linear_stiffness_ratio && ties.linear_friction && ties.wall_modulus);
    let values = odd_values();
    let text = calibrated_material(EXAMPLE, &values, &ties, &origin()).unwrap();
    println!("{text}");
    let back = parse(&text);
    let want = apply(&start, &ties, &values);
    for p in Parameter::ALL {
        let (got, expected) = (p.get(&back).unwrap(), p.get(&want).unwrap());
        assert!(close(got, expected, 1e-6), "{}: {got} != {expected}", p.key());
    }
    assert!(close(back.wall.emod, want.wall.emod, 1e-6));
    // Everything else is exactly the starting material's: the parameters as read back,
    // applied to it, give the file's material bit for bit (the packing vessel included).
    let read: Vec<(Parameter, f64)> = values.iter().map(|&(p, _)| (p, p.get(&back).unwrap())).collect();
    assert_eq!(back, apply(&start, &ties, &read));
    assert_eq!(back.packing.wall_emod, start.packing.wall_emod);

    // Every comment is kept, and every line that held no calibrated value is unchanged.
    for c in comments(EXAMPLE) {
        assert!(text.contains(c), "comment lost: {c}");
    }
    let changed = ["effective_modulus", "stiffness_ratio", "friction =", "tensile_strength", "cohesion"];
    let changed = |l: &str| {
        changed.iter().any(|k| l.starts_with(k))
            || l.starts_with("friction_angle")
            || l.starts_with("installation_gap")
    };
    let out: HashSet<&str> = text.lines().collect();
    for l in EXAMPLE.lines().filter(|l| !changed(l)) {
        assert!(out.contains(l), "line changed or lost: {l}");
    }
    // Each changed value says what it was, ahead of its own comment, which keeps its column
    // where the value leaves room.
    assert!(text.contains(
        "effective_modulus = \"7.83143 GPa\" # calibrated (was \"6.45 GPa\") # published set: flat_joint.effective_modulus"
    ));
    let line = |t: &'static str, start: &str| t.lines().find(|l| l.starts_with(start)).unwrap();
    let text: &'static str = text.leak();
    for (key, new, was) in [
        ("friction_angle = ", "\"52.3457 deg\"", "\"49.5 deg\""),
        ("stiffness_ratio = ", "2.34568", "2.1"),
        ("cohesion = ", "\"8.12346 MPa\"", "\"7.15 MPa\""),
    ] {
        let (before, after) = (line(EXAMPLE, key), line(text, key));
        assert!(after.starts_with(&format!("{key}{new} ")), "{after}");
        assert_eq!(after.find('#'), before.find('#'), "{before}\n{after}");
        let comment = &before[before.find('#').unwrap()..];
        assert!(after.ends_with(&format!("# calibrated (was {was}) {comment}")), "{after}");
    }
    // The header says where it came from and how good it is.
    assert!(text.starts_with("# Calibrated material file, written by `rockdem calibrate`"));
    assert!(text.contains("calibrations/rock.toml"));
    assert!(text.contains("Mean absolute error over the 4 targets: 1.23 %"));
    assert!(text.contains(
        "[packing]\nwall_modulus = \"6.45 GPa\" # not calibrated: the starting linear modulus, which the calibration packed with\ncloud_porosity"
    ));
}

#[test]
fn recalibrating_a_calibrated_file_replaces_its_header_and_notes() {
    let start = parse(EXAMPLE);
    let ties = Ties::of(&start);
    let once = calibrated_material(EXAMPLE, &odd_values(), &ties, &origin()).unwrap();
    let again = [(Parameter::Cohesion, 9e6)];
    let twice = calibrated_material(&once, &again, &Ties::of(&parse(&once)), &origin()).unwrap();
    assert_eq!(twice.matches("written by `rockdem calibrate`").count(), 1, "{twice}");
    assert!(
        twice.contains(
            "cohesion = \"9 MPa\"             # calibrated (was \"8.12346 MPa\") # published set: cohesion"
        ),
        "{twice}"
    );
    assert_eq!(twice.matches("# calibrated (was").count(), once.matches("# calibrated (was").count());
    assert_eq!(parse(&twice).bonding, apply(&parse(&once), &Ties::default(), &again).bonding);
}

#[test]
fn platens_and_packing_follow_as_the_file_says() {
    // A [wall] that gives the linear modulus follows it; a packing wall modulus given is kept.
    let text = EXAMPLE.replace(
        "# [wall] not given: platens use the linear modulus, stiffness ratio 1 and no friction.",
        "[wall]\neffective_modulus = \"6.45 GPa\" # as the grains",
    );
    let text = text.replace(
        "# pressure_tolerance, ratio_limit",
        "wall_modulus = \"20 GPa\"\n# pressure_tolerance, ratio_limit",
    );
    let start = parse(&text);
    let ties = Ties::of(&start);
    assert!(ties.wall_modulus);
    let values = [(Parameter::FlatJointModulus, 8e9)];
    let out = calibrated_material(&text, &values, &ties, &origin()).unwrap();
    let back = parse(&out);
    assert_eq!(back.wall.emod, 8e9);
    assert_eq!(back.linear.emod, 8e9);
    assert_eq!(back.packing.wall_emod, 20e9);
    assert!(out.contains(
        "[wall]\neffective_modulus = \"8 GPa\"    # calibrated (was \"6.45 GPa\") # as the grains"
    ));
    assert!(!out.contains("not calibrated"));
    assert_eq!(back, apply(&start, &ties, &values));

    // A file without [packing] gets one for the pinned packing wall modulus.
    let (head, rest) = EXAMPLE.split_once("[packing]").unwrap();
    let text = format!("{head}{}", &rest[rest.find("[linear]").unwrap()..]);
    let start = parse(&text);
    let ties = Ties::of(&start);
    let out = calibrated_material(&text, &values, &ties, &origin()).unwrap();
    assert!(out.contains("\n[packing]\nwall_modulus = \"6.45 GPa\" # not calibrated"), "{out}");
    assert_eq!(parse(&out), apply(&start, &ties, &values));
}

#[test]
fn a_calibrated_key_absent_from_its_table_is_inserted() {
    let text = EXAMPLE
        .replace("friction = 0.46                # published set: friction (ball-ball", "# (ball-ball");
    assert!(material_file::parse(&text, "rock.toml", "rock").is_err(), "linear.friction is required");
    let out = calibrated_material(&text, &[(Parameter::LinearFriction, 0.55)], &Ties::default(), &origin())
        .unwrap();
    assert_eq!(parse(&out).linear.friction, 0.55);
    assert!(out.contains("friction = 0.55 # calibrated (not in the starting file)"));
    // A table that is not there is an error, not a new table.
    let no_linear = EXAMPLE.replace("[linear]", "[linear_gone]");
    let e = calibrated_material(&no_linear, &[(Parameter::LinearFriction, 0.5)], &Ties::default(), &origin());
    assert!(e.unwrap_err().to_string().contains("no [linear] table"));
}

// --- The report folder -----------------------------------------------------------------------

fn target(name: &str, property: Property, value: f64) -> Target {
    Target { name: name.into(), property, value, weight: 1.0 }
}

fn varied() -> Vec<Varied> {
    vec![
        Varied { parameter: Parameter::TensileStrength, lower: 1e6, upper: 20e6, start: 3.6e6 },
        Varied { parameter: Parameter::FlatJointModulus, lower: 1e9, upper: 30e9, start: 6.45e9 },
        Varied { parameter: Parameter::Cohesion, lower: 1e6, upper: 50e6, start: 7.15e6 },
        Varied { parameter: Parameter::FrictionAngle, lower: 0.3, upper: 1.3, start: 49.5_f64.to_radians() },
    ]
}

fn problem(targets: Vec<Target>) -> Problem {
    Problem {
        varied: varied(),
        targets,
        envelope_sigma3: Vec::new(),
        seeds: vec![11, 12, 13],
        budget: Budget { evaluations: 40, wall_clock_s: Some(3600.0) },
        stage_iterations: 4,
        stage_tolerance: 0.02,
        search: Search::Staged,
    }
}

/// A made-up history: staged evaluations that measure some targets, then a refinement that
/// measures all of them and closes in on `truth` (the laboratory values), slowly.
fn history(p: &Problem) -> Vec<EvaluationRecord> {
    let n = p.targets.len();
    let stages = ["tension", "tension", "elasticity", "compression", "compression", "friction"];
    let mut out = Vec::new();
    for i in 0..20 {
        let stage = stages.get(i).copied().unwrap_or("refinement");
        let complete = i >= stages.len() || i == 1;
        let off = 0.02 + 0.4 * 0.75f64.powi(i as i32) * if i % 3 == 0 { 1.3 } else { 1.0 };
        let achieved: Vec<Option<f64>> = (0..n)
            .map(|k| {
                let measured = complete || k % 2 == i % 2;
                measured.then(|| p.targets[k].value * (1.0 + off * if k % 2 == 0 { 1.0 } else { -0.6 }))
            })
            .collect();
        let spread = achieved.iter().map(|a| a.map(|a| 0.02 * a)).collect();
        let objective = rockdem_lab::calibration::driver::objective(&p.targets, &achieved);
        out.push(EvaluationRecord {
            index: i,
            stage: stage.into(),
            x: p.varied.iter().map(|v| v.start * (1.0 + 0.01 * i as f64)).collect(),
            achieved,
            spread,
            objective,
            complete,
            elapsed_s: 30.0 * (i + 1) as f64,
            failed: None,
        });
    }
    out
}

fn calibrated(p: &Problem) -> Calibrated {
    let history = history(p);
    let best = history
        .iter()
        .filter(|r| r.complete)
        .min_by(|a, b| a.objective.total_cmp(&b.objective))
        .unwrap()
        .clone();
    Calibrated { best, history, stop: Stop::Evaluations }
}

const CALIBRATION: &str = "# A calibration of the synthetic rock.\nmaterial = \"synthetic-rock.toml\"\nseeds = [11, 12, 13]\n\
[targets]\nucs = \"60 MPa\" # <laboratory> & co\n";

/// Writes the outputs of a calibration with `targets` into a fresh folder.
fn write(
    name: &str,
    targets: Vec<Target>,
    setup: impl FnOnce(&Path),
) -> (PathBuf, Problem, Calibrated, String) {
    let dir = scratch(name);
    setup(&dir);
    let p = problem(targets);
    let c = calibrated(&p);
    let ties = Ties::of(&parse(EXAMPLE));
    let path = Path::new("calibrations/synthetic.toml");
    let material = calibration_report::material_file(EXAMPLE, &parse(EXAMPLE), &ties, path, &p, &c).unwrap();
    let inputs = Inputs {
        calibration_file: path,
        calibration_text: CALIBRATION,
        problem: &p,
        calibrated: &c,
        material_text: &material,
        session_s: 123.4,
    };
    calibration_report::write(&dir, &inputs).unwrap();
    (dir, p, c, material)
}

fn with_peaks() -> Vec<Target> {
    vec![
        target("ucs", Property::Ucs, 60e6),
        target("youngs_modulus", Property::YoungsModulus, 10e9),
        target("poissons_ratio", Property::PoissonsRatio, 0.25),
        target("brazilian_strength", Property::DirectTensionStrength, 5e6),
        target("peak", Property::Peak { sigma3: 5e6 }, 85e6),
        target("peak", Property::Peak { sigma3: 10e6 }, 105e6),
    ]
}

fn check_png(path: &Path) {
    let decoder = png::Decoder::new(std::fs::File::open(path).unwrap());
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!((info.width, info.height), (1200, 800), "{}", path.display());
    let colours: HashSet<&[u8]> = buf[..info.buffer_size()].chunks(3).collect();
    assert!(colours.len() >= 5, "{}: only {} colours", path.display(), colours.len());
}

fn check_svg(path: &Path, texts: &[&str]) {
    let svg = std::fs::read_to_string(path).unwrap();
    let doc = roxmltree::Document::parse(&svg).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert_eq!(doc.root_element().tag_name().name(), "svg");
    for t in texts {
        assert!(svg.contains(t), "{}: no {t:?}", path.display());
    }
}

/// The page without its data URIs.
fn outside_data_uris(html: &str) -> String {
    let mut rest = html;
    let mut out = String::new();
    while let Some(i) = rest.find("data:") {
        out.push_str(&rest[..i]);
        let end = rest[i..].find('"').map_or(rest.len(), |j| i + j);
        rest = &rest[end..];
    }
    out.push_str(rest);
    out
}

#[test]
fn the_report_folder_holds_every_output() {
    let (dir, p, c, material) = write("peaks", with_peaks(), |_| {});
    for f in [
        MATERIAL_FILE,
        "summary.json",
        "convergence.png",
        "convergence.svg",
        "envelope.png",
        "envelope.svg",
        "report.html",
    ] {
        assert!(dir.join(f).is_file(), "no {f}");
    }
    assert_eq!(std::fs::read_to_string(dir.join(MATERIAL_FILE)).unwrap(), material);

    // The errors, computed here from the best evaluation.
    let s: Value = serde_json::from_slice(&std::fs::read(dir.join("summary.json")).unwrap()).unwrap();
    let errors: Vec<f64> = p
        .targets
        .iter()
        .zip(&c.best.achieved)
        .map(|(t, a)| 100.0 * (a.unwrap() - t.value) / t.value)
        .collect();
    let rows = s["targets"].as_array().unwrap();
    assert_eq!(rows.len(), p.targets.len());
    for ((row, e), t) in rows.iter().zip(&errors).zip(&p.targets) {
        assert!(close(row["error_percent"].as_f64().unwrap(), *e, 1e-12), "{row}");
        assert_eq!(row["name"], t.name.as_str());
        assert_eq!(row["property"], t.property.name().as_str());
        assert_eq!(row["target"].as_f64().unwrap(), t.value);
        assert_eq!(row["weight"].as_f64().unwrap(), 1.0);
    }
    assert!(rows[0]["sd"].as_f64().unwrap() > 0.0);
    assert_eq!(rows[0]["display"]["unit"], "MPa");
    assert_eq!(rows[1]["display"]["unit"], "GPa");
    let mean = errors.iter().map(|e| e.abs()).sum::<f64>() / errors.len() as f64;
    let max = errors.iter().map(|e| e.abs()).fold(0.0, f64::max);
    assert!(close(s["mean_abs_error_percent"].as_f64().unwrap(), mean, 1e-12));
    assert!(close(s["max_abs_error_percent"].as_f64().unwrap(), max, 1e-12));
    assert!(mean > 0.1, "the made-up history never reaches its targets exactly");
    assert_eq!(s["evaluations"], 20);
    assert_eq!(s["best_evaluation"], c.best.index);
    assert_eq!(c.best.index, 19);
    assert_eq!(s["stop"], "evaluations");
    assert_eq!(s["elapsed_s"].as_f64().unwrap(), 600.0);
    assert_eq!(s["session_s"].as_f64().unwrap(), 123.4);
    assert_eq!(s["seeds"], serde_json::json!([11, 12, 13]));
    let params = s["parameters"].as_array().unwrap();
    assert_eq!(params.len(), 4);
    assert_eq!(params[1]["key"], "flat_joint.effective_modulus");
    assert_eq!(params[1]["start"].as_f64().unwrap(), 6.45e9);
    assert_eq!(params[1]["calibrated"].as_f64().unwrap(), c.best.x[1]);
    assert_eq!(params[1]["display"]["unit"], "GPa");
    assert_eq!(params[3]["display"]["unit"], "deg");
    assert_eq!(s["envelope"]["sigma3_pa"], serde_json::json!([0.0, 5e6, 10e6]));

    for fig in ["convergence", "envelope"] {
        check_png(&dir.join(format!("{fig}.png")));
    }
    check_svg(&dir.join("convergence.svg"), &["evaluation", "RMS error", "refinement", "best so far"]);
    check_svg(&dir.join("envelope.svg"), &["laboratory", "virtual tests", "Mohr-Coulomb", "Hoek-Brown"]);

    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    let text = outside_data_uris(&html);
    for bad in ["http:", "https:", "<script", "<link", "src=\"/", "url("] {
        assert!(!text.contains(bad), "{bad} in the page");
    }
    assert_eq!(html.matches("src=\"data:image/png;base64,").count(), 2);
    // The calibration file and the calibrated material verbatim (escaped), the tables.
    assert!(html.contains("ucs = &quot;60 MPa&quot; # &lt;laboratory&gt; &amp; co"));
    assert!(html.contains("# calibrated (was &quot;6.45 GPa&quot;)"));
    assert!(html.contains("mean absolute error"));
    // Mean ± sd as papers write it: the sd to 2 digits (1.2 MPa here), the mean to match.
    let (m, sd) = (c.best.achieved[0].unwrap() / 1e6, c.best.spread[0].unwrap() / 1e6);
    assert!((1.0..10.0).contains(&sd));
    assert!(html.contains(&format!("<td>{m:.1} ± {sd:.1}</td>")), "{m} {sd}");
    assert!(html.contains(&format!("{:.2}", mean)));
    assert!(html.contains(&format!("{:+.2}", errors[0])));
    assert!(html.contains("laboratory brazilian_strength, model: direct_tension_strength"));
    assert!(html.contains("σ1 at peak, σ3 = 5 MPa (MPa)"));
    assert!(html.contains("flat_joint.effective_modulus"));
    assert!(html.contains("6.45 GPa"));
    assert!(html.contains("the budget of 40 evaluations was used up"));
    assert!(html.contains("Mohr-Coulomb c (MPa)"));
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn without_peaks_there_is_no_envelope() {
    let targets = vec![
        target("ucs", Property::Ucs, 60e6),
        target("youngs_modulus", Property::YoungsModulus, 10e9),
        target("brazilian_strength", Property::BrazilianStrength, 5e6),
    ];
    // A stale envelope of an earlier calibration in the folder goes too.
    let (dir, ..) = write("no-peaks", targets, |d| {
        std::fs::write(d.join("envelope.png"), b"stale").unwrap();
        std::fs::write(d.join("envelope.svg"), b"stale").unwrap();
    });
    assert!(!dir.join("envelope.png").exists());
    assert!(!dir.join("envelope.svg").exists());
    check_png(&dir.join("convergence.png"));
    let s: Value = serde_json::from_slice(&std::fs::read(dir.join("summary.json")).unwrap()).unwrap();
    assert!(s["envelope"].is_null());
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    assert_eq!(html.matches("src=\"data:image/png;base64,").count(), 1);
    std::fs::remove_dir_all(dir).unwrap();
}
