//! Local damping measured in a moving frame: `−α|F|sign(v − u)`. A disc under a constant
//! force decelerates at the analytic (1 ± α)|F|/m depending on the frame, and a vibrating
//! pair carried along at a steady velocity is damped exactly as the same pair at rest once its
//! frame moves with it, which the rest frame does not do.

use glam::DVec2;
use proptest::prelude::*;
use rockdem_engine::{DampingFrame, FlowEnd, LinearProps, StepParams, Timestep, World};

const ALPHA: f64 = 0.7;
const DT: f64 = 1e-6;

fn world() -> World {
    let params = StepParams { timestep: Timestep::Fixed(DT), local_damping: ALPHA, ..StepParams::default() };
    World::new(params, LinearProps { emod: 1.0e8, kratio: 1.5, friction: 0.0 })
}

#[test]
fn the_frame_sets_whether_damping_helps_or_resists_a_constant_force() {
    // A free disc at +1 m/s pushed back by F = −2 N: in the rest frame sign(v) = +1, so the
    // damping −α|F| adds to F; in a frame at +3 m/s sign(v − u) = −1 and it opposes F.
    for (frame, factor) in [(None, 1.0 + ALPHA), (Some(3.0), 1.0 - ALPHA)] {
        let mut w = world();
        let i = w.add_disc(DVec2::ZERO, 1e-3, 2600.0);
        w.particles.vel[i] = DVec2::new(1.0, 0.0);
        w.particles.apply(i, DVec2::new(-2.0, 0.0));
        if let Some(u) = frame {
            w.particles.set_damping_frame(i, DVec2::new(u, 0.0));
        }
        let n = 1000;
        w.run(n).unwrap();
        let m = w.particles.mass[i];
        let expected = 1.0 - factor * 2.0 / m * DT * n as f64;
        assert!(expected > 0.0, "the disc must keep moving forward for the test to hold");
        let v = w.particles.vel[i].x;
        assert!((v - expected).abs() < 1e-12, "frame {frame:?}: v = {v}, expected {expected}");
    }
}

#[test]
fn frames_set_in_one_pass_follow_each_disc_s_position() {
    // The same constant-force case for two discs far apart, their frames set together from
    // their positions: the disc at x = 0 gets the rest frame (damping adds to F), the one at
    // x = 1 m a frame at +3 m/s (damping opposes F).
    let mut w = world();
    let discs = [w.add_disc(DVec2::ZERO, 1e-3, 2600.0), w.add_disc(DVec2::new(1.0, 0.0), 1e-3, 2600.0)];
    for &i in &discs {
        w.particles.vel[i] = DVec2::new(1.0, 0.0);
        w.particles.apply(i, DVec2::new(-2.0, 0.0));
    }
    w.particles.set_damping_frames(|_, x| DVec2::new(3.0 * x.x, 0.0));
    let n = 1000;
    w.run(n).unwrap();
    for (i, factor) in discs.into_iter().zip([1.0 + ALPHA, 1.0 - ALPHA]) {
        let expected = 1.0 - factor * 2.0 / w.particles.mass[i] * DT * n as f64;
        assert!(expected > 0.0, "the disc must keep moving forward for the test to hold");
        let v = w.particles.vel[i].x;
        assert!((v - expected).abs() < 1e-12, "disc {i}: v = {v}, expected {expected}");
    }
}

/// Two discs apart (no contact) joined by a linear spring applied as a force pair, kicked
/// apart so they vibrate about its rest length.
/// Returns their separation and relative velocity after `steps`, for a common drift `drift`
/// and a damping frame moving at `frame`.
fn vibrating_pair(drift: DVec2, frame: Option<DVec2>, kick: f64, steps: u64) -> (DVec2, DVec2) {
    let mut w = world();
    let r = 1e-3;
    let a = w.add_disc(DVec2::ZERO, r, 2600.0);
    let b = w.add_disc(DVec2::new(2.5 * r, 0.0), r, 2600.0);
    w.particles.vel[a] = drift - DVec2::new(kick, 0.0);
    w.particles.vel[b] = drift + DVec2::new(kick, 0.0);
    if let Some(u) = frame {
        w.particles.set_damping_frame(a, u);
        w.particles.set_damping_frame(b, u);
    }
    let (k, rest) = (5e4, 2.5 * r);
    for _ in 0..steps {
        let d = w.particles.pos[b] - w.particles.pos[a];
        let f = k * (d.length() - rest) * d.normalize();
        w.particles.apply(a, f);
        w.particles.apply(b, -f);
        w.cycle().unwrap();
    }
    let p = &w.particles;
    (p.pos[b] - p.pos[a], p.vel[b] - p.vel[a])
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(16))]

    #[test]
    fn a_pair_damped_in_its_own_frame_vibrates_as_at_rest(
        ux in 0.5f64..5.0,
        uy in -5.0f64..5.0,
        kick in 1e-3f64..1e-2,
    ) {
        let steps = 3000;
        let drift = DVec2::new(ux, uy);
        let (d0, v0) = vibrating_pair(DVec2::ZERO, None, kick, steps);
        let (d1, v1) = vibrating_pair(drift, Some(drift), kick, steps);
        // The same motion up to rounding of the drifting positions.
        let scale = v0.abs().max_element().max(kick);
        prop_assert!((v1 - v0).abs().max_element() < 1e-6 * scale, "{v0} vs {v1}");
        prop_assert!((d1 - d0).length() < 1e-9 * d0.length());
        // In the rest frame the drifting pair is damped differently: the frame matters.
        let (_, v2) = vibrating_pair(drift, None, kick, steps);
        prop_assert!((v2 - v0).abs().max_element() > 1e-3 * scale, "{v0} vs {v2}");
    }
}

