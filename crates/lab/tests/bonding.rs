//! Installing flat joints on a packing: the bonded, gapped and slit counts follow the
//! fractions, the assignment is a seeded shuffle, and a new joint is force-free.

use rockdem_engine::{Law, measure};
use rockdem_lab::bench::{self, BenchScene, FLAT_JOINT};
use rockdem_lab::bonding::{FlatJointSpec, Spread, Varying, install_flat_joints};

fn spec() -> FlatJointSpec {
    FlatJointSpec {
        bonded_fraction: 0.6,
        gapped_fraction: 0.25,
        gap: Varying { mean: 2.0e-6, spread: Spread::Normal { sd: 1.0e-6 } },
        installation_gap: 1.0e-5,
        ..FLAT_JOINT
    }
}

#[test]
fn fractions_seeded_shuffle_and_force_free_installation() {
    let base = bench::build(BenchScene { particles: 1_500, seed: 2, ..BenchScene::default() }).unwrap();
    let mut a = base.clone();
    let count = install_flat_joints(&mut a, &spec(), 4).unwrap();
    let n = count.installed as f64;
    assert_eq!(count.bonded, (0.6 * n).round() as usize);
    assert_eq!(count.gapped, (0.25 * n).round() as usize);
    assert_eq!(count.bonded + count.gapped + count.slit, count.installed);
    let joints: Vec<_> = a
        .contacts()
        .iter()
        .filter_map(|c| match &c.law {
            Law::FlatJoint(f) => Some(f),
            _ => None,
        })
        .collect();
    assert_eq!(joints.len(), count.installed);
    assert_eq!(joints.iter().filter(|f| f.is_bonded()).count(), count.bonded);
    assert_eq!(joints.iter().filter(|f| f.gap0() > 0.0).count(), count.gapped);
    // Installation gap 1e-5 m: pairs that are not yet touching get joints too.
    assert!(count.installed > base.contacts().iter().filter(|c| !c.is_wall() && c.law.is_active()).count());
    // Force-free: a step after installation, the joints carry no load yet (the discs have
    // not moved relative to each other).
    a.particles.vel.iter_mut().for_each(|v| *v = glam::DVec2::ZERO);
    a.particles.spin.iter_mut().for_each(|w| *w = 0.0);
    a.walls.iter_mut().for_each(|w| w.velocity = glam::DVec2::ZERO);
    a.cycle().unwrap();
    let ff: f64 = a
        .contacts()
        .iter()
        .zip(a.loads())
        .filter(|(c, _)| matches!(c.law, Law::FlatJoint(_)))
        .map(|(_, l)| l.force.length())
        .fold(0.0, f64::max);
    assert_eq!(ff, 0.0, "largest flat-joint force right after installation");

    // Same seed, same assignment; another seed, another one.
    let mut b = base.clone();
    install_flat_joints(&mut b, &spec(), 4).unwrap();
    let mut c = base.clone();
    install_flat_joints(&mut c, &spec(), 5).unwrap();
    let bonded =
        |w: &rockdem_engine::World| -> Vec<bool> { w.contacts().iter().map(|c| c.law.is_bonded()).collect() };
    b.cycle().unwrap();
    assert_eq!(bonded(&a), bonded(&b));
    assert_ne!(bonded(&a), bonded(&c));
    assert!(measure::strain_energy(&b).is_finite());
}

#[test]
fn bad_fractions_are_rejected_with_the_field_named() {
    let mut w = bench::build(BenchScene { particles: 300, seed: 2, ..BenchScene::default() }).unwrap();
    let bad = FlatJointSpec { bonded_fraction: 0.8, gapped_fraction: 0.3, ..spec() };
    let err = install_flat_joints(&mut w, &bad, 1).unwrap_err().to_string();
    assert!(err.contains("gapped_fraction"), "{err}");
}
