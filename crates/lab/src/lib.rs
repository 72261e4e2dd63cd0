//! Virtual rock laboratory built on the engine.
