//! Flat joints and parallel bonds inside the engine, driven by prescribed disc motions: the
//! verification cases of fistPkg's flat-joint test projects (brief §1.4.12), failure loads,
//! bond-break events and the energy they release.

use glam::DVec2;
use rockdem_engine::contact::flat_joint::{BreakMode, ElementState, ShearBreak};
use rockdem_engine::{
    BondKind, Bonded, Fixity, FlatJoint, FlatJointProps, Law, Linear, LinearProps, ParallelBond,
    ParallelBondProps, StepParams, Timestep, World,
};

const R: f64 = 6.25e-3;
const KN: f64 = 2.32e12;
const KS: f64 = 1.0087e12;
const DT: f64 = 1.0e-6;
/// Interface half-length λ·R with λ = 0.8.
const RFJ: f64 = 5.0e-3;

fn props(strength: f64, bonded_friction: f64) -> FlatJointProps {
    FlatJointProps {
        elements: 4,
        radius_multiplier: 0.8,
        emod: KN * 2.0 * R, // k_n = E*/L with L = R1 + R2
        kratio: KN / KS,
        tensile_strength: strength,
        cohesion: strength,
        friction_angle: 0.0,
        friction: bonded_friction,
        shear_break: ShearBreak::DropToZero,
        strength_cap: f64::INFINITY,
    }
}

/// Discs at the given centres, all velocities and spins prescribed, with a flat joint of
/// `props` on every touching pair.
fn jointed(centres: &[DVec2], props: &FlatJointProps, bonded: bool, gap0: f64) -> World {
    let params = StepParams { timestep: Timestep::Fixed(DT), local_damping: 0.0, ..StepParams::default() };
    let mut w = World::new(params, LinearProps { emod: 1.0e9, kratio: 1.5, friction: 0.0 });
    for &c in centres {
        w.add_disc(c, R, 2500.0);
    }
    w.particles.fixity = vec![Fixity::ALL; centres.len()];
    w.refresh().unwrap();
    for k in 0..w.contacts().len() {
        let fj = FlatJoint::install(props, R, Some(R), 1.0, gap0, bonded);
        w.set_law(k, Law::FlatJoint(Box::new(fj)));
    }
    w
}

fn joint(w: &World, k: usize) -> &FlatJoint {
    match &w.contacts()[k].law {
        Law::FlatJoint(f) => f,
        other => panic!("expected a flat joint, got {other:?}"),
    }
}

