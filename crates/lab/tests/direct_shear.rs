//! Direct shear: the shear box by construction, the CNS target, a small CNL test and
//! determinism across thread counts.

mod common;

use common::synthetic_rock;
use glam::DVec2;
use rockdem_engine::EngineError;
use rockdem_lab::genesis::genesis;
use rockdem_lab::machines::direct_shear::{self, DirectShearSettings, SPEED_UP_DROP, cns_target, shear_box};
use rockdem_lab::machines::outcome::Outcome;
use rockdem_lab::shape::{Shape, Zone};
use rockdem_lab::specimen::Specimen;
use std::sync::OnceLock;

const SIGMA_N: f64 = 0.51e6;

/// A 30 × 15 mm block, ~500 grains (15 grains high: coarse, but enough for a shear zone).
fn block() -> Specimen {
    static BLOCK: OnceLock<Specimen> = OnceLock::new();
    BLOCK
        .get_or_init(|| {
            genesis(&synthetic_rock(), Shape::ShearBlock { width: 0.03, height: 0.015 }, 7).unwrap()
        })
        .clone()
}

/// Settings of the small tests: 0.1 m/s (v_s/H ≈ 7 s⁻¹, quasi-static on this block) and a
/// relaxed seating ratio so seating ends in ~1000 steps.
fn settings() -> DirectShearSettings {
    DirectShearSettings {
        normal_stress: SIGMA_N,
        shear_velocity: 0.1,
        max_shear_displacement: Some(0.5e-3),
        record_every: 50,
        seating_ratio: 1e-3,
        ..Default::default()
    }
}

fn col(o: &Outcome, name: &str) -> Vec<f64> {
    o.history.column(name).unwrap()
}

#[test]
fn shear_box_geometry_by_construction() {
    let sp = block();
    let s = settings();
    let sb = shear_box(&sp, &s).unwrap();
    let w = &sb.walls;
    let at = |k: usize| &w[k - sb.first];
    assert_eq!(sb.split_plane_y, 0.0);
    let r_avg = sp.world.particles.mean_radius();
    // Default gap 0.5·D_avg.
    let sb_default = shear_box(&sp, &DirectShearSettings::default()).unwrap();
    assert!((sb_default.gap - r_avg).abs() < 1e-15);
    // The gap between the side walls' ends at the split plane, centred on it.
    for (lo, up) in [(sb.lower_left, sb.upper_left), (sb.lower_right, sb.upper_right)] {
        let lower_top = at(lo).a.y.max(at(lo).b.y);
        let upper_bottom = at(up).a.y.min(at(up).b.y);
        assert!((upper_bottom - lower_top - sb.gap).abs() < 1e-15);
        assert!((upper_bottom + lower_top).abs() < 1e-15);
    }
    // Walls touch the outermost grains without overlap: the smallest gap to each wall is 0,
    // over all grains for the top and bottom, and over each half's grains for its side walls
    // (so the lower box pushes its half from the first step).
    let p = &sp.world.particles;
    let min_gap = |f: &dyn Fn(usize) -> f64, zone: Option<Zone>| {
        (0..p.len()).filter(|&i| zone.is_none_or(|z| sp.zones[i] == z)).map(f).fold(f64::INFINITY, f64::min)
    };
    let left = |k: usize| move |i: usize| p.pos[i].x - p.radius[i] - at(k).a.x;
    let right = |k: usize| move |i: usize| at(k).a.x - p.pos[i].x - p.radius[i];
    let gaps = [
        min_gap(&|i| p.pos[i].y - p.radius[i] - at(sb.bottom).a.y, None),
        min_gap(&|i| at(sb.top).a.y - p.pos[i].y - p.radius[i], None),
        min_gap(&left(sb.lower_left), Some(Zone::Lower)),
        min_gap(&right(sb.lower_right), Some(Zone::Lower)),
        min_gap(&left(sb.upper_left), Some(Zone::Upper)),
        min_gap(&right(sb.upper_right), Some(Zone::Upper)),
    ];
    for g in gaps {
        assert!(g.abs() < 1e-12, "{g}");
    }
    // Closed corners: side walls reach past the top/bottom walls, which reach past the
    // outermost side wall, and the bottom wall is longer on +x by the maximum shear
    // displacement.
    let ext = 2.0 * p.max_radius();
    let (x_min, x_max) = (
        at(sb.lower_left).a.x.min(at(sb.upper_left).a.x),
        at(sb.lower_right).a.x.max(at(sb.upper_right).a.x),
    );
    assert!((at(sb.lower_left).a.y - (at(sb.bottom).a.y - ext)).abs() < 1e-15);
    assert!((at(sb.upper_left).b.y - (at(sb.top).a.y + ext)).abs() < 1e-15);
    assert!((at(sb.bottom).a.x - (x_min - ext)).abs() < 1e-15);
    assert!((at(sb.bottom).b.x - (x_max + ext + 0.5e-3)).abs() < 1e-15);
    assert_eq!(sb.lower(), [sb.bottom, sb.lower_left, sb.lower_right]);
    assert_eq!(sb.upper(), [sb.top, sb.upper_left, sb.upper_right]);
    // Only shear blocks.
    let rect = genesis(&synthetic_rock(), Shape::Rectangle { width: 0.01, height: 0.01 }, 1).unwrap();
    assert!(shear_box(&rect, &s).is_err());
}

