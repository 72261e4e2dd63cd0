//! Acoustic-emission events from constructed bond breaks in a small flat-jointed hexagonal
//! lattice: a strained lattice in equilibrium, one or two joints made to break, and the
//! monitor's events, source types and clustering checked against what the break must give.

use glam::{DMat2, DVec2};
use rockdem_engine::contact::flat_joint::ShearBreak;
use rockdem_engine::{Fixity, FlatJoint, FlatJointProps, Law, LinearProps, StepParams, World};
use rockdem_lab::acoustic::AcousticSettings;
use rockdem_lab::acoustic::monitor::{AeEvent, Monitor};
use rockdem_lab::acoustic::tensor::SourceType;

const R: f64 = 0.5e-3;
const COLS: usize = 13;
const ROWS: usize = 13;
const DENSITY: f64 = 2500.0;
const EMOD: f64 = 6.45e9;
/// Strain of the lattice before the breaks: small against any strength used.
const STRAIN: f64 = 1e-4;
/// Shear-wave speed given to the monitor: √(E/(2(1 + ν)ρ)) with ν = 1/4, as for a material.
fn wave_speed() -> f64 {
    (EMOD / (2.5 * DENSITY)).sqrt()
}

fn props(tensile_strength: f64, cohesion: f64) -> FlatJointProps {
    FlatJointProps {
        elements: 2,
        radius_multiplier: 1.0,
        emod: EMOD,
        kratio: 2.1,
        tensile_strength,
        cohesion,
        friction_angle: 0.5,
        friction: 0.5,
        shear_break: ShearBreak::DropToZero,
        strength_cap: f64::INFINITY,
    }
}

/// A hexagonal lattice of touching discs, every contact a bonded, unbreakable flat joint,
/// with no damping: the outer ring fixed, the rest free.
struct Lattice {
    world: World,
}

impl Lattice {
    fn new() -> Self {
        let d = 2.0 * R;
        let h = 0.5 * 3f64.sqrt() * d;
        let params = StepParams { local_damping: 0.0, ..StepParams::default() };
        let mut w = World::new(params, LinearProps { emod: EMOD, kratio: 2.1, friction: 0.5 });
        for row in 0..ROWS {
            for col in 0..COLS {
                let x = (col as f64 - (COLS / 2) as f64) * d + if row % 2 == 1 { 0.5 * d } else { 0.0 };
                w.add_disc(DVec2::new(x, (row as f64 - (ROWS / 2) as f64) * h), R, DENSITY);
            }
        }
        w.particles.fixity = vec![Fixity::ALL; w.particles.len()];
        w.refresh().unwrap();
        let strong = props(1e20, 1e20);
        for k in 0..w.contacts().len() {
            w.set_law(k, Law::FlatJoint(Box::new(FlatJoint::install(&strong, R, Some(R), 1.0, 0.0, true))));
        }
        Lattice { world: w }
    }

    /// Imposes the homogeneous strain `eps` in one affine step, then frees the interior
    /// discs. A homogeneously strained perfect lattice is in equilibrium.
    fn strain(&mut self, eps: DMat2) {
        let w = &mut self.world;
        let dt = w.dt().unwrap();
        for i in 0..w.particles.len() {
            w.particles.vel[i] = eps * w.particles.pos[i] / dt;
        }
        w.cycle().unwrap();
        let n = w.particles.len();
        for i in 0..n {
            w.particles.vel[i] = DVec2::ZERO;
            let (row, col) = (i / COLS, i % COLS);
            if row > 0 && row < ROWS - 1 && col > 0 && col < COLS - 1 {
                w.particles.fixity[i] = Fixity::FREE;
            }
        }
        w.invalidate();
        w.run(5).unwrap();
        assert!(w.take_events().is_empty());
    }

    fn disc(row: usize, col: usize) -> u32 {
        (row * COLS + col) as u32
    }

    /// Makes the joint between two discs fail at the next step: with no tensile strength
    /// (a tensile break) or no cohesion (a shear break).
    fn weaken(&mut self, a: u32, b: u32, tension: bool) {
        let key = rockdem_engine::contact::ball_ball_key(a, b);
        let weak = if tension { props(1e-9, 1e20) } else { props(1e20, 1e-9) };
        let c = self.world.contacts_mut().iter_mut().find(|c| c.key == key).expect("a contact");
        let Law::FlatJoint(fj) = &mut c.law else { panic!("a flat joint") };
        fj.set_strengths(&weak).unwrap();
    }

    /// A monitor with the default windows, no damping and the lattice's wave speed.
    fn monitor(&mut self) -> Monitor {
        let settings = AcousticSettings { local_damping: 0.0, ..AcousticSettings::default() };
        Monitor::new(settings, &mut self.world, wave_speed())
    }

    /// Steps `n` times, showing each step to the monitor.
    fn run(&mut self, m: &mut Monitor, n: usize) {
        for _ in 0..n {
            self.world.cycle().unwrap();
            m.observe(&self.world);
        }
    }
}

/// Centre disc and its right-hand neighbour (a horizontal contact, normal x̂).
const CENTRE: (usize, usize) = (ROWS / 2, COLS / 2);

fn centre_pair() -> (u32, u32) {
    (Lattice::disc(CENTRE.0, CENTRE.1), Lattice::disc(CENTRE.0, CENTRE.1 + 1))
}

fn one_break(eps: DMat2, tension: bool) -> Vec<AeEvent> {
    let mut l = Lattice::new();
    l.strain(eps);
    let mut m = l.monitor();
    let (a, b) = centre_pair();
    l.weaken(a, b, tension);
    l.run(&mut m, 300);
    m.finish(&l.world)
}

