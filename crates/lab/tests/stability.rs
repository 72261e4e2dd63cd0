//! The automatic time step keeps a compressed packing stable for 1e5 steps, and three times
//! that step is caught as an instability with a clear error instead of a NaN dump.

use rockdem_engine::{EngineError, Timestep, measure};
use rockdem_lab::bench::{self, BenchScene};

#[test]
fn automatic_step_is_stable_and_three_times_it_is_reported() {
    let mut world = bench::build(BenchScene { particles: 400, seed: 7, ..BenchScene::default() }).unwrap();
    let dt = world.dt().unwrap();
    let mut stable = world.clone();
    for _ in 0..100 {
        stable.run(1_000).unwrap();
        let (kinetic, strain) = (measure::kinetic_energy(&stable), measure::strain_energy(&stable));
        assert!(kinetic < strain, "kinetic energy {kinetic} J grew past the strain energy {strain} J");
    }
    assert_eq!(stable.step, world.step + 100_000);

    // 3× is refused before it runs: it exceeds 2·sqrt(m/k) of some disc.
    let mut refused = world.clone();
    refused.params.timestep = Timestep::Fixed(3.0 * dt);
    let err = refused.run(100_000).expect_err("three times the automatic step must be refused");
    match &err {
        EngineError::TimestepTooLarge { dt: asked, limit, particle } => {
            assert!(*particle < world.particles.len());
            assert!(*asked > *limit && *limit > dt);
        }
        other => panic!("expected a time-step error, got {other:?}"),
    }
    let text = err.to_string();
    assert!(text.contains("unstable") && text.contains("particle"), "{text}");
    assert_eq!(refused.step, world.step, "nothing was stepped");

    // A blow-up the bound does not foresee (here: the stiffness jumps after the step was fixed)
    // is caught while running, with the step and the disc named, and the state stays finite.
    // A 5 cm skin: the contact list is never rebuilt, so the step is never re-checked.
    world.params.timestep = Timestep::Fixed(2.0 * dt);
    world.params.skin = Some(0.05);
    world.refresh().unwrap();
    for c in world.contacts_mut() {
        if let rockdem_engine::Law::Linear(l) = &mut c.law {
            l.kn *= 4.0;
        }
    }
    let err = world.run(100_000).expect_err("a fourfold stiffer packing at twice the step must blow up");
    match &err {
        EngineError::Unstable { particle, travel, radius, step, .. } => {
            assert!(*particle < world.particles.len() && *step > 0);
            assert!(travel > &(0.5 * radius));
        }
        other => panic!("expected an instability report, got {other:?}"),
    }
    assert!(err.to_string().contains("unstable"));
    assert!(world.particles.pos.iter().all(|p| p.is_finite()), "the state must stay finite");
}

#[test]
fn bonded_scenes_are_stable_at_the_automatic_step_and_caught_at_three_times_it() {
    use rockdem_lab::bench::BenchLaw;
    for law in [BenchLaw::FlatJoint, BenchLaw::ParallelBond] {
        let mut world = bench::build(BenchScene { particles: 400, seed: 5, law }).unwrap();
        let dt = world.dt().unwrap();
        let mut stable = world.clone();
        stable.run(30_000).unwrap_or_else(|e| panic!("{law:?}: {e}"));
        assert!(measure::kinetic_energy(&stable) < measure::strain_energy(&stable), "{law:?}");
        world.params.timestep = Timestep::Fixed(3.0 * dt);
        let err = world.run(30_000).expect_err("three times the automatic step must be refused");
        assert!(matches!(err, EngineError::TimestepTooLarge { .. }), "{law:?}: {err}");
    }
}
