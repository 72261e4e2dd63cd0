//! The VTK XML writer, read back with an independent parser (vtkio), and the time series
//! `rockdem run` writes with `record.vtk_every` / `--vtk-every`.

#[path = "support/paths.rs"]
mod paths;
use paths::{assert_no_temporaries, examples, scratch};

mod common;

use common::R;
use glam::DVec2;
use proptest::prelude::*;
use rockdem_engine::contact::flat_joint::BreakMode;
use rockdem_engine::{BondBreakEvent, BondKind, StepParams, World};
use rockdem_io::test_file;
use rockdem_io::vtk::{bonds_vtp, cracks_vtp, particles_vtu, pvd, walls_vtp, write_state};
use std::path::Path;
use std::process::{Command, Output};
use vtkio::Vtk;
use vtkio::model::{Attribute, DataSet, IOBuffer, Piece, PolyDataPiece, UnstructuredGridPiece};

/// Three touching discs in a row on a floor, the first two joined by a flat joint.
fn world() -> World {
    let params = StepParams { gravity: DVec2::new(0.0, -9.81), ..StepParams::default() };
    let mut w = common::jointed_row(params, &[R, 0.9 * R, R], 1.95 * R, (-1.0, 1.0));
    w.run(20).unwrap();
    w
}

fn crack() -> BondBreakEvent {
    BondBreakEvent {
        step: 7,
        time: 1e-6,
        contact: 1,
        particle1: 0,
        particle2: 1,
        wall: false,
        kind: BondKind::FlatJoint,
        element: 0,
        mode: BreakMode::Shear,
        position: DVec2::new(1.0e-3, 2.0e-3),
        normal: DVec2::new(1.0, 0.0),
        length: 4.0e-4,
        sigma: 0.0,
        tau: 1e6,
        energy: 2.5e-9,
    }
}

fn piece<P>(vtk: Vtk, f: impl Fn(DataSet) -> Option<Piece<P>>) -> P {
    match f(vtk.data).expect("wrong data set type") {
        Piece::Inline(p) => *p,
        _ => panic!("expected an inline piece"),
    }
}

fn poly(xml: &str) -> PolyDataPiece {
    let vtk = Vtk::parse_xml(xml.as_bytes()).expect("PolyData parses");
    piece(vtk, |d| match d {
        DataSet::PolyData { mut pieces, .. } => Some(pieces.remove(0)),
        _ => None,
    })
}

fn f64s(attrs: &[Attribute], name: &str) -> Vec<f64> {
    let a = attrs
        .iter()
        .find_map(|a| match a {
            Attribute::DataArray(d) if d.name == name => Some(d),
            _ => None,
        })
        .unwrap_or_else(|| panic!("no array {name}"));
    a.data.clone().cast_into::<f64>().expect("numeric array")
}

fn num_lines(p: &PolyDataPiece) -> usize {
    p.lines.as_ref().map_or(0, |l| l.num_cells())
}

#[test]
fn particles_read_back() {
    let w = world();
    let vtk = Vtk::parse_xml(particles_vtu(&w).as_bytes()).expect("vtu parses");
    let p: UnstructuredGridPiece = piece(vtk, |d| match d {
        DataSet::UnstructuredGrid { mut pieces, .. } => Some(pieces.remove(0)),
        _ => None,
    });
    assert_eq!(p.num_points(), 3);
    assert_eq!(p.cells.num_cells(), 3);
    assert_eq!(f64s(&p.data.point, "radius"), w.particles.radius);
    assert_eq!(f64s(&p.data.point, "velocity").len(), 9);
    let IOBuffer::F64(pts) = &p.points else { panic!("Float64 points") };
    assert_eq!(pts[3], w.particles.pos[1].x);
    // Each active contact counts at both discs (a disc–wall contact at its disc only).
    let counts = f64s(&p.data.point, "contact_count");
    let ends: usize =
        w.contacts().iter().filter(|c| c.law.is_active()).map(|c| 1 + !c.is_wall() as usize).sum();
    assert!(ends >= 2, "the bonded pair is active");
    assert_eq!(counts.iter().sum::<f64>() as usize, ends);
}

