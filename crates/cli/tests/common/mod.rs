//! Small models shared by the CLI's output tests.

use glam::DVec2;
use rockdem_engine::{FlatJoint, FlatJointProps, Law, LinearProps, StepParams, Wall, World};

/// Disc radius of the small models (m).
pub const R: f64 = 1.0e-3;

/// Discs of the given radii in a row at the given spacing on a floor wall, the first two
/// joined by a bonded flat joint.
pub fn jointed_row(params: StepParams, radii: &[f64], spacing: f64, floor: (f64, f64)) -> World {
    let lin = LinearProps { emod: 1.0e9, kratio: 2.0, friction: 0.5 };
    let mut w = World::new(params, lin);
    for (i, &r) in radii.iter().enumerate() {
        w.add_disc(DVec2::new(spacing * i as f64, R), r, 2500.0);
    }
    w.add_wall(Wall::new(DVec2::new(floor.0, 0.0), DVec2::new(floor.1, 0.0), lin));
    w.refresh().unwrap();
    let props = FlatJointProps {
        elements: 2,
        radius_multiplier: 1.0,
        emod: 1.0e9,
        kratio: 2.0,
        tensile_strength: 1e6,
        cohesion: 1e6,
        friction_angle: 0.5,
        friction: 0.5,
        shear_break: Default::default(),
        strength_cap: f64::INFINITY,
    };
    let k = w.contacts().iter().position(|c| !c.is_wall() && c.i == 0 && c.j == 1).unwrap();
    let joint = FlatJoint::install(&props, radii[0], Some(radii[1]), 1.0, 0.0, true);
    w.set_law(k, Law::FlatJoint(Box::new(joint)));
    w
}
