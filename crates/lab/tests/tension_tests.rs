//! The Brazilian and direct tension machines on small synthetic-rock specimens.

mod common;

use common::synthetic_rock;
use rockdem_engine::EngineError;
use rockdem_lab::genesis::genesis;
use rockdem_lab::machines::brazilian::{self, BrazilianSettings, brazilian_strength};
use rockdem_lab::machines::direct_tension::{self, DirectTensionSettings, grip_stress};
use rockdem_lab::machines::outcome::{Outcome, Summary};
use rockdem_lab::shape::Shape;
use rockdem_lab::specimen::Specimen;
use std::f64::consts::PI;
use std::time::Instant;

const DISC: f64 = 0.028;
const BAR: Shape = Shape::TensionBar { width: 0.02, height: 0.04, grip: 0.004 };

fn quiet(_: rockdem_lab::machines::outcome::Progress) {}

fn brazilian_settings() -> BrazilianSettings {
    BrazilianSettings { seating_ratio: 1e-4, seating_max_steps: 20_000, ..BrazilianSettings::default() }
}

/// Makes the specimen (seed 7), runs `test` on it and prints what every test reports, after
/// `own`, the test's own results.
fn run_on(
    shape: Shape,
    test: impl FnOnce(Specimen) -> Result<Outcome, EngineError>,
    own: impl FnOnce(&Summary) -> String,
) -> Outcome {
    let t0 = Instant::now();
    let specimen = genesis(&synthetic_rock(), shape, 7).unwrap();
    let grains = specimen.world.particles.len();
    let genesis_s = t0.elapsed().as_secs_f64();
    let out = test(specimen).unwrap();
    let m = &out.summary;
    println!(
        "{} {shape:?}, {grains} grains: sigma_t = {:.3} MPa, {}, steps {}, dt {:.3e} s, cracks {} ({} before \
         peak), I = {:.2e}, KE/SE = {:.2e}, genesis {genesis_s:.1} s, test {:.1} s",
        m.test,
        m.peak_strength_pa / 1e6,
        own(m),
        m.steps,
        m.timestep_s,
        m.cracks.total,
        m.cracks_before_peak,
        m.quasi_static.inertial_number,
        m.quasi_static.kinetic_to_strain_energy,
        m.wall_clock_s,
    );
    out
}

fn run_brazilian(diameter: f64, s: &BrazilianSettings) -> Outcome {
    let run = |specimen| brazilian::run(specimen, s, &mut quiet);
    run_on(Shape::Disc { diameter }, run, |m| {
        format!(
            "peak force {:.1} N, closure at peak {:.2e} D, seating {} steps",
            m.conditions["peak_force_n"],
            m.conditions["platen_displacement_at_peak_m"] / diameter,
            m.conditions["seating_steps"],
        )
    })
}

fn run_tension(shape: Shape, s: &DirectTensionSettings) -> Outcome {
    let run = |specimen| direct_tension::run(specimen, s, &mut quiet);
    run_on(shape, run, |m| {
        format!(
            "grip {:.3} MPa, E = {:.2} GPa, strain at peak {:.2e}",
            m.conditions["grip_stress_at_peak_pa"] / 1e6,
            m.moduli.get("youngs_modulus_secant_pa").copied().unwrap_or(f64::NAN) / 1e9,
            m.conditions["axial_strain_at_peak"],
        )
    })
}

#[test]
fn brazilian_strength_of_known_forces() {
    // 2F/(πDt): F = π·1000 N on a 50 mm disc 1 m thick gives 2·1000/0.05 = 40 kPa.
    assert_eq!(brazilian_strength(PI * 1000.0, 0.05, 1.0), 40_000.0);
    assert_eq!(brazilian_strength(PI * 500.0, 0.1, 0.5), 20_000.0);
    assert_eq!(brazilian_strength(PI * 1e4, 0.05, 1.0), 2.0 * 1e4 / 0.05);
    assert_eq!(brazilian_strength(0.0, 0.05, 1.0), 0.0);
}

