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

    world.params.timestep = Timestep::Fixed(3.0 * dt);
    let err = world.run(100_000).expect_err("three times the critical step must blow up");
    match &err {
        EngineError::Unstable { particle, travel, radius, .. } => {
            assert!(*particle < world.particles.len());
            assert!(travel > &(0.5 * radius));
        }
        other => panic!("expected an instability report, got {other:?}"),
    }
    let text = err.to_string();
    assert!(text.contains("unstable") && text.contains("particle"), "{text}");
    assert!(world.particles.pos.iter().all(|p| p.is_finite()), "the state must stay finite");
}