#[test]
fn a_tensile_break_is_one_tensile_event() {
    let events = one_break(DMat2::from_diagonal(DVec2::splat(STRAIN)), true);
    assert_eq!(events.len(), 1, "{events:#?}");
    let e = &events[0];
    eprintln!("{e:#?}");
    // Both elements of the joint broke in tension, in one event of the two grains.
    assert_eq!((e.cracks, e.tension, e.shear, e.grains), (2, 2, 0, 2));
    assert!(e.moment > 0.0 && e.magnitude.is_finite());
    assert!(e.r_ratio > 30.0, "R = {}", e.r_ratio);
    assert_eq!(e.source, SourceType::Tensile);
    // The crack opens along x: the x dipole dominates.
    assert!(e.tensor.xx > e.tensor.yy.abs(), "{:?}", e.tensor);
    // The moment peaks early in the window of one shear-wave crossing of the source (0.4 of
    // it: the default temporal factor of 1 leaves a margin).
    assert!(e.peak_step > e.start_step);
    assert!(((e.peak_step - e.start_step) as f64) < 0.6 * (e.end_step - e.start_step) as f64, "{e:?}");
}

#[test]
fn a_shear_break_is_one_double_couple() {
    // Pure shear: the horizontal joint is sheared along y, with no normal displacement.
    let g = STRAIN;
    let events = one_break(DMat2::from_cols(DVec2::new(0.0, g), DVec2::new(g, 0.0)), false);
    assert_eq!(events.len(), 1, "{events:#?}");
    let e = &events[0];
    eprintln!("{e:#?}");
    assert_eq!((e.cracks, e.tension, e.shear), (2, 0, 2));
    assert!(e.r_ratio.abs() < 10.0, "R = {}", e.r_ratio);
    assert_eq!(e.source, SourceType::Shear);
    // A double couple on the xy planes: the off-diagonal terms carry the moment.
    let off = 0.5 * (e.tensor.xy + e.tensor.yx);
    assert!(off.abs() > 3.0 * e.tensor.xx.abs().max(e.tensor.yy.abs()), "{:?}", e.tensor);
}

fn isotropic() -> DMat2 {
    DMat2::from_diagonal(DVec2::splat(STRAIN))
}

#[test]
fn breaks_close_in_space_and_time_are_one_event() {
    let mut l = Lattice::new();
    l.strain(isotropic());
    let mut m = l.monitor();
    let (a, b) = centre_pair();
    l.weaken(a, b, true);
    // The next joint to the right, one diameter away, breaks a few steps later.
    let c = Lattice::disc(CENTRE.0, CENTRE.1 + 2);
    l.run(&mut m, 2);
    l.weaken(b, c, true);
    l.run(&mut m, 300);
    let events = m.finish(&l.world);
    assert_eq!(events.len(), 1, "{events:#?}");
    assert_eq!((events[0].cracks, events[0].grains), (4, 3));
}

#[test]
fn breaks_far_apart_in_space_are_two_events() {
    let mut l = Lattice::new();
    l.strain(isotropic());
    let mut m = l.monitor();
    // Two horizontal joints 8 diameters apart, in the same step.
    let left = (Lattice::disc(CENTRE.0, 2), Lattice::disc(CENTRE.0, 3));
    let right = (Lattice::disc(CENTRE.0, 10), Lattice::disc(CENTRE.0, 11));
    l.weaken(left.0, left.1, true);
    l.weaken(right.0, right.1, true);
    l.run(&mut m, 300);
    let events = m.finish(&l.world);
    assert_eq!(events.len(), 2, "{events:#?}");
    assert!(events[0].centroid.x < 0.0 && events[1].centroid.x > 0.0);
    assert!(events.iter().all(|e| e.cracks == 2 && e.start_step == events[0].start_step));
}

#[test]
fn breaks_far_apart_in_time_are_two_events() {
    let mut l = Lattice::new();
    l.strain(isotropic());
    let mut m = l.monitor();
    let (a, b) = centre_pair();
    l.weaken(a, b, true);
    l.run(&mut m, 300);
    assert_eq!(m.started(), 1);
    // The same neighbourhood, long after the first event closed.
    let c = Lattice::disc(CENTRE.0, CENTRE.1 + 2);
    l.weaken(b, c, true);
    l.run(&mut m, 300);
    let events = m.finish(&l.world);
    assert_eq!(events.len(), 2, "{events:#?}");
    assert!(events[1].start_step > events[0].end_step);
}

#[test]
fn the_thickness_factor_scales_the_moment() {
    let run = |thickness: Option<f64>| {
        let mut l = Lattice::new();
        l.strain(isotropic());
        let settings = AcousticSettings { local_damping: 0.0, thickness, ..AcousticSettings::default() };
        let mut m = Monitor::new(settings, &mut l.world, wave_speed());
        let (a, b) = centre_pair();
        l.weaken(a, b, true);
        l.run(&mut m, 300);
        m.finish(&l.world).remove(0)
    };
    let (unit, thin) = (run(None), run(Some(1e-3)));
    assert!((thin.moment - 1e-3 * unit.moment).abs() <= 1e-12 * unit.moment);
    assert!((thin.magnitude - unit.magnitude + 2.0).abs() < 1e-9, "Mw drops by (2/3)·3 = 2");
    assert!((thin.r_ratio - unit.r_ratio).abs() < 1e-9, "R does not depend on the thickness");
}
