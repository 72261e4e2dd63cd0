//! rockdem-lab: the virtual rock laboratory on top of the engine — materials, genesis,
//! specimens and their files, the testing machines, acoustic emission, packings and the
//! benchmark scene.

pub mod acoustic;
pub mod atomic;
pub mod bench;
pub mod bonding;
pub mod calibration;
mod check;
pub mod genesis;
pub mod json_lines;
pub mod machines;
pub mod material;
pub mod memory;
pub mod packing;
pub mod shape;
pub mod specimen;
pub mod specimen_file;
