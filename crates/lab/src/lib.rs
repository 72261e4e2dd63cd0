//! rockdem-lab: the virtual rock laboratory on top of the engine — packings, specimens and
//! the benchmark scene.

pub mod bench;
pub mod bonding;
pub mod packing;
