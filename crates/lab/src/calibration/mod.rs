//! Automated calibration of micro-parameters against laboratory targets (docs/calibration.md):
//! the parameters and their material-file keys, the targets, the virtual tests of an
//! evaluation, the journal, and the driver.

pub mod design;
pub mod driver;
pub mod journal;
pub mod kriging;
pub mod parameter;
pub mod target;
pub mod virtual_lab;
