//! Genesis: packing targets, bond assignment statistics, a force-free specimen at rest,
//! shapes, and bit-identical specimens for any thread count.

mod common;

use common::synthetic_rock;
use glam::DVec2;
use rockdem_engine::measure::{self, Region};
use rockdem_engine::{Law, LinearProps, ParallelBondProps};
use rockdem_lab::bonding::{ParallelBondSpec, Varying};
use rockdem_lab::genesis::{self, genesis};
use rockdem_lab::material::{Bonding, Material, SizeDistribution};
use rockdem_lab::shape::{Shape, Zone};

const SQUARE: Shape = Shape::Rectangle { width: 0.02, height: 0.02 };

fn with_bonded_fraction(phi: f64) -> Material {
    let mut m = synthetic_rock();
    if let Bonding::FlatJoint(fj) = &mut m.bonding {
        fj.bonded_fraction = phi;
        fj.gapped_fraction = 0.2;
        fj.gap = Varying::fixed(1e-5);
    }
    m
}

#[test]
fn packing_reaches_the_cloud_porosity_and_the_material_pressure() {
    let m = synthetic_rock();
    let v = genesis::pack(&m, SQUARE, 3).unwrap();
    assert!((v.cloud_porosity - m.packing.cloud_porosity).abs() <= 0.005, "{}", v.cloud_porosity);
    let p_m = m.packing.pressure;
    assert!(((v.pressure - p_m) / p_m).abs() <= m.packing.pressure_tolerance, "{}", v.pressure);
    // Independent check of the wall pressure: the averaged stress of a central circle of
    // diameter 0.8 × the vessel (fistPkg's measurement circle) is isotropic P_m within the
    // scatter of a ~500-grain packing.
    let size = v.rect.max - v.rect.min;
    let circle = Region::Circle { centre: DVec2::ZERO, radius: 0.4 * size.x.min(size.y) };
    let s = measure::average_stress(&v.world, circle);
    for (name, sigma) in [("xx", s.x_axis.x), ("yy", s.y_axis.y)] {
        assert!(((-sigma - p_m) / p_m).abs() < 0.15, "sigma_{name} = {sigma}");
    }
    assert!(s.y_axis.x.abs() < 0.1 * p_m, "shear {}", s.y_axis.x);
    // Rescaling after grain scaling restores the material's size range.
    let r = &v.world.particles.radius;
    let (lo, hi) = (m.grains.radius_min, m.grains.radius_max);
    assert!(r.iter().all(|&r| r >= lo * (1.0 - 1e-12) && r <= hi * (1.0 + 1e-12)));
    assert!(measure::unbalanced_ratio(&v.world) <= m.packing.ratio_limit);
}

/// Friction while the grains are scaled jams them looser: the lever on the packed porosity
/// that the cloud porosity and the pressure are not (docs/material-file.md). Frictionless,
/// the default, is fistPkg's grain scaling.
#[test]
fn packing_friction_raises_the_packed_porosity_at_the_same_pressure() {
    let shape = Shape::Rectangle { width: 0.03, height: 0.03 };
    let porosity = |friction: f64| {
        let mut m = synthetic_rock();
        m.packing.friction = friction;
        let v = genesis::pack(&m, shape, 2).unwrap();
        let p_m = m.packing.pressure;
        assert!(((v.pressure - p_m) / p_m).abs() <= m.packing.pressure_tolerance, "{}", v.pressure);
        measure::porosity(&v.world, Region::Rect { min: v.rect.min, max: v.rect.max })
    };
    assert_eq!(synthetic_rock().packing.friction, 0.0);
    let (n0, n1, n3) = (porosity(0.0), porosity(0.1), porosity(0.3));
    assert!(n0 < n1 && n1 < n3, "porosity {n0} {n1} {n3} at friction 0, 0.1, 0.3");
    assert!(n3 - n0 > 0.015, "friction 0.3 loosens the packing by {}", n3 - n0);
}

