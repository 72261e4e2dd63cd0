//! rockdem-engine: the 2D discrete-element kernel of rockdem.
//!
//! Discs (structure-of-arrays), straight walls, a cell-grid broad phase with a Verlet skin,
//! persistent contacts sorted by pair key, contact laws dispatched by `enum`, explicit
//! central-difference integration with local damping, and measurements. No files, no CLI,
//! no printing: the lab crate drives it.
//!
//! Results are bit-identical for any thread count: contact forces go into per-contact slots
//! and each disc sums its own contacts in a fixed order; global sums use fixed chunks.

mod cache;
pub mod contact;
pub mod domain;
pub mod error;
pub mod events;
mod integrate;
pub mod measure;
pub mod params;
pub mod particles;
mod split;
pub mod timestep;
pub mod walls;
pub mod world;

pub use contact::{
    Bonded, Contact, FlatJoint, FlatJointProps, Law, Linear, LinearProps, ParallelBond, ParallelBondProps,
};
pub use domain::{Domain, Escape};
pub use error::EngineError;
pub use events::{BondBreakEvent, BondKind};
pub use params::{StepParams, Timestep};
pub use particles::{DampingFrame, Fixity, FlowEnd, Particles};
pub use walls::Wall;
pub use world::{World, WorldState};
