//! Settling a bed: the spheres placed on their lattice settle under the preparation
//! gravity (a graded bed in two phases: the substrate under the held fine layer, then
//! the whole bed), then the gravity is unloaded to the scenario's and the bed relaxed.

use core::fmt;

use rand_core::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;

use super::lattice::{Layer, uniform};
use super::{BedParamError, BedParams, BedStats, SurfaceSpan, bed_stats, place_lattice};
use crate::error::{ParamError, SetupError, StepError};
use crate::math::{Real, Vec2, lit};
use crate::world::World;

/// What preparing a bed did and what it gave.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct BedReport {
    /// Steps spent settling under the preparation gravity.
    pub settle_steps: u64,
    /// Steps spent relaxing under the scenario gravity.
    pub relax_steps: u64,
    /// Mean kinetic energy per sphere at the end of settling (J).
    pub settle_energy: f64,
    /// The threshold it had to fall below (J).
    pub energy_threshold: f64,
    /// Statistics of the final bed.
    pub stats: BedStats,
}

/// Failure to prepare, save or load a bed.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum BedError {
    /// Bad parameters or a capacity too small for the bed.
    Setup(SetupError),
    /// The simulation failed.
    Step(StepError),
    /// The kinetic energy did not fall below the threshold within the maximum time.
    NotSettled {
        /// Mean kinetic energy per sphere when giving up (J).
        energy: f64,
    },
    /// The bytes are not a saved bed of this precision and capacity (bad magic/version,
    /// truncated, or inconsistent records).
    Decode,
    /// The output buffer is too small.
    BufferTooSmall,
}

impl From<SetupError> for BedError {
    fn from(e: SetupError) -> Self {
        BedError::Setup(e)
    }
}
impl From<ParamError> for BedError {
    fn from(e: ParamError) -> Self {
        BedError::Setup(SetupError::Param(e))
    }
}
impl From<StepError> for BedError {
    fn from(e: StepError) -> Self {
        BedError::Step(e)
    }
}

impl fmt::Display for BedError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BedError::Setup(e) => write!(f, "bed set-up: {e}"),
            BedError::Step(e) => write!(f, "bed simulation: {e}"),
            BedError::NotSettled { energy } => write!(
                f,
                "bed did not settle (kinetic energy per sphere {energy:e} J)"
            ),
            BedError::Decode => {
                f.write_str("not a valid saved bed for this precision and capacity")
            }
            BedError::BufferTooSmall => f.write_str("buffer too small for the bed"),
        }
    }
}

impl core::error::Error for BedError {}

/// Steps between kinetic-energy checks while settling.
const CHECK_EVERY: u64 = 200;

/// Put the surface layer's spheres (the first ones) back on their lattice sites, at rest:
/// the sites are replayed from the seed, so nothing is stored. Placed through
/// [`World::place_spheres`], which keeps the neighbour list.
fn hold_surface<R: Real, const N: usize, const K: usize, const C: usize, const M: usize>(
    world: &mut World<R, N, K, C, M>,
    l: &Layer,
    params: &BedParams,
) -> Result<(), BedError> {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(params.seed);
    let spread = params.radius_spread;
    let r_max = l.mean_radius * (1.0 + spread);
    let slack_x = 0.5 * (l.pitch_x - 2.0 * r_max);
    let mut k = 0usize;
    world.place_spheres(|spheres| {
        l.for_each_site(|x, y| {
            let _radius = uniform(&mut rng);
            let jitter = slack_x * (2.0 * uniform(&mut rng) - 1.0);
            spheres.place(
                k,
                Vec2::new(lit(x + jitter), lit(y)),
                Vec2::zeros(),
                R::ZERO,
            );
            k += 1;
            Ok(())
        })
    })
}

/// Prepare a bed in `world`: lattice, settle under the preparation gravity, switch to
/// the scenario gravity and relax.
///
/// # Errors
/// Invalid parameters, a simulation failure, or no settling within the maximum time.
pub fn build_bed<R: Real, const N: usize, const K: usize, const C: usize, const M: usize>(
    world: &mut World<R, N, K, C, M>,
    params: &BedParams,
) -> Result<BedReport, BedError> {
    build_bed_with_progress(world, params, &mut |_, _| {})
}

/// [`build_bed`], calling `progress(simulated_time, energy_per_sphere)` at every check.
///
/// # Errors
/// As [`build_bed`].
pub fn build_bed_with_progress<
    R: Real,
    const N: usize,
    const K: usize,
    const C: usize,
    const M: usize,
