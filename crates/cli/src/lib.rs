//! The `rockdem` command line as a library, so that its file formats and argument parsers
//! can be tested (and reused by other front ends) without running the binary.

pub mod bench;
pub mod calibrate;
pub mod calibration_file;
pub mod calibration_report;
pub mod csv_rows;
pub mod envelope;
pub mod events_csv;
pub mod farm;
pub mod figures;
pub mod genesis;
pub mod material_file;
pub mod material_writer;
pub mod outputs;
pub mod plots;
pub mod pool;
pub mod progress;
pub mod replot;
pub mod report;
pub mod run;
pub mod stdout;
pub mod study;
pub mod study_file;
pub mod study_report;
pub mod study_tables;
pub mod sweep;
pub mod sweep_file;
pub mod sweep_report;
pub mod sweep_tables;
pub mod table;
pub mod test_file;
pub mod thresholds;
pub mod toml_errors;
pub mod units;
pub mod vtk;
