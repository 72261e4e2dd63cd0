//! Material files: the example reads to the expected SI values, and every kind of mistake is
//! reported with the file, the key, the value and what was expected.

use rockdem_engine::contact::flat_joint::ShearBreak;
use rockdem_io::material_file::{self, MaterialFileError};
use rockdem_lab::bonding::Spread;
use rockdem_lab::material::{Bonding, DensityKind, Material, SizeDistribution};
use std::path::Path;

const EXAMPLE: &str = include_str!("../../../examples/materials/synthetic-rock.toml");

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs())
}

fn parse(text: &str) -> Result<Material, MaterialFileError> {
    material_file::parse(text, "rock.toml", "rock")
}

/// The error for `text`, checked to name the file and to contain every one of `want`.
fn error(text: &str, want: &[&str]) -> MaterialFileError {
    let e = parse(text).expect_err("should be refused");
    let msg = e.to_string();
    assert!(msg.starts_with("rock.toml"), "no file name in: {msg}");
    for w in want {
        assert!(msg.contains(w), "`{w}` missing from:\n{msg}");
    }
    e
}

/// The example with `old` replaced by `new` (which must occur).
fn edit(old: &str, new: &str) -> String {
    assert!(EXAMPLE.contains(old), "{old}");
    EXAMPLE.replacen(old, new, 1)
}

/// 1-based line of the first occurrence of `needle` in `text`.
fn line_of(text: &str, needle: &str) -> usize {
    text[..text.find(needle).unwrap()].matches('\n').count() + 1
}

#[test]
fn the_example_material_reads_to_si() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/materials/synthetic-rock.toml");
    let m = material_file::load(&path).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(m.name, "synthetic rock");
    let g = &m.grains;
    assert!(close(g.radius_min, 4e-4, 1e-12) && close(g.radius_max, 6e-4, 1e-12));
    assert_eq!(g.distribution, SizeDistribution::Normal { sd: 0.25 * (g.radius_max - g.radius_min) });
    assert!(close(g.density, 1147.3, 1e-12));
    assert_eq!(g.density_kind, DensityKind::Bulk);
    assert_eq!(m.thickness, 1.0);
    assert_eq!(m.packing.cloud_porosity, 0.08);
    assert_eq!(m.packing.pressure, 1e6);
    assert_eq!(m.packing.max_steps, 2_000_000);
    assert!(close(m.linear.emod, 6.45e9, 1e-12));
    assert_eq!((m.linear.kratio, m.linear.friction), (2.1, 0.46));
    // No [wall]: the linear modulus, ratio 1, no friction; the vessel walls likewise.
    assert_eq!((m.wall.emod, m.wall.kratio, m.wall.friction), (m.linear.emod, 1.0, 0.0));
    assert_eq!(m.packing.wall_emod, m.linear.emod);
    assert_eq!(m.local_damping, 0.7);
    let Bonding::FlatJoint(fj) = m.bonding else { panic!("{:?}", m.bonding) };
    assert_eq!(fj.props.elements, 2);
    assert_eq!(fj.props.radius_multiplier, 1.0);
    assert!(close(fj.props.emod, 6.45e9, 1e-12));
    assert!(close(fj.props.friction_angle, 0.863938, 1e-6), "{}", fj.props.friction_angle);
    assert!(close(fj.tensile_strength.mean, 3.6e6, 1e-12));
    assert!(close(fj.cohesion.mean, 7.15e6, 1e-12));
    assert_eq!(fj.tensile_strength.spread, Spread::None);
    assert_eq!((fj.props.tensile_strength, fj.props.cohesion), (fj.tensile_strength.mean, fj.cohesion.mean));
    assert_eq!(fj.props.friction, 0.46);
    assert_eq!(fj.props.shear_break, ShearBreak::DropToZero);
    assert_eq!(fj.props.strength_cap, f64::INFINITY, "no strength_cap: the faithful law");
    assert!(close(fj.installation_gap, 4e-5, 1e-12));
    assert_eq!((fj.bonded_fraction, fj.gapped_fraction), (0.98, 0.0));
    assert_eq!(fj.gap.mean, 0.0);
}

#[test]
fn bare_numbers_are_si_and_optional_tables_default() {
    let text = r#"
        [particles]
        radius_min = 0.0004
        radius_max = 6e-4
        density = 2650
        [linear]
        effective_modulus = 1e9
        stiffness_ratio = 1
        friction = 0.5
        [wall]
        friction = 0.1
        [parallel_bond]
        effective_modulus = "1 GPa"
        stiffness_ratio = 1.5
        tensile_strength = "10 MPa"
        tensile_strength_sd = "2 MPa"
        cohesion = 1e7
        friction_angle = 0.5
        installation_gap = 0
    "#;
    let m = parse(text).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(m.name, "rock");
    assert_eq!(m.grains.distribution, SizeDistribution::Uniform);
    assert_eq!(m.grains.density_kind, DensityKind::Grain);
    assert_eq!(m.grains.radius_min, 4e-4);
    assert_eq!((m.wall.emod, m.wall.kratio, m.wall.friction), (1e9, 1.0, 0.1));
    let Bonding::ParallelBond(pb) = m.bonding else { panic!() };
    assert_eq!(pb.tensile_strength.spread, Spread::Normal { sd: 2e6 });
    assert_eq!(pb.props.friction_angle, 0.5);
    assert_eq!(pb.props.moment_factor, 1.0);
}

