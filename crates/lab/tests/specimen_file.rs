//! The specimen file: exact round trip, determinism, and a clear error (never a panic) for
//! every kind of bad file.

use glam::DVec2;
use proptest::prelude::*;
use proptest::sample::Index;
use proptest::test_runner::FileFailurePersistence;
use rockdem_engine::{Law, StepParams, World};
use rockdem_lab::bench::{CONTACT, FLAT_JOINT, STRAIN_RATE};
use rockdem_lab::bonding::{FlatJointSpec, Spread, Varying, install_flat_joints};
use rockdem_lab::material::{Bonding, DensityKind, Grains, Material, Packing, SizeDistribution};
use rockdem_lab::packing::{PackSpec, Packed, pack};
use rockdem_lab::shape::{Shape, Zone};
use rockdem_lab::specimen::{GenesisReport, RadiusBin, Specimen};
use rockdem_lab::specimen_file::{FORMAT_VERSION, SpecimenFileError};
use std::fs;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// Header bytes before the payload: magic, version, length.
const HEADER: usize = 28;
const SEED: u64 = 7;
const RADIUS: (f64, f64) = (0.4e-3, 0.6e-3);

/// Flat joints with spreads and gaps, so that contacts differ from one another.
fn joints() -> FlatJointSpec {
    FlatJointSpec {
        tensile_strength: Varying { mean: 5.0e6, spread: Spread::Weibull { shape: 3.0 } },
        cohesion: Varying { mean: 20.0e6, spread: Spread::Normal { sd: 4.0e6 } },
        bonded_fraction: 0.8,
        gapped_fraction: 0.1,
        gap: Varying { mean: 2.0e-6, spread: Spread::Normal { sd: 1.0e-6 } },
        installation_gap: 5.0e-6,
        ..FLAT_JOINT
    }
}

/// A packed, flat-jointed, compressed box of 300 discs wrapped as a specimen (genesis stands
/// apart from the file format, so the test builds its specimen by hand).
fn build() -> Specimen {
    let spec = PackSpec {
        count: 300,
        radius: RADIUS,
        aspect: 2.0,
        porosity: 0.16,
        density: 2650.0,
        contact: CONTACT,
        seed: SEED,
    };
    let Packed { mut world, rect, ratio } = pack(&spec, StepParams::default(), 20_000).unwrap();
    world.ball_ball = CONTACT;
    for c in world.contacts_mut() {
        if let Law::Linear(l) = &mut c.law {
            l.friction = CONTACT.friction;
        }
    }
    let bonds = install_flat_joints(&mut world, &joints(), SEED).unwrap();
    let v = 0.5 * STRAIN_RATE * rect.size().y;
    world.walls[0].velocity = DVec2::new(0.0, v);
    world.walls[2].velocity = DVec2::new(0.0, -v);
    world.invalidate();
    world.run(300).unwrap();
    assert!(
        world.contacts().iter().any(|c| matches!(&c.law, Law::FlatJoint(f) if f.strain_energy() > 0.0)),
        "the flat joints should carry load"
    );

    let n = world.particles.len();
    let size = rect.size();
    let material = Material {
        name: "hand-made sandstone".into(),
        grains: Grains {
            radius_min: RADIUS.0,
            radius_max: RADIUS.1,
            distribution: SizeDistribution::Normal { sd: 0.05e-3 },
            density: 2650.0,
            density_kind: DensityKind::Grain,
        },
        packing: Packing {
            cloud_porosity: 0.08,
            pressure: 1.0e6,
            pressure_tolerance: 1.0e-2,
            ratio_limit: 8.0e-3,
            max_steps: 2_000_000,
            calm_overlap: 0.25,
            friction: 0.0,
            wall_emod: 1.0e9,
        },
        bonding: Bonding::FlatJoint(joints()),
        linear: CONTACT,
        wall: CONTACT,
        local_damping: 0.7,
        thickness: 1.0,
    };
    material.validate().unwrap();
    let width = (RADIUS.1 - RADIUS.0) / 10.0;
    let radius_histogram = (0..10)
        .map(|b| {
            let lo = RADIUS.0 + b as f64 * width;
            let hi = lo + width;
            let last = b == 9;
            let count =
                world.particles.radius.iter().filter(|&&r| r >= lo && (r < hi || (last && r <= hi))).count();
            RadiusBin { lo, hi, count }
        })
        .collect();
    let active = world.contacts().iter().filter(|c| !c.is_wall() && c.law.is_active()).count();
    let report = GenesisReport {
        seed: SEED,
        particles: n,
        cloud_particles: n,
        cloud_porosity: 0.08,
        packed_porosity: 0.16,
        porosity: 0.161,
        pressure: 1.0e6,
        scaling_iterations: 12,
        coordination_number: 2.0 * active as f64 / n as f64,
        bond_coordination_number: 2.0 * bonds.bonded as f64 / n as f64,
        bonds,
        locked_in_stress: [-1.2e5, -2.5e5, 3.0e3],
        ratio,
        steps: world.step,
        grain_density: 2650.0,
        resolution: size.x.min(size.y) / (RADIUS.0 + RADIUS.1),
        radius_histogram,
        warnings: vec!["coarse resolution: fewer than 20 grains across".into()],
    };
    Specimen {
        material,
        shape: Shape::Rectangle { width: size.x, height: size.y },
        world,
        zones: vec![Zone::Body; n],
        report,
    }
}