#[test]
fn bonds_cracks_and_walls_read_back() {
    let w = world();
    let b = poly(&bonds_vtp(&w));
    let shown: Vec<_> =
        w.contacts().iter().filter(|c| !c.is_wall() && (c.law.is_bonded() || c.law.is_active())).collect();
    assert!(!shown.is_empty());
    assert_eq!(b.num_points(), 3);
    assert_eq!(num_lines(&b), shown.len());
    let bonded = f64s(&b.data.cell, "bonded");
    assert_eq!(bonded, shown.iter().map(|c| c.law.is_bonded() as u8 as f64).collect::<Vec<_>>());
    assert!(bonded.contains(&1.0));
    let (fnorm, fabs) = (f64s(&b.data.cell, "normal_force"), f64s(&b.data.cell, "force"));
    assert!(fnorm.iter().zip(&fabs).all(|(n, a)| n.abs() <= a * (1.0 + 1e-12)));

    let events = [crack()];
    let c = poly(&cracks_vtp(&events));
    assert_eq!(c.num_points(), 2);
    assert_eq!(num_lines(&c), 1);
    assert_eq!(f64s(&c.data.cell, "mode"), vec![2.0]);
    assert_eq!(f64s(&c.data.cell, "energy"), vec![2.5e-9]);
    // Normal along x: the crack runs along y, 0.4 mm long about (1, 2) mm.
    let IOBuffer::F64(pts) = &c.points else { panic!("Float64 points") };
    assert_eq!(pts.as_slice(), &[1.0e-3, 2.0e-3 - 2.0e-4, 0.0, 1.0e-3, 2.0e-3 + 2.0e-4, 0.0]);

    let wl = poly(&walls_vtp(&w));
    assert_eq!((wl.num_points(), num_lines(&wl)), (2, 1));
    let empty = poly(&cracks_vtp(&[]));
    assert_eq!((empty.num_points(), num_lines(&empty)), (0, 0));
}

#[test]
fn write_state_files_import_and_pvd_is_xml() {
    let w = world();
    let dir = scratch("state-files");
    let paths = write_state(&dir, "s0001", &w, &[crack()]).unwrap();
    assert_eq!(paths.len(), 4);
    for p in &paths {
        Vtk::import(p).unwrap_or_else(|e| panic!("{}: {e:?}", p.display()));
    }
    let parts = |stem: &str| vec![format!("{stem}_particles.vtu"), format!("{stem}_walls.vtp")];
    let text = pvd(&[(0.0, parts("s0000")), (1.5e-3, parts("s0001"))]);
    let doc = roxmltree::Document::parse(&text).expect("pvd is XML");
    let sets: Vec<_> = doc.descendants().filter(|n| n.has_tag_name("DataSet")).collect();
    assert_eq!(doc.root_element().attribute("type"), Some("Collection"));
    assert_eq!(sets.len(), 4);
    let attr = |k: usize, a: &str| sets[k].attribute(a).unwrap();
    assert_eq!(attr(3, "timestep").parse::<f64>().unwrap(), 1.5e-3);
    assert_eq!((attr(2, "part"), attr(3, "part")), ("0", "1"));
    assert_eq!((attr(2, "file"), attr(3, "file")), ("s0001_particles.vtu", "s0001_walls.vtp"));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The energies of cracks carrying `values`, written and read back.
fn energies_read_back(values: &[f64]) -> (Vec<f64>, String) {
    let events: Vec<_> = values.iter().map(|&energy| BondBreakEvent { energy, ..crack() }).collect();
    let text = cracks_vtp(&events);
    (f64s(&poly(&text).data.cell, "energy"), text)
}

#[test]
fn floats_are_written_compact_and_read_back_exactly() {
    let values = [1e-300, -2.5e12, 0.1, 1.0 / 3.0, -0.0, f64::MAX, f64::MIN_POSITIVE, 5e-324];
    let (back, text) = energies_read_back(&values);
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&back), bits(&values));
    let longest = text.split_whitespace().map(str::len).max().unwrap();
    assert!(longest <= 32, "a {longest}-character token: floats are not compact");
    assert!(text.contains(" 1e-300 ") || text.contains("\n1e-300\n"), "{text}");
}

proptest! {
    #[test]
    fn any_finite_float_round_trips(
        values in prop::collection::vec(
            prop::num::f64::POSITIVE
                | prop::num::f64::NEGATIVE
                | prop::num::f64::NORMAL
                | prop::num::f64::SUBNORMAL
                | prop::num::f64::ZERO,
            1..20,
        )
    ) {
        let (back, _) = energies_read_back(&values);
        prop_assert_eq!(back, values);
    }
}

/// `rockdem run` of `test` (a test file on the example material, whose path is substituted
/// for `MATERIAL`) into `dir/out` on 2 threads, with the extra arguments.
fn rockdem_run(dir: &Path, test: &str, extra: &[&str]) -> Output {
    let material = examples().join("materials/synthetic-rock.toml");
    let test = test.replace("MATERIAL", &material.display().to_string().replace('\\', "/"));
    std::fs::write(dir.join("test.toml"), test).unwrap();
    Command::new(env!("CARGO_BIN_EXE_rockdem"))
        .arg("run")
        .arg(dir.join("test.toml"))
        .arg("--out")
        .arg(dir.join("out"))
        .args(["--quiet", "--threads", "2"])
        .args(extra)
        .output()
        .expect("rockdem runs")
}

