//! The versioned specimen file (`.rds`): a specimen is made once (genesis is slow) and tested
//! many times, so it must survive on disk bit for bit. The layout is described byte by byte
//! in `docs/specimen-file.md`:
//!
//! ```text
//! magic "ROCKDEM-SPECIMEN" (16) | version u32 LE | payload length u64 LE | payload | CRC-32 u32 LE
//! ```
//!
//! The payload is the postcard encoding of the material, shape, zones, genesis report and
//! the full engine state. Reading checks every layer (magic, version, length, checksum,
//! decoding, consistency) and reports the first failure with the file named, without ever
//! panicking on bad input.

use crate::atomic::write_atomic;
use crate::material::Material;
use crate::shape::{Shape, Zone};
use crate::specimen::{GenesisReport, Specimen};
use rockdem_engine::contact::flat_joint::MAX_ELEMENTS;
use rockdem_engine::contact::{Law, ball_ball_key, ball_wall_key};
use rockdem_engine::{World, WorldState};
use std::path::Path;

/// The first bytes of every specimen file, so that a wrong file is recognised at once rather
/// than failing somewhere in the payload.
pub const MAGIC: [u8; 16] = *b"ROCKDEM-SPECIMEN";

/// The format version this build writes and reads. Bump it whenever the payload's meaning or
/// encoding changes (postcard is not self-describing: any added, removed or reordered field
/// in a saved type changes the encoding), so that old files are refused with a clear message
/// instead of being misread.
pub const FORMAT_VERSION: u32 = 2;

/// Magic, version and payload length.
const HEADER_LEN: usize = 16 + 4 + 8;
/// The trailing CRC-32.
const CHECKSUM_LEN: usize = 4;
/// What `from_bytes` reports as the path, having no file.
const MEMORY: &str = "<memory>";

/// Why a specimen file could not be read or written. Every variant names the file, because
/// a campaign touches many specimens and the user must know which one is at fault.
#[derive(Debug, thiserror::Error)]
pub enum SpecimenFileError {
    /// The file system refused: missing directory, permissions, disk full.
    #[error("cannot access the specimen file {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// The file is something else altogether (a material TOML given in place of a specimen,
    /// say).
    #[error("{path} is not a rockdem specimen file (it does not start with ROCKDEM-SPECIMEN)")]
    NotASpecimen {
        /// The file.
        path: String,
    },
    /// The file was written by another version of the format, whose payload this build
    /// cannot interpret.
    #[error(
        "{path} is in rockdem specimen format version {found}, but this build reads format \
         version {supported} only"
    )]
    UnsupportedVersion {
        /// The file.
        path: String,
        /// Version in the file.
        found: u32,
        /// Version this build reads.
        supported: u32,
    },
    /// The file ends early, typically an interrupted copy or download.
    #[error("{path} is truncated: expected at least {expected_len} bytes, found {actual_len}")]
    Truncated {
        /// The file.
        path: String,
        /// Bytes the header announces (or, if the header itself is cut, the shortest
        /// possible specimen file).
        expected_len: u64,
        /// Bytes present.
        actual_len: u64,
    },
    /// The file is complete but its content is damaged or contradicts itself.
    #[error("{path} is corrupt: {detail}")]
    Corrupt {
        /// The file.
        path: String,
        /// What is wrong.
        detail: String,
    },
}

/// What the payload holds, for reading.
#[derive(serde::Deserialize)]
struct Payload {
    material: Material,
    shape: Shape,
    zones: Vec<Zone>,
    report: GenesisReport,
    state: WorldState,
}

/// The same fields as [`Payload`], in the same order, borrowed for writing (postcard encodes
/// `&T` as `T` and `&[T]` as `Vec<T>`).
#[derive(serde::Serialize)]
struct PayloadRef<'a> {
    material: &'a Material,
    shape: &'a Shape,
    zones: &'a [Zone],
    report: &'a GenesisReport,
    state: WorldState,
}

impl Specimen {
    /// The file image of the specimen. Deterministic (no timestamps, no hash-map order), so
    /// the same specimen always gives the same bytes and files can be compared or hashed.
    pub fn to_bytes(&self) -> Vec<u8> {
        let payload = PayloadRef {
            material: &self.material,
            shape: &self.shape,
            zones: &self.zones,
            report: &self.report,
            state: self.world.state(),
        };
        // Encoding into a Vec fails only for types postcard cannot represent (maps or
        // sequences of unknown length), and the saved types have none.
        let payload = postcard::to_stdvec(&payload).expect("the specimen types are postcard-encodable");
        let mut bytes = Vec::with_capacity(HEADER_LEN + payload.len() + CHECKSUM_LEN);
        bytes.extend_from_slice(&MAGIC);
        bytes.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        bytes.extend_from_slice(&(payload.len() as u64).to_le_bytes());
        bytes.extend_from_slice(&payload);
        bytes.extend_from_slice(&crc32fast::hash(&payload).to_le_bytes());
        bytes
    }

    /// Rebuilds a specimen from a file image, checking it fully; errors name the path
    /// `<memory>`. Never panics, whatever the bytes.
    pub fn from_bytes(bytes: &[u8]) -> Result<Specimen, SpecimenFileError> {
        decode(bytes, MEMORY)
    }

    /// Writes the specimen atomically: an interrupted write leaves the previous file (or
    /// none), never a truncated one.
    pub fn write(&self, path: &Path) -> Result<(), SpecimenFileError> {
        write_atomic(path, &self.to_bytes())
            .map_err(|source| SpecimenFileError::Io { path: path.display().to_string(), source })
    }

