//! The bed's starting lattice: the layers its spheres are placed in (a fine layer on an
//! optional coarse substrate, and an inlaid layer's shoulders), and the seeded jittered
//! placement of the spheres on their sites.

use core::num::NonZeroU32;

use rand_core::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

use super::{BedError, BedParamError, BedParams, LayoutError, SurfaceSpan};
use crate::error::{Capacity, CapacityError, ParamError, SetupError};
use crate::math::{Real, Vec2, lit};
use crate::world::World;

impl BedParams {
    /// The bed's starting lattice, every parameter it depends on checked.
    pub(super) fn lattice(&self) -> Result<Lattice, ParamError> {
        if !(self.mean_radius.is_finite() && self.mean_radius > 0.0) {
            return Err(BedParamError::MeanRadius.into());
        }
        if !(self.radius_spread.is_finite() && (0.0..0.5).contains(&self.radius_spread)) {
            return Err(BedParamError::RadiusSpread.into());
        }
        if self.count == 0 {
            return Err(BedParamError::SphereCount.into());
        }
        if !(self.headroom.is_finite() && self.headroom >= 0.0) {
            return Err(BedParamError::Headroom.into());
        }
        for t in [self.prep_gravity, self.gravity] {
            if !(t.is_finite() && t >= 0.0) {
                return Err(BedParamError::Gravity.into());
            }
        }
        for t in [
            self.settle_energy_ratio,
            self.min_settle_time,
            self.max_settle_time,
            self.relax_time,
        ] {
            if !(t.is_finite() && t >= 0.0) {
                return Err(BedParamError::Settling.into());
            }
        }
        if !(self.prep_gravity > 0.0 && self.settle_energy_ratio > 0.0) {
            return Err(BedParamError::Settling.into());
        }
        self.layout
            .check(self.count, self.width, self.radius_spread)?;
        let Some(graded) = self.layout.graded() else {
            let fine = Layer::new(0.0, self.width, self.mean_radius, self.radius_spread)
                .ok_or(BedParamError::Width)?;
            let surface = fine.with_rows(self.count, 0.0);
            let top = surface.top() + surface.pitch_y;
            return Ok(Lattice {
                surface,
                substrate: None,
                shoulders: None,
                top,
            });
        };
        let surface_count = graded.surface_count;
        let substrate_count = self.count - surface_count;
        let coarse = Layer::new(
            0.0,
            self.width,
            graded.substrate_grain * self.mean_radius,
            self.radius_spread,
        )
        .ok_or(BedParamError::Width)?;
        // The substrate fills whole rows from the floor; the fine layer lies on top of it,
        // centred, as wide as its span. It is placed on the lattice's top and lowered onto
        // the settled substrate before it settles itself (`build_bed`).
        let (x0, w) = match graded.span.width() {
            None => (0.0, self.width),
            Some(w) => (0.5 * (self.width - w), w),
        };
        let fine = Layer::new(x0, w, self.mean_radius, self.radius_spread).ok_or(
            if graded.span.width().is_some() {
                ParamError::Layout(LayoutError::NarrowSurface)
            } else {
                ParamError::Bed(BedParamError::Width)
            },
        )?;
        let fine_rows = surface_count.div_ceil(fine.columns.get());
        // An inlaid layer: the substrate's columns clear of the pocket (whole lattice
        // cells outside it) carry shoulder rows, as many as make the layer's height.
        let shoulders = if let SurfaceSpan::Inlaid { .. } = graded.span {
            let per_side = NonZeroU32::new(libm::floor(x0 / coarse.pitch_x) as u32)
                .ok_or(LayoutError::NoShoulderRoom)?;
            let height = fine_rows as f64 * fine.pitch_y;
            let rows = (libm::round(height / coarse.pitch_y) as u32).max(1);
            let count = per_side
                .get()
                .checked_mul(rows)
                .and_then(|n| n.checked_mul(2));
            let needed = count.and_then(|n| n.checked_add(coarse.columns.get()));
            match (count, needed) {
                (Some(count), Some(needed)) if substrate_count >= needed => {
                    Some((per_side, rows, count))
                }
                // Not a full substrate row under the pocket.
                _ => return Err(LayoutError::ShoulderSpheres.into()),
            }
        } else {
            None
        };
        let shoulder_count = shoulders.map_or(0, |(_, _, n)| n);
        let mut substrate = coarse.with_rows(substrate_count - shoulder_count, 0.0);
        substrate.balanced = true;
        let floor = substrate.top();
        let shoulders = shoulders.map(|(per_side, rows, count)| {
            let side = Layer {
                count: count / 2,
                columns: per_side,
                rows,
                y0: floor,
                ..substrate
            };
            let right_x0 = substrate.x0
                + f64::from(substrate.columns.get().saturating_sub(per_side.get()))
                    * substrate.pitch_x;
            [
                side,
                Layer {
                    x0: right_x0,
                    ..side
                },
            ]
        });
        let mut surface = fine.with_rows(surface_count, floor);
        surface.balanced = true;
        let shoulder_top = shoulders.as_ref().map_or(0.0, |[l, _]| l.top());
        let top = surface.top().max(shoulder_top) + surface.pitch_y;
        Ok(Lattice {
            surface,
            substrate: Some(substrate),
            shoulders,
            top,
        })
    }
}

