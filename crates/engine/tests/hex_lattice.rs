//! A pre-compressed hexagonal packing of equal discs under a small imposed homogeneous strain
//! returns, through the averaged-stress measurement, the lattice's analytic elastic
//! constants: ν = (kn − ks)/(3kn + ks), E = 2√3·kn(kn + ks)/((3kn + ks)·t)
//! (affine response of a triangular lattice of normal and shear springs).

use glam::{DMat2, DVec2};
use rockdem_engine::measure::{Region, average_stress};
use rockdem_engine::{Fixity, LinearProps, StepParams, Timestep, World};

const R: f64 = 1.0e-3;
/// Initial overlap as a fraction of the spacing: keeps every contact closed under `STRAIN`.
const PRECOMPRESSION: f64 = 1.0e-5;
const STRAIN: f64 = 1.0e-7;
const COLS: usize = 30;
const ROWS: usize = 30;

struct Lattice {
    world: World,
    region: Region,
}

fn lattice(props: LinearProps, thickness: f64) -> Lattice {
    let d = 2.0 * R * (1.0 - PRECOMPRESSION);
    let h = 0.5 * 3f64.sqrt() * d;
    let params = StepParams {
        thickness,
        timestep: Timestep::Fixed(1.0e-3),
        local_damping: 0.0,
        ..StepParams::default()
    };
    let mut world = World::new(params, props);
    for row in 0..ROWS {
        for col in 0..COLS {
            let x = col as f64 * d + if row % 2 == 1 { 0.5 * d } else { 0.0 };
            world.add_disc(DVec2::new(x, row as f64 * h), R, 2600.0);
        }
    }
    world.particles.fixity = vec![Fixity::ALL; world.particles.len()];
    // A whole number of rectangular cells (d × 2h, two discs and six contacts each), shifted off
    // every contact point, so that it holds exactly the contacts of an infinite lattice.
    let min = DVec2::new(5.1 * d, 4.1 * h);
    let region = Region::Rect { min, max: min + DVec2::new(18.0 * d, 20.0 * h) };
    Lattice { world, region }
}

/// Stress change for the strain increment `eps` imposed as one affine step.
fn stress_response(l: &mut Lattice, eps: DMat2) -> DMat2 {
    let w = &mut l.world;
    w.cycle().unwrap();
    let before = average_stress(w, l.region);
    let dt = w.dt().unwrap();
    for i in 0..w.particles.len() {
        w.particles.vel[i] = eps * w.particles.pos[i] / dt;
    }
    w.cycle().unwrap(); // shear increments from the velocities, then the affine move
    w.particles.vel.iter_mut().for_each(|v| *v = DVec2::ZERO);
    w.cycle().unwrap(); // normal forces at the strained positions
    average_stress(w, l.region) - before
}

fn check(kn_over_ks: f64, thickness: f64) {
    let props = LinearProps { emod: 3.0e9, kratio: kn_over_ks, friction: 1.0e3 };
    let kn = props.emod * thickness;
    let ks = kn / kn_over_ks;
    let e_exact = 2.0 * 3f64.sqrt() * kn * (kn + ks) / ((3.0 * kn + ks) * thickness);
    let nu_exact = (kn - ks) / (3.0 * kn + ks);

    let mut l = lattice(props, thickness);
    let s = stress_response(&mut l, DMat2::from_cols(DVec2::new(STRAIN, 0.0), DVec2::ZERO));
    // Columns of the matrix: x_axis = (σxx, σyx), y_axis = (σxy, σyy).
    let (c11, c12) = (s.x_axis.x / STRAIN, s.y_axis.y / STRAIN);
    assert!(s.x_axis.y.abs() < 1e-9 * s.x_axis.x, "no shear stress from a normal strain: {s:?}");
    let e = (c11 * c11 - c12 * c12) / c11;
    let nu = c12 / c11;
    assert!((e - e_exact).abs() < 1e-3 * e_exact, "E = {e}, expected {e_exact}");
    assert!((nu - nu_exact).abs() < 1e-3 * nu_exact.abs().max(1e-2), "ν = {nu}, expected {nu_exact}");

    // The lattice is isotropic: straining along y gives the same constants ...
    let mut l = lattice(props, thickness);
    let s = stress_response(&mut l, DMat2::from_cols(DVec2::ZERO, DVec2::new(0.0, STRAIN)));
    assert!((s.y_axis.y / STRAIN - c11).abs() < 1e-3 * c11);
    assert!((s.x_axis.x / STRAIN - c12).abs() < 1e-3 * c11);
    // ... and a simple shear loads it with the shear modulus G = E/(2(1 + ν)).
    let mut l = lattice(props, thickness);
    let s = stress_response(
        &mut l,
        DMat2::from_cols(DVec2::new(0.0, 0.5 * STRAIN), DVec2::new(0.5 * STRAIN, 0.0)),
    );
    let g_exact = e_exact / (2.0 * (1.0 + nu_exact));
    let g = s.x_axis.y / STRAIN;
    assert!((g - g_exact).abs() < 1e-3 * g_exact, "G = {g}, expected {g_exact}");
    assert!((s.y_axis.x - s.x_axis.y).abs() < 1e-6 * s.x_axis.y.abs(), "symmetric stress");
}

#[test]
fn hexagonal_lattice_has_the_analytic_elastic_constants() {
    check(1.5, 1.0);
    check(2.5, 1.0);
    check(1.0, 0.5);
}