#[test]
fn invalid_settings_are_named() {
    let bad = DirectShearSettings { shear_velocity: -1.0, ..Default::default() };
    match bad.validate() {
        Err(EngineError::InvalidParameter { name, .. }) => assert_eq!(name, "shear_velocity"),
        e => panic!("{e:?}"),
    }
    let bad = DirectShearSettings { post_peak: Some(1.5), ..Default::default() };
    assert!(bad.validate().unwrap_err().to_string().contains("post_peak"));
    assert!(DirectShearSettings::default().validate().is_ok());
}

#[test]
fn cns_target_follows_the_dilation() {
    assert_eq!(cns_target(1e6, 0.0, 1e-3), 1e6);
    assert!((cns_target(1e6, 2e9, 1e-4) - 1.2e6).abs() < 1e-6);
    assert!((cns_target(1e6, 2e9, -1e-4) - 0.8e6).abs() < 1e-6);
    // In a run: the target column is σn0 + k·δn (δn of the step before the record: within a
    // step's wall travel) and the normal stress follows it.
    let k = 1e9;
    let s = DirectShearSettings {
        normal_stiffness: Some(k),
        max_shear_displacement: Some(0.25e-3),
        ..settings()
    };
    let o = direct_shear::run(block(), &s, &mut |_| {}).unwrap();
    assert_eq!(o.summary.conditions["normal_stiffness_pa_per_m"], k);
    let (dn, target, sigma) =
        (col(&o, "normal_displacement_m"), col(&o, "normal_stress_target_pa"), col(&o, "normal_stress_pa"));
    assert!(dn.last().unwrap() > &2e-5, "the block dilates: {:?}", dn.last());
    for i in 0..dn.len() {
        let expected = cns_target(SIGMA_N, k, dn[i]);
        assert!(((target[i] - expected) / expected).abs() < 1e-3, "{i}: {} vs {expected}", target[i]);
    }
    // Held within 1 % of the moving target through the peak.
    let tau = col(&o, "shear_stress_pa");
    let peak = (0..tau.len()).fold(0, |b, i| if tau[i] > tau[b] { i } else { b });
    let max_err = (0..=peak).map(|i| ((sigma[i] - target[i]) / target[i]).abs()).fold(0.0, f64::max);
    assert!(max_err < 0.01, "max |σn − target|/target up to the peak = {max_err}");
    assert!(target.last().unwrap() > &(1.02 * SIGMA_N), "the target rose with the dilation");
}

