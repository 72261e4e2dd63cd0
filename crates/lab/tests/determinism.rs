//! Same scene and seed ⇒ bit-identical particle positions for 1 and 2 threads.

use rockdem_lab::bench::{self, BenchScene};

fn positions(threads: usize) -> Vec<(u64, u64)> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    pool.install(|| {
        let mut world = bench::build(BenchScene::default()).unwrap();
        world.run(2_000).unwrap();
        assert!(world.rebuilds() > 1, "the run should cross contact-list rebuilds");
        world.particles.pos.iter().map(|p| (p.x.to_bits(), p.y.to_bits())).collect()
    })
}

#[test]
fn benchmark_scene_is_bit_identical_for_one_and_two_threads() {
    let one = positions(1);
    let two = positions(2);
    assert_eq!(one.len(), 10_000);
    assert!(one == two, "positions differ between 1 and 2 threads");
}

/// A weakly flat-jointed scene whose bonds break while it is compressed: positions and the
/// bond-break events must match bit for bit between 1 and 2 threads.
fn broken_bonds(threads: usize) -> (Vec<(u64, u64)>, Vec<String>) {
    use rockdem_lab::bonding::{self, Varying};
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    pool.install(|| {
        let mut world =
            bench::build(BenchScene { particles: 3_000, seed: 3, ..BenchScene::default() }).unwrap();
        let weak = bonding::FlatJointSpec {
            tensile_strength: Varying { mean: 0.05e6, spread: bonding::Spread::Weibull { shape: 3.0 } },
            cohesion: Varying { mean: 0.2e6, spread: bonding::Spread::Normal { sd: 0.05e6 } },
            ..bench::FLAT_JOINT
        };
        bonding::install_flat_joints(&mut world, &weak, 11).unwrap();
        world.run(3_000).unwrap();
        let events: Vec<String> = world.take_events().iter().map(|e| format!("{e:?}")).collect();
        (world.particles.pos.iter().map(|p| (p.x.to_bits(), p.y.to_bits())).collect(), events)
    })
}

#[test]
fn bond_breaks_are_bit_identical_for_one_and_two_threads() {
    let (pos1, ev1) = broken_bonds(1);
    let (pos2, ev2) = broken_bonds(2);
    assert!(ev1.len() > 50, "the scene should break bonds, broke {}", ev1.len());
    assert!(ev1 == ev2, "bond-break events differ between 1 and 2 threads");
    assert!(pos1 == pos2, "positions differ between 1 and 2 threads");
}