/// The spheres' starting positions: a fine layer on top of an optional coarse one, and,
/// for an inlaid fine layer, the substrate's shoulders left and right of it.
pub(super) struct Lattice {
    pub(super) surface: Layer,
    pub(super) substrate: Option<Layer>,
    pub(super) shoulders: Option<[Layer; 2]>,
    pub(super) top: f64,
}

impl Lattice {
    /// Spheres per lattice column, the surface layer's and the substrate's added
    /// ([`BED_DEPTH`]).
    pub(super) fn depth(&self) -> f64 {
        let per_column = |l: &Layer| f64::from(l.count) / f64::from(l.columns.get());
        per_column(&self.surface) + self.substrate.as_ref().map_or(0.0, per_column)
    }
}

/// `count` spheres of mean radius `mean_radius` on lattice sites in rows from `y0` up,
/// in columns from `x0`.
#[derive(Clone, Copy)]
pub(super) struct Layer {
    pub(super) count: u32,
    pub(super) mean_radius: f64,
    pub(super) x0: f64,
    pub(super) columns: NonZeroU32,
    pub(super) pitch_x: f64,
    pub(super) pitch_y: f64,
    pub(super) rows: u32,
    pub(super) y0: f64,
    /// Fill a partial last row from the walls inwards (graded beds) instead of from the
    /// left (uniform beds, as they always were).
    pub(super) balanced: bool,
}

impl Layer {
    pub(super) fn new(x0: f64, width: f64, mean_radius: f64, spread: f64) -> Option<Self> {
        let r_max = mean_radius * (1.0 + spread);
        let pitch = 2.0 * r_max * 1.02;
        if !(width.is_finite() && width >= 2.0 * pitch) {
            return None;
        }
        let columns = NonZeroU32::new(libm::floor(width / pitch) as u32)?;
        Some(Layer {
            count: 0,
            mean_radius,
            x0,
            columns,
            pitch_x: width / f64::from(columns.get()),
            pitch_y: pitch,
            rows: 0,
            y0: 0.0,
            balanced: false,
        })
    }

    pub(super) fn with_rows(&self, count: u32, y0: f64) -> Self {
        Layer {
            count,
            rows: count.div_ceil(self.columns.get()),
            y0,
            ..*self
        }
    }

    pub(super) fn top(&self) -> f64 {
        self.y0 + self.rows as f64 * self.pitch_y
    }

    fn site(&self, row: u32, col: u32) -> (f64, f64) {
        (
            self.x0 + (col as f64 + 0.5) * self.pitch_x,
            self.y0 + 0.5 * self.pitch_y + row as f64 * self.pitch_y,
        )
    }

    /// Sites in placement order: row by row; a partial last row from the left, or, if
    /// `balanced`, from the walls inwards alternately so that it stays left–right balanced.
    pub(super) fn for_each_site(
        &self,
        mut f: impl FnMut(f64, f64) -> Result<(), BedError>,
    ) -> Result<(), BedError> {
        let columns = self.columns.get();
        let full_rows = self.count / self.columns;
        for row in 0..full_rows {
            for col in 0..columns {
                let (x, y) = self.site(row, col);
                f(x, y)?;
            }
        }
        let left = self.count % self.columns;
        for k in 0..left {
            let col = if !self.balanced {
                k
            } else if k % 2 == 0 {
                k / 2
            } else {
                columns - 1 - k / 2
            };
            let (x, y) = self.site(full_rows, col);
            f(x, y)?;
        }
        Ok(())
    }
}

