//! The table codec over caller-lent cells ([`encode`], [`decode`], [`TableView::new`]),
//! and [`Table`], which lends its own inline storage: the firmware keeps a `static`
//! table, the host a `Vec<Cell>`.

use super::axes::{Axes, GridIndex, GridPoint};
use super::cell::Cell;
use super::error::{AxesError, Axis, Part, TableError, len_u32};
use super::format::{
    CRC, CRC_LEN, FORMAT_VERSION, HeaderRef, MAGIC, PREFIX_LEN, TableHeader, parse, postcard_len,
};
use super::provenance::Provenance;

/// A lookup table of hop outcomes with capacity for `CELLS` cells, stored inline.
///
/// Invariant: either the table is [`Table::empty`] (no axes, no cells), or its axes are
/// valid and it holds exactly `axes.cell_count()` well-formed cells in the order of
/// [`Axes::flat_index`].
#[derive(Debug, Clone, PartialEq)]
pub struct Table<const CELLS: usize> {
    axes: Axes,
    provenance: Provenance,
    cells: heapless::Vec<Cell, CELLS>,
}

/// A borrowed, valid, non-empty table without its capacity parameter; what the
/// planner reads.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TableView<'a> {
    axes: &'a Axes,
    provenance: &'a Provenance,
    cells: &'a [Cell],
}

impl<'a> TableView<'a> {
    /// A view of cells kept elsewhere (e.g. a host `Vec` filled by [`decode`]).
    ///
    /// # Errors
    /// [`TableError::BadAxes`] for no cells (a view is never empty),
    /// [`TableError::CellCount`] unless there is one cell per grid point,
    /// [`TableError::BadCell`] for a malformed cell.
    pub fn new(
        axes: &'a Axes,
        provenance: &'a Provenance,
        cells: &'a [Cell],
    ) -> Result<Self, TableError> {
        if cells.is_empty() {
            return Err(TableError::BadAxes(AxesError::Empty(Axis::Omega)));
        }
        check_cells(axes, cells)?;
        Ok(TableView {
            axes,
            provenance,
            cells,
        })
    }

    /// The axes.
    pub fn axes(&self) -> &'a Axes {
        self.axes
    }
    /// The provenance.
    pub fn provenance(&self) -> &'a Provenance {
        self.provenance
    }
    /// All cells, ω fastest.
    pub fn cells(&self) -> &'a [Cell] {
        self.cells
    }
    /// The cell at a grid position, `None` if out of the grid.
    pub fn cell_at(&self, i: GridIndex) -> Option<&'a Cell> {
        self.cells.get(self.axes.flat_index(i)?)
    }
}

fn check_cells(axes: &Axes, cells: &[Cell]) -> Result<(), TableError> {
    let expected = axes.cell_count();
    if cells.len() != expected {
        return Err(TableError::CellCount {
            found: len_u32(cells.len()),
            expected: len_u32(expected),
        });
    }
    match cells.iter().position(|c| !c.is_well_formed()) {
        Some(i) => Err(TableError::BadCell { index: len_u32(i) }),
        None => Ok(()),
    }
}

fn capacity_check(needed: usize, capacity: usize) -> Result<(), TableError> {
    if needed > capacity {
        Err(TableError::TooLarge {
            needed: len_u32(needed),
            capacity: len_u32(capacity),
        })
    } else {
        Ok(())
    }
}

impl<const CELLS: usize> Table<CELLS> {
    /// The empty table: no axes, no cells. A planner given it falls back to the
    /// rigid-ground model. `const`, so a table can live in a `static` and be filled with
    /// [`Table::decode_into`].
    pub const fn empty() -> Self {
        Table {
            axes: Axes::empty(),
            provenance: Provenance {
                rover_side_m: 0.0,
                rover_mass_kg: 0.0,
                corner_radius_m: 0.0,
                wheel_inertia_kg_m2: 0.0,
                spin_up_s: 0.0,
                youngs_modulus_pa: 0.0,
                poisson_ratio: 0.0,
                density_kg_m3: 0.0,
                restitution: 0.0,
                mean_radius_m: 0.0,
                radius_spread: 0.0,
                bed_spheres: 0,
                bed_width_m: 0.0,
                slab_factor: 0.0,
                seeds_per_cell: 0,
                engine_version: heapless::String::new(),
                scenario_hash: 0,
            },
            cells: heapless::Vec::new(),
        }
    }