/// The jaws start touching the disc, overlapping no grain, on the circle of radius 1.5 R.
#[test]
fn curved_jaws_touch_the_disc_without_overlap() {
    let mut specimen = genesis(&synthetic_rock(), Shape::Disc { diameter: DISC }, 2).unwrap();
    let w = &mut specimen.world;
    let radius = brazilian::JAW_RADIUS_RATIO * 0.5 * DISC;
    let props = specimen.material.wall;
    let jaws = [brazilian::curved_jaw(w, radius, -1.0, props), brazilian::curved_jaw(w, radius, 1.0, props)];
    let step = 2.0 * brazilian::JAW_HALF_ANGLE / brazilian::JAW_SEGMENTS as f64;
    let chord = 2.0 * radius * (0.5 * step).sin();
    let outer = radius + chord * chord / (8.0 * radius);
    for (jaw, side) in jaws.iter().zip([-1.0, 1.0]) {
        assert_eq!(jaw.len(), brazilian::JAW_SEGMENTS);
        let p = &w.particles;
        let gap = |k: usize| {
            (0..p.len())
                .map(|i| (p.pos[i] - w.walls[k].closest_point(p.pos[i])).length() - p.radius[i])
                .fold(f64::MAX, f64::min)
        };
        let closest = jaw.iter().map(|&k| gap(k)).fold(f64::MAX, f64::min);
        // Between the jaw's circle and the vertices' circle.
        assert!(closest >= -1e-12 && closest <= outer - radius, "gap {closest:.3e} m");
        // The vertices lie on one circle, a sagitta outside the jaw's, about a centre on the
        // loaded axis beyond the disc; the middle vertex is the jaw's low point.
        let ends: Vec<_> = jaw.iter().flat_map(|&k| [w.walls[k].a, w.walls[k].b]).collect();
        let low = ends[ends.len() / 2];
        assert!(low.x.abs() < 1e-15 && side * low.y > 0.0, "low point {low}");
        let centre = glam::DVec2::new(0.0, low.y - side * outer);
        for e in &ends {
            assert!(((*e - centre).length() - outer).abs() < 1e-12, "vertex {e}");
        }
        // Consecutive chords share their end points, and the jaw spans ±30°: `outer` wide.
        assert!(ends.chunks(2).zip(ends[1..].chunks(2)).all(|(s, t)| t.len() < 2 || s[1] == t[1]));
        let width = (ends[0].x - ends[ends.len() - 1].x).abs();
        assert!((width - outer).abs() < 1e-12, "width {width} m");
    }
}

#[test]
fn grip_stress_of_known_forces() {
    // F/(W·t): 1e4 N over 20 mm × 1 m is 0.5 MPa.
    assert_eq!(grip_stress(1e4, 0.02, 1.0), 5e5);
    assert_eq!(grip_stress(-2.0, 0.5, 2.0), -2.0);
    assert_eq!(grip_stress(1e5, 0.05, 1.0), 2e6);
    assert_eq!(grip_stress(-3.0, 2.0, 0.5), -3.0);
}

#[test]
fn tests_need_their_own_shape() {
    let s = genesis(&synthetic_rock(), Shape::Rectangle { width: 0.012, height: 0.012 }, 1).unwrap();
    let e = brazilian::run(s.clone(), &BrazilianSettings::default(), &mut quiet).unwrap_err();
    assert!(matches!(e, EngineError::InvalidParameter { name: "shape", .. }));
    let e = direct_tension::run(s, &DirectTensionSettings::default(), &mut quiet).unwrap_err();
    assert!(matches!(e, EngineError::InvalidParameter { name: "shape", .. }));
}