/// Uniform deviate in [0, 1) from the top 53 bits.
pub(super) fn uniform(rng: &mut Xoshiro256PlusPlus) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// Configure `world` and fill it with the bed's lattice of spheres (not yet settled).
///
/// # Errors
/// Invalid parameters or capacities.
pub fn place_lattice<R: Real, const N: usize, const K: usize, const C: usize, const M: usize>(
    world: &mut World<R, N, K, C, M>,
    params: &BedParams,
) -> Result<(), BedError> {
    let cfg = params.world_config()?;
    let l = params.lattice()?;
    fits_capacity::<N>(params.count as usize)?;
    world.configure(&cfg)?;
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(params.seed);
    // The fine surface layer first: contact histories live with the lower index, so the
    // fine spheres keep those of their (few) coarse neighbours, and a coarse sphere, which
    // can touch a dozen fine ones, keeps only its coarse neighbours'.
    place_layer(world, &l.surface, params.radius_spread, &mut rng)?;
    if let Some(substrate) = &l.substrate {
        place_layer(world, substrate, params.radius_spread, &mut rng)?;
    }
    for side in l.shoulders.iter().flatten() {
        place_layer(world, side, params.radius_spread, &mut rng)?;
    }
    Ok(())
}

/// [`Capacity::Particles`] unless `count` spheres fit a world of capacity `N`.
pub(super) fn fits_capacity<const N: usize>(count: usize) -> Result<(), BedError> {
    if count > N {
        return Err(SetupError::Capacity(CapacityError {
            what: Capacity::Particles,
            limit: N as u32,
        })
        .into());
    }
    Ok(())
}

