//! A wall's resultant is the sum of its contacts' loads: discs pressed into a straight wall by
//! known overlaps push it with `Σ k_n δ` and turn it about its centre by `Σ −x k_n δ`, the
//! contact points lying at the discs' abscissae, half the overlap below the wall's line.

use glam::DVec2;
use proptest::prelude::*;
use rockdem_engine::{Fixity, LinearProps, StepParams, Wall, World};

proptest! {
    #[test]
    fn the_wall_carries_the_sum_of_its_contacts_force_and_moment(
        discs in prop::collection::vec((-0.9f64..0.9, 0.5e-3f64..1.5e-3, 1e-7f64..1e-5), 1..7),
    ) {
        let props = LinearProps { emod: 1.0e8, kratio: 1.5, friction: 0.5 };
        let mut w = World::new(StepParams::default(), props);
        let half = 0.05;
        w.add_wall(Wall::new(DVec2::new(-half, 0.0), DVec2::new(half, 0.0), props));
        let (mut force, mut moment) = (0.0, 0.0);
        for &(s, r, overlap) in &discs {
            let x = s * half;
            let i = w.add_disc(DVec2::new(x, r - overlap), r, 2600.0);
            w.particles.fixity[i] = Fixity::ALL;
            let f = props.stiffness(r, None, w.params.thickness).0 * overlap;
            force += f;
            moment -= x * f;
        }
        w.cycle().unwrap();
        let wall = &w.walls[0];
        let scale = force * half;
        prop_assert!(wall.force.x.abs() <= 1e-9 * force, "{:?}", wall.force);
        prop_assert!((wall.force.y + force).abs() <= 1e-9 * force, "{} against {}", wall.force.y, -force);
        prop_assert!((wall.moment - moment).abs() <= 1e-9 * scale, "{} against {moment}", wall.moment);
    }
}
