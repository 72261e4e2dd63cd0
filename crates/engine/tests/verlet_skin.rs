//! The contact list is rebuilt when, and only when, some disc has drifted more than half the
//! Verlet skin since the last rebuild, measured against the skin that list was built with
//! (0.2 × the mean radius by default, so it follows an edit of the radii once the model is
//! invalidated).

use glam::DVec2;
use proptest::prelude::*;
use rockdem_engine::{LinearProps, StepParams, Timestep, World};

const DT: f64 = 1e-6;
const R: f64 = 1e-3;

/// Two free discs far apart, the first drifting at `v` along x with nothing to slow it.
fn drifting_pair(v: f64) -> World {
    let params = StepParams { timestep: Timestep::Fixed(DT), local_damping: 0.0, ..StepParams::default() };
    let mut w = World::new(params, LinearProps { emod: 1.0e8, kratio: 1.5, friction: 0.0 });
    let i = w.add_disc(DVec2::ZERO, R, 2600.0);
    w.add_disc(DVec2::new(0.0, 100.0 * R), R, 2600.0);
    w.particles.vel[i] = DVec2::new(v, 0.0);
    w
}

/// Runs `cycles` steps and checks that the list is rebuilt at the first of them and then
/// every `period` steps: a list built at the start of step c is stale once the disc has moved
/// `period` steps, the first count with period·v·dt > skin/2.
fn assert_rebuilt_every(w: &mut World, period: u64, cycles: u64) -> Result<(), TestCaseError> {
    let start = w.rebuilds();
    for c in 0..cycles {
        w.cycle().unwrap();
        prop_assert_eq!(w.rebuilds() - start, c / period + 1, "after step {} of period {}", c, period);
    }
    Ok(())
}

proptest! {
    #[test]
    fn the_list_is_rebuilt_each_time_a_disc_drifts_half_the_skin_it_was_built_with(
        whole in 1u32..12, fraction in 0.1f64..0.9, scale in prop::sample::select(vec![0.5, 2.0, 3.0]),
    ) {
        // Half the default skin is `ratio` steps of drift, kept a tenth of a step away from a
        // whole number so that rounding in the positions cannot move a rebuild.
        let ratio = whole as f64 + fraction;
        let skin = 0.2 * R;
        let mut w = drifting_pair(0.5 * skin / (ratio * DT));
        assert_rebuilt_every(&mut w, ratio.floor() as u64 + 1, 40)?;

        // Scaled radii scale the default skin, and so the drift allowed, once invalidated.
        for r in w.particles.radius.iter_mut() {
            *r *= scale;
        }
        w.invalidate();
        let scaled = ratio * scale;
        prop_assume!((scaled - scaled.round()).abs() > 0.05);
        assert_rebuilt_every(&mut w, scaled.floor() as u64 + 1, 60)?;
    }
}
