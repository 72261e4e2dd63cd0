//! Head-on collision of two discs without damping: kinetic energy is the same after the
//! collision as before, and momentum is conserved to round-off.

use glam::DVec2;
use rockdem_engine::{LinearProps, StepParams, Timestep, World, measure};

const SUBSTEPS: f64 = 2000.0;

#[test]
fn elastic_head_on_collision_conserves_energy_and_momentum() {
    let props = LinearProps { emod: 1.0e8, kratio: 1.5, friction: 0.5 };
    let (r1, r2) = (1.0e-3, 0.7e-3);
    let mut w = World::new(StepParams { local_damping: 0.0, ..StepParams::default() }, props);
    w.add_disc(DVec2::new(0.0, 0.0), r1, 2600.0);
    w.add_disc(DVec2::new(3.0e-3, 0.0), r2, 2600.0);
    // A fixed step of 1/SUBSTEPS of the contact duration π·sqrt(m*/k_n).
    let (m1, m2) = (w.particles.mass[0], w.particles.mass[1]);
    let kn = props.stiffness(r1, Some(r2), 1.0).0;
    let duration = std::f64::consts::PI * (m1 * m2 / (m1 + m2) / kn).sqrt();
    w.params.timestep = Timestep::Fixed(duration / SUBSTEPS);
    w.particles.vel[0] = DVec2::new(0.3, 0.0);
    w.particles.vel[1] = DVec2::new(-0.5, 0.0);
    let p = &w.particles;
    let momentum0 = p.mass[0] * p.vel[0] + p.mass[1] * p.vel[1];
    let e0 = measure::kinetic_energy(&w);
    // Approach, collide, separate: run until the discs are well apart again.
    let mut touched = false;
    for _ in 0..2_000_000 {
        w.cycle().unwrap();
        let gap = (w.particles.pos[1] - w.particles.pos[0]).length() - r1 - r2;
        touched |= gap < 0.0;
        if touched && gap > 1.0e-4 {
            break;
        }
    }
    assert!(touched, "the discs never met");
    let p = &w.particles;
    let momentum = p.mass[0] * p.vel[0] + p.mass[1] * p.vel[1];
    let e = measure::kinetic_energy(&w);
    assert!((e - e0).abs() < 1e-6 * e0, "kinetic energy {e0} -> {e}");
    assert!(
        (momentum - momentum0).length() < 1e-14 * momentum0.length().max(p.mass[0]),
        "{momentum0:?} -> {momentum:?}"
    );
    // Head on: the discs exchange momentum along x only and do not spin.
    assert!(p.vel[0].y.abs() < 1e-15 && p.spin[0] == 0.0 && p.spin[1] == 0.0);
    // 1D elastic collision: v1' = ((m1 − m2)v1 + 2 m2 v2)/(m1 + m2).
    let (m1, m2) = (p.mass[0], p.mass[1]);
    let v1 = ((m1 - m2) * 0.3 + 2.0 * m2 * -0.5) / (m1 + m2);
    assert!((p.vel[0].x - v1).abs() < 1e-6 * v1.abs(), "{} vs {v1}", p.vel[0].x);
}