    /// Reads and checks a specimen file; errors name `path`.
    pub fn read(path: &Path) -> Result<Specimen, SpecimenFileError> {
        let name = path.display().to_string();
        let bytes =
            std::fs::read(path).map_err(|source| SpecimenFileError::Io { path: name.clone(), source })?;
        decode(&bytes, &name)
    }
}

/// Reads a little-endian field at `at`; the caller has checked the length.
fn field<const N: usize>(bytes: &[u8], at: usize) -> [u8; N] {
    let mut out = [0; N];
    out.copy_from_slice(&bytes[at..at + N]);
    out
}

/// Checks the layers in file order, so that the error is the most basic thing wrong.
fn decode(bytes: &[u8], path: &str) -> Result<Specimen, SpecimenFileError> {
    let name = || path.to_string();
    let actual_len = bytes.len() as u64;
    let truncated =
        |expected_len: u64| SpecimenFileError::Truncated { path: name(), expected_len, actual_len };
    let corrupt = |detail: String| SpecimenFileError::Corrupt { path: name(), detail };
    let shortest = (HEADER_LEN + CHECKSUM_LEN) as u64;

    // Magic: a file cut inside it is still recognisably ours.
    if bytes.len() < MAGIC.len() {
        return Err(if MAGIC.starts_with(bytes) { truncated(shortest) } else { not_a_specimen(name()) });
    }
    if bytes[..MAGIC.len()] != MAGIC {
        return Err(not_a_specimen(name()));
    }
    // Version, before the length: another version may lay out the rest differently.
    if bytes.len() < 20 {
        return Err(truncated(shortest));
    }
    let found = u32::from_le_bytes(field(bytes, 16));
    if found != FORMAT_VERSION {
        return Err(SpecimenFileError::UnsupportedVersion { path: name(), found, supported: FORMAT_VERSION });
    }
    if bytes.len() < HEADER_LEN {
        return Err(truncated(shortest));
    }
    let payload_len = u64::from_le_bytes(field(bytes, 20));
    let total = payload_len.saturating_add(shortest);
    if actual_len < total {
        return Err(truncated(total));
    }
    if actual_len > total {
        return Err(corrupt(format!(
            "{} bytes follow the checksum (the header announces a payload of {payload_len} bytes)",
            actual_len - total
        )));
    }
    // Now `total == bytes.len()`, so the payload length fits in usize.
    let end = HEADER_LEN + payload_len as usize;
    let payload = &bytes[HEADER_LEN..end];
    let stored = u32::from_le_bytes(field(bytes, end));
    let computed = crc32fast::hash(payload);
    if stored != computed {
        return Err(corrupt(format!(
            "checksum mismatch: the file records CRC-32 {stored:#010x}, the payload has {computed:#010x}"
        )));
    }
    let (p, rest) = postcard::take_from_bytes::<Payload>(payload)
        .map_err(|e| corrupt(format!("the payload does not decode: {e}")))?;
    if !rest.is_empty() {
        return Err(corrupt(format!("{} unused bytes at the end of the payload", rest.len())));
    }
    check_consistency(&p).map_err(corrupt)?;
    Ok(Specimen {
        material: p.material,
        shape: p.shape,
        world: World::from_state(p.state),
        zones: p.zones,
        report: p.report,
    })
}

fn not_a_specimen(path: String) -> SpecimenFileError {
    SpecimenFileError::NotASpecimen { path }
}

/// What the engine relies on without checking: a specimen that passes can be stepped
/// without indexing out of bounds.
fn check_consistency(p: &Payload) -> Result<(), String> {
    let s = &p.state;
    let pa = &s.particles;
    let n = pa.pos.len();
    let lengths = [
        ("vel", pa.vel.len()),
        ("rot", pa.rot.len()),
        ("spin", pa.spin.len()),
        ("radius", pa.radius.len()),
        ("mass", pa.mass.len()),
        ("inertia", pa.inertia.len()),
        ("inertial_mass", pa.inertial_mass.len()),
        ("inertial_inertia", pa.inertial_inertia.len()),
        ("force", pa.force.len()),
        ("moment", pa.moment.len()),
        ("disp", pa.disp.len()),
        ("fixity", pa.fixity.len()),
    ];
    if let Some((name, len)) = lengths.iter().find(|(_, len)| *len != n) {
        return Err(format!("the particle array {name} has {len} entries for {n} particles"));
    }
    if p.zones.len() != n {
        return Err(format!("{} zones for {n} particles", p.zones.len()));
    }
    let walls = s.walls.len();
    for (k, c) in s.contacts.iter().enumerate() {
        let (i, j) = (c.i as usize, c.j as usize);
        let (pieces, what) = if c.is_wall() { (walls, "wall") } else { (n, "disc") };
        if i >= n || j >= pieces {
            return Err(format!(
                "contact {k} joins disc {i} and {what} {j}, but there are {n} discs and {walls} walls"
            ));
        }
        let key = if c.is_wall() { ball_wall_key(c.i, c.j) } else { ball_ball_key(c.i, c.j) };
        if key != c.key || (!c.is_wall() && c.i >= c.j) {
            return Err(format!(
                "contact {k} has key {:#x}, which does not match its pieces {i} and {j}",
                c.key
            ));
        }
        if let Law::FlatJoint(f) = &c.law {
            let e = f.element_count();
            if !(1..=MAX_ELEMENTS).contains(&e) {
                return Err(format!(
                    "contact {k} is a flat joint of {e} elements (1 to {MAX_ELEMENTS} allowed)"
                ));
            }
        }
    }
    if let Some(k) = s.contacts.windows(2).position(|w| w[0].key >= w[1].key) {
        return Err(format!("contacts {k} and {} are not in strictly increasing key order", k + 1));
    }
    Ok(())
}
