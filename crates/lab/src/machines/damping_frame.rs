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
use rockdem_engine::World;

/// A loaded end of the specimen: its position along y (m) and its velocity along y (m/s).
#[derive(Clone, Copy, Debug)]
pub(crate) struct End {
    pub y: f64,
    pub v: f64,
}

/// Sets every grain's damping frame to the axial flow between two ends: u_y linear in y from
/// `bottom.v` at `bottom.y` to `top.v` at `top.y`, constant beyond them, and u_x = 0 (the
/// lateral expansion is the specimen's own response, not imposed).
pub(crate) fn axial_flow(w: &mut World, bottom: End, top: End) {
    let span = top.y - bottom.y;
    w.particles.set_damping_frames(|_, x| {
        let s = ((x.y - bottom.y) / span).clamp(0.0, 1.0);
        DVec2::new(0.0, bottom.v + s * (top.v - bottom.v))
    });
}

/// Sets each grain's damping frame to its shear box's velocity, as the direct shear's
/// relative kinetic energy measures its dynamics: the lower half is carried along at v_s.
/// Damped in the rest frame, its grains pulled the lower box 13–40 % harder than the upper
/// box held (the test block and the main example), and the main example's peak moved −10 %
/// at half the rate.
pub(crate) fn boxes(w: &mut World, zones: &[Zone], lower: DVec2, upper: DVec2) {
    w.particles.set_damping_frames(|i, _| if zones[i] == Zone::Lower { lower } else { upper });
}

/// Back to damping in the rest frame, once the machine has stopped.
pub(crate) fn clear(w: &mut World) {
    w.particles.damping_frame.clear();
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
        let u: Vec<f64> = w.particles.damping_frame.iter().map(|u| u.y).collect();
        assert_eq!(u, [2.0, 2.0, 0.0, -1.0, -2.0, -2.0]);
        assert!(w.particles.damping_frame.iter().all(|u| u.x == 0.0));
        clear(&mut w);
        assert!(w.particles.damping_frame.is_empty());
    }
}
