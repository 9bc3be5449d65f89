//! Tables on the host, the sweep's last stage: a finished sweep ([`SweepTable`]) as the
//! file `table.bin` in hop-core's format (`hop_core::table`, DESIGN §4), and a decoded
//! table ([`LoadedTable`]) for `inspect`, `plot` and `plan`. The sweep does not depend on
//! this module.
//!
//! [`encode`] and [`decode`] are the only places that touch the byte format.

use crate::sweep::aggregate::{CellStats, CellValidity};
pub use crate::sweep::params::{HOST_TABLE_CELLS, core_axes};
use crate::sweep::run::FailKind;
pub use crate::sweep::table::SweepTable;
use anyhow::Context;
use hop_core::table::{
    Axes, Cell, HopValues, Provenance, TableError, TableHeader, TableView, Validity,
};

/// hop-core's cell for aggregated statistics. A failed cell's reason becomes its
/// validity by [`Validity::of_no_hop`]: `stuck` and `timeout` by name, every other reason
/// [`Validity::NumericalFailure`].
pub fn core_cell(c: &CellStats) -> Cell {
    let seeds_used = u8::try_from(c.hops).unwrap_or(u8::MAX);
    let with_values = |validity| {
        let mut cell = Cell::hop(
            HopValues {
                theta_deg: c.theta_rad.to_degrees() as f32,
                speed_m_s: c.speed_m_s as f32,
                vx_m_s: c.vx_m_s as f32,
                vy_m_s: c.vy_m_s as f32,
            },
            c.theta_spread_rad.to_degrees() as f32,
            c.speed_spread_m_s as f32,
            seeds_used,
        );
        cell.validity = validity;
        cell
    };
    match c.validity {
        CellValidity::Hop => with_values(Validity::Hop),
        CellValidity::Mixed => with_values(Validity::Mixed),
        CellValidity::Failed(k) => Cell::no_hop(Validity::of_no_hop(k.reason()), 0),
    }
}

/// Aggregated statistics back from hop-core's cell (the inverse of [`core_cell`], in f32
/// precision) for a table of `seeds` seeds per cell. The spreads of v_x and v_y are not in
/// the format and read NaN; a failed cell's reason is [`Validity::no_hop_reason`]'s, so a
/// numerical, capacity, side-wall or other failure reads `numerical`. `None` for a cell
/// that was not computed.
pub fn cell_stats(c: &Cell, seeds: u32) -> Option<CellStats> {
    let validity = match c.validity {
        Validity::Hop => CellValidity::Hop,
        Validity::Mixed => CellValidity::Mixed,
        Validity::NotComputed => return None,
        v => CellValidity::Failed(v.no_hop_reason().map_or(FailKind::Other, FailKind::NoHop)),
    };
    let f = f64::from;
    Some(CellStats {
        theta_rad: f(c.theta_deg).to_radians(),
        speed_m_s: f(c.speed_m_s),
        vx_m_s: f(c.vx_m_s),
        vy_m_s: f(c.vy_m_s),
        theta_spread_rad: f(c.theta_spread_deg).to_radians(),
        speed_spread_m_s: f(c.speed_spread_m_s),
        vx_spread_m_s: f64::NAN,
        vy_spread_m_s: f64::NAN,
        hops: u32::from(c.seeds_used),
        seeds,
        validity,
    })
}

/// Encodes checked parts into a new buffer.
fn encode_parts(
    axes: &Axes,
    provenance: &Provenance,
    cells: &[Cell],
) -> Result<Vec<u8>, TableError> {
    // Checked first: the codec encodes its parts as they are.
    TableView::new(axes, provenance, cells)?;
    let mut buf = vec![0u8; hop_core::table::encoded_len(axes, provenance, cells)?];
    let n = hop_core::table::encode(axes, provenance, cells, &mut buf)?;
    buf.truncate(n);
    Ok(buf)
}

/// Decodes `table.bin` bytes into a `Vec` of cells (at most [`HOST_TABLE_CELLS`]).
///
/// # Errors
/// As [`hop_core::table::decode`].
pub fn decode_parts(bytes: &[u8]) -> Result<(hop_core::table::Decoded, Vec<Cell>), TableError> {
    let header = TableHeader::decode(bytes)?;
    let mut cells = vec![Cell::NOT_COMPUTED; (header.cell_count as usize).min(HOST_TABLE_CELLS)];
    let d = hop_core::table::decode(bytes, &mut cells)?;
    cells.truncate(d.cells);
    Ok((d, cells))
}

