//! `events.csv`: the acoustic-emission events of a run in the AE mode, one row per event,
//! units in the column names, every number at full precision, so that `rockdem plot` reads
//! back exactly what the run drew.

use crate::csv_rows::CsvRows;
use crate::plots::EventMark;
use rockdem_lab::acoustic::monitor::AeEvent;
use rockdem_lab::acoustic::tensor::SourceType;
use std::path::Path;

/// Columns of `events.csv`. The tensor components are `m_<force><arm>` (N·m, for the
/// reporting thickness), `m1_nm ≥ m2_nm` are the eigenvalues of its symmetric part.
pub const EVENT_COLUMNS: [&str; 22] = [
    "id",
    "start_step",
    "end_step",
    "peak_step",
    "start_time_s",
    "end_time_s",
    "x_m",
    "y_m",
    "cracks",
    "cracks_tension",
    "cracks_shear",
    "grains",
    "m_xx_nm",
    "m_xy_nm",
    "m_yx_nm",
    "m_yy_nm",
    "m1_nm",
    "m2_nm",
    "m0_nm",
    "mw",
    "r_ratio_percent",
    "source",
];

/// The events as CSV.
pub fn events_csv(events: &[AeEvent]) -> anyhow::Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(EVENT_COLUMNS)?;
    for e in events {
        let t = &e.tensor;
        let [m1, m2] = t.eigenvalues();
        let numbers = [
            e.start_time,
            e.end_time,
            e.centroid.x,
            e.centroid.y,
            t.xx,
            t.xy,
            t.yx,
            t.yy,
            m1,
            m2,
            e.moment,
            e.magnitude,
            e.r_ratio,
        ]
        .map(|v| v.to_string());
        let counts = [e.id as u64, e.start_step, e.end_step, e.peak_step].map(|v| v.to_string());
        let sizes = [e.cracks, e.tension, e.shear, e.grains].map(|v| v.to_string());
        let row = counts.iter().chain(&numbers[..4]).chain(&sizes).chain(&numbers[4..]);
        w.write_record(row.map(String::as_str).chain([e.source.name()]))?;
    }
    Ok(w.into_inner()?)
}

/// Reads the events of an `events.csv` back for the specimen figure: centroid, magnitude
/// and source type.
pub fn read_event_marks(path: &Path) -> anyhow::Result<Vec<EventMark>> {
    let file = CsvRows::read(path)?;
    let (x, y, mw, source) =
        (file.column("x_m")?, file.column("y_m")?, file.column("mw")?, file.column("source")?);
    let names: Vec<&str> = SourceType::ALL.iter().map(|t| t.name()).collect();
    file.rows()
        .map(|r| {
            let Some(kind) = SourceType::ALL.into_iter().find(|t| t.name() == r.text(source)) else {
                return Err(r.bad(source, &format!("is not one of {}", names.join(", "))));
            };
            Ok(EventMark { centre: [r.number(x)?, r.number(y)?], magnitude: r.number(mw)?, source: kind })
        })
        .collect()
}
