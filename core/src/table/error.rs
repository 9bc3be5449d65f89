//! Errors of the table module.

use core::fmt;

/// One axis of a table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Axis {
    /// Torquer speed ω, rad/s.
    Omega,
    /// Sand friction μ.
    Mu,
    /// Rolling friction μ_r.
    MuR,
    /// Gravity g, m/s².
    G,
}

impl Axis {
    /// All axes, in the order of [`crate::table::Axes`] fields (ω, μ, μ_r, g).
    pub const ALL: [Axis; 4] = [Axis::Omega, Axis::Mu, Axis::MuR, Axis::G];

    /// Short name with unit, for messages.
    pub const fn name(self) -> &'static str {
        match self {
            Axis::Omega => "omega [rad/s]",
            Axis::Mu => "mu",
            Axis::MuR => "mu_r",
            Axis::G => "g [m/s^2]",
        }
    }
}

impl fmt::Display for Axis {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Why a set of axes was refused.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum AxesError {
    /// The axis has no value (an unswept axis still holds its one value).
    Empty(Axis),
    /// The axis has more values than [`crate::table::MAX_AXIS_LEN`].
    TooLong {
        /// Which axis.
        axis: Axis,
        /// Its length.
        len: u32,
    },
    /// A value is NaN or infinite.
    NonFinite(Axis),
    /// The values are not strictly increasing (unsorted or duplicated).
    NotIncreasing(Axis),
    /// A value lies outside the physical domain (ω ≤ 0, μ < 0, μ_r < 0 or g ≤ 0).
    OutOfDomain(Axis),
}

impl fmt::Display for AxesError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            AxesError::Empty(a) => write!(f, "axis {a} is empty"),
            AxesError::TooLong { axis, len } => write!(
                f,
                "axis {axis} has {len} values, more than {}",
                crate::table::MAX_AXIS_LEN
            ),
            AxesError::NonFinite(a) => write!(f, "axis {a} holds a NaN or infinite value"),
            AxesError::NotIncreasing(a) => {
                write!(
                    f,
                    "axis {a} is not strictly increasing (unsorted or duplicate)"
                )
            }
            AxesError::OutOfDomain(a) => write!(f, "axis {a} holds a value outside its domain"),
        }
    }
}

impl core::error::Error for AxesError {}

/// Which part of an encoded table failed to parse.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Part {
    /// The postcard header (axes, provenance, cell count).
    Header,
    /// The postcard cell payload.
    Cells,
}

/// Error of building, encoding or decoding a [`crate::table::Table`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum TableError {
    /// The bytes do not start with the magic `b"HOPT"`.
    BadMagic,
    /// The format version is not the one this build reads.
    Version {
        /// Version found in the bytes.
        found: u16,
        /// Version this build reads and writes.
        supported: u16,
    },
    /// The bytes end before the table does.
    Truncated {
        /// Bytes the framing asks for.
        needed: u32,
        /// Bytes present.
        available: u32,
    },
    /// Bytes follow the end of the table.
    TrailingBytes {
        /// How many.
        extra: u32,
    },
    /// The CRC-32 stored after the body does not match the body.
    Crc {
        /// CRC stored in the bytes.
        stored: u32,
        /// CRC computed over the bytes.
        computed: u32,
    },
    /// The table has more cells than the decoding capacity.
    TooLarge {
        /// Cells in the table.
        needed: u32,
        /// Capacity (`CELLS`) of the destination.
        capacity: u32,
    },
    /// The axes are invalid.
    BadAxes(AxesError),
    /// The cell count does not equal the product of the axis lengths.
    CellCount {
        /// Cells given (or stated by the header).
        found: u32,
        /// Product of the axis lengths.
        expected: u32,
    },
    /// A cell marked as a hop carries non-finite or negative values, or no seeds.
    BadCell {
        /// Flat index of the cell (see [`crate::table::Axes::flat_index`]).
        index: u32,
    },
    /// A part passed the CRC but is not valid postcard for this format.
    Malformed(Part),
    /// The output buffer is too small for the encoded table.
    BufferTooSmall {
        /// Bytes the encoding needs.
        needed: u32,
        /// Bytes in the buffer.
        available: u32,
    },
}

impl fmt::Display for TableError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TableError::BadMagic => f.write_str("not a hopdem table (bad magic)"),
            TableError::Version { found, supported } => write!(
                f,
                "table format version {found} is not supported (this build reads {supported})"
            ),
            TableError::Truncated { needed, available } => {
                write!(f, "table truncated: {available} bytes of {needed}")
            }
            TableError::TrailingBytes { extra } => {
                write!(f, "{extra} unexpected bytes after the table")
            }
            TableError::Crc { stored, computed } => write!(
                f,
                "table CRC mismatch: stored {stored:#010x}, computed {computed:#010x}"
            ),
            TableError::TooLarge { needed, capacity } => write!(
                f,
                "table has {needed} cells, more than the capacity of {capacity}"
            ),
            TableError::BadAxes(e) => write!(f, "bad table axes: {e}"),
            TableError::CellCount { found, expected } => {
                write!(f, "table has {found} cells but its axes span {expected}")
            }
            TableError::BadCell { index } => {
                write!(
                    f,
                    "cell {index} is a hop with non-finite or negative values"
                )
            }
            TableError::Malformed(Part::Header) => f.write_str("table header is malformed"),
            TableError::Malformed(Part::Cells) => f.write_str("table cells are malformed"),
            TableError::BufferTooSmall { needed, available } => write!(
                f,
                "buffer of {available} bytes too small for the {needed}-byte table"
            ),
        }
    }
}

impl core::error::Error for TableError {}

impl From<AxesError> for TableError {
    fn from(e: AxesError) -> Self {
        TableError::BadAxes(e)
    }
}

/// Saturating conversion of a length to the u32 carried by errors.
pub(crate) fn len_u32(n: usize) -> u32 {
    u32::try_from(n).unwrap_or(u32::MAX)
}