/// A packing on which grain scaling once stalled at 0.97 MPa for 1 MPa over 85 iterations
/// (a calibration point: linear E* 6.995 GPa, kn/ks 1.771, seed 3): the frictionless grains
/// crept apart each iteration by as much as the stiffness estimate grew them.
#[test]
fn grain_scaling_reaches_the_pressure_where_the_stiffness_estimate_lags() {
    let mut m = synthetic_rock();
    m.linear = LinearProps { emod: 6_994_947_280.658_46, kratio: 1.771_468_771_860_550_6, ..m.linear };
    // The spread as a material file defaults it, to the last bit: packings are chaotic.
    m.grains.distribution =
        SizeDistribution::Normal { sd: 0.25 * (m.grains.radius_max - m.grains.radius_min) };
    let v = genesis::pack(&m, Shape::Rectangle { width: 0.0265, height: 0.0625 }, 3).unwrap();
    let p_m = m.packing.pressure;
    assert!(((v.pressure - p_m) / p_m).abs() <= m.packing.pressure_tolerance, "{}", v.pressure);
    assert!(v.scaling_iterations < 60, "{} iterations", v.scaling_iterations);
}

/// Pearson correlation of two series.
fn correlation(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx).powi(2)).sum();
    let syy: f64 = y.iter().map(|b| (b - my).powi(2)).sum();
    sxy / (sxx * syy).sqrt()
}

#[test]
fn bond_types_honour_the_fractions_without_spatial_bias() {
    let phi = 0.5;
    let s = genesis(&with_bonded_fraction(phi), Shape::Rectangle { width: 0.03, height: 0.03 }, 5).unwrap();
    let n = s.report.bonds.installed as f64;
    assert!(n > 1000.0, "{n}");
    // Binomial tolerance (3σ) on each fraction.
    for (count, p) in [(s.report.bonds.bonded, phi), (s.report.bonds.gapped, 0.2), (s.report.bonds.slit, 0.3)]
    {
        let sd = (p * (1.0 - p) / n).sqrt();
        assert!((count as f64 / n - p).abs() <= 3.0 * sd, "{count} of {n}, expected {p}");
    }
    // Under independence, a correlation of n samples is ≈ N(0, 1/n): 4/√n is a 1-in-15,000
    // threshold. fistPkg's list-order assignment fails the index test.
    let (mut bonded, mut index, mut xs, mut ys) = (vec![], vec![], vec![], vec![]);
    let p = &s.world.particles;
    for (k, c) in s.world.contacts().iter().enumerate() {
        if let Law::FlatJoint(fj) = &c.law {
            bonded.push(f64::from(u8::from(fj.is_bonded())));
            index.push(k as f64);
            let mid = 0.5 * (p.pos[c.i as usize] + p.pos[c.j as usize]);
            xs.push(mid.x);
            ys.push(mid.y);
        }
    }
    let limit = 4.0 / n.sqrt();
    for (name, v) in [("index", &index), ("x", &xs), ("y", &ys)] {
        let r = correlation(&bonded, v);
        assert!(r.abs() < limit, "bonded vs {name}: r = {r:.4}, limit {limit:.4}");
    }
    // Quadrants: chi-square with 3 degrees of freedom below 16.27 (p = 0.001).
    let mut table = [[0.0f64; 2]; 4];
    for ((b, x), y) in bonded.iter().zip(&xs).zip(&ys) {
        table[usize::from(*x > 0.0) + 2 * usize::from(*y > 0.0)][*b as usize] += 1.0;
    }
    let chi2: f64 = table
        .iter()
        .map(|row| {
            let total = row[0] + row[1];
            let expect = [total * (1.0 - phi), total * phi];
            (0..2).map(|k| (row[k] - expect[k]).powi(2) / expect[k]).sum::<f64>()
        })
        .sum();
    assert!(chi2 < 16.27, "chi2 = {chi2}");
}

/// Every bonded contact of a released specimen carries no force: the joints were installed
/// with their notional surfaces at the packed geometry, and the specimen is at rest.
fn assert_force_free_at_rest(m: &Material, shape: Shape) {
    let s = genesis(m, shape, 11).unwrap();
    let w = &s.world;
    assert!(s.report.ratio <= m.packing.ratio_limit, "ratio {}", s.report.ratio);
    assert!(w.walls.is_empty());
    let mut bonds = 0;
    for (c, l) in w.contacts().iter().zip(w.loads()) {
        if c.law.is_bonded() {
            bonds += 1;
            assert!(l.force.length() < 1e-9, "{:?}", l.force);
            assert!(l.moment1.abs() < 1e-12 && l.moment2.abs() < 1e-12);
        }
    }
    assert!(bonds > 100);
    assert!(measure::kinetic_energy(w) < 1e-20, "{}", measure::kinetic_energy(w));
    for sigma in s.report.locked_in_stress {
        assert!(sigma.abs() < 1.0, "locked-in stress {sigma} Pa");
    }
}