    /// Builds a table from its cells, given in the order of [`Axes::flat_index`].
    ///
    /// # Errors
    /// [`TableError::TooLarge`] if the axes span more than `CELLS` cells,
    /// [`TableError::CellCount`] if `cells` does not have one cell per grid point,
    /// [`TableError::BadCell`] for a hop cell with non-finite or negative values.
    pub fn new(axes: Axes, provenance: Provenance, cells: &[Cell]) -> Result<Self, TableError> {
        capacity_check(axes.cell_count(), CELLS)?;
        check_cells(&axes, cells)?;
        let mut v = heapless::Vec::new();
        for c in cells {
            v.push(*c).map_err(|_| TableError::TooLarge {
                needed: len_u32(cells.len()),
                capacity: len_u32(CELLS),
            })?;
        }
        Ok(Table {
            axes,
            provenance,
            cells: v,
        })
    }

    /// Builds a table by calling `f` for each grid point, in cell order.
    ///
    /// # Errors
    /// As [`Table::new`].
    pub fn from_fn(
        axes: Axes,
        provenance: Provenance,
        mut f: impl FnMut(GridIndex, GridPoint) -> Cell,
    ) -> Result<Self, TableError> {
        capacity_check(axes.cell_count(), CELLS)?;
        let mut cells = heapless::Vec::new();
        for flat in 0..axes.cell_count() {
            let (Some(i), Some(p)) = (
                axes.grid_index(flat),
                axes.grid_index(flat).and_then(|i| axes.point(i)),
            ) else {
                break;
            };
            cells.push(f(i, p)).map_err(|_| TableError::TooLarge {
                needed: len_u32(axes.cell_count()),
                capacity: len_u32(CELLS),
            })?;
        }
        check_cells(&axes, &cells)?;
        Ok(Table {
            axes,
            provenance,
            cells,
        })
    }

    /// True for [`Table::empty`].
    pub fn is_empty(&self) -> bool {
        self.cells.is_empty()
    }

    /// The axes (all empty for [`Table::empty`]).
    pub fn axes(&self) -> &Axes {
        &self.axes
    }

    /// The provenance (zeroed for [`Table::empty`]).
    pub fn provenance(&self) -> &Provenance {
        &self.provenance
    }

    /// All cells, ω fastest.
    pub fn cells(&self) -> &[Cell] {
        &self.cells
    }

    /// The cell at the given axis indices, `None` if any index is out of its axis.
    pub fn cell(&self, i_omega: usize, i_mu: usize, i_mu_r: usize, i_g: usize) -> Option<&Cell> {
        let i = GridIndex {
            omega: i_omega,
            mu: i_mu,
            mu_r: i_mu_r,
            g: i_g,
        };
        self.cells.get(self.axes.flat_index(i)?)
    }

