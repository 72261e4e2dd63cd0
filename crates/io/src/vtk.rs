//! VTK XML output (ParaView): discs, bonds, cracks and walls of a [`World`] as ASCII
//! `.vtu`/`.vtp` files, and a `.pvd` collection tying snapshots to their times.
//!
//! A small hand-written writer: every data array is `format="ascii"`, floats are written
//! with `{:e}` (the shortest form that reads back exactly, in exponent form, so 1e-300 is
//! six characters and not three hundred), and the model's plane is z = 0.

use anyhow::Context;
use rockdem_engine::contact::flat_joint::BreakMode;
use rockdem_engine::{BondBreakEvent, World};
use rockdem_lab::atomic::write_atomic;
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// VTK cell type of a single vertex.
const VTK_VERTEX: u8 = 1;

/// A value of an ASCII data array, in the form VTK's readers parse.
trait Ascii {
    fn write(&self, out: &mut String);
}

impl Ascii for f64 {
    fn write(&self, out: &mut String) {
        let _ = write!(out, "{self:e}");
    }
}

macro_rules! ascii_int {
    ($($t:ty),*) => {$(
        impl Ascii for $t {
            fn write(&self, out: &mut String) {
                let _ = write!(out, "{self}");
            }
        }
    )*};
}
ascii_int!(u8, i64, usize);

/// Appends a `DataArray` of `comps` components holding `values`.
fn data_array<T: Ascii>(out: &mut String, ty: &str, name: &str, comps: usize, values: &[T]) {
    let _ = write!(out, "<DataArray type=\"{ty}\" Name=\"{name}\"");
    if comps != 1 {
        let _ = write!(out, " NumberOfComponents=\"{comps}\"");
    }
    out.push_str(" format=\"ascii\">\n");
    for (k, v) in values.iter().enumerate() {
        if k > 0 {
            out.push(if k % comps == 0 { '\n' } else { ' ' });
        }
        v.write(out);
    }
    out.push_str("\n</DataArray>\n");
}

/// Flattens (x, y) pairs into (x, y, 0) triples.
fn xyz(points: impl IntoIterator<Item = [f64; 2]>) -> Vec<f64> {
    points.into_iter().flat_map(|[x, y]| [x, y, 0.0]).collect()
}

fn header(out: &mut String, kind: &str) {
    let _ = writeln!(out, "<?xml version=\"1.0\"?>");
    let _ = writeln!(out, "<VTKFile type=\"{kind}\" version=\"1.0\" byte_order=\"LittleEndian\">");
    let _ = writeln!(out, "<{kind}>");
}

fn footer(out: &mut String, kind: &str) {
    let _ = writeln!(out, "</Piece>\n</{kind}>\n</VTKFile>");
}