fn assert_ok(out: &Output) {
    let (stdout, stderr) = (String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "{stdout}\n{stderr}");
}

/// `(step, time_s)` of every history row of the test in `dir`.
fn history(dir: &Path) -> Vec<(f64, f64)> {
    let mut r = csv::Reader::from_path(dir.join("history.csv")).unwrap();
    let header = r.headers().unwrap().clone();
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let (step, time) = (col("step"), col("time_s"));
    r.records()
        .map(|row| row.unwrap())
        .map(|row| (row[step].parse().unwrap(), row[time].parse().unwrap()))
        .collect()
}

fn particle_count(path: &Path) -> usize {
    let vtk = Vtk::import(path).unwrap_or_else(|e| panic!("{}: {e:?}", path.display()));
    let p: UnstructuredGridPiece = piece(vtk, |d| match d {
        DataSet::UnstructuredGrid { mut pieces, .. } => Some(pieces.remove(0)),
        _ => None,
    });
    p.num_points()
}

/// One snapshot of a series: its time and the step its file names carry.
struct Snapshot {
    time: f64,
    step: u64,
}

/// Reads `dir/series.pvd` and checks it against the test's own outputs in `dir`: each time
/// has the four parts in order, the times increase, every file reads back, every snapshot
/// has the final particle count, and the last one no more cracks than `cracks.csv`.
fn read_series(dir: &Path) -> Vec<Snapshot> {
    let text = std::fs::read_to_string(dir.join("series.pvd")).unwrap();
    let doc = roxmltree::Document::parse(&text).expect("series.pvd is XML");
    assert_eq!(doc.root_element().attribute("type"), Some("Collection"));
    let sets: Vec<_> = doc.descendants().filter(|n| n.has_tag_name("DataSet")).collect();
    assert!(!sets.is_empty() && sets.len() % 4 == 0, "{} data sets", sets.len());
    let particles = particle_count(&dir.join("final_particles.vtu"));
    let mut snapshots: Vec<Snapshot> = Vec::new();
    let mut last_cracks = 0;
    for time_step in sets.chunks(4) {
        let time: f64 = time_step[0].attribute("timestep").unwrap().parse().unwrap();
        let file = |k: usize| time_step[k].attribute("file").unwrap();
        let stem = file(0).strip_suffix("_particles.vtu").expect("part 0 is the particles");
        let step = stem.strip_prefix("vtk/step-").expect("snapshots in vtk/");
        assert_eq!(step.len(), 8, "{stem}: the step is zero-padded to 8 digits");
        for (k, (set, part)) in
            time_step.iter().zip(["particles.vtu", "bonds.vtp", "cracks.vtp", "walls.vtp"]).enumerate()
        {
            assert_eq!(set.attribute("part"), Some(k.to_string().as_str()));
            assert_eq!(set.attribute("timestep").unwrap().parse::<f64>().unwrap(), time);
            assert_eq!(file(k), format!("{stem}_{part}"));
            let path = dir.join(file(k));
            Vtk::import(&path).unwrap_or_else(|e| panic!("{}: {e:?}", path.display()));
        }
        assert_eq!(particle_count(&dir.join(file(0))), particles, "{}", file(0));
        let cracks_xml = std::fs::read_to_string(dir.join(file(2))).unwrap();
        last_cracks = num_lines(&poly(&cracks_xml));
        if let Some(prev) = snapshots.last() {
            assert!(time > prev.time, "times not increasing at {stem}");
        }
        snapshots.push(Snapshot { time, step: step.parse().unwrap() });
    }
    let catalogue = csv::Reader::from_path(dir.join("cracks.csv")).unwrap().records().count();
    assert!(last_cracks <= catalogue, "{last_cracks} cracks in the last snapshot, {catalogue} in cracks.csv");
    snapshots
}

/// A tiny direct shear test of the example material (a 20 × 10 mm block sheared 0.1 mm).
const TINY_SHEAR: &str = r#"
test = "direct_shear"
material = "MATERIAL"
shape = "shear-block:20mmx10mm"
seed = 3
[loading]
normal_stress = "0.51 MPa"
max_shear_displacement = "0.1 mm"
ramp_steps = 200
seating_ratio = 1e-3
seating_max_steps = 3000
[record]
every = 20
vtk_every = 1000
"#;

