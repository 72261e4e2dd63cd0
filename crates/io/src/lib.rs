//! rockdem's files: the material, test, calibration, study and sweep files with units and
//! their error reports, the material writer, the CSV tables, and every output a test writes
//! (summary, history, cracks, figures, VTK, reports). The command line and the Python package
//! both read and write through this crate, so there is one reader of each format.

pub mod calibration_file;
pub mod calibration_report;
pub mod csv_rows;
pub mod envelope;
pub mod events_csv;
pub mod figures;
pub mod format;
pub mod machine;
pub mod material_file;
pub mod material_writer;
pub mod outputs;
pub mod plots;
pub mod replot;
pub mod report;
pub mod shape;
pub mod study_file;
pub mod study_plan;
pub mod study_report;
pub mod study_tables;
pub mod sweep_file;
pub mod sweep_plan;
pub mod sweep_report;
pub mod sweep_tables;
pub mod table;
pub mod test_file;
pub mod test_run;
pub mod thresholds;
pub mod toml_errors;
pub mod units;
pub mod vtk;