>(
    world: &mut World<R, N, K, C, M>,
    params: &BedParams,
    progress: &mut dyn FnMut(f64, f64),
) -> Result<BedReport, BedError> {
    place_lattice(world, params)?;
    let dt = world.dt().to_f64();
    params
        .preparation_steps(dt)
        .map_err(|e| BedError::Setup(e.into()))?;
    let species_threshold = |scale: f64| {
        let r = scale * params.mean_radius;
        let mass = 4.0 / 3.0 * core::f64::consts::PI * r * r * r * params.sand.density / scale;
        params.settle_energy_ratio * mass * params.prep_gravity * r
    };
    let threshold = species_threshold(1.0);
    let min_steps = libm::ceil(params.min_settle_time / dt) as u64;
    let max_steps = libm::ceil(params.max_settle_time / dt) as u64;
    if let Some(graded) = params.layout.graded() {
        // A graded bed settles in two phases. First the substrate, with the fine layer
        // held at its lattice sites above it: in the loose initial lattice the
        // substrate's pores are wider than a fine sphere, and a free fine layer would rain
        // into them. Then the fine layer, still a lattice at rest, is lowered until its
        // bottom row touches the highest substrate sphere under it (dropped from its
        // initial height it would splash into a bumpy surface), let go, and the whole bed
        // settles as a uniform one does. Settled, the substrate's pores are too small to
        // let fine spheres through (checked in tests/graded_bed.rs). With a level fill
        // (`Graded::level`), the fine layer is poured to a level top instead of lowered as
        // a block (`fill_to_level`).
        let l = params.lattice()?;
        let fine = graded.surface_count as usize;
        let inlaid = matches!(graded.span, SurfaceSpan::Inlaid { .. });
        let coarse = (params.count as usize).saturating_sub(fine).max(1);
        let coarse_threshold = species_threshold(graded.substrate_grain);
        let start = world.steps();
        // An inlaid layer is held as a block that follows the substrate down as it
        // compacts (lowered onto it at every check): held where it was placed, it would
        // leave a gap beneath it that the shoulders beside it would fall into.
        let mut block = l.surface;
        loop {
            for _ in 0..CHECK_EVERY {
                world.step()?;
                hold_surface(world, &block, params)?;
            }
            if inlaid {
                block.y0 = block.y0.min(floor_under(world, &block, fine));
                hold_surface(world, &block, params)?;
            }
            let energy = world.grains().kinetic_energy().to_f64() / coarse as f64;
            progress(world.time().to_f64(), energy);
            if world.steps() - start >= min_steps && energy < coarse_threshold {
                break;
            }
            if world.steps() - start >= max_steps {
                return Err(BedError::NotSettled { energy });
            }
        }
        let s = &l.surface;
        if graded.level {
            fill_to_level(world, s, params)?;
            return finish_settling(world, params, progress, threshold, min_steps, max_steps);
        }
        if inlaid {
            // Already resting on the substrate, confined by the shoulders.
            return finish_settling(world, params, progress, threshold, min_steps, max_steps);
        }
        let reach = graded.substrate_grain * params.mean_radius * (1.0 + params.radius_spread);
        let (x_lo, x_hi) = (
            s.x0 - reach,
            s.x0 + f64::from(s.columns.get()) * s.pitch_x + reach,
        );
        let g = &world.grains();
        let mut floor = 0.0f64;
        for i in fine..g.len() {
            if let (Some(p), Some(r)) = (g.pos.get(i), g.radius.get(i)) {
                let (x, y) = (p.x.to_f64(), p.y.to_f64());
                if (x_lo..=x_hi).contains(&x) {
                    floor = floor.max(y + r.to_f64());
                }
            }
        }
        let lowered = Layer { y0: floor, ..*s };
        hold_surface(world, &lowered, params)?;
    }
    finish_settling(world, params, progress, threshold, min_steps, max_steps)
}

/// Stream of the generator that jitters a level-filled layer (independent of the lattice's).
const LEVEL_FILL_STREAM: u64 = 0x6c65_7665_6c5f_6669;

/// The lowest centre height a sphere of radius ≤ `r_max` may take in the column centred at
/// `x` (jittered by up to ±`slack`) without overlapping a substrate sphere (index ≥ `fine`)
/// or the floor.
fn column_base<R: Real, const N: usize, const K: usize, const C: usize, const M: usize>(
    world: &World<R, N, K, C, M>,
    fine: usize,
    x: f64,
    slack: f64,
    r_max: f64,
) -> f64 {
    let g = &world.grains();
    let mut base = r_max;
    for (p, r) in g.pos.iter().zip(&g.radius).take(g.len()).skip(fine) {
        let (xs, ys, reach) = (p.x.to_f64(), p.y.to_f64(), r.to_f64() + r_max);
        let dx = ((x - xs).abs() - slack).max(0.0);
        if dx < reach {
            base = base.max(ys + libm::sqrt(reach * reach - dx * dx));
        }
    }
    base
}

