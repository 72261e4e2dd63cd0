//! Discs under gravity on walls: a disc on an incline sticks or slides with the analytic
//! acceleration, and a settled column loads its wall with exactly its weight.

use glam::DVec2;
use rockdem_engine::{Fixity, LinearProps, StepParams, Timestep, Wall, World, measure};

const G: f64 = 9.81;

/// A disc with fixed rotation resting on a wall inclined at `theta`, placed at its static
/// normal overlap so it does not bounce. Returns the model and the downhill unit vector.
fn disc_on_incline(theta: f64, mu: f64, damping: f64) -> (World, DVec2) {
    let props = LinearProps { emod: 1.0e8, kratio: 1.5, friction: mu };
    let params = StepParams {
        local_damping: damping,
        gravity: DVec2::new(0.0, -G),
        timestep: Timestep::Auto { safety: 0.5 },
        ..StepParams::default()
    };
    let mut w = World::new(params, props);
    let downhill = DVec2::new(theta.cos(), -theta.sin());
    let normal = DVec2::new(theta.sin(), theta.cos());
    let r = 1.0e-3;
    let i = w.add_disc(DVec2::ZERO, r, 2600.0);
    let m = w.particles.mass[i];
    let kn = 2.0 * props.emod;
    let overlap = m * G * theta.cos() / kn;
    w.particles.pos[i] = normal * (r - overlap);
    w.particles.fixity[i] = Fixity::SPIN;
    w.add_wall(Wall::new(-downhill, downhill, props));
    (w, downhill)
}

#[test]
fn disc_sticks_on_an_incline_flatter_than_the_friction_angle() {
    let mu = 0.5;
    let ks = 2.0 * 1.0e8 / 1.5;
    // 10°: the undamped shear overshoot 2·m·g·sinθ stays below μ·m·g·cosθ, so the disc only
    // creeps by the elastic shear deflection m·g·sinθ/k_s.
    let theta = 10f64.to_radians();
    let (mut w, downhill) = disc_on_incline(theta, mu, 0.7);
    w.run(200_000).unwrap();
    let m = w.particles.mass[0];
    let along = w.particles.disp[0].dot(downhill);
    assert!((along - m * G * theta.sin() / ks).abs() < 1e-6 * along, "crept {along} m");
    assert!(w.particles.vel[0].length() < 1e-12);
    // 25° (tan θ = 0.47 < μ): the first overshoot slips a little, then the disc stops for good,
    // held by a shear force equal to the downhill weight.
    let theta = 25f64.to_radians();
    let (mut w, downhill) = disc_on_incline(theta, mu, 0.7);
    w.run(200_000).unwrap();
    let settled = w.particles.disp[0].dot(downhill);
    w.run(200_000).unwrap();
    assert!((w.particles.disp[0].dot(downhill) - settled).abs() < 1e-9 * settled);
    assert!(settled < 10.0 * m * G * theta.sin() / ks, "crept {settled} m");
    let wall_force = w.walls[0].force;
    assert!((wall_force.dot(downhill) - m * G * theta.sin()).abs() < 1e-9 * m * G);
}

#[test]
fn disc_slides_with_the_analytic_acceleration_on_a_steep_incline() {
    let (theta, mu) = (35f64.to_radians(), 0.4);
    assert!(theta.tan() > mu);
    let (mut w, downhill) = disc_on_incline(theta, mu, 0.0);
    w.run(2_000).unwrap();
    let (v0, t0) = (w.particles.vel[0].dot(downhill), w.time);
    w.run(20_000).unwrap();
    let (v1, t1) = (w.particles.vel[0].dot(downhill), w.time);
    let a = (v1 - v0) / (t1 - t0);
    let exact = G * (theta.sin() - mu * theta.cos());
    assert!((a - exact).abs() < 1e-6 * exact, "a = {a}, expected {exact}");
}

#[test]
fn settled_column_loads_its_wall_with_its_weight() {
    let props = LinearProps { emod: 1.0e8, kratio: 1.5, friction: 0.5 };
    let params = StepParams { gravity: DVec2::new(0.0, -G), ..StepParams::default() };
    let mut w = World::new(params, props);
    w.add_wall(Wall::new(DVec2::new(-0.01, 0.0), DVec2::new(0.01, 0.0), props));
    let radii = [1.0e-3, 0.7e-3, 1.2e-3, 0.9e-3, 1.0e-3, 0.8e-3];
    let mut y = 0.0;
    for r in radii {
        w.add_disc(DVec2::new(0.0, y + r), r, 2600.0);
        y += 2.0 * r;
    }
    let weight: f64 = w.particles.mass.iter().sum::<f64>() * G;
    w.run(200_000).unwrap();
    assert!(measure::unbalanced_ratio(&w) < 1e-8);
    let f = w.walls[0].force;
    assert!((-f.y - weight).abs() < 1e-6 * weight, "wall force {} vs weight {weight}", -f.y);
    assert!(f.x.abs() < 1e-12 * weight);
}
