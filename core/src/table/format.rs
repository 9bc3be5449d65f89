//! The byte format: framing, header and CRC (see the [`crate::table`] module doc).

use super::axes::{Axes, AxesWire};
use super::error::{Part, TableError, len_u32};
use super::provenance::Provenance;
use serde::{Deserialize, Serialize};

/// First four bytes of every encoded table.
pub const MAGIC: [u8; 4] = *b"HOPT";

/// Format version this build writes and reads.
pub const FORMAT_VERSION: u16 = 1;

/// Bytes before the body: magic (4), version (2), body length (4).
pub const PREFIX_LEN: usize = 10;

/// Bytes of the CRC trailer.
pub const CRC_LEN: usize = 4;

/// The CRC: CRC-32/ISO-HDLC (the zlib / Ethernet CRC-32: poly 0x04C11DB7 reflected,
/// init and xorout 0xFFFFFFFF; check value 0xCBF43926 for `b"123456789"`).
pub const CRC: crc::Crc<u32> = crc::Crc::<u32>::new(&crc::CRC_32_ISO_HDLC);

/// Postcard length of a value, computed without writing it.
pub(crate) fn postcard_len<T: Serialize + ?Sized>(v: &T) -> Result<usize, postcard::Error> {
    postcard::serialize_with_flavor(v, postcard::ser_flavors::Size::default())
}

/// The header as written: borrows the table's parts.
#[derive(Serialize)]
pub(crate) struct HeaderRef<'a> {
    pub(crate) axes: &'a Axes,
    pub(crate) provenance: &'a Provenance,
    pub(crate) cell_count: u32,
}

/// The header as read, before validation.
#[derive(Deserialize)]
struct HeaderWire {
    axes: AxesWire,
    provenance: Provenance,
    cell_count: u32,
}

/// The decoded and validated header of an encoded table, with its CRC status.
///
/// Produced by [`TableHeader::decode`] (also [`crate::table::Table::decode_header`]),
/// which checks the framing, the version and the header but, unlike
/// [`crate::table::Table::decode`], does not refuse a CRC mismatch: it reports both CRCs
/// so that an inspection tool can show them.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct TableHeader {
    /// Format version found (equal to [`FORMAT_VERSION`]).
    pub format_version: u16,
    /// Validated axes.
    pub axes: Axes,
    /// Scenario provenance.
    pub provenance: Provenance,
    /// Number of cells (equal to `axes.cell_count()`).
    pub cell_count: u32,
    /// Total encoded length in bytes, CRC included.
    pub encoded_len: usize,
    /// CRC stored in the trailer.
    pub crc_stored: u32,
    /// CRC computed over the bytes.
    pub crc_computed: u32,
}

impl TableHeader {
    /// True if the stored CRC matches the bytes.
    pub fn crc_ok(&self) -> bool {
        self.crc_stored == self.crc_computed
    }

    /// Decodes the header of an encoded table (stage 1 of the decode).
    ///
    /// # Errors
    /// [`TableError::BadMagic`], [`TableError::Version`], [`TableError::Truncated`],
    /// [`TableError::TrailingBytes`]; a header that does not parse or validate gives
    /// [`TableError::Crc`] if the CRC also fails (the header error is then a symptom of
    /// corruption), otherwise [`TableError::Malformed`], [`TableError::BadAxes`] or
    /// [`TableError::CellCount`].
    pub fn decode(bytes: &[u8]) -> Result<TableHeader, TableError> {
        parse(bytes).map(|(h, _)| h)
    }
}

fn le_u16(b: &[u8], at: usize) -> Option<u16> {
    let s = b.get(at..at + 2)?;
    Some(u16::from_le_bytes(s.try_into().ok()?))
}

fn le_u32(b: &[u8], at: usize) -> Option<u32> {
    let s = b.get(at..at + 4)?;
    Some(u32::from_le_bytes(s.try_into().ok()?))
}

fn truncated(needed: usize, bytes: &[u8]) -> TableError {
    TableError::Truncated {
        needed: len_u32(needed),
        available: len_u32(bytes.len()),
    }
}

