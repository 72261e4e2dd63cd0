//! The linear law inside the engine: normal force = k_n·overlap for disc–disc and disc–wall
//! contacts; the shear force grows by k_s·Δδ_s and is capped at μ·F_n.

use glam::DVec2;
use rockdem_engine::{Fixity, Law, LinearProps, StepParams, Timestep, Wall, World};

const PROPS: LinearProps = LinearProps { emod: 5.0e8, kratio: 2.0, friction: 0.3 };

fn world(dt: f64) -> World {
    World::new(
        StepParams { timestep: Timestep::Fixed(dt), local_damping: 0.0, ..StepParams::default() },
        PROPS,
    )
}

fn linear(w: &World, k: usize) -> rockdem_engine::Linear {
    match &w.contacts()[k].law {
        Law::Linear(l) => *l,
        other => panic!("expected a linear contact, got {other:?}"),
    }
}

#[test]
fn normal_force_is_kn_times_overlap_for_two_discs() {
    let (r1, r2, overlap) = (1.0e-3, 0.6e-3, 2.0e-6);
    let mut w = world(1e-7);
    w.add_disc(DVec2::ZERO, r1, 2500.0);
    w.add_disc(DVec2::new(r1 + r2 - overlap, 0.0), r2, 2500.0);
    w.particles.fixity = vec![Fixity::ALL; 2];
    w.cycle().unwrap();
    let kn = 2.0 * r2 * 1.0 * PROPS.emod / (r1 + r2);
    let f = w.loads()[0].force;
    assert!((f.x - kn * overlap).abs() < 1e-9 * kn * overlap, "{f:?} vs {}", kn * overlap);
    assert_eq!(f.y, 0.0);
    // Each disc receives the contact force, equal and opposite.
    assert_eq!(w.particles.force[0], -f);
    assert_eq!(w.particles.force[1], f);
}

#[test]
fn normal_force_is_kn_times_overlap_against_a_wall_face_and_end() {
    let (r, overlap) = (0.8e-3, 3.0e-6);
    let props = LinearProps { emod: 2.0e9, kratio: 1.5, friction: 0.0 };
    let kn = 2.0 * props.emod; // A = 2·r·t, L = r.
    let mut w = world(1e-7);
    // On the face of a horizontal wall.
    w.add_disc(DVec2::new(0.0, r - overlap), r, 2500.0);
    w.add_wall(Wall::new(DVec2::new(-0.01, 0.0), DVec2::new(0.01, 0.0), props));
    // Beyond the end point of a vertical wall at x = 0.05, y in [0, 0.01]: contact at (0.05, 0.01).
    let dir = DVec2::new(1.0, 1.0).normalize();
    w.add_disc(DVec2::new(0.05, 0.01) + dir * (r - overlap), r, 2500.0);
    w.add_wall(Wall::new(DVec2::new(0.05, 0.0), DVec2::new(0.05, 0.01), props));
    w.particles.fixity = vec![Fixity::ALL; 2];
    w.cycle().unwrap();
    let expect = kn * overlap;
    let f0 = w.particles.force[0];
    assert!((f0.y - expect).abs() < 1e-9 * expect && f0.x.abs() < 1e-9 * expect, "{f0:?}");
    let f1 = w.particles.force[1];
    assert!((f1 - expect * dir).length() < 1e-8 * expect, "{f1:?} vs {:?}", expect * dir);
    // The walls take the reaction.
    assert!((w.walls[0].force.y + expect).abs() < 1e-9 * expect);
    assert!((w.walls[1].force + expect * dir).length() < 1e-8 * expect);
}

#[test]
fn shear_force_grows_by_ks_times_increment_then_slips_at_mu_fn() {
    let (r, overlap, dt, v) = (1.0e-3, 4.0e-6, 1.0e-7, 0.01);
    let mut w = world(dt);
    w.add_disc(DVec2::ZERO, r, 2500.0);
    w.add_disc(DVec2::new(2.0 * r - overlap, 0.0), r, 2500.0);
    w.particles.fixity = vec![Fixity::ALL; 2];
    // Disc 2 slides along +y (the tangent t̂ = ẑ × x̂ = +y) at v; no normal motion.
    w.particles.vel[1] = DVec2::new(0.0, v);
    let kn = PROPS.emod * 1.0;
    let ks = kn / PROPS.kratio;
    let fn_ = kn * overlap;
    let per_step = ks * v * dt;
    let steps_to_slip = PROPS.friction * fn_ / per_step;
    let mut slip_step = None;
    for n in 1..=(2.0 * steps_to_slip) as usize {
        w.cycle().unwrap();
        let l = linear(&w, 0);
        if l.slipping {
            slip_step.get_or_insert(n);
            assert!((l.fs.abs() - PROPS.friction * l.fn_).abs() < 1e-12 * fn_, "step {n}");
            assert_eq!(l.fs.signum(), -1.0);
        } else {
            assert!(slip_step.is_none(), "stuck again at step {n}");
            // As disc 2 moves off the line of centres the tangent turns by α = v·t/d, and only
            // v·cos α is shear travel: the relative deficit is at most α²/2 (below 4e-8 here).
            let alpha = n as f64 * v * dt / (2.0 * r - overlap);
            let tol = (0.5 * alpha * alpha).max(1e-12) * 1.01;
            assert!((l.fs + per_step * n as f64).abs() <= tol * per_step * n as f64, "step {n}: {}", l.fs);
        }
    }
    // Sliding off-centre also opens the overlap by (v·t)²/(2d), 4e-4 of it at the slip point,
    // so slip starts within that fraction before the step at which k_s·v·t reaches μ·F_n.
    let slip_step = slip_step.expect("the contact never slipped") as f64;
    assert!(
        slip_step <= steps_to_slip.ceil() && slip_step >= 0.999 * steps_to_slip,
        "{slip_step} vs {steps_to_slip}"
    );
    assert!(w.friction_work() > 0.0);
}
