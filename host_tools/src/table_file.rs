//! The table as the host tools hold it, and its file `table.bin`.
//!
//! [`HostTable`] is the std-side view of a finished sweep (axes, per-cell statistics,
//! parameters, evaluator description). [`encode`] and [`decode`] are the only place that
//! knows the byte layout of `table.bin`.
//!
//! **Interim layout.** hop-core's table format (`hop_core::table`, DESIGN §4) is being
//! written on another branch. Until it lands, `table.bin` uses this interim layout, which
//! has the same parts (magic, version, CRC-32 over a postcard payload):
//!
//! | bytes | content |
//! |---|---|
//! | 0..8 | magic `HOPDEMTI` ("hopdem table, interim") |
//! | 8..10 | format version, u16 LE ([`INTERIM_VERSION`]) |
//! | 10..14 | payload length, u32 LE |
//! | 14..18 | CRC-32/ISO-HDLC of the payload, u32 LE |
//! | 18.. | postcard payload ([`HostTable`] with the evaluator description as JSON text) |
//!
//! Switching to hop-core's format replaces the bodies of `encode` and `decode` only.

use crate::sweep::aggregate::CellStats;
use crate::sweep::params::SweepParams;
use serde::{Deserialize, Serialize};

/// Magic bytes of the interim layout.
pub const INTERIM_MAGIC: &[u8; 8] = b"HOPDEMTI";
/// Version of the interim layout.
pub const INTERIM_VERSION: u16 = 1;
const HEADER_LEN: usize = 18;
const CRC: crc::Crc<u32> = crc::Crc::<u32>::new(&crc::CRC_32_ISO_HDLC);

/// A finished table: one [`CellStats`] per cell, in table order (ω slowest, then μ, μ_r,
/// g fastest).
#[derive(Clone, Debug, PartialEq)]
pub struct HostTable {
    /// Hash of the parameters and evaluator that produced it.
    pub params_hash: String,
    /// The sweep's parameters (axes, seeds, bed).
    pub params: SweepParams,
    /// The evaluator's description (engine version, scenario).
    pub evaluator: serde_json::Value,
    /// The cells.
    pub cells: Vec<CellStats>,
}

impl HostTable {
    /// Axis lengths `[ω, μ, μ_r, g]`.
    pub fn dims(&self) -> [usize; 4] {
        self.params.axes().map(|a| a.len())
    }

    /// Linear index of a cell from its axis indices.
    pub fn linear(&self, [i, j, k, l]: [usize; 4]) -> usize {
        let [_, nm, nr, ng] = self.dims();
        ((i * nm + j) * nr + k) * ng + l
    }

    /// The cell at axis indices `[ω, μ, μ_r, g]`.
    pub fn cell(&self, idx: [usize; 4]) -> &CellStats {
        &self.cells[self.linear(idx)]
    }

    /// Number of valid cells.
    pub fn valid_cells(&self) -> usize {
        self.cells.iter().filter(|c| c.is_valid()).count()
    }

    /// Engine name and version from the evaluator description, if it gives them.
    pub fn engine(&self) -> String {
        let get = |k: &str| {
            self.evaluator
                .get(k)
                .and_then(|v| v.as_str())
                .map(str::to_string)
        };
        match (get("engine"), get("engine_version")) {
            (Some(e), Some(v)) => format!("{e} {v}"),
            (Some(e), None) => e,
            _ => "unknown engine".to_string(),
        }
    }
}

/// Why a `table.bin` was rejected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TableFileError {
    /// Shorter than its header or its stated payload.
    #[error("truncated table: {got} bytes, expected {need}")]
    Truncated {
        /// Bytes present.
        got: usize,
        /// Bytes needed.
        need: usize,
    },
    /// Not a hopdem table.
    #[error("not a hopdem table (bad magic bytes)")]
    BadMagic,
    /// A format version this build does not read.
    #[error("unsupported table format version {found} (this build reads {supported})")]
    WrongVersion {
        /// Version in the file.
        found: u16,
        /// Version this build reads.
        supported: u16,
    },
    /// Payload damaged.
    #[error("CRC mismatch: stored {stored:08x}, computed {computed:08x} (the table is corrupted)")]
    Crc {
        /// CRC in the header.
        stored: u32,
        /// CRC of the payload as read.
        computed: u32,
    },
    /// Extra bytes after the payload.
    #[error("{0} trailing bytes after the payload")]
    Trailing(usize),
    /// The CRC matched but the payload does not decode or is inconsistent.
    #[error("malformed payload: {0}")]
    Malformed(String),
}