/// Lattice sites of a column from `base` up with pitch `pitch`, at heights ≤ `level`.
fn sites_below(base: f64, pitch: f64, level: f64) -> u64 {
    if level < base {
        0
    } else {
        libm::floor((level - base) / pitch) as u64 + 1
    }
}

/// Pour the fine layer (`layer`, the first `layer.count` spheres, still held on its lattice
/// above the settled substrate) to a level top: each of the layer's lattice columns is
/// stacked at the lattice's vertical pitch from the substrate under it (its
/// [`column_base`]), and the layer takes the `layer.count` lowest of these sites, so that
/// every column ends at the same height to within one pitch (ties at that height go to
/// the columns from the left). The spheres keep their radii, are placed at rest with a
/// seeded horizontal jitter within their column, and touch neither each other nor the
/// substrate.
///
/// # Errors
/// [`BedParamError::Headroom`] if the level would reach the domain's top.
fn fill_to_level<R: Real, const N: usize, const K: usize, const C: usize, const M: usize>(
    world: &mut World<R, N, K, C, M>,
    layer: &Layer,
    params: &BedParams,
) -> Result<(), BedError> {
    let fine = (layer.count as usize).min(world.grains().len());
    let r_max = layer.mean_radius * (1.0 + params.radius_spread);
    let slack = 0.5 * (layer.pitch_x - 2.0 * r_max);
    let pitch = layer.pitch_y;
    let column_x = |c: u32| layer.x0 + (c as f64 + 0.5) * layer.pitch_x;
    let count_at = |world: &World<R, N, K, C, M>, level: f64| -> u64 {
        (0..layer.columns.get())
            .map(|c| {
                sites_below(
                    column_base(world, fine, column_x(c), slack, r_max),
                    pitch,
                    level,
                )
            })
            .sum()
    };
    // Bisect for the level at which the site count reaches `fine`:
    // count(lo) < fine ≤ count(hi).
    let mut lo = -pitch;
    let mut hi = world.height().to_f64();
    if count_at(world, hi) < fine as u64 {
        return Err(ParamError::Bed(BedParamError::Headroom).into());
    }
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if !(mid > lo && mid < hi) {
            break;
        }
        if count_at(world, mid) >= fine as u64 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    if hi + r_max >= world.height().to_f64() {
        return Err(ParamError::Bed(BedParamError::Headroom).into());
    }
    let mut at_level = (fine as u64).saturating_sub(count_at(world, lo));
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(params.seed ^ LEVEL_FILL_STREAM);
    let mut i = 0usize;
    for c in 0..layer.columns.get() {
        let x = column_x(c);
        let mut y = column_base(world, fine, x, slack, r_max);
        while y <= hi && i < fine {
            if y > lo {
                if at_level == 0 {
                    break;
                }
                at_level -= 1;
            }
            let jitter = slack * (2.0 * uniform(&mut rng) - 1.0);
            let g = world.grains_mut();
            if let (Some(p), Some(v), Some(w)) =
                (g.pos.get_mut(i), g.vel.get_mut(i), g.omega.get_mut(i))
            {
                *p = Vec2::new(lit(x + jitter), lit(y));
                *v = Vec2::zeros();
                *w = R::ZERO;
            }
            i += 1;
            y += pitch;
        }
    }
    Ok(())
}

/// The height to which a held block of fine spheres (`block`, the first `fine` spheres)
/// can come down: the highest point of the substrate spheres below its bottom (centres
/// below it) that reach under its span.
fn floor_under<R: Real, const N: usize, const K: usize, const C: usize, const M: usize>(
    world: &World<R, N, K, C, M>,
    block: &Layer,
    fine: usize,
) -> f64 {
    let (x_lo, x_hi) = (
        block.x0,
        block.x0 + f64::from(block.columns.get()) * block.pitch_x,
    );
    let g = &world.grains();
    let mut floor = 0.0f64;
    for (p, r) in g.pos.iter().zip(&g.radius).take(g.len()).skip(fine) {
        let (x, y, r) = (p.x.to_f64(), p.y.to_f64(), r.to_f64());
        let dx = (x_lo - x).max(x - x_hi).max(0.0);
        if y < block.y0 && dx < r {
            floor = floor.max(y + libm::sqrt(r * r - dx * dx));
        }
    }
    floor
}