/// Runs a small Brazilian test and a small direct tension test and checks each.
#[test]
fn brazilian_and_direct_tension_fail_after_a_peak() {
    let braz = run_brazilian(DISC, &brazilian_settings());
    let m = &braz.summary;
    let stress = braz.history.column("tensile_stress_pa").unwrap();
    let last = *stress.last().unwrap();
    assert_eq!(m.conditions["post_peak_reached"], 1.0, "the test should end after the peak");
    assert!(last < 0.8 * m.peak_strength_pa + 1e-9);
    // Plausible: below the flat-joint tensile strength (3.6 MPa: a split needs many bonds to
    // break at once, and contacts are inclined to the load) and near the synthetic rock's lab
    // value, 1.46 MPa; a coarse disc of ~28 grains across may stray by a factor of ~2.
    assert!(
        m.peak_strength_pa > 0.6e6 && m.peak_strength_pa < 3.6e6,
        "sigma_t = {:.3} MPa",
        m.peak_strength_pa / 1e6
    );
    assert!(m.cracks_before_peak > 0, "cracks should form before the peak");
    assert!(m.quasi_static.ok, "{:?}", m.quasi_static.warnings);
    assert_eq!(m.test, "brazilian");
    // Splitting: most cracks along the loaded (vertical) diameter.
    let near = braz.cracks.iter().filter(|c| c.position.x.abs() < DISC / 4.0).count();
    let share = near as f64 / braz.cracks.len() as f64;
    println!("brazilian: {near} of {} cracks within D/4 of the loaded diameter", braz.cracks.len());
    assert!(share > 0.6, "only {:.0} % of the cracks lie within D/4 of the loaded diameter", 100.0 * share);
    // ... and from the centre (ISRM 1978): the run-up to the peak lies in the central half.
    let along = m.conditions["split_origin_along_over_r"];
    println!("brazilian: split origin {along:.2} R from the centre");
    assert_eq!(m.conditions["central_split"], 1.0, "split origin {along:.2} R");

    let dt = run_tension(BAR, &DirectTensionSettings::default());
    let m = &dt.summary;
    assert_eq!(m.conditions["post_peak_reached"], 1.0, "the test should end after the peak");
    let stress = dt.history.column("axial_stress_pa").unwrap();
    assert!(*stress.last().unwrap() < 0.8 * m.peak_strength_pa + 1e-9);
    assert!(m.peak_strength_pa > 0.3e6 && m.peak_strength_pa < 3.6e6);
    assert!(m.quasi_static.ok, "{:?}", m.quasi_static.warnings);
    assert_eq!(m.test, "direct_tension");
    assert!(m.moduli["youngs_modulus_secant_pa"] > 0.0);
    assert!(m.cracks_before_peak > 0 || m.cracks.total > 0);
    // The circles average σyy over the central 0.8 W; the grip reaction is the mean over the
    // whole cross-section. Quasi-statically the axial force is the same on every section,
    // so they differ only by the free-edge grains and by the sampling of a few grains.
    let grip = m.conditions["grip_stress_at_peak_pa"];
    let diff = (grip - m.peak_strength_pa).abs() / m.peak_strength_pa;
    assert!(diff < 0.1, "circle {:.3} MPa vs grip {grip:.3e} Pa", m.peak_strength_pa / 1e6);
    println!(
        "sigma_t: Brazilian {:.3} MPa, direct {:.3} MPa (ratio {:.2}; lab ≈ 0.77, not asserted in 2D)",
        braz.summary.peak_strength_pa / 1e6,
        m.peak_strength_pa / 1e6,
        m.peak_strength_pa / braz.summary.peak_strength_pa
    );
}

/// Same specimen, 1 and 2 threads: bit-identical histories of short runs.
#[test]
fn histories_are_identical_for_one_and_two_threads() {
    let disc = genesis(&synthetic_rock(), Shape::Disc { diameter: 0.015 }, 3).unwrap();
    let bar = genesis(&synthetic_rock(), Shape::TensionBar { width: 0.012, height: 0.024, grip: 0.003 }, 3)
        .unwrap();
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let b = BrazilianSettings {
                max_strain: 4e-4,
                seating_max_steps: 200,
                ..BrazilianSettings::default()
            };
            let t = DirectTensionSettings { max_strain: 4e-5, ..DirectTensionSettings::default() };
            let hb = brazilian::run(disc.clone(), &b, &mut quiet).unwrap().history;
            let ht = direct_tension::run(bar.clone(), &t, &mut quiet).unwrap().history;
            let bits = |h: &rockdem_lab::machines::record::History| -> Vec<u64> {
                h.rows.iter().flatten().map(|v| v.to_bits()).collect()
            };
            assert!(hb.rows.len() > 20 && ht.rows.len() > 20);
            (bits(&hb), bits(&ht))
        })
    };
    assert!(run(1) == run(2), "histories differ between 1 and 2 threads");
}

/// Example-size runs for the defaults (50 mm disc, 50 × 100 mm bar); slow, run with
/// `--ignored`.
#[test]
#[ignore]
fn example_size_runs() {
    run_brazilian(0.05, &BrazilianSettings::default());
    run_tension(
        Shape::TensionBar { width: 0.05, height: 0.1, grip: 0.01 },
        &DirectTensionSettings::default(),
    );
}
