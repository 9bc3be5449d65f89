//! Uniform cell grid for the neighbour search, in fixed memory (counting sort).
//!
//! Cells are squares of side ≥ the largest contact distance 2 r_max, so every contact
//! partner of a sphere lies in its own or one of the 8 neighbouring cells. Within a
//! cell, sphere indices are in increasing order, so the visiting order of pairs is
//! canonical (and float sums accumulate in the same order on every target).

use crate::error::{Capacity, CapacityError};
use crate::math::{Real, Vec2};

/// Cell grid over the domain [0, nx·h] × [0, ny·h].
#[derive(Debug, Clone, Copy, bytemuck::Zeroable)]
pub struct Grid<R: Real, const N: usize, const C: usize> {
    /// Cells along x.
    pub nx: u32,
    /// Cells along y.
    pub ny: u32,
    /// 1 / cell side.
    pub inv_cell: R,
    cell_of: [Index; N],
    start: [Index; C],
    len: [Index; C],
    ids: [Index; N],
}

/// Sphere and cell indices of the grid: 16 bits (half the memory of u32), so N ≤ 65 535
/// and C ≤ 65 536 (checked at compile time in [`Grid::new`]).
pub type Index = u16;

impl<R: Real, const N: usize, const C: usize> Grid<R, N, C> {
    /// Empty grid (call [`Grid::configure`] before use).
    pub const fn new() -> Self {
        const {
            assert!(
                N <= Index::MAX as usize && C <= Index::MAX as usize + 1,
                "grid indices are 16 bits: N <= 65 535, C <= 65 536"
            );
        }
        Grid {
            nx: 0,
            ny: 0,
            inv_cell: R::ZERO,
            cell_of: [0; N],
            start: [0; C],
            len: [0; C],
            ids: [0; N],
        }
    }

    /// Size the grid for a domain `width` × `height` with cells of side ≥ `min_cell`.
    ///
    /// # Errors
    /// [`Capacity::Cells`] when the domain needs more than C cells.
    pub fn configure(&mut self, width: R, height: R, min_cell: R) -> Result<(), CapacityError> {
        let err = CapacityError {
            what: Capacity::Cells,
            limit: C as u32,
        };
        let nx = (width / min_cell).floor().to_f64().max(1.0);
        let ny = (height / min_cell).floor().to_f64().max(1.0);
        if nx * ny > C as f64 || nx.is_nan() || ny.is_nan() {
            return Err(err);
        }
        self.nx = nx as u32;
        self.ny = ny as u32;
        // Cells at least min_cell wide: floor the count, so the side is ≥ min_cell.
        self.inv_cell = R::from_f64(nx) / width;
        Ok(())
    }

    /// Number of cells in use.
    pub fn cells(&self) -> usize {
        (self.nx as usize) * (self.ny as usize)
    }

    /// Cell coordinates of a point, clamped into the grid.
    #[inline]
    pub fn coords(&self, p: &Vec2<R>) -> (u32, u32) {
        cell_coords(p, self.inv_cell, self.nx, self.ny)
    }

    /// Sort the `active` spheres among `pos[..n]` into cells.
    ///
    /// # Errors
    /// [`Capacity::Cells`] if a sphere maps to a cell beyond the C the grid holds, which
    /// [`Grid::configure`] rules out (nx·ny ≤ C): the check makes the invariant one the
    /// compiler can see, so the rebuild has no panic path.
    pub fn rebuild(
        &mut self,
        pos: &[Vec2<R>],
        active: &[bool],
        n: usize,
    ) -> Result<(), CapacityError> {
        let broken = CapacityError {
            what: Capacity::Cells,
            limit: C as u32,
        };
        let cells = self.cells().min(C);
        let n = n.min(N);
        self.len.iter_mut().take(cells).for_each(|l| *l = 0);
        let (inv_cell, nx, ny) = (self.inv_cell, self.nx, self.ny);
        for ((p, a), cell) in pos.iter().zip(active).zip(self.cell_of.iter_mut()).take(n) {
            if *a {
                let (cx, cy) = cell_coords(p, inv_cell, nx, ny);
                let c = (cy * nx + cx) as usize;
                *self.len.get_mut(c).ok_or(broken)? += 1;
                *cell = c as Index;
            }
        }
        // Running sum ≤ n ≤ N ≤ 65 535: fits the index type.
        let mut acc: Index = 0;
        for (start, len) in self.start.iter_mut().zip(&self.len).take(cells) {
            acc += *len;
            *start = acc;
        }
        let n = n.min(pos.len()).min(active.len());
        for i in (0..n).rev() {
            if active.get(i) == Some(&true) {
                let c = self.cell_of.get(i).copied().ok_or(broken)? as usize;
                let start = self.start.get_mut(c).ok_or(broken)?;
                *start -= 1;
                *self.ids.get_mut(*start as usize).ok_or(broken)? = i as Index;
            }
        }
        Ok(())
    }

    /// Sphere indices in cell (cx, cy), increasing; empty outside the grid.
    #[inline]
    pub fn cell(&self, cx: i64, cy: i64) -> &[Index] {
        if cx < 0 || cy < 0 || cx >= self.nx as i64 || cy >= self.ny as i64 {
            return &[];
        }
        let c = (cy as usize) * (self.nx as usize) + cx as usize;
        match (self.start.get(c), self.len.get(c)) {
            (Some(&s), Some(&l)) => self
                .ids
                .get(s as usize..s as usize + l as usize)
                .unwrap_or(&[]),
            _ => &[],
        }
    }

    /// Cell coordinates of sphere `i` from the last rebuild.
    #[inline]
    pub fn cell_of(&self, i: usize) -> (i64, i64) {
        let c = u32::from(self.cell_of.get(i).copied().unwrap_or(0));
        let nx = self.nx.max(1);
        ((c % nx) as i64, (c / nx) as i64)
    }
}

/// Cell coordinates of `p` in a grid of `nx` × `ny` cells of side 1/`inv_cell`, clamped
/// into the grid: saturating casts (below 0 and NaN → 0), then the last cell.
#[inline]
fn cell_coords<R: Real>(p: &Vec2<R>, inv_cell: R, nx: u32, ny: u32) -> (u32, u32) {
    let cx = (p.x * inv_cell).to_u32_sat().min(nx.max(1) - 1);
    let cy = (p.y * inv_cell).to_u32_sat().min(ny.max(1) - 1);
    (cx, cy)
}

impl<R: Real, const N: usize, const C: usize> Default for Grid<R, N, C> {
    fn default() -> Self {
        Self::new()
    }
}
