//! What a prepared bed is like: its surface height, bulk area fraction, largest overlap
//! and kinetic energy ([`bed_stats`]), and the relief of its free surface over a strip
//! ([`surface_relief`]).

use crate::math::Real;
use crate::world::World;

/// Geometry of a bed.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct BedStats {
    /// Mean height of the free surface (m): the average over columns one mean diameter
    /// wide of the highest sphere top.
    pub surface: f64,
    /// 2-D area fraction of sphere cross-sections in the bulk window (away from floor,
    /// walls and surface by 3 mean radii), counting spheres by centre.
    pub area_fraction: f64,
    /// Largest overlap over the mean radius.
    pub max_overlap_ratio: f64,
    /// Mean kinetic energy per active sphere (J).
    pub energy_per_sphere: f64,
    /// Active spheres.
    pub spheres: u32,
}

/// Most columns over which [`bed_stats`] and [`surface_relief`] take the surface's tops
/// (a fixed array on the stack, 4 KiB): the study's 0.40 m bed has 317 columns of one
/// mean diameter.
pub const SURFACE_COLUMNS: usize = 512;

/// Surface height, bulk area fraction, largest overlap and kinetic energy of a bed.
pub fn bed_stats<R: Real, const N: usize, const K: usize, const C: usize, const M: usize>(
    world: &World<R, N, K, C, M>,
    mean_radius: f64,
) -> BedStats {
    let g = &world.grains();
    let n = g.len();
    let width = world.width().to_f64();
    let bin = 2.0 * mean_radius;
    let bins = (libm::floor(width / bin) as usize).clamp(1, SURFACE_COLUMNS);
    let mut tops = [0.0f64; SURFACE_COLUMNS];
    let mut spheres = 0u32;
    for ((p, r), a) in g.pos.iter().zip(&g.radius).zip(&g.active).take(n) {
        if !*a {
            continue;
        }
        spheres += 1;
        let b = ((p.x.to_f64() / width * bins as f64) as usize).min(bins - 1);
        if let Some(t) = tops.get_mut(b) {
            *t = t.max(p.y.to_f64() + r.to_f64());
        }
    }
    let surface = tops.iter().take(bins).sum::<f64>() / bins as f64;
    let margin = 3.0 * mean_radius;
    let (x0, x1, y0, y1) = (margin, width - margin, margin, surface - margin);
    let mut area = 0.0;
    for ((p, r), a) in g.pos.iter().zip(&g.radius).zip(&g.active).take(n) {
        let (x, y) = (p.x.to_f64(), p.y.to_f64());
        if *a && x >= x0 && x < x1 && y >= y0 && y < y1 {
            area += core::f64::consts::PI * r.to_f64() * r.to_f64();
        }
    }
    let window = (x1 - x0).max(0.0) * (y1 - y0).max(0.0);
    let mut max_overlap = 0.0f64;
    world.for_each_overlap(|_, _, overlap| max_overlap = max_overlap.max(overlap.to_f64()));
    BedStats {
        surface,
        area_fraction: if window > 0.0 { area / window } else { 0.0 },
        max_overlap_ratio: max_overlap / mean_radius,
        energy_per_sphere: g.kinetic_energy().to_f64() / spheres.max(1) as f64,
        spheres,
    }
}

/// The free surface of a bed over a strip of its width (see [`surface_relief`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceRelief {
    /// Lowest column top in the strip (m; 0 for a column without spheres: the floor).
    pub lowest: f64,
    /// Highest column top in the strip (m).
    pub highest: f64,
    /// Mean column top (m).
    pub mean: f64,
    /// Columns in the strip.
    pub columns: u32,
}

impl SurfaceRelief {
    /// Highest minus lowest column top (m).
    pub fn relief(&self) -> f64 {
        self.highest - self.lowest
    }
}

/// The free surface of `world` over `x0 ≤ x < x1`: the top of the highest active sphere in
/// each of the columns `column` wide that tile the strip (at most 512; a last, narrower
/// column included), as `bed_stats` measures the whole width. Under the rover's footprint
/// this tells how flat the ground it is set on is. A column that holds no sphere centre
/// reads as the floor, so make `column` at least the spheres' spacing (a mean diameter
/// in a settled bed).
///
/// Returns `None` for an empty or non-finite strip or a column width ≤ 0.
pub fn surface_relief<R: Real, const N: usize, const K: usize, const C: usize, const M: usize>(
    world: &World<R, N, K, C, M>,
    x0: f64,
    x1: f64,
    column: f64,
) -> Option<SurfaceRelief> {
    if !(x0.is_finite() && x1.is_finite() && column.is_finite() && x1 > x0 && column > 0.0) {
        return None;
    }
    let columns = (libm::ceil((x1 - x0) / column) as usize).clamp(1, SURFACE_COLUMNS);
    let mut tops = [0.0f64; SURFACE_COLUMNS];
    let g = &world.grains();
    for ((p, r), a) in g.pos.iter().zip(&g.radius).zip(&g.active).take(g.len()) {
        let x = p.x.to_f64();
        if !*a || x < x0 || x >= x1 {
            continue;
        }
        let c = (((x - x0) / (x1 - x0) * columns as f64) as usize).min(columns - 1);
        if let Some(t) = tops.get_mut(c) {
            *t = t.max(p.y.to_f64() + r.to_f64());
        }
    }
    let tops = tops.get(..columns)?;
    Some(SurfaceRelief {
        lowest: tops.iter().copied().fold(f64::INFINITY, f64::min),
        highest: tops.iter().copied().fold(0.0, f64::max),
        mean: tops.iter().sum::<f64>() / columns as f64,
        columns: columns as u32,
    })
}

#[cfg(test)]
mod tests {
    use super::super::tests::{W, graded};
    use super::*;
    use crate::bed::place_lattice;

    #[test]
    fn surface_relief_measures_the_column_tops() {
        let p = graded();
        let mut w = W::new();
        place_lattice(&mut w, &p).unwrap();
        let l = p.lattice().unwrap();
        let s = &l.surface;
        let r = p.mean_radius;
        // Over the fine layer: every column's top is the top row's height plus one radius
        // (r̄ ± 10 %).
        let top = s.top() - 0.5 * s.pitch_y;
        let f = surface_relief(&w, s.x0, s.x0 + 20.0 * s.pitch_x, s.pitch_x).unwrap();
        assert_eq!(f.columns, 20);
        assert!(f.lowest >= top + 0.9 * r - 1e-12 && f.highest <= top + 1.1 * r + 1e-12);
        assert!(f.relief() <= 0.2 * r + 1e-12 && f.lowest <= f.mean && f.mean <= f.highest);
        // Across the layer's edge the step down to the bare substrate shows.
        let sub_top = l.substrate.as_ref().unwrap().top();
        let e = surface_relief(&w, 0.0, 0.03, 2.0 * r).unwrap();
        assert!(e.lowest < sub_top && e.highest > top, "{e:?}");
        // An empty strip is the floor; bad strips are refused.
        let empty = surface_relief(&W::new(), 0.0, 0.01, 1e-3).unwrap();
        assert_eq!((empty.lowest, empty.highest, empty.columns), (0.0, 0.0, 10));
        for (x0, x1, c) in [(0.02, 0.01, 1e-3), (0.0, 0.01, 0.0), (0.0, f64::NAN, 1e-3)] {
            assert_eq!(surface_relief(&w, x0, x1, c), None);
        }
    }
}
