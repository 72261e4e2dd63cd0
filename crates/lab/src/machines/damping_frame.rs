//! The frame each grain's local damping is measured in during loading: the mean flow the
//! machine imposes. Local damping, −α|F|sign(v) (Cundall 1987), is not Galilean invariant. A
//! grain that the loading carries one way for the whole test never changes the sign of its
//! velocity, and the damping then acts on it as a drag of α|F| against the loading instead
//! of damping its vibration: a rate effect of the numerical damping, not of the rock. Measured
//! from the mean flow, the damping acts on the fluctuation about it only, as periodic-cell DEM
//! codes damp the fluctuation about the cell's homogeneous flow (YADE's NewtonIntegrator, with
//! `Cell::bodyFluctuationVel`).

use crate::shape::Zone;
use glam::DVec2;
use rockdem_engine::{DampingFrame, World};

/// A loaded end of the specimen: its position along y (m) and its velocity along y (m/s).
pub(crate) use rockdem_engine::FlowEnd as End;

/// Sets every grain's damping frame to the axial flow between two ends: u_y linear in y from
/// `bottom.v` at `bottom.y` to `top.v` at `top.y`, constant beyond them, and u_x = 0 (the
/// lateral expansion is the specimen's own response, not imposed). The motion update
/// evaluates it at each grain's height in every step.
pub(crate) fn axial_flow(w: &mut World, bottom: End, top: End) {
    w.particles.damping_frame = DampingFrame::Axial { bottom, top };
}

/// The same flow, evaluated at the grains' present heights and kept as they move: for
/// machines that refresh it only now and then.
pub(crate) fn axial_flow_at_present(w: &mut World, bottom: End, top: End) {
    let flow = DampingFrame::Axial { bottom, top };
    w.particles.set_damping_frames(|i, x| flow.velocity(i, x));
}

/// Sets each grain's damping frame to its shear box's velocity, as the direct shear's
/// relative kinetic energy measures its dynamics: the lower half is carried along at v_s.
/// Damped in the rest frame, its grains pulled the lower box 13–40 % harder than the upper
/// box held (the test block and the main example), and the main example's peak moved −10 %
/// at half the rate. The grains are grouped once (0 lower, 1 upper); after that a call
/// sets only the two velocities, which the servo changes every step.
pub(crate) fn boxes(w: &mut World, zones: &[Zone], lower: DVec2, upper: DVec2) {
    match &mut w.particles.damping_frame {
        DampingFrame::Groups { group, velocity } if group.len() == zones.len() && velocity.len() == 2 => {
            velocity.copy_from_slice(&[lower, upper]);
        }
        frame => {
            let group = zones.iter().map(|&z| u8::from(z != Zone::Lower)).collect();
            *frame = DampingFrame::Groups { group, velocity: vec![lower, upper] };
        }
    }
}

/// Back to damping in the rest frame, once the machine has stopped.
pub(crate) fn clear(w: &mut World) {
    w.particles.damping_frame = DampingFrame::Rest;
}

#[cfg(test)]
mod tests {
    use super::*;
    use rockdem_engine::{LinearProps, StepParams};

    #[test]
    fn the_frame_is_the_linear_flow_between_the_ends() {
        let mut w = World::new(StepParams::default(), LinearProps { emod: 1e9, kratio: 1.0, friction: 0.0 });
        for y in [-2.0, -1.0, 0.0, 0.5, 1.0, 3.0] {
            w.add_disc(DVec2::new(0.3, y), 0.01, 1000.0);
        }
        axial_flow(&mut w, End { y: -1.0, v: 2.0 }, End { y: 1.0, v: -2.0 });
        let p = &w.particles;
        let u: Vec<DVec2> = p.pos.iter().enumerate().map(|(i, &x)| p.damping_frame.velocity(i, x)).collect();
        let expected = [2.0, 2.0, 0.0, -1.0, -2.0, -2.0].map(|v| DVec2::new(0.0, v));
        assert_eq!(u, expected);
        axial_flow_at_present(&mut w, End { y: -1.0, v: 2.0 }, End { y: 1.0, v: -2.0 });
        assert_eq!(w.particles.damping_frame, DampingFrame::Discs(expected.to_vec()));
        clear(&mut w);
        assert_eq!(w.particles.damping_frame, DampingFrame::Rest);
    }
}
