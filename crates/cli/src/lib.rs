//! The `rockdem` command line as a library: the commands, their arguments and their terminal
//! output, and the task farm that runs many tests. The files they read and write are in
//! [`rockdem_io`], shared with the Python package.

pub mod bench;
pub mod calibrate;
pub mod envelope;
pub mod farm;
pub mod genesis;
pub mod pool;
pub mod progress;
pub mod replot;
pub mod run;
pub mod stdout;
pub mod study;
pub mod sweep;
pub mod thresholds;
