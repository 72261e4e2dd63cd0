//! The benchmark scene: a dense random packing of discs between two platens (the top and
//! bottom walls of a box), compressed at a constant platen speed.

use crate::bonding::{self, FlatJointSpec, ParallelBondSpec, Varying};
use crate::packing::{PackSpec, Packed, pack};
use glam::DVec2;
use rockdem_engine::contact::flat_joint::ShearBreak;
use rockdem_engine::{EngineError, FlatJointProps, Law, LinearProps, ParallelBondProps, StepParams, World};

/// Contact law between the discs of the benchmark scene.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum BenchLaw {
    /// Linear springs with friction only.
    #[default]
    Linear,
    /// Flat joints on all touching pairs: N = 2, 98 % bonded, the rest slit.
    FlatJoint,
    /// Parallel bonds on all touching pairs, beside the linear law.
    ParallelBond,
}

/// Settings of the benchmark scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BenchScene {
    /// Number of discs (radii uniform in [0.4, 0.6] mm).
    pub particles: usize,
    /// Seed of the packing and of the bond assignment.
    pub seed: u64,
    /// Law between the discs.
    pub law: BenchLaw,
}

impl Default for BenchScene {
    fn default() -> Self {
        BenchScene { particles: 10_000, seed: 1, law: BenchLaw::Linear }
    }
}

/// The cement of the bonded scenes, a sandstone-like order of magnitude (brief §7.1):
/// modulus, stiffness ratio, tensile strength, cohesion (Pa) and friction angle (rad).
const CEMENT: (f64, f64, f64, f64, f64) = (1.0e9, 1.5, 5.0e6, 20.0e6, 30.0 * std::f64::consts::PI / 180.0);

/// Flat-joint bonding of the scene.
pub const FLAT_JOINT: FlatJointSpec = FlatJointSpec {
    props: FlatJointProps {
        elements: 2,
        radius_multiplier: 1.0,
        emod: CEMENT.0,
        kratio: CEMENT.1,
        tensile_strength: CEMENT.2,
        cohesion: CEMENT.3,
        friction_angle: CEMENT.4,
        friction: 0.5,
        shear_break: ShearBreak::DropToZero,
        strength_cap: f64::INFINITY,
    },
    tensile_strength: Varying::fixed(CEMENT.2),
    cohesion: Varying::fixed(CEMENT.3),
    installation_gap: 0.0,
    bonded_fraction: 0.98,
    gapped_fraction: 0.0,
    gap: Varying::fixed(0.0),
};

/// Parallel-bond bonding of the scene, with the same cement.
pub const PARALLEL_BOND: ParallelBondSpec = ParallelBondSpec {
    props: ParallelBondProps {
        radius_multiplier: 1.0,
        emod: CEMENT.0,
        kratio: CEMENT.1,
        tensile_strength: CEMENT.2,
        cohesion: CEMENT.3,
        friction_angle: CEMENT.4,
        moment_factor: 1.0,
    },
    tensile_strength: Varying::fixed(CEMENT.2),
    cohesion: Varying::fixed(CEMENT.3),
    installation_gap: 0.0,
};

/// Contact properties of the scene: a stiff, frictional granular material.
pub const CONTACT: LinearProps = LinearProps { emod: 1.0e9, kratio: 1.5, friction: 0.5 };

/// Axial strain rate of the platens (1/s); each platen moves at ½·ε̇·H.
pub const STRAIN_RATE: f64 = 0.2;

/// Packs the scene and sets the platens moving; the returned model is ready to step.
pub fn build(scene: BenchScene) -> Result<World, EngineError> {
    let spec = PackSpec {
        count: scene.particles,
        radius: (0.4e-3, 0.6e-3),
        aspect: 2.0,
        porosity: 0.16,
        density: 2650.0,
        contact: CONTACT,
        seed: scene.seed,
    };
    let Packed { mut world, rect, .. } = pack(&spec, StepParams::default(), 20_000)?;
    world.ball_ball = CONTACT;
    for c in world.contacts_mut() {
        if let Law::Linear(l) = &mut c.law {
            l.friction = CONTACT.friction;
        }
    }
    match scene.law {
        BenchLaw::Linear => {}
        BenchLaw::FlatJoint => {
            bonding::install_flat_joints(&mut world, &FLAT_JOINT, scene.seed)?;
        }
        BenchLaw::ParallelBond => {
            bonding::install_parallel_bonds(&mut world, &PARALLEL_BOND, scene.seed)?;
        }
    }
    let v = 0.5 * STRAIN_RATE * rect.size().y;
    world.walls[0].velocity = DVec2::new(0.0, v);
    world.walls[2].velocity = DVec2::new(0.0, -v);
    world.invalidate();
    Ok(world)
}