/// One named array of a PolyData cell or point data section.
enum Field {
    F64(&'static str, Vec<f64>),
    I64(&'static str, Vec<i64>),
}

/// A PolyData file of straight two-point lines over `points` (x, y, 0 triples), `lines`
/// holding the point index pairs, with one value per line in each of `cell_data`.
fn lines_vtp(points: &[f64], lines: &[[usize; 2]], cell_data: &[Field]) -> String {
    let mut out = String::new();
    header(&mut out, "PolyData");
    let _ = writeln!(
        out,
        "<Piece NumberOfPoints=\"{}\" NumberOfVerts=\"0\" NumberOfLines=\"{}\" NumberOfStrips=\"0\" \
         NumberOfPolys=\"0\">",
        points.len() / 3,
        lines.len()
    );
    out.push_str("<Points>\n");
    data_array(&mut out, "Float64", "Points", 3, points);
    out.push_str("</Points>\n<Lines>\n");
    let conn: Vec<usize> = lines.iter().flatten().copied().collect();
    let offsets: Vec<usize> = (1..=lines.len()).map(|k| 2 * k).collect();
    data_array(&mut out, "Int64", "connectivity", 1, &conn);
    data_array(&mut out, "Int64", "offsets", 1, &offsets);
    out.push_str("</Lines>\n<CellData>\n");
    for f in cell_data {
        match f {
            Field::F64(name, v) => data_array(&mut out, "Float64", name, 1, v),
            Field::I64(name, v) => data_array(&mut out, "Int64", name, 1, v),
        }
    }
    out.push_str("</CellData>\n");
    footer(&mut out, "PolyData");
    out
}

/// The discs as an UnstructuredGrid of vertex cells at their centres, with point data
/// `radius`, `velocity`, `displacement`, `spin`, `rotation` and `contact_count` (contacts
/// with an active law, disc–wall contacts included).
pub fn particles_vtu(w: &World) -> String {
    let p = &w.particles;
    let n = p.len();
    let mut count = vec![0i64; n];
    for c in w.contacts().iter().filter(|c| c.law.is_active()) {
        count[c.i as usize] += 1;
        if !c.is_wall() {
            count[c.j as usize] += 1;
        }
    }
    let mut out = String::new();
    header(&mut out, "UnstructuredGrid");
    let _ = writeln!(out, "<Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{n}\">");
    out.push_str("<Points>\n");
    data_array(&mut out, "Float64", "Points", 3, &xyz(p.pos.iter().map(|v| [v.x, v.y])));
    out.push_str("</Points>\n<Cells>\n");
    let idx: Vec<usize> = (0..n).collect();
    let offsets: Vec<usize> = (1..=n).collect();
    data_array(&mut out, "Int64", "connectivity", 1, &idx);
    data_array(&mut out, "Int64", "offsets", 1, &offsets);
    data_array(&mut out, "UInt8", "types", 1, &vec![VTK_VERTEX; n]);
    out.push_str("</Cells>\n<PointData Scalars=\"radius\" Vectors=\"velocity\">\n");
    data_array(&mut out, "Float64", "radius", 1, &p.radius);
    data_array(&mut out, "Float64", "velocity", 3, &xyz(p.vel.iter().map(|v| [v.x, v.y])));
    data_array(&mut out, "Float64", "displacement", 3, &xyz(p.disp.iter().map(|v| [v.x, v.y])));
    data_array(&mut out, "Float64", "spin", 1, &p.spin);
    data_array(&mut out, "Float64", "rotation", 1, &p.rot);
    data_array(&mut out, "Int64", "contact_count", 1, &count);
    out.push_str("</PointData>\n");
    footer(&mut out, "UnstructuredGrid");
    out
}

/// Disc–disc contacts that are bonded or active, as lines between the disc centres (the
/// points are all disc centres, indexed as the discs). Cell data: `bonded` (0/1),
/// `normal_force` (the load on disc j projected on the unit vector from centre i to centre
/// j: positive in compression, negative in tension) (N) and `force` (its magnitude) (N).
pub fn bonds_vtp(w: &World) -> String {
    let p = &w.particles;
    let (mut lines, mut bonded, mut normal, mut force) = (vec![], vec![], vec![], vec![]);
    for (k, c) in w.contacts().iter().enumerate() {
        if c.is_wall() || !(c.law.is_bonded() || c.law.is_active()) {
            continue;
        }
        let (i, j) = (c.i as usize, c.j as usize);
        let n = (p.pos[j] - p.pos[i]).normalize_or_zero();
        let (f_n, f_abs) = w.loads().get(k).map_or((0.0, 0.0), |l| (l.force.dot(n), l.force.length()));
        lines.push([i, j]);
        bonded.push(i64::from(c.law.is_bonded()));
        normal.push(f_n);
        force.push(f_abs);
    }
    let cell_data =
        [Field::I64("bonded", bonded), Field::F64("normal_force", normal), Field::F64("force", force)];
    lines_vtp(&xyz(p.pos.iter().map(|v| [v.x, v.y])), &lines, &cell_data)
}

/// Cracks as segments of their length centred at their position along t̂ = (−n_y, n_x).
/// Cell data: `mode` (1 tension, 2 shear), `step` and `energy` (J).
pub fn cracks_vtp(events: &[BondBreakEvent]) -> String {
    let mut pts = Vec::with_capacity(2 * events.len());
    for e in events {
        let half = 0.5 * e.length * e.normal.perp();
        let (a, b) = (e.position - half, e.position + half);
        pts.push([a.x, a.y]);
        pts.push([b.x, b.y]);
    }
    let lines: Vec<[usize; 2]> = (0..events.len()).map(|k| [2 * k, 2 * k + 1]).collect();
    let mode = events
        .iter()
        .map(|e| match e.mode {
            BreakMode::Tension => 1,
            BreakMode::Shear => 2,
        })
        .collect();
    let step = events.iter().map(|e| e.step as i64).collect();
    let energy = events.iter().map(|e| e.energy).collect();
    let cell_data = [Field::I64("mode", mode), Field::I64("step", step), Field::F64("energy", energy)];
    lines_vtp(&xyz(pts), &lines, &cell_data)
}

/// The walls as lines from `a` to `b`.
pub fn walls_vtp(w: &World) -> String {
    let pts = xyz(w.walls.iter().flat_map(|wall| [[wall.a.x, wall.a.y], [wall.b.x, wall.b.y]]));
    let lines: Vec<[usize; 2]> = (0..w.walls.len()).map(|k| [2 * k, 2 * k + 1]).collect();
    lines_vtp(&pts, &lines, &[])
}

/// Escapes a string for an XML attribute value.
fn escape_attr(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for ch in s.chars() {
        match ch {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            c => out.push(c),
        }
    }
    out
}

/// A ParaView `.pvd` collection: per time, the files of its parts (`part="0"`, `"1"`, …, in
/// order), relative to the `.pvd`, so that ParaView shows each part as its own time series.
pub fn pvd(entries: &[(f64, Vec<String>)]) -> String {
    let mut out = String::new();
    header(&mut out, "Collection");
    for (t, files) in entries {
        for (part, file) in files.iter().enumerate() {
            let _ = writeln!(
                out,
                "<DataSet timestep=\"{t:e}\" group=\"\" part=\"{part}\" file=\"{}\"/>",
                escape_attr(file)
            );
        }
    }
    out.push_str("</Collection>\n</VTKFile>\n");
    out
}

/// The files of one state, after its stem and `_`.
const PARTS: [&str; 4] = ["particles.vtu", "bonds.vtp", "cracks.vtp", "walls.vtp"];

/// Writes `<stem>_particles.vtu`, `<stem>_bonds.vtp`, `<stem>_cracks.vtp` and
/// `<stem>_walls.vtp` into `dir` (which must exist), each atomically, and returns their
/// paths in that order.
pub fn write_state(
    dir: &Path,
    stem: &str,
    w: &World,
    cracks: &[BondBreakEvent],
) -> anyhow::Result<Vec<PathBuf>> {
    let texts = [particles_vtu(w), bonds_vtp(w), cracks_vtp(cracks), walls_vtp(w)];
    let mut paths = Vec::with_capacity(PARTS.len());
    for (part, text) in PARTS.iter().zip(texts) {
        let path = dir.join(format!("{stem}_{part}"));
        write_atomic(&path, text.as_bytes()).with_context(|| format!("writing {}", path.display()))?;
        paths.push(path);
    }
    Ok(paths)
}

/// The folder of the snapshots, inside the series' folder.
const SERIES_FOLDER: &str = "vtk";

/// The collection of a time series, next to its folder.
const SERIES_PVD: &str = "series.pvd";

/// The start of a snapshot's stem, before its zero-padded step.
const SNAPSHOT_PREFIX: &str = "step-";

/// A time series of snapshots for ParaView, written as the test runs: the state of every
/// `every`-th record (the first one included) into `<dir>/vtk/step-<NNNNNNNN>_*`, and after
/// each snapshot `<dir>/series.pvd` rewritten atomically, so that a run that is killed
/// still leaves a series ParaView opens.
#[derive(Debug)]
pub struct Series {
    dir: PathBuf,
    every: u64,
    /// Records seen so far.
    records: u64,
    /// Time and part files of each snapshot, relative to `dir`.
    entries: Vec<(f64, Vec<String>)>,
}

impl Series {
    /// A series into `dir` (created at the first snapshot), one snapshot every `every` >= 1
    /// records.
    pub fn new(dir: &Path, every: u64) -> Self {
        Series { dir: dir.to_path_buf(), every, records: 0, entries: Vec::new() }
    }

    /// Counts one record of the model `w` with the cracks so far, and writes a snapshot if
    /// it is due. The first snapshot removes the snapshots an earlier run left in the
    /// folder, which the new `series.pvd` would not list.
    pub fn record(&mut self, w: &World, cracks: &[BondBreakEvent]) -> anyhow::Result<()> {
        let due = self.records.is_multiple_of(self.every);
        self.records += 1;
        if !due {
            return Ok(());
        }
        let folder = self.dir.join(SERIES_FOLDER);
        if self.entries.is_empty() {
            std::fs::create_dir_all(&folder).with_context(|| format!("creating {}", folder.display()))?;
            remove_snapshots(&folder)?;
        }
        let paths = write_state(&folder, &format!("{SNAPSHOT_PREFIX}{:08}", w.step), w, cracks)?;
        let files = paths
            .iter()
            .map(|p| format!("{SERIES_FOLDER}/{}", p.file_name().expect("a file name").to_string_lossy()))
            .collect();
        self.entries.push((w.time, files));
        let path = self.dir.join(SERIES_PVD);
        write_atomic(&path, pvd(&self.entries).as_bytes())
            .with_context(|| format!("writing {}", path.display()))
    }
}

/// Removes the snapshot files (`step-*_particles.vtu`, …) in `folder`, and nothing else.
fn remove_snapshots(folder: &Path) -> anyhow::Result<()> {
    let entries = std::fs::read_dir(folder).with_context(|| format!("reading {}", folder.display()))?;
    for entry in entries {
        let path = entry.with_context(|| format!("reading {}", folder.display()))?.path();
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let snapshot = name.strip_prefix(SNAPSHOT_PREFIX).is_some_and(|rest| {
            PARTS.iter().any(|p| rest.strip_suffix(p).is_some_and(|step| step.ends_with('_')))
        });
        if snapshot && path.is_file() {
            std::fs::remove_file(&path).with_context(|| format!("removing {}", path.display()))?;
        }
    }
    Ok(())
}