    /// A borrowed view for the planner; `None` for the empty table.
    pub fn view(&self) -> Option<TableView<'_>> {
        if self.is_empty() {
            None
        } else {
            Some(TableView {
                axes: &self.axes,
                provenance: &self.provenance,
                cells: &self.cells,
            })
        }
    }

    /// Exact number of bytes [`Table::encode`] writes.
    ///
    /// # Errors
    /// [`TableError::BadAxes`] for the empty table.
    pub fn encoded_len(&self) -> Result<usize, TableError> {
        encoded_len(&self.axes, &self.provenance, &self.cells)
    }

    /// Encodes the table into `buf`; returns the number of bytes written ([`encode`]).
    ///
    /// # Errors
    /// [`TableError::BufferTooSmall`] (nothing useful is left in `buf`),
    /// [`TableError::BadAxes`] for the empty table.
    pub fn encode(&self, buf: &mut [u8]) -> Result<usize, TableError> {
        encode(&self.axes, &self.provenance, &self.cells, buf)
    }

    /// Decodes the header only (no capacity check, CRC reported, not enforced).
    ///
    /// # Errors
    /// See [`TableHeader::decode`].
    pub fn decode_header(bytes: &[u8]) -> Result<TableHeader, TableError> {
        TableHeader::decode(bytes)
    }

    /// Decodes a table.
    ///
    /// Stages (STYLE 4.8): framing (magic, version, length); header (axes validated,
    /// cell count equal to their product and at most `CELLS`); CRC; cells (each
    /// well-formed).
    ///
    /// # Errors
    /// Every [`TableError`] variant except [`TableError::BufferTooSmall`]; never panics.
    pub fn decode(bytes: &[u8]) -> Result<Self, TableError> {
        let mut t = Self::empty();
        t.decode_into(bytes)?;
        Ok(t)
    }

    /// Decodes a table into `self` in place (no large stack copy). On error `self` is
    /// left unchanged.
    ///
    /// # Errors
    /// As [`Table::decode`].
    pub fn decode_into(&mut self, bytes: &[u8]) -> Result<(), TableError> {
        let (header, cell_bytes) = check_bytes(bytes, CELLS)?;
        self.cells.clear();
        self.cells
            .resize(header.cell_count as usize, Cell::NOT_COMPUTED)
            .map_err(|_| TableError::TooLarge {
                needed: header.cell_count,
                capacity: len_u32(CELLS),
            })?;
        write_cells(cell_bytes, &mut self.cells)?;
        self.axes = header.axes;
        self.provenance = header.provenance;
        Ok(())
    }
}

fn header_ref<'a>(axes: &'a Axes, provenance: &'a Provenance, cells: &[Cell]) -> HeaderRef<'a> {
    HeaderRef {
        axes,
        provenance,
        cell_count: len_u32(cells.len()),
    }
}

fn body_len(axes: &Axes, provenance: &Provenance, cells: &[Cell]) -> Result<usize, TableError> {
    if cells.is_empty() {
        return Err(TableError::BadAxes(AxesError::Empty(Axis::Omega)));
    }
    let mut n = postcard_len(&header_ref(axes, provenance, cells))
        .map_err(|_| TableError::Malformed(Part::Header))?;
    for c in cells {
        n += postcard_len(c).map_err(|_| TableError::Malformed(Part::Cells))?;
    }
    Ok(n)
}

/// Exact number of bytes [`encode`] writes for these parts.
///
/// # Errors
/// [`TableError::BadAxes`] for no cells.
pub fn encoded_len(
    axes: &Axes,
    provenance: &Provenance,
    cells: &[Cell],
) -> Result<usize, TableError> {
    Ok(PREFIX_LEN + body_len(axes, provenance, cells)? + CRC_LEN)
}

/// Encodes a table from its parts into `buf`; returns the number of bytes written. The
/// parts are taken as they are: build them with [`TableView::new`] (or a [`Table`]) to
/// have them checked.
///
/// # Errors
/// [`TableError::BufferTooSmall`] (nothing useful is left in `buf`),
/// [`TableError::BadAxes`] for no cells.
pub fn encode(
    axes: &Axes,
    provenance: &Provenance,
    cells: &[Cell],
    buf: &mut [u8],
) -> Result<usize, TableError> {
    let body_len = body_len(axes, provenance, cells)?;
    let total = PREFIX_LEN + body_len + CRC_LEN;
    let too_small = TableError::BufferTooSmall {
        needed: len_u32(total),
        available: len_u32(buf.len()),
    };
    let out = buf.get_mut(..total).ok_or(too_small)?;
    let body_len_u32 = u32::try_from(body_len).map_err(|_| too_small)?;
    let (prefix, rest) = out.split_at_mut_checked(PREFIX_LEN).ok_or(too_small)?;
    let (magic, after_magic) = prefix.split_first_chunk_mut::<4>().ok_or(too_small)?;
    *magic = MAGIC;
    let (version, len) = after_magic.split_first_chunk_mut::<2>().ok_or(too_small)?;
    *version = FORMAT_VERSION.to_le_bytes();
    *len.first_chunk_mut::<4>().ok_or(too_small)? = body_len_u32.to_le_bytes();
    let (body, crc_out) = rest.split_at_mut_checked(body_len).ok_or(too_small)?;
    let mut free = &mut *body;
    let used = postcard::to_slice(&header_ref(axes, provenance, cells), free)
        .map_err(|_| too_small)?
        .len();
    free = free.get_mut(used..).ok_or(too_small)?;
    for c in cells {
        let used = postcard::to_slice(c, free).map_err(|_| too_small)?.len();
        free = free.get_mut(used..).ok_or(too_small)?;
    }
    let mut digest = CRC.digest();
    digest.update(prefix.get(4..).ok_or(too_small)?);
    digest.update(body);
    *crc_out.first_chunk_mut::<4>().ok_or(too_small)? = digest.finalize().to_le_bytes();
    Ok(total)
}

