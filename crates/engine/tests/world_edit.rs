//! Editing a model (removing discs and walls) and saving and restoring its state.

use glam::DVec2;
use rockdem_engine::{FlatJoint, FlatJointProps, Law, LinearProps, StepParams, Wall, World, WorldState};

const R: f64 = 1.0e-3;

fn props() -> FlatJointProps {
    FlatJointProps {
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
    }
}

/// A row of five touching discs on a floor wall, joined by flat joints, under gravity.
fn row() -> World {
    let params = StepParams { gravity: DVec2::new(0.0, -9.81), ..StepParams::default() };
    let lin = LinearProps { emod: 1.0e9, kratio: 2.0, friction: 0.5 };
    let mut w = World::new(params, lin);
    for k in 0..5 {
        w.add_disc(DVec2::new(2.0 * R * k as f64, R), R, 2500.0);
    }
    w.add_wall(Wall::new(DVec2::new(-1.0, 0.0), DVec2::new(1.0, 0.0), lin));
    w.add_wall(Wall::new(DVec2::new(-1.0, 1.0), DVec2::new(1.0, 1.0), lin));
    w.refresh().unwrap();
    for k in 0..w.contacts().len() {
        if !w.contacts()[k].is_wall() {
            w.set_law(k, Law::FlatJoint(Box::new(FlatJoint::install(&props(), R, Some(R), 1.0, 0.0, true))));
        }
    }
    w
}

#[test]
fn removing_discs_renumbers_contacts_and_keeps_their_state() {
    let mut w = row();
    w.run(200).unwrap();
    let before: Vec<_> = w.contacts().to_vec();
    // Remove the middle disc: the joints 1–2 and 2–3 and its floor contact go.
    let map = w.remove_discs(|i| i != 2);
    assert_eq!(map, vec![Some(0), Some(1), None, Some(2), Some(3)]);
    assert_eq!(w.particles.len(), 4);
    let kept: Vec<_> = before.iter().filter(|c| c.i != 2 && (c.is_wall() || c.j != 2)).collect();
    assert_eq!(w.contacts().len(), kept.len());
    for (new, old) in w.contacts().iter().zip(kept) {
        let renum = |i: u32| map[i as usize].unwrap();
        assert_eq!(new.i, renum(old.i));
        assert_eq!(new.j, if old.is_wall() { old.j } else { renum(old.j) });
        assert_eq!(new.law, old.law, "state must survive renumbering");
    }
    assert!(w.contacts().windows(2).all(|p| p[0].key < p[1].key));
    w.run(100).unwrap();
}

#[test]
fn removing_walls_drops_their_contacts_only() {
    let mut w = row();
    w.run(50).unwrap();
    let ball_ball = w.contacts().iter().filter(|c| !c.is_wall()).count();
    // The ceiling touches nothing; removing the floor leaves it as wall 0.
    w.remove_walls(|k| k == 1);
    assert_eq!(w.walls.len(), 1);
    assert_eq!(w.walls[0].a.y, 1.0);
    assert_eq!(w.contacts().len(), ball_ball);
    // Without a floor the bonded row falls freely: a = g (undamped; local damping would
    // take 70 % of it).
    w.params.local_damping = 0.0;
    let v0 = w.particles.vel[0].y;
    let dt = w.dt().unwrap();
    w.run(100).unwrap();
    let a = (w.particles.vel[0].y - v0) / (100.0 * dt);
    assert!((a + 9.81).abs() < 1e-6 * 9.81, "{a}");
}

#[test]
fn a_restored_state_continues_like_the_original() {
    let mut w = row();
    w.run(300).unwrap();
    let state = w.state();
    let mut a = World::from_state(state.clone());
    let mut b = World::from_state(state.clone());
    assert_eq!(a.state(), state);
    a.run(500).unwrap();
    b.run(500).unwrap();
    assert_eq!(a.particles.pos, b.particles.pos);
    assert_eq!(a.step, state.step + 500);
    // The restored model carries on from the saved contact history: its joints still hold
    // the row up, so it moves as little as the original does over the same steps.
    w.run(500).unwrap();
    for (p, q) in a.particles.pos.iter().zip(&w.particles.pos) {
        assert!((*p - *q).length() < 1e-3 * R, "{p} vs {q}");
    }
    let restored: WorldState = a.state();
    assert_eq!(restored.contacts.len(), w.contacts().len());
}