#[test]
fn a_run_leaves_a_series_of_every_nth_loading_record() {
    let dir = scratch("shear");
    // A snapshot of an earlier run is removed; other files in vtk/ are left alone.
    let vtk = dir.join("out/vtk");
    std::fs::create_dir_all(&vtk).unwrap();
    std::fs::write(vtk.join("step-99999999_particles.vtu"), "stale").unwrap();
    std::fs::write(vtk.join("notes.txt"), "mine").unwrap();
    // The command line overrides the file's `vtk_every = 1000`.
    let every = 40;
    let out = rockdem_run(&dir, TINY_SHEAR, &["--vtk-every", &every.to_string()]);
    assert_ok(&out);
    let out_dir = dir.join("out");
    let rows = history(&out_dir);
    assert!(rows.len() > 2 * every, "{} records: too few to test the rule", rows.len());
    let snapshots = read_series(&out_dir);
    // Direct shear records only while shearing: every history row is a loading record.
    assert_eq!(snapshots.len(), rows.len().div_ceil(every));
    for (k, s) in snapshots.iter().enumerate() {
        let (step, time) = rows[k * every];
        assert_eq!((s.step as f64, s.time), (step, time), "snapshot {k} is not record {}", k * every);
    }
    assert!(!vtk.join("step-99999999_particles.vtu").exists(), "a stale snapshot is left");
    assert!(vtk.join("notes.txt").is_file());
    assert_eq!(std::fs::read_dir(&vtk).unwrap().count(), 4 * snapshots.len() + 1);
    assert_no_temporaries(&out_dir);
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn each_confinement_of_a_biaxial_series_has_its_own_series() {
    let dir = scratch("biaxial");
    let test = r#"
test = "biaxial"
material = "MATERIAL"
shape = "rectangle:10mmx20mm"
seed = 2
[loading]
confinement = ["0 MPa", "0.5 MPa"]
strain_rate = "2 /s"
seating_ratio = 1e-3
seating_max_steps = 2000
max_strain = 0.005
[record]
every = 50
vtk_every = 25
"#;
    assert_ok(&rockdem_run(&dir, test, &[]));
    assert!(!dir.join("out/series.pvd").exists(), "a series at the top of a biaxial series");
    for sub in ["sigma3_0MPa", "sigma3_0.5MPa"] {
        let out_dir = dir.join("out").join(sub);
        // The first history row of a compression test is the state before loading.
        let records = history(&out_dir).len() - 1;
        assert_eq!(read_series(&out_dir).len(), records.div_ceil(25), "{sub}");
    }
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_snapshot_that_cannot_be_written_fails_the_run_naming_the_file() {
    let dir = scratch("unwritable");
    std::fs::create_dir_all(dir.join("out")).unwrap();
    std::fs::write(dir.join("out/vtk"), "a file where the snapshot folder goes").unwrap();
    let out = rockdem_run(&dir, TINY_SHEAR, &["--vtk-every", "40"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(err.contains("VTK time series") && err.contains("vtk") && !err.contains("panicked"), "{err}");
    assert!(!dir.join("out/series.pvd").exists());
    std::fs::remove_dir_all(dir).unwrap();
}

/// A tiny direct shear test file in `examples/` with `[record]` holding `record`.
fn shear_with(record: &str) -> Result<test_file::TestFile, test_file::TestFileError> {
    let text = format!(
        "test = \"direct_shear\"\nmaterial = \"materials/synthetic-rock.toml\"\n[record]\n{record}\n"
    );
    test_file::parse(&text, "t.toml", &examples())
}

#[test]
fn vtk_every_is_a_whole_number_of_records() {
    assert_eq!(shear_with("vtk_every = 4").unwrap().vtk_every, Some(4));
    assert_eq!(shear_with("every = 7").unwrap().vtk_every, None);
    for bad in ["0", "-1", "1.5", "\"x\""] {
        let e = shear_with(&format!("vtk_every = {bad}")).expect_err(bad);
        let msg = e.to_string();
        for want in
            ["t.toml:4:13", &format!("record.vtk_every = {bad}"), "expected a whole number of records >= 1"]
        {
            assert!(msg.contains(want), "`{want}` missing from:\n{msg}");
        }
        assert_eq!(e.details().key.as_deref(), Some("record.vtk_every"));
    }
}

#[test]
fn a_bad_vtk_every_stops_the_run_before_any_work() {
    let dir = scratch("bad");
    let out = rockdem_run(&dir, &TINY_SHEAR.replace("vtk_every = 1000", "vtk_every = 1.5"), &[]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(err.contains("record.vtk_every = 1.5") && !err.contains("panicked"), "{err}");
    assert!(!dir.join("out").exists(), "the output folder was made for a bad file");
    let out = rockdem_run(&dir, TINY_SHEAR, &["--vtk-every", "0"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(err.contains("--vtk-every") && err.contains("'0'") && !err.contains("panicked"), "{err}");
    assert!(!dir.join("out").exists(), "the output folder was made for a bad option");
    std::fs::remove_dir_all(dir).unwrap();
}
