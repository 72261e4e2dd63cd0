//! Calibration files: the synthetic-rock calibration reads to the expected SI values, and
//! every kind of mistake is reported with the file, the position, the key, the value and
//! what was expected, never with a panic. Nothing here runs a simulation.

use proptest::prelude::*;
use rockdem_io::calibration_file::{self, CalibrationFile};
use rockdem_io::material_file;
use rockdem_io::toml_errors::FileError;
use rockdem_lab::calibration::driver::Search;
use rockdem_lab::calibration::parameter::{Parameter, Ties};
use rockdem_lab::calibration::target::{Property, Target};
use rockdem_lab::machines::brazilian::BrazilianSettings;
use rockdem_lab::machines::compression::CompressionSettings;
use rockdem_lab::machines::direct_tension::DirectTensionSettings;
use rockdem_lab::shape::Shape;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

const MATERIAL: &str =
    include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/materials/synthetic-rock.toml"));

/// A parallel-bonded material (docs/material-file.md, "A minimal file").
const PARALLEL_BONDED: &str = r#"
[particles]
radius_min = "0.4 mm"
radius_max = "0.6 mm"
density = "2650 kg/m^3"

[linear]
effective_modulus = "1 GPa"
stiffness_ratio = 1.5
friction = 0.5

[parallel_bond]
effective_modulus = "1 GPa"
stiffness_ratio = 1.5
tensile_strength = "10 MPa"
cohesion = "10 MPa"
friction_angle = "0 deg"
installation_gap = 0
"#;

/// The calibration of the synthetic rock against its laboratory data.
const VALID: &str = r#"material = "materials/synthetic-rock.toml"
seeds = [1, 2]

[budget]
evaluations = 40
wall_clock = "55 min"

[parameters]
"flat_joint.effective_modulus" = ["3 GPa", "15 GPa"]
"flat_joint.stiffness_ratio" = [1, 4]
"flat_joint.tensile_strength" = ["1 MPa", "10 MPa"]
"flat_joint.cohesion" = ["2 MPa", "30 MPa"]
"flat_joint.friction_angle" = ["20 deg", "70 deg"]

[targets]
ucs = "12.40 MPa"
youngs_modulus = "5.96 GPa"
poissons_ratio = 0.15
brazilian_strength = "1.46 MPa"
peaks = [
  { sigma3 = "0.5 MPa", sigma1 = "18.00 MPa" },
  { sigma3 = "1 MPa", sigma1 = "20.85 MPa" },
  { sigma3 = "2 MPa", sigma1 = "24.90 MPa" },
  { sigma3 = "4 MPa", sigma1 = "30.31 MPa" },
]

[specimens]
compression = "rectangle:26.5mmx62.5mm"

[loading.compression]
strain_rate = "2 /s"
post_peak = 0.9
"#;

/// A file of calibration settings with one parameter and one target, for the tests that
/// vary one part.
const SMALL: &str = r#"material = "materials/synthetic-rock.toml"
[parameters]
"flat_joint.cohesion" = ["2 MPa", "30 MPa"]
[targets]
ucs = "12.4 MPa"
"#;

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * a.abs().max(b.abs())
}

