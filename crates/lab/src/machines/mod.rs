//! The virtual testing machines: each file is one laboratory test, driven the way the lab
//! does it (brief §4), on a specimen from genesis. They share the servo, the seating stage,
//! the peak tracking and post-peak stop, the history and crack recording and the
//! quasi-static checks of this module's other files, and the settings checks of
//! `crate::check`.

pub mod analysis;
pub mod brazilian;
pub mod compression;
mod damping_frame;
pub mod direct_shear;
pub mod direct_tension;
mod extent;
pub mod interrupt;
mod loading;
pub mod membrane;
pub mod outcome;
mod peak;
pub mod quasi_static;
pub mod record;
mod seating;
pub mod servo;
pub mod split_origin;
