//! The synthetic-rock material of examples/materials/synthetic-rock.toml, built in code.

use rockdem_engine::contact::flat_joint::ShearBreak;
use rockdem_engine::{FlatJointProps, LinearProps};
use rockdem_lab::bonding::{FlatJointSpec, Varying};
use rockdem_lab::material::{Bonding, DensityKind, Grains, Material, Packing, SizeDistribution};

/// The published starting flat-joint parameters of the synthetic rock.
pub fn synthetic_rock() -> Material {
    let linear = LinearProps { emod: 6.45e9, kratio: 2.1, friction: 0.46 };
    let props = FlatJointProps {
        elements: 2,
        radius_multiplier: 1.0,
        emod: 6.45e9,
        kratio: 2.1,
        tensile_strength: 3.6e6,
        cohesion: 7.15e6,
        friction_angle: 49.5f64.to_radians(),
        friction: 0.46,
        shear_break: ShearBreak::DropToZero,
        strength_cap: f64::INFINITY,
    };
    Material {
        name: "synthetic rock".into(),
        grains: Grains {
            radius_min: 0.4e-3,
            radius_max: 0.6e-3,
            distribution: SizeDistribution::Normal { sd: 0.05e-3 },
            density: 1147.3,
            density_kind: DensityKind::Bulk,
        },
        packing: Packing {
            cloud_porosity: 0.08,
            pressure: 1e6,
            pressure_tolerance: 1e-2,
            ratio_limit: 8e-3,
            max_steps: 2_000_000,
            calm_overlap: 0.25,
            friction: 0.0,
            wall_emod: 6.45e9,
        },
        bonding: Bonding::FlatJoint(FlatJointSpec {
            props,
            tensile_strength: Varying::fixed(3.6e6),
            cohesion: Varying::fixed(7.15e6),
            installation_gap: 0.04e-3,
            bonded_fraction: 0.98,
            gapped_fraction: 0.0,
            gap: Varying::fixed(0.0),
        }),
        linear,
        wall: LinearProps { kratio: 1.0, friction: 0.0, ..linear },
        local_damping: 0.7,
        thickness: 1.0,
    }
}