/// Checks the framing and decodes the header; returns it with the cell bytes.
pub(crate) fn parse(bytes: &[u8]) -> Result<(TableHeader, &[u8]), TableError> {
    let magic = bytes.get(..4).ok_or_else(|| truncated(PREFIX_LEN, bytes))?;
    if magic != MAGIC {
        return Err(TableError::BadMagic);
    }
    let version = le_u16(bytes, 4).ok_or_else(|| truncated(PREFIX_LEN, bytes))?;
    if version != FORMAT_VERSION {
        return Err(TableError::Version {
            found: version,
            supported: FORMAT_VERSION,
        });
    }
    let body_len = le_u32(bytes, 6).ok_or_else(|| truncated(PREFIX_LEN, bytes))?;
    let body_end = usize::try_from(body_len)
        .ok()
        .and_then(|l| l.checked_add(PREFIX_LEN))
        .ok_or(TableError::Truncated {
            needed: u32::MAX,
            available: len_u32(bytes.len()),
        })?;
    let total = body_end.checked_add(CRC_LEN).ok_or(TableError::Truncated {
        needed: u32::MAX,
        available: len_u32(bytes.len()),
    })?;
    if bytes.len() < total {
        return Err(truncated(total, bytes));
    }
    if bytes.len() > total {
        return Err(TableError::TrailingBytes {
            extra: len_u32(bytes.len() - total),
        });
    }
    let covered = bytes
        .get(4..body_end)
        .ok_or_else(|| truncated(total, bytes))?;
    let body = bytes
        .get(PREFIX_LEN..body_end)
        .ok_or_else(|| truncated(total, bytes))?;
    let crc_stored = le_u32(bytes, body_end).ok_or_else(|| truncated(total, bytes))?;
    let crc_computed = CRC.checksum(covered);

    let header = parse_header(body);
    match header {
        Ok((axes, provenance, cell_count, cells)) => Ok((
            TableHeader {
                format_version: version,
                axes,
                provenance,
                cell_count,
                encoded_len: total,
                crc_stored,
                crc_computed,
            },
            cells,
        )),
        Err(_) if crc_stored != crc_computed => Err(TableError::Crc {
            stored: crc_stored,
            computed: crc_computed,
        }),
        Err(e) => Err(e),
    }
}

type ParsedHeader<'a> = (Axes, Provenance, u32, &'a [u8]);

fn parse_header(body: &[u8]) -> Result<ParsedHeader<'_>, TableError> {
    let (wire, cells) = postcard::take_from_bytes::<HeaderWire>(body)
        .map_err(|_| TableError::Malformed(Part::Header))?;
    let axes = wire.axes.validate()?;
    let expected = len_u32(axes.cell_count());
    if wire.cell_count != expected {
        return Err(TableError::CellCount {
            found: wire.cell_count,
            expected,
        });
    }
    // Postcard accepts overlong varints; refuse them so that bytes ↔ table is one to one.
    let canonical = postcard_len(&HeaderRef {
        axes: &axes,
        provenance: &wire.provenance,
        cell_count: wire.cell_count,
    })
    .map_err(|_| TableError::Malformed(Part::Header))?;
    if canonical != body.len() - cells.len() {
        return Err(TableError::Malformed(Part::Header));
    }
    Ok((axes, wire.provenance, wire.cell_count, cells))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crc_is_the_standard_crc32() {
        assert_eq!(CRC.checksum(b"123456789"), 0xCBF4_3926);
    }

    #[test]
    fn short_inputs_are_truncated_or_bad_magic() {
        assert_eq!(
            TableHeader::decode(b""),
            Err(TableError::Truncated {
                needed: 10,
                available: 0
            })
        );
        assert_eq!(
            TableHeader::decode(b"HOPX\x01\x00"),
            Err(TableError::BadMagic)
        );
        assert_eq!(
            TableHeader::decode(b"HOPT\x02\x00\0\0\0\0"),
            Err(TableError::Version {
                found: 2,
                supported: 1
            })
        );
        assert_eq!(
            TableHeader::decode(b"HOPT\x01\x00\xff\xff\xff\xff"),
            Err(TableError::Truncated {
                needed: u32::MAX,
                available: 10
            })
        );
    }
}