/// The specimen, built once for all tests.
fn specimen() -> &'static Specimen {
    static SPECIMEN: OnceLock<Specimen> = OnceLock::new();
    SPECIMEN.get_or_init(build)
}

/// Its file image.
fn bytes() -> &'static [u8] {
    static BYTES: OnceLock<Vec<u8>> = OnceLock::new();
    BYTES.get_or_init(|| specimen().to_bytes())
}

/// A fresh, empty directory of the test's own.
fn dir(test: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join("specimen_file").join(test);
    let _ = fs::remove_dir_all(&d);
    fs::create_dir_all(&d).unwrap();
    d
}

fn assert_same(a: &Specimen, b: &Specimen) {
    assert_eq!(a.material, b.material);
    assert_eq!(a.shape, b.shape);
    assert_eq!(a.zones, b.zones);
    assert_eq!(a.report, b.report);
    assert!(a.world.state() == b.world.state(), "world states differ");
}

fn positions(w: &World) -> Vec<(u64, u64)> {
    w.particles.pos.iter().map(|p| (p.x.to_bits(), p.y.to_bits())).collect()
}

#[test]
fn write_then_read_gives_the_same_specimen_and_bytes() {
    let path = dir("round_trip").join("box.rds");
    let original = specimen();
    original.write(&path).unwrap();
    let back = Specimen::read(&path).unwrap();
    assert_same(original, &back);
    assert!(back.to_bytes() == bytes(), "re-encoding the read-back specimen changed the bytes");
    let from_memory = Specimen::from_bytes(bytes()).unwrap();
    assert_same(original, &from_memory);
    // The file really carries joint state and wall contacts.
    let state = back.world.state();
    assert!(state.contacts.iter().any(|c| c.is_wall()));
    assert!(state.contacts.iter().any(|c| matches!(&c.law, Law::FlatJoint(f) if f.is_bonded())));
}

#[test]
fn writing_twice_gives_identical_bytes() {
    let d = dir("deterministic");
    let (a, b) = (d.join("a.rds"), d.join("b.rds"));
    specimen().write(&a).unwrap();
    specimen().clone().write(&b).unwrap();
    let first = fs::read(&a).unwrap();
    assert!(first == fs::read(&b).unwrap(), "two writes of the same specimen differ");
    specimen().write(&a).unwrap();
    assert!(first == fs::read(&a).unwrap(), "overwriting changed the bytes");
    assert!(first == bytes(), "the file differs from to_bytes");
}

#[test]
fn truncated_files_are_reported_with_the_path() {
    let d = dir("truncated");
    let full = bytes();
    let len = full.len();
    for cut in [0, 5, 16, 18, 20, 27, HEADER, HEADER + 1, len / 2, len - 5, len - 4, len - 1] {
        let path = d.join(format!("cut-{cut}.rds"));
        fs::write(&path, &full[..cut]).unwrap();
        let err = Specimen::read(&path).unwrap_err();
        assert!(
            matches!(
                err,
                SpecimenFileError::Truncated { actual_len, .. } if actual_len == cut as u64
            ) || matches!(err, SpecimenFileError::NotASpecimen { .. }),
            "cut at {cut}: {err:?}"
        );
        let msg = err.to_string();
        assert!(msg.contains(&path.display().to_string()), "cut at {cut}: {msg}");
        if cut >= HEADER {
            // The header is whole: the announced length is reported.
            assert!(msg.contains(&format!("{len} bytes")), "cut at {cut}: {msg}");
        }
    }
}

