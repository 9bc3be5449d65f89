//! Lookup tables of hop outcomes: θ and v against torquer ω, sand friction μ, rolling
//! friction μ_r and gravity g (DESIGN 4), and their byte format.
//!
//! # Byte format (version 1)
//!
//! All integers outside the postcard parts are little-endian.
//!
//! | offset | size | content |
//! |---|---|---|
//! | 0 | 4 | magic `b"HOPT"` ([`MAGIC`]) |
//! | 4 | 2 | format version, u16 ([`FORMAT_VERSION`]) |
//! | 6 | 4 | body length L, u32 |
//! | 10 | L | body: postcard header, then the postcard cells |
//! | 10 + L | 4 | CRC-32/ISO-HDLC ([`CRC`]), u32, over bytes 4 .. 10 + L (version, length, body) |
//!
//! The total is exactly 14 + L bytes; anything after is refused
//! ([`TableError::TrailingBytes`]).
//!
//! The postcard header is, field by field: the four axes ω, μ, μ_r, g, each a varint
//! length followed by that many f32 (4 bytes LE each); the [`Provenance`] fields in
//! declaration order (f32 as 4 bytes LE, u32 and u64 as varints, u8 as one byte, the
//! engine version as a varint length and UTF-8 bytes); the cell count as a u32 varint.
//! Then come exactly `cell count` cells, concatenated without a length prefix, each a
//! postcard [`Cell`]: six f32 (θ, v, v_x, v_y, θ spread, v spread), `seeds_used` (one
//! byte) and the [`Validity`] variant index (varint, one byte) — 26 bytes per cell.
//! Cells are in the order of [`Axes::flat_index`] (ω fastest). No `usize` is ever
//! serialized. Varints must be canonical (postcard would accept overlong ones; the
//! decoder refuses them, [`TableError::Malformed`]), so a table has exactly one encoding:
//! `encode(decode(bytes)) == bytes`.
//!
//! # Decoding
//!
//! In stages (STYLE 4.8): the framing (magic, then version, then length: a short input
//! is [`TableError::Truncated`]); the header, whose axes are validated and whose cell
//! count must equal their product ([`TableError::CellCount`]) and fit the capacity
//! ([`TableError::TooLarge`]); the CRC ([`TableError::Crc`]); then the cells, each
//! well-formed ([`TableError::BadCell`]). A header that fails to parse or validate is
//! reported as [`TableError::Crc`] when the CRC also fails, since corruption is then the
//! cause. So every single-byte change of an encoded table is refused: in the magic or
//! version by name, in the length field as a truncation or trailing bytes, anywhere
//! else as a CRC mismatch. Decoding needs no allocator and never panics.

mod axes;
mod cell;
mod codec;
mod error;
mod format;
mod provenance;

pub use axes::{Axes, AxisValues, GridIndex, GridPoint, MAX_AXIS_LEN};
pub use cell::{Cell, HopValues, Validity};
pub use codec::{Decoded, Table, TableView, decode, encode, encoded_len};
pub use error::{AxesError, Axis, Part, TableError};
pub use format::{CRC, CRC_LEN, FORMAT_VERSION, MAGIC, PREFIX_LEN, TableHeader};
pub use provenance::{ENGINE_VERSION_LEN, Provenance};

#[cfg(test)]
mod tests;
