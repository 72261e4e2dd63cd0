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
