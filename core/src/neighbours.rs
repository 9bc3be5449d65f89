//! Verlet neighbour list: for each sphere i, the spheres j > i within the contact reach
//! plus a skin, in fixed memory, built from the cell grid and reused for as many steps
//! as no pair can have closed the skin.
//!
//! **Validity.** The list is built at positions p⁰ with the cutoff
//! r_i + r_j + s (skin s). Each later drift moves a sphere by |v| Δt, so after k drifts no
//! sphere has moved more than D = Σ (max_i |v_i| Δt + ε), where ε bounds the rounding of
//! the position update (machine ε × (W + H), above half an ulp of any coordinate in the
//! box). A pair left out was farther apart than r_i + r_j + s and has closed by at most
//! 2D, so it cannot touch while 2D < s. The world rebuilds when 2D reaches 0.9 s (the
//! tenth covers the rounding of the cutoff test), when a sphere is retired, and after
//! anything moves spheres outside the step ([`crate::World::grains_mut`], loading,
//! adding, mirroring).
//!
//! **Build.** The grid's cells are at least 2 r_max wide, so a pair within the cutoff
//! r_i + r_j + s ≤ 2 r_max + s can lie two cells apart: for a sphere closer than
//! 2 r_max + s − (cell side) to an edge of its cell the build also scans the row or column
//! of cells beyond the neighbouring one on that side (a scan of the 3 × 3 only leaves out
//! pairs that then close the skin: `tests/tests/verify/neighbour_list.rs`).
//!
//! **Order.** Candidates are listed in the grid's scan order at build time (cells in row
//! order around i, indices increasing within a cell). The world resolves the touching
//! ones in the scan order of the *current* cells, so its sums accumulate exactly as a
//! grid scan at every step would.

use crate::error::{Capacity, CapacityError};
use crate::grid::{Grid, Index};
use crate::math::{Real, Vec2};

/// Entries of the list per sphere, on average: the pool holds N × this. A settled 2-D
/// bed lists ≈ 2–3 (half of each sphere's near neighbours, at the default skin).
pub const ENTRIES_PER_SPHERE: usize = 4;

/// The skin s as a fraction of the smallest sphere radius: chosen by measurement
/// (BENCHMARKS.md "Neighbour skin"), a hop's fewer rebuilds against a longer list.
pub const SKIN_FRACTION: f64 = 0.8;

/// A half neighbour list in fixed memory: N · [`ENTRIES_PER_SPHERE`] entries.
#[derive(Debug, Clone, Copy, bytemuck::Zeroable)]
pub struct NeighbourList<R: Real, const N: usize> {
    /// First entry of each sphere `0..rows`.
    start: [u32; N],
    /// Partner indices, rows of variable length in sphere order.
    partners: [[Index; ENTRIES_PER_SPHERE]; N],
    /// Entries in use.
    len: u32,
    /// Spheres with a row.
    rows: u32,
    /// True when the list holds every pair that can touch (see the module doc).
    valid: bool,
    /// Displacement bound D since the last build (m).
    drift: R,
    /// Builds since the world was configured.
    builds: u64,
}

impl<R: Real, const N: usize> NeighbourList<R, N> {
    /// Entries of the pool.
    pub const CAPACITY: usize = N * ENTRIES_PER_SPHERE;

    /// An empty, invalid list.
    pub const fn new() -> Self {
        NeighbourList {
            start: [0; N],
            partners: [[0; ENTRIES_PER_SPHERE]; N],
            len: 0,
            rows: 0,
            valid: false,
            drift: R::ZERO,
            builds: 0,
        }
    }

    /// Forget the list: the next step rebuilds it.
    #[inline]
    pub fn invalidate(&mut self) {
        self.valid = false;
    }

    /// Forget the list and the build count (a reconfigured world).
    pub fn reset(&mut self) {
        self.valid = false;
        self.builds = 0;
    }

    /// True when the list holds every pair that can touch.
    pub fn is_valid(&self) -> bool {
        self.valid
    }

    /// Builds since the world was configured.
    pub fn builds(&self) -> u64 {
        self.builds
    }

    /// Entries in use.
    pub fn len(&self) -> usize {
        self.len as usize
    }

    /// True when no pair is listed.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Account for one drift in which no sphere moved more than `step` (m); returns
    /// whether the list is still valid for the skin `skin`.
    #[inline]
    pub fn advance(&mut self, step: R, skin: R) -> bool {
        self.drift += step;
        if self.drift + self.drift >= skin * R::from_f64(0.9) {
            self.valid = false;
        }
        self.valid
    }

    /// The listed partners j > i of sphere `i` (empty beyond the rows).
    #[inline]
    pub fn partners(&self, i: usize) -> &[Index] {
        if i >= self.rows as usize {
            return &[];
        }
        let s = self.start.get(i).copied().unwrap_or(0) as usize;
        let e = if i + 1 < self.rows as usize {
            self.start.get(i + 1).copied().unwrap_or(0) as usize
        } else {
            self.len as usize
        };
        self.partners.as_flattened().get(s..e).unwrap_or(&[])
    }

