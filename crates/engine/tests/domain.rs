//! A free disc that leaves the domain touching nothing is fixed at rest at the first rebuild
//! its flight triggers, within half a skin of the edge, and nothing else in the model changes
//! by a bit.

use glam::DVec2;
use proptest::prelude::*;
use rockdem_engine::{Domain, Fixity, LinearProps, StepParams, Timestep, Wall, World};

const DT: f64 = 2e-7;
const R: f64 = 1e-3;

/// A jostling block of `n × n` discs in a box of four walls, and one disc outside the box's
/// right wall flying off along +x at `v` (m/s) at height `y`, with the domain around the box.
fn scene(n: usize, v: f64, y: f64) -> (World, Domain) {
    let props = LinearProps { emod: 1.0e8, kratio: 1.5, friction: 0.5 };
    let params = StepParams { timestep: Timestep::Fixed(DT), ..StepParams::default() };
    let mut w = World::new(params, props);
    let pitch = 1.95 * R;
    for k in 0..n * n {
        let i = w.add_disc(DVec2::new((k % n) as f64 * pitch, (k / n) as f64 * pitch), R, 2600.0);
        let phase = k as f64 * 0.7;
        w.particles.vel[i] = DVec2::new(phase.sin(), phase.cos());
    }
    let side = (n - 1) as f64 * pitch;
    let (lo, hi) = (DVec2::splat(-0.95 * R), DVec2::splat(side + 0.95 * R));
    let corners = [lo, DVec2::new(hi.x, lo.y), hi, DVec2::new(lo.x, hi.y)];
    for k in 0..4 {
        w.add_wall(Wall::new(corners[k], corners[(k + 1) % 4], props));
    }
    let flyer = w.add_disc(DVec2::new(hi.x + 3.0 * R, y), R, 2600.0);
    w.particles.vel[flyer] = DVec2::new(v, 0.0);
    let domain = Domain::around(&w.particles, &w.walls, 0.0).unwrap();
    (w, domain)
}

/// Every bit of the block's discs and the walls' loads.
fn block_bits(w: &World) -> Vec<u64> {
    let p = &w.particles;
    let n = p.len() - 1;
    let vectors = p.pos[..n].iter().chain(&p.vel[..n]).chain(w.walls.iter().map(|wall| &wall.force));
    let scalars = p.spin[..n].iter().chain(&p.rot[..n]).chain(w.walls.iter().map(|wall| &wall.moment));
    vectors.flat_map(|v| [v.x.to_bits(), v.y.to_bits()]).chain(scalars.map(|s| s.to_bits())).collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]
    #[test]
    fn a_flying_disc_is_stopped_once_outside_and_the_rest_runs_on_unchanged(
        v in 2.0f64..40.0, y in 0.0f64..0.01,
    ) {
        let steps = 3000;
        let (mut free, domain) = scene(6, v, y);
        let (mut kept, _) = scene(6, v, y);
        kept.set_domain(Some(domain)).unwrap();
        free.run(steps).unwrap();
        kept.run(steps).unwrap();
        let flyer = kept.particles.len() - 1;
        let edge = domain.hi.x;
        let half_skin = 0.5 * 0.2 * R;
        // Without the domain it flies the whole way, with nothing to slow it.
        let start = domain.hi.x - R;
        prop_assert!(free.escapes().is_empty());
        prop_assert!((free.particles.pos[flyer].x - (start + v * DT * steps as f64)).abs() < 1e-9);
        prop_assert!(kept.escapes().len() == 1, "escapes: {:?}", kept.escapes());
        let e = kept.escapes()[0];
        prop_assert_eq!(e.disc, flyer);
        prop_assert_eq!(e.vel, DVec2::new(v, 0.0));
        // Found at the first rebuild after it crossed the edge: at most half a skin and a step
        // beyond it.
        prop_assert!(e.pos.x > edge && e.pos.x <= edge + half_skin + v * DT, "{} against {}", e.pos.x, edge);
        prop_assert_eq!(kept.particles.pos[flyer], e.pos);
        prop_assert_eq!((kept.particles.vel[flyer], kept.particles.spin[flyer]), (DVec2::ZERO, 0.0));
        prop_assert_eq!(kept.particles.fixity[flyer], Fixity::ALL);
        prop_assert!(kept.rebuilds() < free.rebuilds(), "{} rebuilds against {}", kept.rebuilds(), free.rebuilds());
        prop_assert!(block_bits(&kept) == block_bits(&free));
    }
}

#[test]
fn a_disc_outside_that_still_touches_something_or_is_pushed_stays_in_the_motion() {
    let params = StepParams { timestep: Timestep::Fixed(DT), ..StepParams::default() };
    let mut w = World::new(params, LinearProps { emod: 1.0e8, kratio: 1.5, friction: 0.5 });
    // A pair at rest a tenth of a radius apart, within the skin, both outside the domain,
    // and a lone disc outside that flies off.
    let a = w.add_disc(DVec2::new(10.0 * R, 0.0), R, 2600.0);
    let b = w.add_disc(DVec2::new(12.1 * R, 0.0), R, 2600.0);
    let lone = w.add_disc(DVec2::new(10.0 * R, 20.0 * R), R, 2600.0);
    w.particles.vel[lone] = DVec2::new(0.0, 5.0);
    // And one outside held by an applied force, as a membrane holds its discs.
    let held = w.add_disc(DVec2::new(-10.0 * R, 20.0 * R), R, 2600.0);
    w.particles.apply(held, DVec2::new(0.0, 1e-3));
    w.set_domain(Some(Domain { lo: DVec2::splat(-R), hi: DVec2::splat(R) })).unwrap();
    w.run(500).unwrap();
    // The first list, and the one its first half skin of flight called for: then it is still.
    assert_eq!(w.rebuilds(), 2);
    let escaped: Vec<usize> = w.escapes().iter().map(|e| e.disc).collect();
    assert_eq!(escaped, vec![lone]);
    assert_eq!((w.particles.fixity[a], w.particles.fixity[b]), (Fixity::FREE, Fixity::FREE));
    assert!(w.particles.vel[held].y > 0.0 && w.particles.fixity[held] == Fixity::FREE);
}

#[test]
fn a_bad_domain_is_refused_by_name() {
    let mut w = World::new(StepParams::default(), LinearProps { emod: 1.0e8, kratio: 1.5, friction: 0.5 });
    let err = w.set_domain(Some(Domain { lo: DVec2::ZERO, hi: DVec2::new(1.0, -1.0) })).unwrap_err();
    assert!(err.to_string().contains("domain.hi.y"), "{err}");
}