/// Encodes a sweep's table into the bytes of `table.bin` (hop-core's format).
/// Deterministic: the same table gives the same bytes.
pub fn encode(table: &SweepTable) -> anyhow::Result<Vec<u8>> {
    let axes =
        core_axes(&table.params).map_err(|e| anyhow::anyhow!("cannot build the table: {e}"))?;
    let cells: Vec<Cell> = table.cells.iter().map(core_cell).collect();
    encode_parts(&axes, &table.provenance, &cells)
        .map_err(|e| anyhow::anyhow!("cannot encode the table: {e}"))
}

/// A decoded, verified table.
#[derive(Clone, Debug, PartialEq)]
pub struct LoadedTable {
    /// Its axes.
    pub axes: Axes,
    /// Its scenario.
    pub provenance: Provenance,
    /// Its cells, ω fastest.
    pub cells: Vec<Cell>,
}

impl LoadedTable {
    /// Axis lengths `[ω, μ, μ_r, g]`.
    pub fn dims(&self) -> [usize; 4] {
        [
            self.axes.omega().len(),
            self.axes.mu().len(),
            self.axes.mu_r().len(),
            self.axes.g().len(),
        ]
    }

    /// Axis values `[ω, μ, μ_r, g]` as f64: the shortest decimal of each f32, so that
    /// 0.1f32 reads 0.1, not 0.10000000149011612.
    pub fn axis_values(&self) -> [Vec<f64>; 4] {
        let f = |v: &[f32]| {
            v.iter()
                .map(|&x| x.to_string().parse::<f64>().unwrap_or(f64::from(x)))
                .collect()
        };
        [
            f(self.axes.omega()),
            f(self.axes.mu()),
            f(self.axes.mu_r()),
            f(self.axes.g()),
        ]
    }

    /// The cell at axis indices `[ω, μ, μ_r, g]`.
    pub fn cell(&self, [i, j, k, l]: [usize; 4]) -> &Cell {
        let [no, nm, nr, _] = self.dims();
        &self.cells[i + no * (j + nm * (k + nr * l))]
    }

    /// Number of cells the planner may use.
    pub fn valid_cells(&self) -> usize {
        self.cells
            .iter()
            .filter(|c| c.validity == Validity::Hop)
            .count()
    }

    /// `engine_version` of the provenance.
    pub fn engine(&self) -> &str {
        self.provenance.engine_version.as_str()
    }

    /// Re-encodes the table (for checks).
    pub fn encode(&self) -> Result<Vec<u8>, TableError> {
        encode_parts(&self.axes, &self.provenance, &self.cells)
    }
}

/// What [`decode`] found besides the table.
#[derive(Clone, Debug, PartialEq)]
pub struct FileInfo {
    /// Format name and version, for `inspect`.
    pub format: String,
    /// Total size, bytes.
    pub size: usize,
    /// CRC-32 (verified).
    pub crc: u32,
}

/// Parses and verifies the bytes of `table.bin`.
pub fn decode(bytes: &[u8]) -> Result<(LoadedTable, FileInfo), TableError> {
    let header = TableHeader::decode(bytes)?;
    let (d, cells) = decode_parts(bytes)?;
    let table = LoadedTable {
        axes: d.axes,
        provenance: d.provenance,
        cells,
    };
    Ok((
        table,
        FileInfo {
            format: format!(
                "hop-core table `{}` v{}",
                String::from_utf8_lossy(&hop_core::table::MAGIC),
                header.format_version
            ),
            size: bytes.len(),
            crc: header.crc_computed,
        },
    ))
}

/// Reads and decodes a table file; the error is one line naming the file and the reason.
pub fn read_table(path: &std::path::Path) -> anyhow::Result<(LoadedTable, FileInfo)> {
    let bytes =
        std::fs::read(path).with_context(|| format!("cannot read table {}", path.display()))?;
    decode(&bytes).map_err(|e| anyhow::anyhow!("bad table {}: {e}", path.display()))
}