#[test]
fn a_unit_of_the_wrong_kind_names_key_value_and_expectation() {
    let text = edit(r#"radius_min = "0.4 mm""#, r#"radius_min = "0.4 kg""#);
    let e = error(
        &text,
        &[r#"particles.radius_min = "0.4 kg": expected a length (m, mm, µm/um, cm)"#, "`kg` is a mass"],
    );
    let line = line_of(&text, "radius_min");
    assert_eq!(e.details().position, Some((line, 14)));
    assert!(e.to_string().contains(&format!("rock.toml:{line}:14: ")), "{e}");
    // The offending line is quoted with a caret under the value.
    assert!(e.to_string().contains(&format!("{line} | radius_min = \"0.4 kg\"")), "{e}");
    assert!(e.to_string().contains("^^^^^^^^"), "{e}");

    let text = edit(r#"friction_angle = "49.5 deg""#, r#"friction_angle = "49.5 MPa""#);
    error(&text, &[r#"flat_joint.friction_angle = "49.5 MPa": expected an angle"#]);
    let text = edit(r#"cohesion = "7.15 MPa""#, r#"cohesion = "7.15 mm""#);
    error(&text, &[r#"flat_joint.cohesion = "7.15 mm": expected a pressure (Pa, kPa, MPa, GPa)"#]);
    let text = edit("stiffness_ratio = 2.1", r#"stiffness_ratio = "2.1 GPa""#);
    error(&text, &[r#"linear.stiffness_ratio = "2.1 GPa": expected a plain number"#]);
    let text = edit(r#"density = "1147.3 kg/m^3""#, r#"density = "1147.3 kgs""#);
    error(&text, &[r#"particles.density = "1147.3 kgs": expected a density"#, "unknown unit `kgs`"]);
    let text = edit(r#"density = "1147.3 kg/m^3""#, "density = true");
    error(&text, &["particles.density = true: invalid type: boolean"]);
}

#[test]
fn a_negative_radius_is_refused() {
    let text = edit(r#"radius_min = "0.4 mm""#, r#"radius_min = "-0.4 mm""#);
    let e = error(&text, &[r#"particles.radius_min = "-0.4 mm": expected a radius > 0"#]);
    assert_eq!(e.details().position.map(|p| p.0), Some(line_of(&text, "radius_min")));
}

#[test]
fn radius_max_below_radius_min_is_refused() {
    let text = edit(r#"radius_max = "0.6 mm""#, r#"radius_max = "0.3 mm""#);
    error(
        &text,
        &[r#"particles.radius_max = "0.3 mm": expected a radius >= particles.radius_min = "0.4 mm""#],
    );
}

#[test]
fn fractions_summing_above_one_are_refused() {
    let text = edit("slit_fraction = 0.02", "slit_fraction = 0.05");
    error(
        &text,
        &["flat_joint.slit_fraction = 0.05: expected bonded_fraction + gapped_fraction + slit_fraction = 1"],
    );
    let text = edit("slit_fraction = 0.02", "").replace("gapped_fraction = 0.0", "gapped_fraction = 0.1");
    error(&text, &["flat_joint.gapped_fraction = 0.1: expected bonded_fraction + gapped_fraction <= 1"]);
    // Without slit_fraction the slits are the rest.
    let text = edit("slit_fraction = 0.02", "");
    let Bonding::FlatJoint(fj) = parse(&text).unwrap().bonding else { panic!() };
    assert_eq!((fj.bonded_fraction, fj.gapped_fraction), (0.98, 0.0));
    let text = edit("bonded_fraction = 0.98", "bonded_fraction = 1.5").replace("slit_fraction = 0.02", "");
    error(&text, &["flat_joint.bonded_fraction = 1.5: expected"]);
}

#[test]
fn an_unknown_key_is_named_with_its_table() {
    let text =
        edit("friction = 0.46                # published set: friction (ball", "porosity = 0.2 # (ball");
    let e = error(&text, &["linear.porosity: unknown field `porosity`", "effective_modulus"]);
    assert_eq!(e.details().position, Some((line_of(&text, "porosity = 0.2"), 1)));
    let text = format!("{EXAMPLE}\n[platen]\nfriction = 0.1\n");
    error(&text, &["platen: unknown field `platen`"]);
}

#[test]
fn exactly_one_bond_law_is_required() {
    let pb = "\n[parallel_bond]\neffective_modulus = 1e9\nstiffness_ratio = 1\ntensile_strength = 1e6\n\
              cohesion = 1e6\nfriction_angle = 0\ninstallation_gap = 0\n";
    let text = format!("{EXAMPLE}{pb}");
    let e = error(&text, &["parallel_bond: [flat_joint] and [parallel_bond] are both given", "exactly one"]);
    assert_eq!(e.details().position.map(|p| p.0), Some(line_of(&text, "[parallel_bond]")));
    let cut = EXAMPLE.find("[flat_joint]").unwrap();
    error(&EXAMPLE[..cut], &["no bond law", "[flat_joint] or [parallel_bond]"]);
}

#[test]
fn malformed_toml_gives_the_line() {
    let text = edit(r#"cohesion = "7.15 MPa""#, r#"cohesion = "7.15 MPa"#);
    let line = line_of(&text, "cohesion = ");
    let e = error(&text, &["invalid TOML", &format!("rock.toml:{line}:")]);
    assert_eq!(e.details().position.map(|p| p.0), Some(line));
    let text = edit("elements = 2", "elements = = 2");
    error(&text, &["invalid TOML", &format!("rock.toml:{}:", line_of(&text, "elements = ="))]);
}

#[test]
fn missing_keys_and_wrong_words_are_named() {
    let text = edit(r#"cohesion = "7.15 MPa""#, "");
    error(&text, &["flat_joint.cohesion: missing: expected a pressure"]);
    let cut = EXAMPLE.find("[linear]").unwrap();
    let end = EXAMPLE.find("[damping]").unwrap();
    let text = format!("{}{}", &EXAMPLE[..cut], &EXAMPLE[end..]);
    error(&text, &["missing table [linear]"]);
    let text = edit(r#"distribution = "normal""#, r#"distribution = "lognormal""#);
    error(&text, &[r#"particles.distribution = "lognormal": unknown variant `lognormal`"#, "`uniform`"]);
    let text = edit("elements = 2", "elements = 0");
    error(&text, &["flat_joint.elements = 0: expected a whole number >= 1"]);
    let text = edit("elements = 2", "elements = 9");
    error(&text, &["flat_joint.elements = 9: expected an element count in 1..=8"]);
    let text = edit(r#"shear_break = "drop""#, r#"shear_break = "residual""#);
    error(&text, &["flat_joint.residual_cohesion: missing: expected a pressure"]);
    let text = edit(r#"shear_break = "drop""#, "shear_break = \"drop\"\nresidual_cohesion = \"1 MPa\"");
    error(&text, &[r#"flat_joint.residual_cohesion = "1 MPa": only for shear_break = "residual""#]);
    let text = edit(r#"shear_break = "drop""#, "shear_break = \"drop\"\nstrength_cap = \"0 MPa\"");
    error(&text, &[r#"flat_joint.strength_cap = "0 MPa": expected a compressive stress > 0"#]);
    let text = edit(r#"shear_break = "drop""#, "shear_break = \"drop\"\nstrength_cap = \"20 mm\"");
    error(&text, &[r#"flat_joint.strength_cap = "20 mm""#, "pressure"]);
    let text = edit(r#"shear_break = "drop""#, "shear_break = \"drop\"\nstrength_cap = \"20 MPa\"");
    let Bonding::FlatJoint(fj) = parse(&text).unwrap().bonding else { panic!("a flat joint") };
    assert!(close(fj.props.strength_cap, 2e7, 1e-12));
    let text = edit(r#"distribution = "normal""#, "distribution = \"uniform\"\nradius_sd = \"0.1 mm\"");
    error(&text, &[r#"particles.radius_sd = "0.1 mm": only for distribution = "normal""#]);
}

#[test]
fn validation_errors_point_at_the_key_that_set_the_value() {
    // Material::validate names only "linear" for the three linear fields: the key whose value
    // matches is the one reported.
    let text =
        edit("friction = 0.46                # published set: friction (ball", "friction = -1 # (ball");
    error(&text, &["linear.friction = -1: expected a friction coefficient >= 0"]);
    let text = edit(
        r#"tensile_strength = "3.6 MPa""#,
        "tensile_strength = \"3.6 MPa\"\ntensile_strength_sd = \"-1 MPa\"",
    );
    error(&text, &[r#"flat_joint.tensile_strength_sd = "-1 MPa": expected a standard deviation >= 0"#]);
    let text = edit(r#"friction_angle = "49.5 deg""#, r#"friction_angle = "95 deg""#);
    error(&text, &[r#"flat_joint.friction_angle = "95 deg": expected an angle in [0, pi/2) rad"#]);
    let text = edit("local = 0.7", "local = 1.2");
    error(&text, &["damping.local = 1.2: expected a damping coefficient in [0, 1)"]);
    let text = edit("cloud_porosity = 0.08", "cloud_porosity = 0.95");
    error(&text, &["packing.cloud_porosity = 0.95: expected a porosity in [0, 0.9)"]);
}

#[test]
fn the_minimal_file_of_the_docs_parses() {
    let doc = include_str!("../../../docs/material-file.md");
    let start = doc.rfind("```toml\n").expect("a toml block") + "```toml\n".len();
    let end = start + doc[start..].find("```").unwrap();
    let m = parse(&doc[start..end]).unwrap_or_else(|e| panic!("{e}"));
    assert!(matches!(m.bonding, Bonding::ParallelBond(_)));
    assert_eq!(m.grains.density, 2650.0);
}