    /// Build the list for the active spheres among `pos[..n]` (radii `radius`, none above
    /// `r_max`) from `grid`, freshly sorted at these positions, with cutoff
    /// r_i + r_j + `skin`.
    ///
    /// # Errors
    /// [`Capacity::Neighbours`] when the pool is full (the list is then invalid).
    #[allow(
        clippy::too_many_arguments,
        reason = "the spheres' arrays, borrowed one by one beside the grid"
    )]
    pub fn build<const C: usize>(
        &mut self,
        grid: &Grid<R, N, C>,
        pos: &[Vec2<R>],
        radius: &[R],
        active: &[bool],
        n: usize,
        r_max: R,
        skin: R,
    ) -> Result<(), CapacityError> {
        self.valid = false;
        let n = n.min(N).min(pos.len()).min(radius.len()).min(active.len());
        let scan = RowScan::new(grid, pos, radius, active, r_max, skin);
        let pool = self.partners.as_flattened_mut();
        let mut len = 0usize;
        for i in 0..n {
            if let Some(s) = self.start.get_mut(i) {
                *s = len as u32;
            }
            let room = scan.row(i, |j| match pool.get_mut(len) {
                Some(slot) => {
                    *slot = j;
                    len += 1;
                    true
                }
                None => false,
            });
            if !room {
                return Err(Self::full());
            }
        }
        self.finish_build(len, n);
        Ok(())
    }

    /// Build the list from rows listed elsewhere ([`RowScan::row`] of every sphere
    /// `0..n`, in parts of consecutive spheres, in order): each part's spheres, each
    /// sphere's first entry counted from the part's first, and the part's entries. The
    /// same list as [`Self::build`] from the same rows.
    ///
    /// # Errors
    /// [`Capacity::Neighbours`] when the pool is full (the list is then invalid).
    pub fn assemble<'a>(
        &mut self,
        n: usize,
        parts: impl Iterator<Item = (core::ops::Range<usize>, &'a [u32], &'a [Index])>,
    ) -> Result<(), CapacityError> {
        self.valid = false;
        let pool = self.partners.as_flattened_mut();
        let mut len = 0usize;
        for (spheres, starts, entries) in parts {
            for (i, at) in spheres.zip(starts) {
                if let Some(s) = self.start.get_mut(i) {
                    *s = (len + *at as usize) as u32;
                }
            }
            let dest = pool.get_mut(len..len + entries.len()).ok_or(Self::full())?;
            dest.copy_from_slice(entries);
            len += entries.len();
        }
        self.finish_build(len, n.min(N));
        Ok(())
    }

    fn full() -> CapacityError {
        CapacityError {
            what: Capacity::Neighbours,
            limit: Self::CAPACITY as u32,
        }
    }

    fn finish_build(&mut self, len: usize, n: usize) {
        self.len = len as u32;
        self.rows = n as u32;
        self.drift = R::ZERO;
        self.valid = true;
        self.builds += 1;
    }
}

/// The scan that lists one sphere's partners j > i within r_i + r_j + skin, in the grid's
/// scan order, from a grid freshly sorted at these positions (the module doc).
pub struct RowScan<'a, R: Real, const N: usize, const C: usize> {
    grid: &'a Grid<R, N, C>,
    pos: &'a [Vec2<R>],
    radius: &'a [R],
    active: &'a [bool],
    skin: R,
    side: R,
    ring: R,
}

impl<'a, R: Real, const N: usize, const C: usize> RowScan<'a, R, N, C> {
    /// The scan over spheres `pos`, `radius`, `active` (none above `r_max`) with `skin`.
    pub fn new(
        grid: &'a Grid<R, N, C>,
        pos: &'a [Vec2<R>],
        radius: &'a [R],
        active: &'a [bool],
        r_max: R,
        skin: R,
    ) -> Self {
        // A sphere within `ring` of a cell edge may have partners two cells away across it
        // (the cutoff reaches 2 r_max + s, a cell is ≥ 2 r_max wide); 10⁻⁴ of a cell more,
        // for the rounding of the cell bounds and radii accepted a hair above r_max.
        let side = R::ONE / grid.inv_cell;
        let ring = R::TWO * r_max + skin - side + side * R::from_f64(1.0e-4);
        RowScan {
            grid,
            pos,
            radius,
            active,
            skin,
            side,
            ring,
        }
    }

    /// Give the partners of sphere `i` (none if it is not active) to `push`, in order;
    /// false as soon as `push` refuses one.
    #[inline]
    pub fn row(&self, i: usize, mut push: impl FnMut(Index) -> bool) -> bool {
        let (Some(pi), Some(ri), Some(true)) = (
            self.pos.get(i),
            self.radius.get(i),
            self.active.get(i).copied(),
        ) else {
            return true;
        };
        let (grid, side, ring) = (self.grid, self.side, self.ring);
        let (cx, cy) = grid.cell_of(i);
        let (left, bottom) = (R::from_u32(cx as u32) * side, R::from_u32(cy as u32) * side);
        let reach = |low: R, high: R| -> (i64, i64) {
            (
                if low < ring { -2 } else { -1 },
                if high < ring { 2 } else { 1 },
            )
        };
        let (x0, x1) = reach(pi.x - left, left + side - pi.x);
        let (y0, y1) = reach(pi.y - bottom, bottom + side - pi.y);
        for dy in y0..=y1 {
            for dx in x0..=x1 {
                for &j in grid.cell(cx + dx, cy + dy) {
                    let ju = j as usize;
                    if ju <= i {
                        continue;
                    }
                    let (Some(pj), Some(rj)) = (self.pos.get(ju), self.radius.get(ju)) else {
                        continue;
                    };
                    let d = *pi - *pj;
                    let cut = *ri + *rj + self.skin;
                    if d.dot(&d) < cut * cut && !push(j) {
                        return false;
                    }
                }
            }
        }
        true
    }
}

impl<R: Real, const N: usize> Default for NeighbourList<R, N> {
    fn default() -> Self {
        Self::new()
    }
}
