//! Same scene and seed ⇒ bit-identical particle positions for any thread count. The step cuts
//! its contacts and discs into a part per thread, where the parts' measured times say, so 3
//! and 7 threads, and every run, test other cuts than 2.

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
fn benchmark_scene_is_bit_identical_for_one_two_three_and_seven_threads() {
    let one = positions(1);
    assert_eq!(one.len(), 10_000);
    for threads in [2, 3, 7] {
        assert!(one == positions(threads), "positions differ between 1 and {threads} threads");
    }
}

/// A weakly flat-jointed scene whose bonds break while it is compressed: positions and the
/// bond-break events must match bit for bit whatever the thread count.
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
fn bond_breaks_are_bit_identical_for_one_two_and_three_threads() {
    let (pos1, ev1) = broken_bonds(1);
    assert!(ev1.len() > 50, "the scene should break bonds, broke {}", ev1.len());
    for threads in [2, 3] {
        let (pos, ev) = broken_bonds(threads);
        assert!(ev1 == ev, "bond-break events differ between 1 and {threads} threads");
        assert!(pos1 == pos, "positions differ between 1 and {threads} threads");
    }
}