#[derive(Serialize, Deserialize)]
struct Wire {
    params_hash: String,
    params_json: String,
    evaluator_json: String,
    cells: Vec<CellStats>,
}

/// Serializes a table into the bytes of `table.bin`. Deterministic: the same table gives
/// the same bytes.
pub fn encode(table: &HostTable) -> anyhow::Result<Vec<u8>> {
    let wire = Wire {
        params_hash: table.params_hash.clone(),
        params_json: serde_json::to_string(&table.params)?,
        evaluator_json: serde_json::to_string(&table.evaluator)?,
        cells: table.cells.clone(),
    };
    let payload = postcard::to_stdvec(&wire)?;
    let mut out = Vec::with_capacity(HEADER_LEN + payload.len());
    out.extend_from_slice(INTERIM_MAGIC);
    out.extend_from_slice(&INTERIM_VERSION.to_le_bytes());
    out.extend_from_slice(&u32::try_from(payload.len())?.to_le_bytes());
    out.extend_from_slice(&CRC.checksum(&payload).to_le_bytes());
    out.extend_from_slice(&payload);
    Ok(out)
}

/// What [`decode`] found besides the table.
#[derive(Clone, Debug, PartialEq)]
pub struct FileInfo {
    /// Layout name and version, for `inspect`.
    pub format: String,
    /// Total size, bytes.
    pub size: usize,
    /// Payload CRC-32 (verified).
    pub crc: u32,
}

/// Parses and verifies the bytes of `table.bin`.
pub fn decode(bytes: &[u8]) -> Result<(HostTable, FileInfo), TableFileError> {
    if bytes.len() < INTERIM_MAGIC.len() {
        return Err(TableFileError::Truncated {
            got: bytes.len(),
            need: HEADER_LEN,
        });
    }
    if &bytes[..8] != INTERIM_MAGIC {
        return Err(TableFileError::BadMagic);
    }
    if bytes.len() < HEADER_LEN {
        return Err(TableFileError::Truncated {
            got: bytes.len(),
            need: HEADER_LEN,
        });
    }
    let u16_at = |i: usize| u16::from_le_bytes([bytes[i], bytes[i + 1]]);
    let u32_at =
        |i: usize| u32::from_le_bytes([bytes[i], bytes[i + 1], bytes[i + 2], bytes[i + 3]]);
    let version = u16_at(8);
    if version != INTERIM_VERSION {
        return Err(TableFileError::WrongVersion {
            found: version,
            supported: INTERIM_VERSION,
        });
    }
    let len = u32_at(10) as usize;
    let stored = u32_at(14);
    let need = HEADER_LEN + len;
    if bytes.len() < need {
        return Err(TableFileError::Truncated {
            got: bytes.len(),
            need,
        });
    }
    let payload = &bytes[HEADER_LEN..need];
    let computed = CRC.checksum(payload);
    if computed != stored {
        return Err(TableFileError::Crc { stored, computed });
    }
    if bytes.len() > need {
        return Err(TableFileError::Trailing(bytes.len() - need));
    }
    let bad = |e: &dyn std::fmt::Display| TableFileError::Malformed(e.to_string());
    let wire: Wire = postcard::from_bytes(payload).map_err(|e| bad(&e))?;
    let params: SweepParams = serde_json::from_str(&wire.params_json).map_err(|e| bad(&e))?;
    params.validate().map_err(|e| bad(&e))?;
    let evaluator = serde_json::from_str(&wire.evaluator_json).map_err(|e| bad(&e))?;
    let table = HostTable {
        params_hash: wire.params_hash,
        params,
        evaluator,
        cells: wire.cells,
    };
    let expected: usize = table.dims().iter().product();
    if table.cells.len() != expected {
        return Err(TableFileError::Malformed(format!(
            "{} cells for axes of {expected}",
            table.cells.len()
        )));
    }
    Ok((
        table,
        FileInfo {
            format: format!("hopdem interim table v{INTERIM_VERSION}"),
            size: bytes.len(),
            crc: computed,
        },
    ))
}

/// Reads and decodes a table file; the error is one line naming the file and the reason.
pub fn read_table(path: &std::path::Path) -> anyhow::Result<(HostTable, FileInfo)> {
    let bytes = std::fs::read(path)
        .map_err(|e| anyhow::anyhow!("cannot read table {}: {e}", path.display()))?;
    decode(&bytes).map_err(|e| anyhow::anyhow!("bad table {}: {e}", path.display()))
}