/// The common end of [`build_bed_with_progress`]: every sphere free, settle until the
/// kinetic energy per sphere falls below `threshold`, then unload the gravity gently.
fn finish_settling<R: Real, const N: usize, const K: usize, const C: usize, const M: usize>(
    world: &mut World<R, N, K, C, M>,
    params: &BedParams,
    progress: &mut dyn FnMut(f64, f64),
    threshold: f64,
    min_steps: u64,
    max_steps: u64,
) -> Result<BedReport, BedError> {
    let dt = world.dt().to_f64();
    let start = world.steps();
    let mut settle_energy;
    loop {
        for _ in 0..CHECK_EVERY {
            world.step()?;
        }
        let n = world.grains().active_count().max(1);
        settle_energy = world.grains().kinetic_energy().to_f64() / n as f64;
        progress(world.time().to_f64(), settle_energy);
        if world.steps() - start >= min_steps && settle_energy < threshold {
            break;
        }
        if world.steps() - start >= max_steps {
            return Err(BedError::NotSettled {
                energy: settle_energy,
            });
        }
    }
    let settle_steps = world.steps();
    // Unload gently: gravity falls geometrically from the preparation value to the
    // scenario value over the first half of the relaxation (a sudden switch releases the
    // contacts' elastic energy at once and launches the surface layer), then holds.
    let relax_steps = libm::ceil(params.relax_time / dt) as u64;
    let ramp_steps = (relax_steps / 2).max(1);
    let (g0, g1) = (params.prep_gravity, params.gravity.max(0.0));
    for k in 0..relax_steps {
        let g = if k < ramp_steps && g1 > 0.0 {
            g0 * libm::pow(g1 / g0, (k + 1) as f64 / ramp_steps as f64)
        } else if k < ramp_steps {
            g0 * (1.0 - (k + 1) as f64 / ramp_steps as f64)
        } else {
            g1
        };
        world.set_gravity(lit(g))?;
        world.step()?;
    }
    world.set_gravity(lit(g1))?;
    Ok(BedReport {
        settle_steps,
        relax_steps,
        settle_energy,
        energy_threshold: threshold,
        stats: bed_stats(world, params.mean_radius),
    })
}

#[cfg(test)]
mod tests {
    use super::super::tests::{W, graded};
    use super::*;
    use crate::bed::Graded;

    #[test]
    fn a_level_fill_tops_every_column_at_one_height() {
        let mut p = graded();
        p.layout = Graded::new(3.0, 126).plateau(0.03).poured_level().into();
        let l = p.lattice().unwrap();
        let s = &l.surface;
        let mut w = W::new();
        place_lattice(&mut w, &p).unwrap();
        // A substrate with a 3 mm step: its columns left of the box's middle raised.
        let fine = s.count as usize;
        for i in fine..w.grains().len() {
            if w.grains().pos[i].x < 0.03 {
                w.grains_mut().pos[i].y += 3.0e-3;
            }
        }
        let before = w.grains().pos;
        fill_to_level(&mut w, s, &p).unwrap();
        let g = &w.grains();
        assert_eq!(
            &g.pos[fine..g.len()],
            &before[fine..g.len()],
            "substrate untouched"
        );
        // Every fine sphere in one of the layer's columns; per column its count and top.
        let mut count = [0u32; 21];
        let mut top = [f64::NEG_INFINITY; 21];
        for i in 0..fine {
            let c = libm::floor((g.pos[i].x - s.x0) / s.pitch_x);
            assert!((0.0..21.0).contains(&c), "sphere {i} outside the layer");
            count[c as usize] += 1;
            top[c as usize] = top[c as usize].max(g.pos[i].y);
            assert_eq!((g.vel[i], g.omega[i]), (Vec2::zeros(), 0.0), "at rest");
        }
        assert_eq!(count.iter().sum::<u32>(), 126);
        let (lo, hi) = top
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), t| {
                (a.min(*t), b.max(*t))
            });
        assert!(
            hi - lo <= s.pitch_y + 1e-12,
            "level within one pitch: {lo}..{hi}"
        );
        // The raised half takes fewer spheres: 3 mm is 2.1 lattice pitches of 1.41 mm.
        let left: u32 = count[..10].iter().sum();
        let right: u32 = count[11..].iter().sum();
        let per_column = (right as f64 - left as f64) / 10.0;
        assert!((1.2..3.2).contains(&per_column), "{count:?}");
        // Nothing overlaps.
        let mut overlaps = 0;
        w.for_each_overlap(|_, _, _| overlaps += 1);
        assert_eq!(overlaps, 0);
    }
}