fn weaken(w: &mut World, props: &FlatJointProps) {
    for c in w.contacts_mut() {
        if let Law::FlatJoint(f) = &mut c.law {
            f.set_strengths(props).unwrap();
        }
    }
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

fn two_grains() -> Vec<DVec2> {
    vec![DVec2::ZERO, DVec2::new(0.0, 2.0 * R)]
}

#[test]
fn two_grain_tension_then_every_element_breaks_in_tension() {
    let p = props(1e20, 0.0);
    let mut w = jointed(&two_grains(), &p, true, 0.0);
    w.particles.vel[1] = DVec2::new(0.0, 0.05);
    w.run(20_000).unwrap();
    // δ = 1 mm: F_n = k_n·2R·t·δ = 2.32e7 N of tension, no moment.
    let fj = joint(&w, 0);
    assert!(rel(fj.fn_tension(), 2.32e7) < 1e-9, "{}", fj.fn_tension());
    assert!(fj.moment().abs() < 1e-6);
    let load = w.loads()[0];
    assert!(rel(-load.force.y, 2.32e7) < 1e-9 && load.force.x.abs() < 1e-6, "{:?}", load.force);
    let stored = fj.strain_energy();
    assert!(rel(stored, 0.5 * 2.32e7 * 1.0e-3) < 1e-9, "½·F·δ = ½F²/K, got {stored}");
    assert!(w.take_events().is_empty());

    w.particles.vel[1] = DVec2::ZERO;
    weaken(&mut w, &props(1e-20, 0.0));
    w.cycle().unwrap();
    let events = w.take_events();
    assert_eq!(events.len(), 4);
    let centre = DVec2::new(0.0, R);
    for (e, ev) in events.iter().enumerate() {
        assert_eq!((ev.element, ev.mode, ev.kind), (e, BreakMode::Tension, BondKind::FlatJoint));
        assert_eq!((ev.particle1, ev.particle2, ev.wall, ev.step), (0, 1, false, 20_001));
        assert!((ev.normal - DVec2::Y).length() < 1e-12);
        assert!(rel(ev.length, 2.5e-3) < 1e-12);
        // Centroids at ξ_e = −R + (e + ½)L_e along t̂ = ẑ × ŷ = −x̂, from the contact point.
        let xi = -RFJ + (e as f64 + 0.5) * 2.5e-3;
        let expected = centre + 0.5 * 1.0e-3 * DVec2::Y + xi * DVec2::new(-1.0, 0.0);
        assert!((ev.position - expected).length() < 1e-12, "{:?} vs {expected:?}", ev.position);
        assert!(rel(ev.sigma, 2.32e7 / (2.0 * RFJ)) < 1e-9);
    }
    let released: f64 = events.iter().map(|e| e.energy).sum();
    assert!(rel(released, stored) < 1e-9, "released {released} of {stored}");
    assert_eq!(joint(&w, 0).fn_tension(), 0.0);
    assert_eq!(w.loads()[0].force, DVec2::ZERO);
}

#[test]
fn two_grain_bending_then_only_the_tension_side_breaks() {
    let p = props(1e20, 0.0);
    let mut w = jointed(&two_grains(), &p, true, 0.0);
    w.particles.spin[0] = -10.0;
    w.particles.spin[1] = 10.0;
    w.run(20_000).unwrap();
    // θ_b = 0.4 rad, no shear at the contact point: M = −k_n·I·θ on disc 2, I = 2R³t/3.
    let m = KN * 2.0 * RFJ.powi(3) / 3.0 * 0.4;
    let fj = joint(&w, 0);
    assert!(rel(fj.moment(), -m) < 1e-9, "{} vs {}", fj.moment(), -m);
    assert!(rel(m, 7.7333e4) < 1e-4);
    assert!(fj.fn_tension().abs() < 1e-6 * m, "no net normal force");
    assert!(fj.fs().abs() < 1e-6 * m, "no shear");
    assert!(rel(w.loads()[0].moment2, -m) < 1e-9 && rel(w.loads()[0].moment1, m) < 1e-9);

    w.particles.spin = vec![0.0; 2];
    weaken(&mut w, &props(1e-20, 0.0));
    w.cycle().unwrap();
    let events = w.take_events();
    // θ_b > 0 closes the ξ > 0 side: elements 0 and 1 are in tension and break.
    assert_eq!(
        events.iter().map(|e| (e.element, e.mode)).collect::<Vec<_>>(),
        [(0, BreakMode::Tension), (1, BreakMode::Tension)]
    );
    let fj = joint(&w, 0);
    assert_eq!(fj.bonded_elements(), 2);
    assert_eq!(fj.elements()[0].state, ElementState::BrokenTension);
    // The compressed half still resists: the integral of k_n·θ·ξ over [0, R].
    let theta = 0.4;
    assert!(rel(fj.moment(), -KN * theta * RFJ.powi(3) / 3.0) < 1e-9);
    assert!(rel(fj.fn_tension(), -KN * theta * RFJ * RFJ / 2.0) < 1e-9);
}

#[test]
fn interlocked_grain_resists_rotation_through_unbonded_joints() {
    let centres = [
        DVec2::ZERO,
        DVec2::new(2.0 * R, 0.0),
        DVec2::new(-2.0 * R, 0.0),
        DVec2::new(0.0, 2.0 * R),
        DVec2::new(0.0, -2.0 * R),
    ];
    let p = props(0.0, 0.0);
    let mut w = jointed(&centres, &p, false, 0.0);
    assert_eq!(w.contacts().len(), 4);
    w.particles.spin[0] = 10.0;
    w.run(20_000).unwrap();
    let theta: f64 = 0.2;
    let m = KN * theta * RFJ.powi(3) / 3.0;
    let f = KN * theta * RFJ * RFJ / 2.0;
    assert!(rel(m, 1.9333e4) < 1e-4 && rel(f, 5.8e6) < 1e-9);
    for k in 0..4 {
        let fj = joint(&w, k);
        assert!(rel(fj.moment().abs(), m) < 1e-9, "joint {k}: {}", fj.moment());
        assert!(rel(fj.fn_tension(), -f) < 1e-9, "joint {k}: compressive {}", fj.fn_tension());
    }
    assert!(w.take_events().is_empty());
    // The middle grain feels four restoring couples; normal forces pass through its centre.
    assert!(rel(w.particles.moment[0], -4.0 * m) < 1e-9, "{}", w.particles.moment[0]);
}

/// Runs one step in which disc 2 moves by `d` relative to disc 1, then stops it.
fn nudge(w: &mut World, d: DVec2) {
    w.particles.vel[1] = d / DT;
    w.cycle().unwrap();
    w.particles.vel[1] = DVec2::ZERO;
}

#[test]
fn tensile_failure_load_is_strength_times_area() {
    let sigma_c = 2.0e6;
    let mut w =
        jointed(&two_grains(), &FlatJointProps { tensile_strength: sigma_c, ..props(1e20, 0.3) }, true, 0.0);
    let area = 2.0 * RFJ;
    // A step to just below the strength, then a step just past it (steps of 1e-10 of it).
    nudge(&mut w, DVec2::new(0.0, sigma_c * (1.0 - 1e-10) / KN));
    w.cycle().unwrap();
    assert!(w.take_events().is_empty());
    assert!(rel(joint(&w, 0).fn_tension(), sigma_c * area) < 1e-9);
    nudge(&mut w, DVec2::new(0.0, 2e-10 * sigma_c / KN));
    let events = w.take_events();
    assert_eq!(events.len(), 4);
    assert!(events.iter().all(|e| e.mode == BreakMode::Tension && rel(e.sigma, sigma_c) < 1e-9));
}

#[test]
fn shear_failure_load_is_mohr_coulomb_under_compression() {
    let (coh, phi, sigma0): (f64, f64, f64) = (3.0e6, 30f64.to_radians(), 1.5e6);
    let p = FlatJointProps { cohesion: coh, friction_angle: phi, ..props(1e20, 0.3) };
    let mut w = jointed(&two_grains(), &p, true, 0.0);
    let area = 2.0 * RFJ;
    nudge(&mut w, DVec2::new(0.0, -sigma0 / KN));
    let tau_c = coh + sigma0 * phi.tan();
    // Shear along t̂ = −x̂ in one step to 1e-7 below the strength, then past it. Sliding
    // disc 2 sideways turns the normal by δ_s/2R ≈ 1e-4 rad, a relative change far below the
    // 1e-7 margin of the test.
    nudge(&mut w, DVec2::new(-tau_c * (1.0 - 1e-7) / KS, 0.0));
    w.cycle().unwrap();
    assert!(w.take_events().is_empty());
    let fs = joint(&w, 0).fs();
    assert!(
        fs < 0.0 && rel(-fs, tau_c * area) < 1e-6,
        "restoring shear force {fs} vs (c + σ tanφ)·2R·t = {}",
        tau_c * area
    );
    nudge(&mut w, DVec2::new(-2e-7 * tau_c / KS, 0.0));
    let events = w.take_events();
    assert_eq!(events.len(), 4);
    assert!(events.iter().all(|e| e.mode == BreakMode::Shear));
    assert!(events.iter().all(|e| rel(e.tau, tau_c) < 1e-6 && rel(-e.sigma, sigma0) < 1e-6));
    // Broken and still compressed, the elements slide at μ·|F_n| (shear dropped to 0 first).
    for _ in 0..5 {
        nudge(&mut w, DVec2::new(-1e-6, 0.0));
    }
    let fj = joint(&w, 0);
    assert!(fj.fn_tension() < 0.0);
    assert!(rel(fj.fs().abs(), 0.3 * fj.fn_tension().abs()) < 1e-12, "{} vs {}", fj.fs(), fj.fn_tension());
}

#[test]
fn gapped_joint_carries_nothing_until_closed_then_compression_only() {
    let g0 = 2.0e-7;
    let mut w = jointed(&two_grains(), &props(0.0, 0.5), false, g0);
    let (area, step) = (2.0 * RFJ, 5.0e-8);
    let mut closed = 0.0;
    for _ in 0..8 {
        nudge(&mut w, DVec2::new(0.0, -step));
        closed += step;
        w.cycle().unwrap();
        let expect = if closed > g0 { -KN * area * (closed - g0) } else { 0.0 };
        let got = joint(&w, 0).fn_tension();
        assert!((got - expect).abs() <= 1e-9 * KN * area * step, "closed {closed}: {got} vs {expect}");
    }
    // Pulled far apart it carries no tension.
    nudge(&mut w, DVec2::new(0.0, 1.0e-5));
    w.cycle().unwrap();
    assert_eq!(joint(&w, 0).fn_tension(), 0.0);
    assert!(w.take_events().is_empty());
}

#[test]
fn parallel_bond_fails_in_tension_at_strength_times_area_and_in_bending_at_the_edge() {
    let sigma_c = 1.0e6;
    let pb = ParallelBondProps {
        radius_multiplier: 0.8,
        emod: KN * 2.0 * R,
        kratio: KN / KS,
        tensile_strength: sigma_c,
        cohesion: 1e20,
        friction_angle: 0.0,
        moment_factor: 1.0,
    };
    let bonded = |w: &mut World| {
        let bond = ParallelBond::install(&pb, R, Some(R), 1.0);
        let linear = Linear::new(1.0e9, 1.0e9, 0.5);
        w.set_law(0, Law::ParallelBond(Box::new(Bonded { linear, bond })));
    };
    let bond = |w: &World| match &w.contacts()[0].law {
        Law::ParallelBond(b) => b.bond,
        other => panic!("{other:?}"),
    };
    let area = 2.0 * RFJ;
    let inertia = 2.0 * RFJ.powi(3) / 3.0;

    let mut w = jointed(&two_grains(), &props(1e20, 0.0), true, 0.0);
    bonded(&mut w);
    nudge(&mut w, DVec2::new(0.0, sigma_c * (1.0 - 1e-10) / KN));
    w.cycle().unwrap();
    assert!(w.take_events().is_empty());
    assert!(rel(bond(&w).fn_tension(), sigma_c * area) < 1e-9);
    nudge(&mut w, DVec2::new(0.0, 2e-10 * sigma_c / KN));
    let events = w.take_events();
    assert_eq!(events.len(), 1);
    assert_eq!((events[0].kind, events[0].mode), (BondKind::ParallelBond, BreakMode::Tension));
    assert!(rel(events[0].length, 2.0 * RFJ) < 1e-12);
    assert!(!bond(&w).is_bonded() && !w.contacts()[0].law.is_persistent());

    // Pure bending: the edge stress β̄·|M̄|·R̄/Ī reaches σ̄c at M̄ = σ̄c·Ī/R̄.
    let mut w = jointed(&two_grains(), &props(1e20, 0.0), true, 0.0);
    bonded(&mut w);
    let theta_fail = sigma_c / (KN * RFJ);
    w.particles.spin[1] = theta_fail * (1.0 - 1e-9) / DT;
    w.cycle().unwrap();
    w.particles.spin[1] = 0.0;
    w.cycle().unwrap();
    assert!(w.take_events().is_empty());
    assert!(rel(bond(&w).moment().abs(), sigma_c * inertia / RFJ) < 1e-8);
    w.particles.spin[1] = 2e-9 * theta_fail / DT;
    w.cycle().unwrap();
    let events = w.take_events();
    assert_eq!(events.len(), 1);
    assert_eq!(events[0].mode, BreakMode::Tension);
}

#[test]
fn opened_joint_persists_until_its_faces_are_two_radii_apart_then_retires() {
    let mut w = jointed(&two_grains(), &props(0.0, 0.5), false, 0.0);
    let skin = 0.2 * R;
    // Pull disc 2 off by 3 mm: far beyond the search range, but less than 2R = 10 mm.
    w.particles.vel[1] = DVec2::new(0.0, 1.0);
    w.run(3_000).unwrap();
    assert!(w.particles.pos[1].y - 2.0 * R > 2.0 * skin, "the gap is beyond the search range");
    assert!(w.rebuilds() > 1);
    assert_eq!(w.contacts().len(), 1, "an opened flat joint is kept");
    assert!(matches!(w.contacts()[0].law, Law::FlatJoint(_)));
    assert_eq!(joint(&w, 0).fn_tension(), 0.0);
    // Beyond 2R of relative displacement, with nothing bonded, it goes at the next rebuild.
    w.run(9_000).unwrap();
    assert!(joint_gone(&w));
    // Brought back into contact, the pair meets again through the linear law.
    w.particles.vel[1] = DVec2::new(0.0, -1.0);
    w.run(12_100).unwrap();
    assert_eq!(w.contacts().len(), 1);
    assert!(matches!(w.contacts()[0].law, Law::Linear(_)));
}

fn joint_gone(w: &World) -> bool {
    w.contacts().iter().all(|c| !matches!(c.law, Law::FlatJoint(_)))
}