#[test]
fn small_cnl_test_has_a_peak_a_drop_and_balanced_forces() {
    let o = direct_shear::run(block(), &settings(), &mut |_| {}).unwrap();
    let sm = &o.summary;
    let (ds, tau, sigma) =
        (col(&o, "shear_displacement_m"), col(&o, "shear_stress_pa"), col(&o, "normal_stress_pa"));
    let (up, low) = (col(&o, "shear_force_upper_n"), col(&o, "shear_force_lower_n"));
    // Ran to the end.
    assert!(*ds.last().unwrap() >= 0.5e-3);
    let peak = (0..tau.len()).fold(0, |b, i| if tau[i] > tau[b] { i } else { b });
    assert_eq!(sm.peak_strength_pa, tau[peak]);
    // Plausible peak: above zero, and below σn·tan(φ) + c with the bond cohesion 7.15 MPa
    // and a friction angle < 60°; the intact synthetic rock's τ_p at 0.5 MPa is a few MPa.
    assert!(tau[peak] > 0.5e6 && tau[peak] < 20e6, "{}", tau[peak]);
    // A real peak: not at the end, and τ drops by ≥ 30 % afterwards (brittle failure).
    assert!(peak < tau.len() / 2, "peak at record {peak} of {}", tau.len());
    let after = tau[peak..].iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(after < 0.7 * tau[peak], "post-peak minimum {after} vs peak {}", tau[peak]);
    assert!(sm.conditions["residual_shear_stress_pa"] < 0.7 * tau[peak]);
    // σn held within 1 % from seating through the peak, at every record and at every step.
    let worst = sigma[..=peak].iter().map(|s| ((s - SIGMA_N) / SIGMA_N).abs()).fold(0.0, f64::max);
    assert!(worst < 0.01, "largest recorded σn error {worst}");
    assert!(sm.conditions["max_normal_stress_error"] < 0.01, "{}", sm.conditions["max_normal_stress_error"]);
    // Cracks start before the peak.
    assert!(sm.cracks_before_peak > 0 && sm.cracks_before_peak < sm.cracks.total);
    let first = o.cracks.first().unwrap().step as f64;
    assert!(first < col(&o, "step")[peak]);
    // The halves are in equilibrium: the lower box pushes as hard as the upper box holds over
    // the rising part from 50 % of the peak. Damped in the rest frame, the grains carried
    // along at v_s would feel a drag of α|F| each, and the lower box would need 10–40 % more.
    let mut worst: f64 = 0.0;
    for i in 0..=peak {
        if tau[i] > 0.5 * tau[peak] {
            worst = worst.max(((up[i] - low[i]) / up[i]).abs());
        }
    }
    assert!(worst < 0.04, "upper and lower shear forces differ by up to {:.1} %", 100.0 * worst);
    assert!(sm.moduli["shear_stiffness_pa_per_m"] > 0.0);
    assert!(sm.moduli["dilation_angle_deg"].is_finite());
    assert!(sm.quasi_static.ok, "{:?}", sm.quasi_static);
    assert_eq!(sm.test, "direct_shear");
    // The machine's extent is the domain: it holds the box's walls where they started, and
    // any grain stopped for leaving it lies outside, at rest.
    let w = &o.specimen.world;
    let domain = w.domain().expect("the machine sets a domain");
    assert!(w.walls.iter().all(|wall| [wall.a, wall.b].iter().all(|&x| domain.contains(x - wall.disp))));
    assert_eq!(sm.conditions["escaped_grains"], w.escapes().len() as f64);
    for e in w.escapes() {
        assert!(!domain.contains(w.particles.pos[e.disc]) && w.particles.vel[e.disc] == DVec2::ZERO, "{e:?}");
    }
}

/// The post-peak speed-up: nothing changes before τ has fallen to 80 % of its peak (the run
/// is bit for bit the one without it up to there), and the lower box then reaches the
/// post-peak velocity exactly.
#[test]
fn the_speed_up_starts_past_the_peak_and_changes_nothing_before() {
    let vp = 0.3;
    let fast = DirectShearSettings { post_peak_velocity: Some(vp), ..settings() };
    let constant = DirectShearSettings { post_peak_velocity: None, ..settings() };
    let run = |s: &DirectShearSettings| direct_shear::run(block(), s, &mut |_| {}).unwrap();
    let (a, b) = (run(&fast), run(&constant));
    let at = a.summary.conditions["speed_up_shear_displacement_m"];
    let (ds, tau) = (col(&a, "shear_displacement_m"), col(&a, "shear_stress_pa"));
    let k = ds.iter().position(|&d| d == at).expect("the speed-up displacement is a record's");
    let peak = a.summary.peak_strength_pa;
    assert!(tau[k] <= SPEED_UP_DROP * peak && ds[k] > a.summary.conditions["peak_shear_displacement_m"]);
    assert_eq!(a.history.rows[..=k], b.history.rows[..=k], "the run before the speed-up is unchanged");
    assert_eq!(b.summary.peak_strength_pa, peak);
    // The last records move at the post-peak velocity (the wall's, prescribed).
    let t = col(&a, "time_s");
    let n = ds.len() - 1;
    let v = (ds[n] - ds[n - 1]) / (t[n] - t[n - 1]);
    assert!((v - vp).abs() < 1e-6 * vp, "lower box at {v} m/s after the speed-up, expected {vp}");
    assert!(!b.summary.conditions.contains_key("speed_up_shear_displacement_m"));
}

#[test]
fn history_is_identical_for_one_and_two_threads() {
    let s = DirectShearSettings {
        max_shear_displacement: Some(2e-5),
        record_every: 20,
        seating_max_steps: 400,
        ..settings()
    };
    let run = |threads| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| direct_shear::run(block(), &s, &mut |_| {}).unwrap())
    };
    let (a, b) = (run(1), run(2));
    assert!(a.history.rows.len() > 5);
    assert_eq!(a.history, b.history);
    assert_eq!(a.cracks, b.cracks);
}