/// A jostling cluster of touching discs under gravity, each disc given a random velocity.
fn cluster(seed: u64) -> World {
    let mut w = world();
    w.params.gravity = DVec2::new(0.0, -9.81);
    let mut state = seed | 1;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let r = 1e-3;
    for k in 0..24 {
        let x = DVec2::new((k % 6) as f64 * 1.9 * r, (k / 6) as f64 * 1.9 * r);
        let i = w.add_disc(x, r * (0.95 + 0.1 * next()), 2600.0);
        w.particles.vel[i] = DVec2::new(next() - 0.5, next() - 0.5);
    }
    w
}

fn same_bits(a: &World, b: &World) -> bool {
    let bits = |w: &World| {
        let p = &w.particles;
        let xs = p.pos.iter().chain(&p.vel).flat_map(|v| [v.x.to_bits(), v.y.to_bits()]);
        xs.chain(p.spin.iter().map(|s| s.to_bits())).collect::<Vec<_>>()
    };
    bits(a) == bits(b)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(16))]

    /// Frames given as group velocities move every disc exactly as the same velocities
    /// written disc by disc before each step.
    #[test]
    fn group_frames_are_the_per_disc_frames_bit_for_bit(
        seed in any::<u64>(),
        split in 0usize..25,
        lower in -2.0f64..2.0,
        rate in -1e3f64..1e3,
    ) {
        let (mut grouped, mut written) = (cluster(seed), cluster(seed));
        let group: Vec<u8> = (0..24).map(|i| u8::from(i >= split)).collect();
        for step in 0..300 {
            let velocity = vec![DVec2::new(lower, 0.0), DVec2::new(0.0, rate * step as f64 * 1e-6)];
            grouped.particles.damping_frame = DampingFrame::Groups { group: group.clone(), velocity: velocity.clone() };
            written.particles.set_damping_frames(|i, _| velocity[group[i] as usize]);
            grouped.cycle().unwrap();
            written.cycle().unwrap();
        }
        prop_assert!(same_bits(&grouped, &written));
    }

    /// An axial flow is evaluated at each disc's height at the start of every step: the same
    /// bits as `u_y = v_b + clamp((y − y_b)/(y_t − y_b), 0, 1)·(v_t − v_b)` written before it.
    #[test]
    fn axial_flow_is_the_flow_written_at_each_step_s_heights(
        seed in any::<u64>(),
        yb in -2e-3f64..4e-3,
        span in 1e-4f64..8e-3,
        vb in 0.3f64..1.0,
        vt in -1.0f64..-0.3,
    ) {
        let (mut flowing, mut written) = (cluster(seed), cluster(seed));
        let (bottom, top) = (FlowEnd { y: yb, v: vb }, FlowEnd { y: yb + span, v: vt });
        flowing.particles.damping_frame = DampingFrame::Axial { bottom, top };
        for _ in 0..300 {
            written.particles.set_damping_frames(|_, x| {
                let s = ((x.y - bottom.y) / (top.y - bottom.y)).clamp(0.0, 1.0);
                DVec2::new(0.0, bottom.v + s * (top.v - bottom.v))
            });
            flowing.cycle().unwrap();
            written.cycle().unwrap();
        }
        prop_assert!(same_bits(&flowing, &written));
        // The flow mattered: the rest frame moves the discs differently.
        let mut rest = cluster(seed);
        rest.run(300).unwrap();
        prop_assert!(!same_bits(&flowing, &rest));
    }
}
