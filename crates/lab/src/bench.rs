//! The benchmark scene: a dense random packing of discs between two platens (the top and
//! bottom walls of a box), compressed at a constant platen speed.

use crate::packing::{PackSpec, Packed, pack};
use glam::DVec2;
use rockdem_engine::{EngineError, LinearProps, StepParams, World};

/// Settings of the benchmark scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BenchScene {
    /// Number of discs (radii uniform in [0.4, 0.6] mm).
    pub particles: usize,
    /// Seed of the packing.
    pub seed: u64,
}

impl Default for BenchScene {
    fn default() -> Self {
        BenchScene { particles: 10_000, seed: 1 }
    }
}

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
        let rockdem_engine::Law::Linear(l) = &mut c.law;
        l.friction = CONTACT.friction;
    }
    let v = 0.5 * STRAIN_RATE * rect.size().y;
    world.walls[0].velocity = DVec2::new(0.0, v);
    world.walls[2].velocity = DVec2::new(0.0, -v);
    world.invalidate();
    Ok(world)
}