/// A fresh folder holding `calibrate.toml` with `text` and `materials/synthetic-rock.toml`
/// with `material`; returns the calibration file's path.
fn write_with(text: &str, material: &str) -> PathBuf {
    static NEXT: AtomicUsize = AtomicUsize::new(0);
    let n = NEXT.fetch_add(1, Ordering::Relaxed);
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("calibration_file").join(n.to_string());
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("materials")).unwrap();
    std::fs::write(dir.join("materials/synthetic-rock.toml"), material).unwrap();
    let path = dir.join("calibrate.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// Loads `text` next to the synthetic rock, and removes the folder again.
fn load_with(text: &str, material: &str) -> (PathBuf, Result<CalibrationFile, FileError>) {
    let path = write_with(text, material);
    let result = calibration_file::load(&path);
    std::fs::remove_dir_all(path.parent().unwrap()).unwrap();
    (path, result)
}

fn load(text: &str) -> Result<CalibrationFile, FileError> {
    load_with(text, MATERIAL).1
}

/// `text` with `old` replaced by `new` (which must occur).
fn edit(text: &str, old: &str, new: &str) -> String {
    assert!(text.contains(old), "{old}");
    text.replacen(old, new, 1)
}

/// 1-based line of the first occurrence of `needle` in `text`.
fn line_of(text: &str, needle: &str) -> usize {
    text[..text.find(needle).unwrap()].matches('\n').count() + 1
}

/// The error for `text` (next to `material`), checked to name the calibration file, to be no
/// panic and to contain every one of `want`.
fn refused_with(text: &str, material: &str, want: &[&str]) -> FileError {
    let (path, result) = load_with(text, material);
    let e = result.expect_err("should be refused");
    let msg = e.to_string();
    assert!(msg.starts_with(&path.display().to_string()), "no file name in: {msg}");
    assert!(!msg.contains("panicked"), "{msg}");
    for w in want {
        assert!(msg.contains(w), "`{w}` missing from:\n{msg}");
    }
    e
}

fn refused(text: &str, want: &[&str]) -> FileError {
    refused_with(text, MATERIAL, want)
}

/// Checks that the error is at the line where `needle` is written.
fn at_line_of(e: &FileError, text: &str, needle: &str) {
    let line = e.details().position.map(|(l, _)| l);
    assert_eq!(line, Some(line_of(text, needle)), "{e}");
}

#[test]
fn the_synthetic_rock_calibration_reads_to_si() {
    let path = write_with(VALID, MATERIAL);
    let dir = path.parent().unwrap().to_path_buf();
    let c = calibration_file::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let material = material_file::load(&dir.join("materials/synthetic-rock.toml")).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();

    assert_eq!(c.path, path);
    assert_eq!(c.material_path, dir.join("materials/synthetic-rock.toml"));
    assert_eq!(c.material_text, MATERIAL);
    assert_eq!(c.material, material);
    // The synthetic rock gives the linear group the flat joints' values and has no [wall].
    let all = Ties {
        linear_modulus: true,
        linear_stiffness_ratio: true,
        linear_friction: true,
        wall_modulus: true,
    };
    assert_eq!(c.ties, all);

    let p = &c.problem;
    let deg = std::f64::consts::PI / 180.0;
    let expected = [
        (Parameter::FlatJointModulus, 3e9, 15e9, 6.45e9),
        (Parameter::FlatJointStiffnessRatio, 1.0, 4.0, 2.1),
        (Parameter::TensileStrength, 1e6, 10e6, 3.6e6),
        (Parameter::Cohesion, 2e6, 30e6, 7.15e6),
        (Parameter::FrictionAngle, 20.0 * deg, 70.0 * deg, 49.5 * deg),
    ];
    assert_eq!(p.varied.len(), expected.len());
    for (v, (parameter, lower, upper, start)) in p.varied.iter().zip(expected) {
        assert_eq!(v.parameter, parameter);
        assert!(close(v.lower, lower) && close(v.upper, upper) && close(v.start, start), "{v:?}");
        assert_eq!(Some(v.start), parameter.get(&material));
    }

    let target = |name: &str, property, value| Target { name: name.into(), property, value, weight: 1.0 };
    let peak = |sigma3: f64, sigma1| target("peak", Property::Peak { sigma3 }, sigma1);
    let expected = [
        target("ucs", Property::Ucs, 12.40e6),
        target("youngs_modulus", Property::YoungsModulus, 5.96e9),
        target("poissons_ratio", Property::PoissonsRatio, 0.15),
        target("brazilian_strength", Property::BrazilianStrength, 1.46e6),
        peak(0.5e6, 18.00e6),
        peak(1e6, 20.85e6),
        peak(2e6, 24.90e6),
        peak(4e6, 30.31e6),
    ];
    assert_eq!(p.targets.len(), expected.len());
    for (t, e) in p.targets.iter().zip(&expected) {
        assert_eq!((&t.name, t.weight), (&e.name, e.weight));
        assert!(close(t.value, e.value), "{t:?}");
        match (t.property, e.property) {
            (Property::Peak { sigma3: a }, Property::Peak { sigma3: b }) => assert!(close(a, b), "{t:?}"),
            (a, b) => assert_eq!(a, b),
        }
    }
    assert!(p.envelope_sigma3.is_empty());
    assert_eq!(p.seeds, [1, 2]);
    assert_eq!(p.budget.evaluations, 40);
    assert_eq!(p.budget.wall_clock_s, Some(3300.0));
    assert_eq!((p.stage_iterations, p.stage_tolerance), (4, 0.02));

    let lab = &c.lab;
    let Shape::Rectangle { width, height } = lab.compression_shape else {
        panic!("{:?}", lab.compression_shape)
    };
    assert!(close(width, 0.0265) && close(height, 0.0625));
    assert_eq!(lab.brazilian_shape, Shape::Disc { diameter: 0.05 });
    assert_eq!(lab.direct_tension_shape, Shape::TensionBar { width: 0.05, height: 0.1, grip: 0.01 });
    assert_eq!(
        lab.compression,
        CompressionSettings { strain_rate: 2.0, post_peak: 0.9, ..Default::default() }
    );
    assert_eq!(lab.brazilian, BrazilianSettings::default());
    assert_eq!(lab.direct_tension, DirectTensionSettings::default());
}

#[test]
fn defaults_fill_in_what_a_small_file_leaves_out() {
    let c = load(SMALL).unwrap_or_else(|e| panic!("{e}"));
    let p = &c.problem;
    assert_eq!(p.seeds, [1]);
    assert_eq!((p.budget.evaluations, p.budget.wall_clock_s), (60, None));
    assert_eq!((p.stage_iterations, p.stage_tolerance), (4, 0.02));
    // The global search with a design of 2d + 1 = 3 evaluations for the one parameter.
    assert_eq!(p.search, Search::Global { design: 3, polish: 0.25, seed: 1 });
    assert_eq!(c.lab.compression_shape, Shape::Rectangle { width: 0.053, height: 0.125 });
    assert_eq!(c.lab.compression, CompressionSettings::default());
}

#[test]
fn stages_budget_weights_tests_and_dotted_keys_are_read() {
    let text = r#"material = "materials/synthetic-rock.toml"
[budget]
wall_clock = "2 h"
[stages]
iterations = 6
tolerance = 0.05
[parameters]
"flat_joint.tensile_strength" = ["1 MPa", "10 MPa"]
[parameters.flat_joint]
installation_gap = ["0.01 mm", "0.1 mm"]
[targets]
brazilian_strength = { value = "1.46 MPa", test = "direct_tension", weight = 2 }
direct_tension_strength = { value = "1.1 MPa", test = "brazilian" }
ucs = { value = "12.4 MPa", weight = 0 }
peaks = [{ sigma3 = "0 MPa", sigma1 = "12.4 MPa", weight = 0.5 }]
[specimens]
brazilian = "disc:40mm"
direct_tension = "tension:40mmx80mm,grip=8mm"
[loading.brazilian]
jaws = "flat"
platen_width = "5 mm"
[loading.direct_tension]
strain_rate = "1 /s"
"#;
    let c = load(text).unwrap_or_else(|e| panic!("{e}"));
    let p = &c.problem;
    assert_eq!(p.budget.wall_clock_s, Some(7200.0));
    assert_eq!((p.stage_iterations, p.stage_tolerance), (6, 0.05));
    let params: Vec<Parameter> = p.varied.iter().map(|v| v.parameter).collect();
    assert_eq!(params, [Parameter::TensileStrength, Parameter::InstallationGap]);
    assert!(close(p.varied[1].lower, 1e-5) && close(p.varied[1].start, 4e-5));
    let t = &p.targets;
    assert_eq!(
        (t[0].name.as_str(), t[0].property, t[0].weight),
        ("brazilian_strength", Property::DirectTensionStrength, 2.0)
    );
    assert_eq!((t[1].name.as_str(), t[1].property), ("direct_tension_strength", Property::BrazilianStrength));
    assert_eq!((t[2].name.as_str(), t[2].weight), ("ucs", 0.0));
    assert_eq!(
        (t[3].name.as_str(), t[3].property, t[3].weight),
        ("peak", Property::Peak { sigma3: 0.0 }, 0.5)
    );
    assert_eq!(c.lab.brazilian_shape, Shape::Disc { diameter: 0.04 });
    assert_eq!(c.lab.brazilian.platen_width, Some(0.005));
    assert_eq!(c.lab.direct_tension.strain_rate, 1.0);
}

#[test]
fn envelope_targets_read_with_their_confinements() {
    let text = edit(
        SMALL,
        "ucs = \"12.4 MPa\"",
        r#"cohesion = "3.7 MPa"
friction_angle = "37 deg"
sigma_ci = "14 MPa"
mi = 9.8
envelope_sigma3 = ["0 MPa", "0.5 MPa", "1 MPa", "2 MPa", "4 MPa"]"#,
    );
    let p = load(&text).unwrap_or_else(|e| panic!("{e}")).problem;
    let props: Vec<Property> = p.targets.iter().map(|t| t.property).collect();
    assert_eq!(props, [Property::Cohesion, Property::FrictionAngle, Property::SigmaCi, Property::Mi]);
    assert!(close(p.targets[1].value, 37f64.to_radians()));
    assert_eq!(p.targets[3].value, 9.8);
    assert_eq!(p.envelope_sigma3, [0.0, 0.5e6, 1e6, 2e6, 4e6]);
}

#[test]
fn the_table_4_targets_read_as_the_equivalent_mohr_coulomb() {
    let text = edit(
        SMALL,
        "ucs = \"12.4 MPa\"",
        r#"equivalent_cohesion = "2.881 MPa"
equivalent_friction_angle = "42.77 deg"
envelope_sigma3 = ["0 MPa", "1 MPa", "4 MPa"]"#,
    );
    let p = load(&text).unwrap_or_else(|e| panic!("{e}")).problem;
    let props: Vec<Property> = p.targets.iter().map(|t| t.property).collect();
    assert_eq!(props, [Property::EquivalentCohesion, Property::EquivalentFrictionAngle]);
    assert!(close(p.targets[1].value, 42.77f64.to_radians()));
    // The Hoek-Brown fit behind them needs three confinements.
    let two = edit(&text, r#"["0 MPa", "1 MPa", "4 MPa"]"#, r#"["0 MPa", "4 MPa"]"#);
    refused(&two, &["equivalent_cohesion", "at least 3", "Hoek-Brown"]);
}

#[test]
fn the_search_table_is_read_and_checked() {
    let with = |table: &str| format!("{SMALL}\n[search]\n{table}\n");
    let p = load(&with("strategy = \"global\"\ndesign = 9\npolish = 0.5\nseed = 4")).unwrap().problem;
    assert_eq!(p.search, Search::Global { design: 9, polish: 0.5, seed: 4 });
    let p = load(&with("strategy = \"staged\"")).unwrap().problem;
    assert_eq!(p.search, Search::Staged);
    let text = with("strategy = \"random\"");
    at_line_of(
        &refused(&text, &["search.strategy", "\"random\"", "\"global\" or \"staged\""]),
        &text,
        "random",
    );
    refused(&with("strategy = \"staged\"\ndesign = 5"), &["search.design", "only the global search"]);
    refused(&with("polish = 1"), &["search.polish", "[0, 1)"]);
    refused(&with("design = 0"), &["search.design", ">= 1"]);
    refused(&with("iterations = 3"), &["search", "iterations", "strategy"]);
}

// --- Parameters ---------------------------------------------------------------------------

#[test]
fn the_tensile_fraction_starts_at_the_materials_and_excludes_the_tensile_strength() {
    let text = edit(
        SMALL,
        r#""flat_joint.cohesion" = ["2 MPa", "30 MPa"]"#,
        r#""flat_joint.tensile_fraction" = [0.05, 1]"#,
    );
    let p = load(&text).unwrap_or_else(|e| panic!("{e}")).problem;
    // The published set: σc 3.6 MPa, c 7.15 MPa, φb 49.5°.
    let want = 3.6 * 49.5f64.to_radians().tan() / 7.15;
    assert!(close(p.varied[0].start, want), "{} against {want}", p.varied[0].start);
    let both =
        edit(&text, "[targets]", "\"flat_joint.tensile_strength\" = [\"1 MPa\", \"10 MPa\"]\n[targets]");
    at_line_of(
        &refused(&both, &["flat_joint.tensile_strength", "one of the two"]),
        &both,
        "\"flat_joint.tensile_strength\"",
    );
}

#[test]
fn an_unknown_parameter_lists_the_valid_ones() {
    let text = edit(SMALL, "\"flat_joint.cohesion\"", "\"flat_joint.modulus\"");
    let e = refused(
        &text,
        &[
            "parameters.flat_joint.modulus",
            "unknown parameter",
            "`flat_joint.effective_modulus`",
            "`linear.friction`",
        ],
    );
    at_line_of(&e, &text, "flat_joint.modulus");
}

#[test]
fn a_flat_joint_parameter_of_a_parallel_bonded_material_is_refused() {
    refused_with(
        SMALL,
        PARALLEL_BONDED,
        &[
            "parameters.flat_joint.cohesion",
            "parallel-bonded",
            "synthetic-rock.toml",
            "`linear.effective_modulus`",
        ],
    );
    // The linear group is in every material.
    let text =
        edit(SMALL, "\"flat_joint.cohesion\" = [\"2 MPa\", \"30 MPa\"]", "\"linear.friction\" = [0.1, 1]");
    let (_, result) = load_with(&text, PARALLEL_BONDED);
    assert_eq!(result.unwrap_or_else(|e| panic!("{e}")).problem.varied[0].start, 0.5);
}

#[test]
fn equal_bounds_are_refused() {
    let text = edit(SMALL, "[\"2 MPa\", \"30 MPa\"]", "[\"7.15 MPa\", \"7150 kPa\"]");
    refused(
        &text,
        &["parameters.flat_joint.cohesion = [\"7.15 MPa\", \"7150 kPa\"]", "equal", "lower < upper"],
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Bounds around the material's stiffness ratio (2.1) read in either spelling order of
    /// the file only when lower < upper; reversed, they are refused as such.
    #[test]
    fn bounds_must_be_ordered(lower in 0.01f64..2.1, upper in 2.1f64..100.0) {
        let ordered = edit(SMALL, "\"flat_joint.cohesion\" = [\"2 MPa\", \"30 MPa\"]",
            &format!("\"flat_joint.stiffness_ratio\" = [{lower:?}, {upper:?}]"));
        let v = load(&ordered).unwrap_or_else(|e| panic!("{e}")).problem.varied[0];
        prop_assert_eq!((v.lower, v.upper, v.start), (lower, upper, 2.1));
        let reversed = edit(SMALL, "\"flat_joint.cohesion\" = [\"2 MPa\", \"30 MPa\"]",
            &format!("\"flat_joint.stiffness_ratio\" = [{upper:?}, {lower:?}]"));
        let e = refused(&reversed, &["parameters.flat_joint.stiffness_ratio", "reversed", "lower < upper"]);
        at_line_of(&e, &reversed, "flat_joint.stiffness_ratio");
    }

    /// A bound <= 0 has no logarithm.
    #[test]
    fn bounds_must_be_positive(lower in -1e7f64..=0.0) {
        let text = edit(SMALL, "[\"2 MPa\", \"30 MPa\"]", &format!("[{lower:?}, \"30 MPa\"]"));
        refused(&text, &["parameters.flat_joint.cohesion", "lower bound > 0", "log space"]);
    }

    /// With the staged start, bounds that leave out the material's cohesion (7.15 MPa) are
    /// refused, with it and them; a global search takes them.
    #[test]
    fn staged_bounds_must_hold_the_start(lower in 7.2f64..20.0, width in 0.1f64..10.0) {
        let upper = lower + width;
        let text = edit(SMALL, "[\"2 MPa\", \"30 MPa\"]", &format!("[\"{lower} MPa\", \"{upper} MPa\"]"));
        let staged = format!("{text}\n[search]\nstrategy = \"staged\"\n");
        let want = ["parameters.flat_joint.cohesion", "the material's value 7.15 MPa", "outside the bounds"];
        refused(&staged, &want);
        prop_assert!(load(&text).is_ok());
    }

    /// Any positive finite laboratory value is taken as written, in SI.
    #[test]
    fn positive_target_values_read(mpa in 0.001f64..1000.0) {
        let text = edit(SMALL, "ucs = \"12.4 MPa\"", &format!("ucs = \"{mpa} MPa\""));
        let t = &load(&text).unwrap_or_else(|e| panic!("{e}")).problem.targets[0];
        prop_assert!(close(t.value, mpa * 1e6));
    }

    /// Seeds are read in order; a repeated one is refused by value.
    #[test]
    fn seeds_must_be_distinct(
        seeds in proptest::collection::hash_set(0u64..1000, 1..5),
        repeat in 0usize..4,
    ) {
        let seeds: Vec<u64> = seeds.into_iter().collect();
        let list = |s: &[u64]| s.iter().map(u64::to_string).collect::<Vec<_>>().join(", ");
        let text = format!("seeds = [{}]\n{SMALL}", list(&seeds));
        prop_assert_eq!(load(&text).unwrap_or_else(|e| panic!("{e}")).problem.seeds, seeds.clone());
        let again = seeds[repeat % seeds.len()];
        let mut twice = seeds.clone();
        twice.push(again);
        let text = format!("seeds = [{}]\n{SMALL}", list(&twice));
        refused(&text, &["seeds", "distinct", &format!("{again} is already in the list")]);
    }
}

#[test]
fn a_start_outside_the_bounds_names_the_value_and_the_bounds() {
    // The staged start starts at the material's values, so they must be in the box.
    let text = edit(
        SMALL,
        "\"flat_joint.cohesion\" = [\"2 MPa\", \"30 MPa\"]",
        "\"flat_joint.effective_modulus\" = [\"7 GPa\", \"15 GPa\"]",
    );
    let staged = format!("{text}\n[search]\nstrategy = \"staged\"\n");
    let e = refused(
        &staged,
        &["parameters.flat_joint.effective_modulus", "6.45 GPa", "[7 GPa, 15 GPa]", "synthetic-rock.toml"],
    );
    at_line_of(&e, &staged, "flat_joint.effective_modulus");
    // A global search covers its box whatever the start: the material's value is kept as
    // the start (for the report) and left out of the design.
    let p = load(&text).unwrap_or_else(|e| panic!("{e}")).problem;
    assert_eq!(p.varied[0].start, 6.45e9);
}

#[test]
fn bounds_of_the_wrong_kind_or_form_are_refused() {
    let text = edit(SMALL, "[\"2 MPa\", \"30 MPa\"]", "[\"2 mm\", \"30 MPa\"]");
    refused(&text, &["parameters.flat_joint.cohesion = \"2 mm\"", "expected a pressure"]);
    let text = edit(SMALL, "[\"2 MPa\", \"30 MPa\"]", "\"2 MPa\"");
    refused(&text, &["parameters.flat_joint.cohesion", "[lower, upper], two pressures"]);
}

#[test]
fn a_bound_the_material_cannot_take_is_refused() {
    let text = edit(
        SMALL,
        "\"flat_joint.cohesion\" = [\"2 MPa\", \"30 MPa\"]",
        "\"flat_joint.friction_angle\" = [\"20 deg\", \"95 deg\"]",
    );
    refused(&text, &["parameters.flat_joint.friction_angle = \"95 deg\"", "invalid at this bound"]);
}

#[test]
fn a_tied_value_is_not_varied_besides_its_leader() {
    let text = edit(
        SMALL,
        "\"flat_joint.cohesion\" = [\"2 MPa\", \"30 MPa\"]",
        "\"linear.effective_modulus\" = [\"1 GPa\", \"10 GPa\"]\n\
         \"flat_joint.effective_modulus\" = [\"3 GPa\", \"15 GPa\"]",
    );
    refused(&text, &["parameters.linear.effective_modulus", "follows flat_joint.effective_modulus"]);
    // Alone, it is varied as any other.
    let text = edit(
        SMALL,
        "\"flat_joint.cohesion\" = [\"2 MPa\", \"30 MPa\"]",
        "\"linear.effective_modulus\" = [\"1 GPa\", \"10 GPa\"]",
    );
    assert_eq!(
        load(&text).unwrap_or_else(|e| panic!("{e}")).problem.varied[0].parameter,
        Parameter::LinearModulus
    );
}

#[test]
fn a_parameter_given_twice_is_refused() {
    let text = edit(SMALL, "[targets]", "flat_joint.cohesion = [\"2 MPa\", \"30 MPa\"]\n[targets]");
    refused(&text, &["parameters.flat_joint.cohesion", "given twice"]);
}

#[test]
fn no_parameters_is_refused() {
    let text = edit(SMALL, "\"flat_joint.cohesion\" = [\"2 MPa\", \"30 MPa\"]\n", "");
    refused(&text, &["parameters", "no parameter to vary"]);
    let text = edit(&text, "[parameters]\n", "");
    refused(&text, &["parameters", "missing"]);
}

// --- Targets ------------------------------------------------------------------------------

#[test]
fn an_unknown_target_lists_the_valid_ones() {
    let text = edit(SMALL, "ucs =", "uniaxial =");
    let e = refused(
        &text,
        &["targets.uniaxial", "unknown key in [targets]", "`ucs`", "`peaks`", "`envelope_sigma3`"],
    );
    at_line_of(&e, &text, "uniaxial");
}

#[test]
fn a_target_of_zero_or_not_finite_is_refused() {
    for value in ["0", "\"0 MPa\"", "\"-3 MPa\"", "\"inf MPa\"", "inf"] {
        let text = edit(SMALL, "\"12.4 MPa\"", value);
        refused(&text, &[&format!("targets.ucs = {value}"), "expected a value > 0 and finite", "relative"]);
    }
    refused(&edit(SMALL, "\"12.4 MPa\"", "nan"), &["targets.ucs = nan", "NaN"]);
    refused(&edit(SMALL, "\"12.4 MPa\"", "{ value = 0 }"), &["targets.ucs.value = 0", "> 0"]);
}

#[test]
fn a_target_of_the_wrong_kind_or_weight_is_refused() {
    refused(
        &edit(SMALL, "\"12.4 MPa\"", "\"12.4 mm\""),
        &["targets.ucs = \"12.4 mm\"", "expected a pressure"],
    );
    refused(
        &edit(SMALL, "\"12.4 MPa\"", "{ value = \"12.4 MPa\", weight = -1 }"),
        &["targets.ucs.weight = -1", "weight >= 0"],
    );
    refused(&edit(SMALL, "\"12.4 MPa\"", "{ weight = 2 }"), &["targets.ucs", "missing `value`"]);
    refused(
        &edit(SMALL, "\"12.4 MPa\"", "{ value = \"12.4 MPa\", wieght = 2 }"),
        &["targets.ucs.wieght", "`value`, `weight`"],
    );
    refused(
        &edit(SMALL, "\"12.4 MPa\"", "{ value = \"12.4 MPa\", weight = 0 }"),
        &["targets", "every weight is 0"],
    );
}

#[test]
fn a_peak_below_its_confinement_is_refused() {
    let text = edit(SMALL, "ucs = \"12.4 MPa\"", "peaks = [{ sigma3 = \"4 MPa\", sigma1 = \"3 MPa\" }]");
    let e = refused(&text, &["targets.peaks[0].sigma1 = \"3 MPa\"", "sigma1 > sigma3 = 4 MPa"]);
    at_line_of(&e, &text, "peaks");
}

#[test]
fn a_repeated_peak_confinement_is_refused() {
    let text = edit(
        SMALL,
        "ucs = \"12.4 MPa\"",
        "peaks = [\n  { sigma3 = \"0.5 MPa\", sigma1 = \"18 MPa\" },\n  \
         { sigma3 = \"500 kPa\", sigma1 = \"19 MPa\" },\n]",
    );
    let e = refused(
        &text,
        &["targets.peaks[1].sigma3 = \"500 kPa\"", "each sigma3 once", "a peak at 500 kPa is already given"],
    );
    at_line_of(&e, &text, "500 kPa");
}

#[test]
fn a_malformed_peak_is_refused() {
    let peaks = |p: &str| edit(SMALL, "ucs = \"12.4 MPa\"", &format!("peaks = {p}"));
    refused(&peaks("[{ sigma3 = \"1 MPa\" }]"), &["targets.peaks[0]", "missing `sigma1`"]);
    refused(
        &peaks("[{ sigma3 = \"1 MPa\", sigma1 = \"20 MPa\", test = \"brazilian\" }]"),
        &["targets.peaks[0].test", "`sigma3`, `sigma1`, `weight`"],
    );
    refused(
        &peaks("[{ sigma3 = \"-1 MPa\", sigma1 = \"20 MPa\" }]"),
        &["targets.peaks[0].sigma3", "stress >= 0"],
    );
    refused(&peaks("{ sigma3 = \"1 MPa\", sigma1 = \"20 MPa\" }"), &["targets.peaks", "a list of peaks"]);
    refused(&peaks("[]"), &["targets.peaks", "a list of peaks"]);
}

#[test]
fn an_envelope_target_needs_its_confinements() {
    let text = edit(SMALL, "ucs = \"12.4 MPa\"", "cohesion = \"3.7 MPa\"");
    let e = refused(&text, &["targets.cohesion", "envelope_sigma3", "at least 2", "Mohr-Coulomb"]);
    at_line_of(&e, &text, "cohesion =");
    // Hoek-Brown needs three: the stricter fit is named.
    let text = edit(
        SMALL,
        "ucs = \"12.4 MPa\"",
        "cohesion = \"3.7 MPa\"\nmi = 9.8\nenvelope_sigma3 = [\"0 MPa\", \"1 MPa\"]",
    );
    refused(&text, &["targets.envelope_sigma3", "mi needs at least 3", "Hoek-Brown"]);
    let text = edit(SMALL, "ucs = \"12.4 MPa\"", "mi = 9.8");
    refused(&text, &["targets.mi", "at least 3"]);
    // And confinements without an envelope target are a mistake too.
    let text =
        edit(SMALL, "ucs = \"12.4 MPa\"", "ucs = \"12.4 MPa\"\nenvelope_sigma3 = [\"0 MPa\", \"1 MPa\"]");
    refused(&text, &["targets.envelope_sigma3", "no envelope target"]);
    let text = edit(
        SMALL,
        "ucs = \"12.4 MPa\"",
        "cohesion = \"3.7 MPa\"\nenvelope_sigma3 = [\"1 MPa\", \"1000 kPa\"]",
    );
    refused(&text, &["targets.envelope_sigma3 = \"1000 kPa\"", "each sigma3 once"]);
}

#[test]
fn a_target_test_must_be_a_tension_test_on_a_tension_target() {
    let text = edit(
        SMALL,
        "ucs = \"12.4 MPa\"",
        "brazilian_strength = { value = \"1.46 MPa\", test = \"uniaxial\" }",
    );
    refused(
        &text,
        &["targets.brazilian_strength.test = \"uniaxial\"", "\"brazilian\" or \"direct_tension\""],
    );
    let text = edit(SMALL, "\"12.4 MPa\"", "{ value = \"12.4 MPa\", test = \"brazilian\" }");
    let e = refused(&text, &["targets.ucs.test", "only the tensile strengths", "no `test` for ucs"]);
    at_line_of(&e, &text, "test =");
}

#[test]
fn no_targets_is_refused() {
    let text = edit(SMALL, "ucs = \"12.4 MPa\"\n", "");
    refused(&text, &["targets", "no target"]);
    let text = edit(&text, "[targets]\n", "");
    refused(&text, &["targets", "missing"]);
}

// --- Material, seeds, budget, specimens, loading ------------------------------------------

#[test]
fn a_missing_material_file_is_named() {
    let text = edit(SMALL, "materials/synthetic-rock.toml", "materials/granite.toml");
    let e = refused(
        &text,
        &[
            "material = \"materials/granite.toml\"",
            "materials/granite.toml",
            "relative to the calibration file's folder",
        ],
    );
    at_line_of(&e, &text, "material =");
    refused(&edit(SMALL, "material = \"materials/synthetic-rock.toml\"\n", ""), &["material", "missing"]);
}

#[test]
fn a_broken_material_is_reported_in_its_own_file() {
    let broken = edit(MATERIAL, "cohesion = \"7.15 MPa\"", "cohesion = \"7.15 mm\"");
    let (_, result) = load_with(SMALL, &broken);
    let msg = result.expect_err("should be refused").to_string();
    assert!(msg.contains("synthetic-rock.toml:") && msg.contains("flat_joint.cohesion"), "{msg}");
}

#[test]
fn empty_seeds_are_refused() {
    let e = refused(&format!("seeds = []\n{SMALL}"), &["seeds = []", "at least one seed"]);
    assert_eq!(e.details().position, Some((1, 9)));
    refused(&format!("seeds = [1, -2]\n{SMALL}"), &["seeds = -2", "whole number >= 0"]);
    refused(&format!("seeds = 3\n{SMALL}"), &["seeds = 3", "a list"]);
}

#[test]
fn budget_and_stages_are_checked() {
    refused(&format!("{SMALL}[budget]\nevaluations = 0\n"), &["budget.evaluations = 0", ">= 1"]);
    refused(
        &format!("{SMALL}[budget]\nwall_clock = \"55 m\"\n"),
        &["budget.wall_clock = \"55 m\"", "expected a time"],
    );
    refused(&format!("{SMALL}[budget]\nwall_clock = 0\n"), &["budget.wall_clock = 0", "time > 0"]);
    refused(&format!("{SMALL}[budget]\nseconds = 60\n"), &["budget.seconds", "`evaluations`, `wall_clock`"]);
    refused(&format!("{SMALL}[stages]\niterations = 0\n"), &["stages.iterations = 0", ">= 1"]);
    refused(&format!("{SMALL}[stages]\ntolerance = 1\n"), &["stages.tolerance = 1", "(0, 1)"]);
}

#[test]
fn an_unknown_top_level_key_lists_the_valid_ones() {
    refused(&format!("seed = 1\n{SMALL}"), &["seed", "at the top level", "`seeds`", "`parameters`"]);
}

#[test]
fn a_shape_unsuitable_for_its_test_is_refused() {
    for (key, shape, need) in [
        ("compression", "disc:50mm", "rectangle:WxH"),
        ("brazilian", "rectangle:50mmx50mm", "disc:D"),
        ("direct_tension", "disc:50mm", "tension:WxH"),
    ] {
        let text = format!("{SMALL}[specimens]\n{key} = \"{shape}\"\n");
        let e = refused(
            &text,
            &[&format!("specimens.{key} = \"{shape}\""), &format!("the {key} test needs a {need}")],
        );
        at_line_of(&e, &text, shape);
    }
    refused(
        &format!("{SMALL}[specimens]\ncompression = \"rectangle:50mm\"\n"),
        &["specimens.compression", "WIDTHxHEIGHT"],
    );
    refused(
        &format!("{SMALL}[specimens]\nbiaxial = \"disc:50mm\"\n"),
        &["specimens.biaxial", "`compression`, `brazilian`, `direct_tension`"],
    );
}

#[test]
fn loading_reads_like_a_test_file_and_takes_no_confinement() {
    let text = format!("{SMALL}[loading.compression]\nconfinement = \"1 MPa\"\n");
    let e = refused(&text, &["loading.compression.confinement", "come from the targets"]);
    at_line_of(&e, &text, "confinement");
    refused(
        &format!("{SMALL}[loading.compression]\npost_peak = 1.5\n"),
        &["loading.compression.post_peak = 1.5", "expected"],
    );
    refused(
        &format!("{SMALL}[loading.brazilian]\nservo_alpha = 0.5\n"),
        &["loading.brazilian.servo_alpha", "`jaws`", "`platen_width`"],
    );
    refused(
        &format!("{SMALL}[loading.direct_tension]\nstrain_rate = \"1 MPa\"\n"),
        &["loading.direct_tension.strain_rate", "strain rate"],
    );
    refused(
        &format!("{SMALL}[loading.biaxial]\nstrain_rate = 1\n"),
        &["loading.biaxial", "`compression`, `brazilian`, `direct_tension`"],
    );
}

#[test]
fn invalid_toml_is_reported_with_its_position() {
    let e = refused(&format!("{SMALL}[budget\n"), &["invalid TOML"]);
    assert!(e.details().position.is_some(), "{e}");
}

#[test]
fn peaks_may_be_written_as_tables() {
    let text = edit(
        SMALL,
        "ucs = \"12.4 MPa\"\n",
        "[[targets.peaks]]\nsigma3 = \"1 MPa\"\nsigma1 = \"20.85 MPa\"\n\
         [[targets.peaks]]\nsigma3 = \"2 MPa\"\nsigma1 = \"24.9 MPa\"\nweight = 3\n",
    );
    let t = load(&text).unwrap_or_else(|e| panic!("{e}")).problem.targets;
    let peaks: Vec<(Property, f64)> = t.iter().map(|t| (t.property, t.weight)).collect();
    assert_eq!(peaks, [(Property::Peak { sigma3: 1e6 }, 1.0), (Property::Peak { sigma3: 2e6 }, 3.0)]);
}