#[test]
fn released_flat_jointed_specimen_is_force_free_and_at_rest() {
    assert_force_free_at_rest(&synthetic_rock(), SQUARE);
}

#[test]
fn released_parallel_bonded_specimen_is_force_free_and_at_rest() {
    let mut m = synthetic_rock();
    let props = ParallelBondProps {
        radius_multiplier: 1.0,
        emod: 6.45e9,
        kratio: 2.1,
        tensile_strength: 5e6,
        cohesion: 5e6,
        friction_angle: 0.0,
        moment_factor: 1.0,
    };
    m.bonding = Bonding::ParallelBond(ParallelBondSpec {
        props,
        tensile_strength: Varying::fixed(5e6),
        cohesion: Varying::fixed(5e6),
        installation_gap: 0.04e-3,
    });
    m.linear = LinearProps { friction: 0.5, ..m.linear };
    assert_force_free_at_rest(&m, SQUARE);
}

#[test]
fn shapes_are_carved_and_zoned() {
    let m = synthetic_rock();
    let d = 0.024;
    let disc = genesis(&m, Shape::Disc { diameter: d }, 2).unwrap();
    let p = &disc.world.particles;
    assert!(p.pos.iter().all(|x| x.length() <= 0.5 * d));
    // The carved disc is full: its grains reach the rim all round.
    let rim = p.pos.iter().zip(&p.radius).filter(|(x, r)| x.length() + **r > 0.5 * d - 1e-3).count();
    assert!(rim as f64 > 0.5 * std::f64::consts::PI * d / 1e-3, "{rim} grains at the rim");
    assert!(disc.report.porosity < 0.2, "{}", disc.report.porosity);

    let (w, h, grip) = (0.02, 0.04, 0.004);
    let bar = genesis(&m, Shape::TensionBar { width: w, height: h, grip }, 2).unwrap();
    for (x, z) in bar.world.particles.pos.iter().zip(&bar.zones) {
        assert!(x.x.abs() <= 0.5 * w && x.y.abs() <= 0.5 * h);
        let expect = if x.y <= -0.5 * h + grip {
            Zone::BottomGrip
        } else if x.y >= 0.5 * h - grip {
            Zone::TopGrip
        } else {
            Zone::Body
        };
        assert_eq!(*z, expect);
    }
    let grips = bar.zones.iter().filter(|z| **z != Zone::Body).count() as f64;
    let share = grips / bar.zones.len() as f64;
    assert!((share - 2.0 * grip / h).abs() < 0.05, "grip share {share}");

    let block = genesis(&m, Shape::ShearBlock { width: 0.03, height: 0.015 }, 2).unwrap();
    let lower = block.zones.iter().filter(|z| **z == Zone::Lower).count() as f64;
    assert!((lower / block.zones.len() as f64 - 0.5).abs() < 0.05);
    for (x, z) in block.world.particles.pos.iter().zip(&block.zones) {
        assert_eq!(*z, if x.y < 0.0 { Zone::Lower } else { Zone::Upper });
    }
    // 15 mm across 1 mm grains: coarser than the advised 25.
    assert!(block.report.warnings.iter().any(|w| w.contains("grains across")), "{:?}", block.report.warnings);
}

#[test]
fn same_material_and_seed_give_identical_specimen_bytes_for_1_and_2_threads() {
    let m = with_bonded_fraction(0.7);
    let bytes = |threads| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| genesis(&m, SQUARE, 8).unwrap().to_bytes())
    };
    let (one, two) = (bytes(1), bytes(2));
    assert!(one == two, "specimen bytes differ between 1 and 2 threads");
    let other = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap()
        .install(|| genesis(&m, SQUARE, 9).unwrap().to_bytes());
    assert!(one != other, "another seed must give another specimen");
}

#[test]
fn bad_material_values_are_named() {
    let mut m = synthetic_rock();
    m.grains.radius_max = 0.3e-3;
    let e = genesis(&m, SQUARE, 1).unwrap_err().to_string();
    assert!(e.contains("radius_max"), "{e}");
    let e = genesis(&synthetic_rock(), Shape::TensionBar { width: 0.02, height: 0.04, grip: 0.03 }, 1)
        .unwrap_err()
        .to_string();
    assert!(e.contains("grip"), "{e}");
}