fn place_layer<R: Real, const N: usize, const K: usize, const C: usize, const M: usize>(
    world: &mut World<R, N, K, C, M>,
    l: &Layer,
    spread: f64,
    rng: &mut Xoshiro256PlusPlus,
) -> Result<(), BedError> {
    let r_max = l.mean_radius * (1.0 + spread);
    let slack_x = 0.5 * (l.pitch_x - 2.0 * r_max);
    l.for_each_site(|x, y| {
        let radius = l.mean_radius * (1.0 + spread * (2.0 * uniform(rng) - 1.0));
        let jitter = slack_x * (2.0 * uniform(rng) - 1.0);
        world.add_sphere(Vec2::new(lit(x + jitter), lit(y)), lit(radius))?;
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::super::tests::{W, graded};
    use super::*;
    use crate::bed::Graded;

    /// The x of a layer's first `M` sites in placement order, and how many sites it has.
    fn site_xs<const M: usize>(l: &Layer) -> ([f64; M], usize) {
        let mut xs = [0.0f64; M];
        let mut k = 0;
        l.for_each_site(|x, _| {
            if let Some(v) = xs.get_mut(k) {
                *v = x;
            }
            k += 1;
            Ok(())
        })
        .unwrap();
        (xs, k)
    }

    #[test]
    fn a_graded_lattice_stacks_the_layers() {
        let l = graded().lattice().unwrap();
        let sub = l.substrate.as_ref().unwrap();
        // 140 substrate spheres: 10 full rows of 14 columns (4.24 mm pitch) from the floor.
        assert_eq!(
            (sub.columns.get(), sub.rows, sub.count, sub.y0),
            (14, 10, 140, 0.0)
        );
        // 126 fine spheres: 6 rows of 21 columns in the middle 30 mm, on the substrate's top.
        let s = &l.surface;
        assert_eq!((s.columns.get(), s.rows, s.count), (21, 6, 126));
        assert!((s.x0 - 0.015).abs() < 1e-15 && (s.y0 - sub.top()).abs() < 1e-15);
        assert!((l.top - (s.top() + s.pitch_y)).abs() < 1e-15);
        let (xs, k) = site_xs::<126>(s);
        assert_eq!(k, 126);
        assert!(xs.iter().all(|x| (0.015..0.045).contains(x)));
    }

    #[test]
    fn an_inlaid_layer_sits_between_shoulders_of_its_height() {
        // 14 substrate columns of 4.29 mm; the 30 mm pocket leaves 3 whole columns on
        // each side, and its 6 fine rows (8.48 mm) match 2 coarse rows (8.48 mm).
        let mut p = graded();
        p.count += 12;
        p.layout = Graded::new(3.0, 126).inlaid(0.03).into();
        let l = p.lattice().unwrap();
        let sub = l.substrate.as_ref().unwrap();
        let [left, right] = l.shoulders.as_ref().unwrap();
        assert_eq!((sub.count, sub.rows), (140, 10));
        let s = &l.surface;
        assert!(
            (s.y0 - sub.top()).abs() < 1e-15,
            "the layer lies in the pocket"
        );
        for side in [left, right] {
            assert_eq!((side.count, side.columns.get(), side.rows), (6, 3, 2));
            assert!((side.y0 - sub.top()).abs() < 1e-15);
            assert!((side.top() - s.top()).abs() < 0.5 * side.pitch_y, "level");
        }
        // Whole lattice cells clear of the pocket: a shoulder sphere cannot reach into it.
        let r_max = 3.0 * p.mean_radius * 1.1;
        let (xl, _) = site_xs::<6>(left);
        let (xr, _) = site_xs::<6>(right);
        let slack = 0.5 * (sub.pitch_x - 2.0 * r_max);
        assert!(
            xl.iter().all(|x| x + slack + r_max <= 0.015 + 1e-12),
            "{xl:?}"
        );
        assert!(
            xr.iter().all(|x| x - slack - r_max >= 0.045 - 1e-12),
            "{xr:?}"
        );
        let mut w = W::new();
        place_lattice(&mut w, &p).unwrap();
        assert_eq!(w.grains().len(), 278);
        let mut overlaps = 0;
        w.for_each_overlap(|_, _, _| overlaps += 1);
        assert_eq!(overlaps, 0);
        // Refused: no room beside the pocket, no full row under it.
        let mut no_room = p;
        no_room.layout = Graded::new(3.0, 126).inlaid(0.055).into();
        let mut no_floor = p;
        no_floor.count = 126 + 12 + 13;
        // Absurd sizes are refused, not overflowed.
        let mut huge = p;
        huge.width = 1e12;
        huge.layout = Graded::new(3.0, 126).inlaid(0.5e12).into();
        for (q, e) in [
            (no_room, LayoutError::NoShoulderRoom),
            (no_floor, LayoutError::ShoulderSpheres),
            (huge, LayoutError::ShoulderSpheres),
        ] {
            assert_eq!(q.world_config().err(), Some(ParamError::Layout(e)), "{q:?}");
        }
    }

    #[test]
    fn a_layer_narrower_than_two_columns_breaks_its_own_rule() {
        // A surface layer of 2 mm holds one column of its 1.41 mm pitch: its width's rule.
        let mut p = graded();
        p.layout = Graded::new(3.0, 126).plateau(2.0e-3).into();
        assert_eq!(
            p.world_config().err(),
            Some(ParamError::Layout(LayoutError::NarrowSurface))
        );
        // A 2 mm box, the spheres wall to wall: the box's.
        let mut q = graded();
        q.layout = crate::bed::BedLayout::Uniform;
        q.width = 2.0e-3;
        assert_eq!(
            q.world_config().err(),
            Some(ParamError::Bed(BedParamError::Width))
        );
    }

    #[test]
    fn a_partial_row_is_balanced_only_in_graded_layers() {
        let mut l = Layer::new(0.0, 0.1, 1e-3, 0.1).unwrap().with_rows(5, 0.0);
        let cols = |l: &Layer| {
            let (v, k) = site_xs::<5>(l);
            assert_eq!(k, 5);
            v
        };
        let uniform = cols(&l);
        assert!(uniform.windows(2).all(|w| w[1] > w[0]), "left to right");
        l.balanced = true;
        let graded = cols(&l);
        assert!(graded[0] < 0.01 && graded[1] > 0.09 && graded[2] < 0.01 && graded[3] > 0.09);
    }

    #[test]
    fn the_initial_lattice_has_no_overlap() {
        for p in [graded(), {
            // A full-width fine layer over a partial substrate row.
            let mut p = graded();
            p.count = 140 + 2 * 85 + 5;
            p.layout = Graded::new(3.0, 2 * 85).into();
            p
        }] {
            let mut w = W::new();
            place_lattice(&mut w, &p).unwrap();
            assert_eq!(w.grains().len(), p.count as usize);
            let mut overlaps = 0;
            w.for_each_overlap(|_, _, _| overlaps += 1);
            assert_eq!(overlaps, 0, "{p:?}");
        }
    }
}