#[test]
fn a_foreign_file_is_not_a_specimen() {
    let d = dir("foreign");
    let toml = d.join("material.toml");
    fs::write(&toml, "name = \"Lac du Bonnet granite\"\n[grains]\nradius_min = \"0.4 mm\"\n").unwrap();
    let short = d.join("short.rds");
    fs::write(&short, "abc").unwrap();
    for path in [toml, short] {
        let err = Specimen::read(&path).unwrap_err();
        assert!(matches!(err, SpecimenFileError::NotASpecimen { .. }), "{err:?}");
        let msg = err.to_string();
        assert!(msg.contains(&path.display().to_string()), "{msg}");
        assert!(msg.contains("ROCKDEM-SPECIMEN"), "{msg}");
    }
}

#[test]
fn another_format_version_is_refused_naming_both_versions() {
    let path = dir("version").join("future.rds");
    let mut b = bytes().to_vec();
    b[16..20].copy_from_slice(&999u32.to_le_bytes());
    fs::write(&path, &b).unwrap();
    let err = Specimen::read(&path).unwrap_err();
    assert!(
        matches!(err, SpecimenFileError::UnsupportedVersion { found: 999, supported: FORMAT_VERSION, .. }),
        "{err:?}"
    );
    let msg = err.to_string();
    assert!(msg.contains("version 999"), "{msg}");
    assert!(msg.contains(&format!("version {FORMAT_VERSION}")), "{msg}");
    assert!(msg.contains(&path.display().to_string()), "{msg}");
}

#[test]
fn a_flipped_payload_byte_fails_the_checksum() {
    let path = dir("flipped").join("flipped.rds");
    let mut b = bytes().to_vec();
    let k = HEADER + (b.len() - HEADER) / 2;
    b[k] ^= 0x10;
    fs::write(&path, &b).unwrap();
    let err = Specimen::read(&path).unwrap_err();
    let SpecimenFileError::Corrupt { ref detail, .. } = err else { panic!("expected Corrupt, got {err:?}") };
    assert!(detail.contains("checksum"), "{detail}");
    assert!(err.to_string().contains(&path.display().to_string()), "{err}");
}

/// Re-encodes a specimen edited into something the engine could not step, with a valid
/// checksum, and returns the error detail.
fn corrupt_detail(edit: impl FnOnce(&mut Specimen)) -> String {
    let mut s = specimen().clone();
    edit(&mut s);
    match Specimen::from_bytes(&s.to_bytes()) {
        Err(SpecimenFileError::Corrupt { path, detail }) => {
            assert_eq!(path, "<memory>");
            detail
        }
        other => panic!("expected Corrupt, got {:?}", other.map(|_| "a specimen")),
    }
}

fn edit_state(s: &mut Specimen, edit: impl FnOnce(&mut rockdem_engine::WorldState)) {
    let mut state = s.world.state();
    edit(&mut state);
    s.world = World::from_state(state);
}

#[test]
fn inconsistent_content_is_corrupt() {
    let d = corrupt_detail(|s| {
        s.zones.pop();
    });
    assert!(d.contains("zones"), "{d}");
    let d = corrupt_detail(|s| edit_state(s, |st| st.contacts.swap(0, 1)));
    assert!(d.contains("order"), "{d}");
    let d = corrupt_detail(|s| {
        edit_state(s, |st| {
            let n = st.particles.len() as u32;
            let c = st.contacts.iter_mut().find(|c| !c.is_wall()).unwrap();
            c.j = n + 5;
        })
    });
    assert!(d.contains("discs"), "{d}");
    let d = corrupt_detail(|s| {
        edit_state(s, |st| {
            let walls = st.walls.len() as u32;
            let c = st.contacts.iter_mut().find(|c| c.is_wall()).unwrap();
            c.j = walls;
        })
    });
    assert!(d.contains("walls"), "{d}");
    let d = corrupt_detail(|s| edit_state(s, |st| st.particles.radius.truncate(10)));
    assert!(d.contains("radius"), "{d}");
    // Bytes after the checksum.
    let mut b = bytes().to_vec();
    b.push(0);
    let err = Specimen::from_bytes(&b).unwrap_err();
    assert!(matches!(err, SpecimenFileError::Corrupt { .. }), "{err:?}");
}

/// Applies byte flips (index, xor mask), an optional cut and appended bytes.
fn mutate(flips: &[(Index, u8)], cut: Option<Index>, append: &[u8]) -> Vec<u8> {
    let mut b = bytes().to_vec();
    for (i, mask) in flips {
        let k = i.index(b.len());
        b[k] ^= mask;
    }
    if let Some(c) = cut {
        b.truncate(c.index(b.len()));
    }
    b.extend_from_slice(append);
    b
}