/// What [`decode`] read besides the cells it wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct Decoded {
    /// The axes (validated).
    pub axes: Axes,
    /// The scenario.
    pub provenance: Provenance,
    /// Cells written to the front of the lent slice: the product of the axis lengths.
    pub cells: usize,
}

/// Every stage of [`decode`] for a destination of `capacity` cells, writing nothing:
/// the header and the cells' bytes.
fn check_bytes(bytes: &[u8], capacity: usize) -> Result<(TableHeader, &[u8]), TableError> {
    let (header, cell_bytes) = parse(bytes)?;
    capacity_check(header.cell_count as usize, capacity)?;
    if !header.crc_ok() {
        return Err(TableError::Crc {
            stored: header.crc_stored,
            computed: header.crc_computed,
        });
    }
    let mut rest = cell_bytes;
    for index in 0..header.cell_count {
        let (cell, r) = postcard::take_from_bytes::<Cell>(rest)
            .map_err(|_| TableError::Malformed(Part::Cells))?;
        if !cell.is_well_formed() {
            return Err(TableError::BadCell { index });
        }
        // Refuse overlong varints (one byte string per table).
        if postcard_len(&cell).ok() != Some(rest.len() - r.len()) {
            return Err(TableError::Malformed(Part::Cells));
        }
        rest = r;
    }
    if !rest.is_empty() {
        return Err(TableError::Malformed(Part::Cells));
    }
    Ok((header, cell_bytes))
}

/// Decodes a table into caller-lent cells: `cells` must hold at least the table's cell
/// count; the first [`Decoded::cells`] entries are written, in the order of
/// [`Axes::flat_index`].
///
/// Stages (STYLE 4.8): framing (magic, version, length); header (axes validated, cell
/// count equal to their product); capacity; CRC; cells (each well-formed). Every byte is
/// checked before the first cell is written, so on error `cells` is unchanged.
///
/// # Errors
/// Every [`TableError`] variant except [`TableError::BufferTooSmall`]
/// ([`TableError::TooLarge`] when `cells` is too short); never panics.
pub fn decode(bytes: &[u8], cells: &mut [Cell]) -> Result<Decoded, TableError> {
    let (header, cell_bytes) = check_bytes(bytes, cells.len())?;
    let n = header.cell_count as usize;
    let capacity = len_u32(cells.len());
    let out = cells.get_mut(..n).ok_or(TableError::TooLarge {
        needed: header.cell_count,
        capacity,
    })?;
    write_cells(cell_bytes, out)?;
    Ok(Decoded {
        axes: header.axes,
        provenance: header.provenance,
        cells: n,
    })
}

/// Writes the checked cells' bytes into `out` (one cell per entry); cannot fail after
/// [`check_bytes`], and its errors are still propagated, never unwrapped.
fn write_cells(cell_bytes: &[u8], out: &mut [Cell]) -> Result<(), TableError> {
    let mut rest = cell_bytes;
    for slot in out {
        let (cell, r) = postcard::take_from_bytes::<Cell>(rest)
            .map_err(|_| TableError::Malformed(Part::Cells))?;
        *slot = cell;
        rest = r;
    }
    Ok(())
}
