//! Measurements and options against closed-form answers: porosity and coordination of a
//! hexagonal lattice, density scaling, and the restitution of a contact dashpot.

use glam::DVec2;
use rockdem_engine::measure::{Region, coordination_number, lens_area, porosity};
use rockdem_engine::{Fixity, LinearProps, StepParams, Timestep, Wall, World};
use std::f64::consts::PI;

const PROPS: LinearProps = LinearProps { emod: 1.0e8, kratio: 1.5, friction: 0.5 };

/// `cols × rows` hexagonal lattice of discs of radius `r` at spacing `d`, all fixed.
fn lattice(cols: usize, rows: usize, r: f64, d: f64) -> World {
    let h = 0.5 * 3f64.sqrt() * d;
    let mut w = World::new(StepParams { timestep: Timestep::Fixed(1e-9), ..StepParams::default() }, PROPS);
    for row in 0..rows {
        for col in 0..cols {
            let x = col as f64 * d + if row % 2 == 1 { 0.5 * d } else { 0.0 };
            w.add_disc(DVec2::new(x, row as f64 * h), r, 2600.0);
        }
    }
    w.particles.fixity = vec![Fixity::ALL; w.particles.len()];
    w
}

#[test]
fn porosity_of_whole_lattice_cells_is_exact() {
    let (r, d) = (1.0e-3, 1.98e-3);
    let h = 0.5 * 3f64.sqrt() * d;
    let mut w = lattice(20, 20, r, d);
    w.cycle().unwrap();
    // A cell d × 2h holds two discs and six contacts, each with a lens overlap.
    let exact = 1.0 - (2.0 * PI * r * r - 6.0 * lens_area(r, r, d)) / (d * 2.0 * h);
    let min = DVec2::new(4.13 * d, 3.07 * h);
    let region = Region::Rect { min, max: min + DVec2::new(10.0 * d, 12.0 * h) };
    let n = porosity(&w, region);
    assert!((n - exact).abs() < 1e-12, "porosity {n}, expected {exact}");
}

#[test]
fn coordination_number_counts_loaded_contacts_per_disc() {
    let (cols, rows) = (30, 30);
    let mut w = lattice(cols, rows, 1.0e-3, 1.99e-3);
    w.cycle().unwrap();
    // Each row has cols − 1 bonds; each pair of neighbouring rows 2·cols − 1.
    let contacts = rows * (cols - 1) + (rows - 1) * (2 * cols - 1);
    let exact = 2.0 * contacts as f64 / (cols * rows) as f64;
    assert!((coordination_number(&w) - exact).abs() < 1e-12);
}

#[test]
fn density_scaling_sets_inertial_masses_and_keeps_the_weight() {
    let g = 9.81;
    let dt = 1.0e-4;
    let params = StepParams {
        gravity: DVec2::new(0.0, -g),
        timestep: Timestep::DensityScaled { dt, safety: 0.8 },
        ..StepParams::default()
    };
    let mut w = World::new(params, PROPS);
    w.add_wall(Wall::new(DVec2::new(-0.01, 0.0), DVec2::new(0.01, 0.0), PROPS));
    let r = 1.0e-3;
    for k in 0..4 {
        w.add_disc(DVec2::new(0.0, r + 2.0 * r * k as f64), r, 2600.0);
    }
    w.refresh().unwrap();
    // The bottom disc sees the wall (k_n = 2E*) and the disc above (k_n = E*), both along y.
    let kn_wall = 2.0 * PROPS.emod;
    let kn_disc = PROPS.emod;
    let k_y = kn_wall + kn_disc;
    let expect = k_y * (dt / 0.8) * (dt / 0.8);
    assert!((w.particles.inertial_mass[0] - expect).abs() < 1e-12 * expect);
    assert!(w.particles.inertial_mass[0] > 100.0 * w.particles.mass[0], "scaled far above the true mass");
    w.run(20_000).unwrap();
    let weight: f64 = w.particles.mass.iter().sum::<f64>() * g;
    assert!((-w.walls[0].force.y - weight).abs() < 1e-6 * weight);
}

#[test]
fn dashpot_gives_the_analytic_restitution() {
    // Linear spring–dashpot: e = exp(−βπ/√(1 − β²)) when the contact ends at zero overlap.
    for beta in [0.1, 0.3, 0.6] {
        let params = StepParams { local_damping: 0.0, viscous_damping: beta, ..StepParams::default() };
        let mut w = World::new(params, PROPS);
        let r = 1.0e-3;
        w.add_wall(Wall::new(DVec2::new(-0.01, 0.0), DVec2::new(0.01, 0.0), PROPS));
        let i = w.add_disc(DVec2::new(0.0, r + 1.0e-5), r, 2600.0);
        let v0 = 0.2;
        w.particles.vel[i] = DVec2::new(0.0, -v0);
        let m = w.particles.mass[i];
        let duration = PI * (m / (2.0 * PROPS.emod)).sqrt();
        w.params.timestep = Timestep::Fixed(duration / 4000.0);
        let mut touched = false;
        for _ in 0..100_000 {
            w.cycle().unwrap();
            let gap = w.particles.pos[i].y - r;
            touched |= gap < 0.0;
            if touched && gap > 1.0e-6 {
                break;
            }
        }
        let e = w.particles.vel[i].y / v0;
        let exact = (-beta * PI / (1.0 - beta * beta).sqrt()).exp();
        assert!((e - exact).abs() < 2e-3 * exact, "β = {beta}: e = {e}, expected {exact}");
    }
}