fn config() -> ProptestConfig {
    ProptestConfig {
        cases: 256,
        failure_persistence: Some(Box::new(FileFailurePersistence::Off)),
        ..ProptestConfig::default()
    }
}

proptest! {
    #![proptest_config(config())]

    /// Random damage never panics and is always detected.
    #[test]
    fn damaged_files_never_panic_and_fail_unless_unchanged(
        flips in prop::collection::vec((any::<Index>(), 1u8..=255), 0..4),
        cut in prop::option::weighted(0.3, any::<Index>()),
        append in prop::collection::vec(any::<u8>(), 0..3),
    ) {
        let damaged = mutate(&flips, cut, &append);
        let result = Specimen::from_bytes(&damaged);
        if damaged == bytes() {
            prop_assert!(result.is_ok(), "an undamaged file was refused: {:?}", result.err());
        } else {
            prop_assert!(result.is_err(), "a damaged file was accepted");
        }
    }

    /// Damage behind a recomputed checksum reaches the decoder and the consistency checks:
    /// still no panic, and any accepted result re-encodes without panicking.
    #[test]
    fn damaged_payloads_with_a_valid_checksum_never_panic(
        flips in prop::collection::vec((any::<Index>(), 1u8..=255), 1..4),
    ) {
        let mut b = bytes().to_vec();
        let end = b.len() - 4;
        for (i, mask) in &flips {
            b[HEADER + i.index(end - HEADER)] ^= mask;
        }
        let crc = crc32(&b[HEADER..end]);
        b[end..].copy_from_slice(&crc.to_le_bytes());
        if let Ok(s) = Specimen::from_bytes(&b) {
            let _ = s.to_bytes();
        }
    }
}

/// CRC-32 (IEEE), bitwise, so that the test does not take the implementation's word for it.
fn crc32(data: &[u8]) -> u32 {
    let mut crc = !0u32;
    for &byte in data {
        crc ^= byte as u32;
        for _ in 0..8 {
            crc = if crc & 1 != 0 { (crc >> 1) ^ 0xEDB8_8320 } else { crc >> 1 };
        }
    }
    !crc
}

#[test]
fn the_checksum_is_crc32_ieee_of_the_payload() {
    let b = bytes();
    let end = b.len() - 4;
    assert_eq!(&b[..16], b"ROCKDEM-SPECIMEN");
    assert_eq!(u32::from_le_bytes(b[16..20].try_into().unwrap()), FORMAT_VERSION);
    assert_eq!(u64::from_le_bytes(b[20..28].try_into().unwrap()), (end - HEADER) as u64);
    assert_eq!(u32::from_le_bytes(b[end..].try_into().unwrap()), crc32(&b[HEADER..end]));
    assert_eq!(crc32(b"123456789"), 0xCBF4_3926, "the standard CRC-32 check value");
}

#[test]
fn the_read_back_world_steps_bit_identically() {
    let path = dir("stepping").join("box.rds");
    specimen().write(&path).unwrap();
    let back = Specimen::read(&path).unwrap();
    let mut a = World::from_state(specimen().world.state());
    let mut b = World::from_state(back.world.state());
    a.run(10).unwrap();
    b.run(10).unwrap();
    assert_eq!(b.step, specimen().world.step + 10);
    assert!(positions(&a) == positions(&b), "positions differ after 10 steps");
    assert!(a.state() == b.state(), "states differ after 10 steps");
    assert!(positions(&b) != positions(&specimen().world), "the discs should have moved");
}

#[test]
fn write_leaves_no_temporary_file_and_a_missing_directory_is_an_io_error() {
    let d = dir("atomic");
    let path = d.join("box.rds");
    specimen().write(&path).unwrap();
    specimen().write(&path).unwrap();
    let names: Vec<String> =
        fs::read_dir(&d).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    assert_eq!(names, ["box.rds"]);

    let missing = d.join("no-such-directory").join("box.rds");
    let err = specimen().write(&missing).unwrap_err();
    assert!(matches!(err, SpecimenFileError::Io { .. }), "{err:?}");
    assert!(err.to_string().contains(&missing.display().to_string()), "{err}");
    assert!(!d.join("no-such-directory").exists());
    let err = Specimen::read(&missing).unwrap_err();
    assert!(matches!(err, SpecimenFileError::Io { .. }), "{err:?}");
    assert!(err.to_string().contains(&missing.display().to_string()), "{err}");
}
