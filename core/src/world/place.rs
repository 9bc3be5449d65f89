//! Putting spheres somewhere between steps without forgetting the neighbour list: each
//! move is measured, and the longest is added to the list's displacement bound as a
//! drift's is (DESIGN §2.3), so the list is rebuilt only when a pair may have closed its
//! skin. A settling graded bed holds its fine layer on its lattice sites after every
//! step (`bed::settle`); through [`World::grains_mut`] each of those steps would rebuild
//! the grid and the list.

use crate::grains::Grains;
use crate::math::{Real, Vec2, norm};

use super::World;

/// Places spheres of one world ([`World::place_spheres`]), measuring the longest move.
pub struct SpherePlacer<'a, R: Real, const N: usize> {
    grains: &'a mut Grains<R, N>,
    longest: R,
    finite: bool,
}

impl<R: Real, const N: usize> SpherePlacer<'_, R, N> {
    /// Put sphere `i` at `pos` with velocity `vel` and spin `omega`; false (nothing
    /// changed) for an index beyond the spheres in use.
    pub fn place(&mut self, i: usize, pos: Vec2<R>, vel: Vec2<R>, omega: R) -> bool {
        if i >= self.grains.len() {
            return false;
        }
        let g = &mut *self.grains;
        let (Some(p), Some(v), Some(w)) = (g.pos.get_mut(i), g.vel.get_mut(i), g.omega.get_mut(i))
        else {
            return false;
        };
        let moved = norm(&(pos - *p));
        self.finite &= moved.is_finite();
        self.longest = self.longest.max(moved);
        *p = pos;
        *v = vel;
        *w = omega;
        true
    }
}

impl<R: Real, const N: usize, const K: usize, const C: usize, const M: usize> World<R, N, K, C, M> {
    /// Move spheres between steps: `f` places them through a [`SpherePlacer`]. Unlike
    /// [`Self::grains_mut`], the neighbour list is kept while it stays valid: the longest
    /// move, plus the rounding of a position, joins its displacement bound, and a move
    /// that could close the skin (or a non-finite position) makes the next step rebuild
    /// it. Radii and species do not change, so the mass table is kept too. The contacts
    /// and every sum of the next step are the same bits as after [`Self::grains_mut`]
    /// (the list changes no result, DESIGN §2.3); only the rebuild is saved.
    pub fn place_spheres<T>(&mut self, f: impl FnOnce(&mut SpherePlacer<'_, R, N>) -> T) -> T {
        let mut placer = SpherePlacer {
            grains: &mut self.grains,
            longest: R::ZERO,
            finite: true,
        };
        let out = f(&mut placer);
        let (longest, finite) = (placer.longest, placer.finite);
        if !finite
            || !self
                .neighbours
                .advance(longest + self.p.position_rounding, self.p.skin)
        {
            self.neighbours.invalidate();
        }
        out
    }
}
